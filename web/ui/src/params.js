// The gain editors, generated from GET /api/v1/params's schema: each change is first a dry
// run (POST /api/v1/params/validate: the margins, "stable by 34 deg at 200 Hz"), then, on
// Apply, a PATCH whose answer (the values now in effect, or the refusal) is shown after it.
import { get, markAvailable, markNotAvailable, request, why } from './api.js';
import { el, fmt } from './dom.js';

/// The merge patch that sets key ("section.name") to value.
export function patchFor(key, value) {
  const parts = key.split('.');
  const patch = {};
  let at = patch;
  parts.slice(0, -1).forEach((p) => { at = at[p] = {}; });
  at[parts[parts.length - 1]] = value;
  return patch;
}

function valueAt(params, key) {
  return key.split('.').reduce((o, p) => (o === undefined || o === null ? undefined : o[p]), params);
}

function checkText(c) {
  const parts = [c.accepted ? 'ok' : 'refused'];
  if (Number.isFinite(c.speed_hz)) parts.push(`at ${fmt(c.speed_hz)} Hz`);
  if (c.condition) parts.push(c.condition);
  if (Number.isFinite(c.margin)) parts.push(`margin ${fmt(c.margin, 3)}`);
  if (Number.isFinite(c.spectral_radius)) parts.push(`rho ${fmt(c.spectral_radius, 4)}`);
  return parts.join(' ');
}

function refusalText(a) {
  const b = a.body ?? {};
  const extra = [b.key, b.check, Number.isFinite(b.margin) ? `margin ${fmt(b.margin, 3)}` : '', Number.isFinite(b.speed_hz) ? `at ${fmt(b.speed_hz)} Hz` : ''].filter(Boolean).join(', ');
  return `${why(a)}${extra ? ` (${extra})` : ''}`;
}

export class ParamEditors {
  constructor(container, panel, revision) {
    this.container = container;
    this.panel = panel;
    this.revision = revision;
    this.rows = new Map();
    this.state = 'idle';
    this.loaded = false;
  }

  async load() {
    const a = await get('/api/v1/params');
    if (a.status === 404) return markNotAvailable(this.panel, '/api/v1/params', a);
    if (!a.ok) return;
    markAvailable(this.panel);
    if (!this.loaded) this.build(a.body.schema ?? []);
    this.loaded = true;
    this.show(a.body);
  }

  build(schema) {
    const sections = new Map();
    for (const s of schema) {
      const section = s.key.split('.')[0];
      if (!sections.has(section)) sections.set(section, []);
      sections.get(section).push(s);
    }
    const groups = [];
    for (const [section, keys] of sections) {
      const rows = keys.map((s) => this.row(s));
      groups.push(el('details', { open: true }, el('summary', { text: section }), ...rows));
    }
    this.container.replaceChildren(...groups);
  }

  row(s) {
    const name = s.key.split('.').slice(1).join('.');
    let input;
    if (s.type === 'boolean') input = el('input', { type: 'checkbox' });
    else if (s.type === 'number') input = el('input', { type: 'number', step: 'any', min: s.min, max: s.max });
    else input = el('input', { type: 'text' });
    input.dataset.key = s.key;
    const dry = el('div', { class: 'dry' });
    const answer = el('div', { class: 'answer-line' });
    const apply = el('button', { class: 'small', text: 'Apply', disabled: true });
    const read = () => (s.type === 'boolean' ? input.checked : s.type === 'number' ? Number(input.value) : input.value);
    let timer = 0;
    let checking;  // the value the dry run is for
    const edited = () => {
      // 'change' follows 'input' when the focus leaves (a click on Apply): the same value,
      // already checked; checking it again would disable the button under the click.
      if (read() === checking) return;
      checking = read();
      clearTimeout(timer);
      apply.disabled = true;
      dry.textContent = 'checking...';
      dry.className = 'dry';
      timer = setTimeout(() => this.validate(s, read(), dry, apply), 250);
    };
    input.addEventListener('input', edited);
    input.addEventListener('change', edited);
    apply.addEventListener('click', () => {
      checking = undefined;  // the next edit is checked, whatever its value
      this.apply(s, read(), answer, apply);
    });
    const range = s.type === 'number' ? `${s.min ?? ''}..${s.max ?? ''}` : '';
    const row = el('div', { class: 'param', 'data-key': s.key, title: s.doc ?? '' },
      el('label', { text: name }), input, el('span', { class: 'unit', text: s.unit ?? '' }), apply,
      el('span', { class: 'range', text: `${range}${s.live ? '' : ' (not while levitated)'}` }), dry, answer);
    this.rows.set(s.key, { s, input, row, apply });
    return row;
  }

  async validate(s, value, dry, apply) {
    const a = await request('POST', '/api/v1/params/validate', patchFor(s.key, value));
    if (a.status === 404) {
      dry.textContent = 'no dry run on this daemon (POST /api/v1/params/validate: 404)';
      apply.disabled = false;
      return;
    }
    if (!a.ok) {
      dry.className = 'dry refused';
      dry.textContent = `dry run: ${refusalText(a)}`;
      return;
    }
    const b = a.body;
    dry.className = `dry ${b.accepted ? 'accepted' : 'refused'}`;
    dry.textContent = `dry run: ${b.summary ?? (b.accepted ? 'accepted' : 'refused')}`;
    dry.title = (b.checks ?? []).map(checkText).join('\n');
    apply.disabled = !b.accepted;
  }

  async apply(s, value, answer, apply) {
    apply.disabled = true;
    answer.textContent = '';  // this answer, not the last one
    const a = await request('PATCH', '/api/v1/params', patchFor(s.key, value));
    if (!a.ok) {
      answer.className = 'answer-line refused';
      answer.textContent = `server: ${refusalText(a)}`;
      return;
    }
    const changed = (a.body.changed ?? []).map((c) => `${c.key} ${c.old} -> ${c.new}`).join(', ');
    answer.className = 'answer-line accepted';
    answer.textContent = `server: applied, revision ${a.body.revision}${changed ? `: ${changed}` : ' (no change)'}`;
    this.show(a.body);
  }

  /// The values in effect (GET or PATCH answer); an input being edited keeps its text.
  show(body) {
    this.revision.textContent = `revision ${body.revision}`;
    for (const { s, input } of this.rows.values()) {
      if (document.activeElement === input) continue;
      const v = valueAt(body.params, s.key);
      if (s.type === 'boolean') input.checked = Boolean(v);
      else input.value = v ?? '';
    }
    this.lock(this.state);
  }

  /// Keys that may not change while levitated are locked outside idle and faulted.
  lock(state) {
    this.state = state;
    const grounded = state === 'idle' || state === 'faulted';
    for (const { s, input } of this.rows.values()) input.disabled = !s.live && !grounded;
  }
}
