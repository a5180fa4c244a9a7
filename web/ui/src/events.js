// The event list: GET /api/v1/events?since=N, followed by its `next`, newest first; the
// stream's event messages only make it ask again at once.
import { get, markAvailable, markNotAvailable } from './api.js';
import { el } from './dom.js';

const KEEP = 200;

function summary(e) {
  const skip = new Set(['t_s', 'time', 'type']);
  const parts = [];
  for (const [k, v] of Object.entries(e)) {
    if (skip.has(k)) continue;
    parts.push(`${k}=${typeof v === 'object' ? JSON.stringify(v) : v}`);
    if (parts.length >= 6) break;
  }
  return parts.join(' ');
}

export class EventList {
  constructor(list, panel, showNotices) {
    this.list = list;
    this.showNotices = showNotices;
    showNotices.addEventListener('change', () => this.render());
    this.panel = panel;
    this.next = 0;
    this.items = [];
    this.busy = false;
  }

  async poll() {
    if (this.busy) return;
    this.busy = true;
    try {
      for (;;) {
        const a = await get(`/api/v1/events?since=${this.next}`);
        if (a.status === 404) return markNotAvailable(this.panel, '/api/v1/events', a);
        if (!a.ok) return;
        markAvailable(this.panel);
        if (a.body.next < this.next) this.items = [];  // the log was replaced
        this.next = a.body.next;
        this.items.push(...a.body.events);
        if (this.items.length > KEEP) this.items.splice(0, this.items.length - KEEP);
        if (a.body.count < 1000) break;
      }
      this.render();
    } finally {
      this.busy = false;
    }
  }

  render() {
    // The loop's overrun notices come in bursts on a loaded machine: hidden unless asked for.
    const shown = this.items.filter((e) => this.showNotices.checked || e.type !== 'loop_notice');
    this.list.replaceChildren(...shown.slice().reverse().map((e) => el('li', { class: `ev ev-${e.type}` },
      el('span', { class: 'time', text: (e.time ?? '').slice(11, 19) }),
      el('span', { class: 'type', text: e.type }),
      el('span', { class: 'what', text: summary(e), title: JSON.stringify(e) }))));
  }
}
