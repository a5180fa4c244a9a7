// The link to the daemon: the WebSocket stream (GET /api/v1/stream) when the daemon has it,
// else polling GET /api/v1/status at the stream's state rate (5 Hz). Either way it keeps
// trying: when the daemon restarts the page comes back by itself.
import { get } from './api.js';

const POLL_MS = 200;
const RETRY_MS = 1000;
const PROBE_MS = 10000;

export class DaemonLink {
  /// on: {status(s), message(msg), link(kind, text)}; kind 'stream' | 'polling' | 'down'.
  constructor(on) {
    this.on = on;
    this.ws = null;
    this.streamSeen = 0;  // when the last state message came
    this.hasStream = null;  // unknown until probed
    this.lastProbe = 0;
  }

  start() {
    this.pollLoop();
    this.probeStream();
  }

  // A plain GET tells whether the route exists (404: this daemon has no stream); the
  // WebSocket API itself does not show an HTTP status.
  async probeStream() {
    this.lastProbe = Date.now();
    const a = await get('/api/v1/stream');
    if (a.status === 0) return;
    this.hasStream = a.status !== 404;
    if (this.hasStream) this.openStream();
  }

  openStream() {
    if (this.ws) return;
    const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/v1/stream`;
    const ws = new WebSocket(url);
    this.ws = ws;
    ws.onmessage = (ev) => {
      let msg;
      try { msg = JSON.parse(ev.data); } catch { return; }
      if (msg.type === 'state' && msg.status) {
        this.streamSeen = Date.now();
        this.on.status(msg.status);
        this.on.link('stream', 'stream');
      }
      this.on.message(msg);
    };
    ws.onclose = () => {
      this.ws = null;
      this.streamSeen = 0;
      setTimeout(() => this.probeStream(), RETRY_MS);
    };
    ws.onerror = () => ws.close();
  }

  async pollLoop() {
    for (;;) {
      const fresh = Date.now() - this.streamSeen < 1000;
      if (!fresh) {
        const a = await get('/api/v1/status');
        if (a.ok) {
          this.on.status(a.body);
          this.on.link('polling', this.hasStream ? 'polling (stream reconnecting)' : 'polling (no stream)');
          if (!this.ws && Date.now() - this.lastProbe > PROBE_MS) this.probeStream();
        } else {
          this.on.link('down', a.status === 0 ? 'daemon unreachable, retrying' : `status: ${a.status}`);
          this.hasStream = null;
          await sleep(RETRY_MS);
          if (!this.ws) this.probeStream();
          continue;
        }
      }
      await sleep(POLL_MS);
    }
  }
}

function sleep(ms) {
  return new Promise((r) => setTimeout(r, ms));
}
