// The trip captures: GET /api/v1/captures (the list), GET /api/v1/captures/{name} (the CSV),
// plotted on a click and downloadable (fetched with the token, saved from a blob).
import { get, markAvailable, markNotAvailable, request, why } from './api.js';
import { el } from './dom.js';
import { plotCsv } from './charts.js';

/// The list's entries as {name, detail}: {captures: [{name, size_bytes, time, reason}]}
/// (docs/web-api.md), or a bare array of names.
export function captureEntries(body) {
  const list = Array.isArray(body) ? body : body?.captures ?? [];
  return list.map((c) => (typeof c === 'string' ? { name: c, detail: '' } : {
    name: c.name,
    detail: [c.time, c.reason, Number.isFinite(c.size_bytes) ? `${Math.round(c.size_bytes / 1024)} KiB` : ''].filter(Boolean).join(', '),
  }));
}

export class CaptureList {
  constructor(list, plot, panel) {
    this.list = list;
    this.plot = plot;
    this.panel = panel;
    this.names = '';
  }

  async poll() {
    const a = await get('/api/v1/captures');
    if (a.status === 404) return markNotAvailable(this.panel, '/api/v1/captures', a);
    if (!a.ok) return;
    markAvailable(this.panel);
    const entries = captureEntries(a.body);
    const names = entries.map((e) => e.name).join('|');
    if (names === this.names) return;
    this.names = names;
    if (!entries.length) {
      this.list.replaceChildren(el('li', { class: 'note', text: 'no trips captured' }));
      return;
    }
    this.list.replaceChildren(...entries.slice().reverse().map((e) => el('li', {},
      el('button', { class: 'link', text: e.name, onclick: () => this.show(e.name) }),
      el('span', { class: 'note', text: ` ${e.detail} ` }),
      el('button', { class: 'small', text: 'download', onclick: () => this.download(e.name) }))));
  }

  async fetchCsv(name) {
    const a = await request('GET', `/api/v1/captures/${encodeURIComponent(name)}`);
    if (!a.ok) throw new Error(why(a));
    return typeof a.body === 'string' ? a.body : JSON.stringify(a.body);
  }

  async show(name) {
    try {
      plotCsv(this.plot, await this.fetchCsv(name));
    } catch (e) {
      this.plot.replaceChildren(el('div', { class: 'error', text: e.message }));
    }
  }

  async download(name) {
    try {
      const url = URL.createObjectURL(new Blob([await this.fetchCsv(name)], { type: 'text/csv' }));
      const a = el('a', { href: url, download: name.endsWith('.csv') ? name : `${name}.csv` });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 1000);
    } catch (e) {
      this.plot.replaceChildren(el('div', { class: 'error', text: e.message }));
    }
  }
}
