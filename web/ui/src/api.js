// The daemon's HTTP API (docs/web-api.md) from the page: same origin, the bearer token from
// the token field (kept in sessionStorage: gone when the tab closes, never in localStorage).
const TOKEN_KEY = 'ambd.token';

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) ?? '';
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

/// One request; resolves to {status, body (parsed JSON or text), ok}; status 0 when the daemon
/// cannot be reached (restarting, stopped). Never throws.
export async function request(method, path, body) {
  const headers = {};
  const t = token();
  if (t) headers.Authorization = `Bearer ${t}`;
  if (body !== undefined) headers['Content-Type'] = method === 'PATCH' ? 'application/merge-patch+json' : 'application/json';
  try {
    const r = await fetch(path, {
      method,
      headers,
      body: body === undefined ? undefined : JSON.stringify(body),
      cache: 'no-store',
    });
    const text = await r.text();
    let parsed = text;
    if ((r.headers.get('Content-Type') ?? '').includes('json')) {
      try { parsed = JSON.parse(text); } catch { /* keep the text */ }
    }
    return { status: r.status, body: parsed, ok: r.ok };
  } catch (e) {
    return { status: 0, body: { error: `no answer from the daemon (${e.message})` }, ok: false };
  }
}

export const get = (path) => request('GET', path);

/// The error text of an answer, for the operator.
export function why(answer) {
  if (answer.status === 0) return answer.body.error;
  const b = answer.body;
  const text = typeof b === 'object' && b !== null ? (b.error ?? b.reason ?? JSON.stringify(b)) : String(b);
  return `${answer.status}: ${text}`;
}

/// A panel whose endpoint this daemon does not have (404): says so instead of failing.
export function markNotAvailable(panel, path, answer) {
  panel.classList.add('na');
  let note = panel.querySelector('.na-note');
  if (!note) {
    note = document.createElement('div');
    note.className = 'na-note';
    panel.append(note);
  }
  note.textContent = answer.status === 404
    ? `not available: this daemon has no ${path}`
    : `not available: ${path}: ${why(answer)}`;
}

export function markAvailable(panel) {
  panel.classList.remove('na');
  panel.querySelector('.na-note')?.remove();
}
