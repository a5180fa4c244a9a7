// The supervisor's state diagram, laid out from its transition table (GET /api/v1/supervisor,
// the table Supervisor::update() walks and docs/supervisor.md shows): rows by distance from
// the first state, each state under the mean of its parents; the present state lit, the
// transitions out of it drawn strong, each edge's events in its tooltip.
import { svg } from './dom.js';

const W = 400;
const H = 250;
const NODE_W = 92;
const NODE_H = 26;

/// Node positions {state: {x, y}} for states (in table order) and transitions.
export function layout(states, transitions) {
  const depth = new Map([[states[0], 0]]);
  const queue = [states[0]];
  while (queue.length) {
    const s = queue.shift();
    for (const t of transitions) {
      if (t.from === s && !depth.has(t.to)) {
        depth.set(t.to, depth.get(s) + 1);
        queue.push(t.to);
      }
    }
  }
  let maxDepth = Math.max(...depth.values());
  for (const s of states) if (!depth.has(s)) depth.set(s, ++maxDepth);  // unreachable: own row
  const rows = [];
  for (const s of states) (rows[depth.get(s)] ??= []).push(s);
  const pos = {};
  const rowGap = (H - NODE_H - 8) / Math.max(1, rows.length - 1);
  rows.forEach((row, r) => {
    const parentX = (s) => {
      const xs = transitions.filter((t) => t.to === s && pos[t.from] && depth.get(t.from) < r).map((t) => pos[t.from].x);
      return xs.length ? xs.reduce((a, b) => a + b, 0) / xs.length : W / 2;
    };
    const wanted = row.map((s, i) => ({ s, x: parentX(s), i }));
    wanted.sort((a, b) => a.x - b.x || a.i - b.i);
    const slot = (W - NODE_W) / Math.max(1, row.length - 1);
    wanted.forEach((w, k) => {
      const x = row.length === 1 ? Math.min(W - NODE_W / 2 - 2, Math.max(NODE_W / 2 + 2, w.x)) : NODE_W / 2 + k * slot;
      pos[w.s] = { x, y: NODE_H / 2 + 4 + r * rowGap };
    });
  });
  return pos;
}

export class StateDiagram {
  constructor(svgElement, table) {
    this.root = svgElement;
    this.root.setAttribute('viewBox', `0 0 ${W} ${H}`);
    this.table = table;
    this.nodes = {};
    this.edges = [];
    const pos = layout(table.states, table.transitions);
    const defs = svg('defs');
    for (const [id, cls] of [['arrow', 'edge'], ['arrow-live', 'edge live']]) {
      const m = svg('marker', { id, viewBox: '0 0 8 8', refX: 7, refY: 4, markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse' });
      m.append(svg('path', { d: 'M0,0 L8,4 L0,8 z', class: `${cls} head` }));
      defs.append(m);
    }
    this.root.append(defs);
    // One edge per (from, to) pair; self-loops (set_speed) are in the node's tooltip.
    const pairs = new Map();
    for (const t of table.transitions) {
      if (t.from === t.to) continue;
      const key = `${t.from}>${t.to}`;
      if (!pairs.has(key)) pairs.set(key, { from: t.from, to: t.to, events: [] });
      pairs.get(key).events.push(t.guard === 'always' ? t.event : `${t.event} [${t.guard}]`);
    }
    for (const e of pairs.values()) {
      const a = pos[e.from];
      const b = pos[e.to];
      const back = pairs.has(`${e.to}>${e.from}`);
      const [x1, y1] = this.border(a, b);
      const [x2, y2] = this.border(b, a);
      // A pair drawn both ways bends apart; a long edge bends so it does not cross nodes.
      const mx = (x1 + x2) / 2;
      const my = (y1 + y2) / 2;
      const len = Math.hypot(x2 - x1, y2 - y1) || 1;
      const bend = back ? 14 : Math.abs(b.y - a.y) > 70 ? 22 : 0;
      const cx = mx + (bend * -(y2 - y1)) / len;
      const cy = my + (bend * (x2 - x1)) / len;
      const path = svg('path', { d: `M${x1},${y1} Q${cx},${cy} ${x2},${y2}`, class: 'edge', 'marker-end': 'url(#arrow)' });
      const title = svg('title');
      title.textContent = `${e.from} -> ${e.to}: ${e.events.join(', ')}`;
      path.append(title);
      this.root.append(path);
      this.edges.push({ ...e, path });
    }
    for (const s of table.states) {
      const p = pos[s];
      const g = svg('g', { class: 'node', 'data-state': s, transform: `translate(${p.x - NODE_W / 2},${p.y - NODE_H / 2})` });
      g.append(svg('rect', { width: NODE_W, height: NODE_H, rx: 6 }));
      const label = svg('text', { x: NODE_W / 2, y: NODE_H / 2 + 4, 'text-anchor': 'middle' });
      label.textContent = s.replace('_', ' ');
      const title = svg('title');
      const selfs = table.transitions.filter((t) => t.from === s && t.to === s).map((t) => t.event);
      title.textContent = s + (selfs.length ? ` (also: ${selfs.join(', ')})` : '');
      g.append(title, label);
      this.root.append(g);
      this.nodes[s] = g;
    }
  }

  // Where the line from a's centre towards b leaves a's box.
  border(a, b) {
    const dx = b.x - a.x;
    const dy = b.y - a.y;
    const sx = dx === 0 ? Infinity : (NODE_W / 2 + 2) / Math.abs(dx);
    const sy = dy === 0 ? Infinity : (NODE_H / 2 + 2) / Math.abs(dy);
    const s = Math.min(sx, sy);
    return [a.x + dx * s, a.y + dy * s];
  }

  /// Lights state (and the transitions leaving it).
  show(state) {
    for (const [s, g] of Object.entries(this.nodes)) g.classList.toggle('lit', s === state);
    for (const e of this.edges) {
      const live = e.from === state;
      e.path.classList.toggle('live', live);
      e.path.setAttribute('marker-end', live ? 'url(#arrow-live)' : 'url(#arrow)');
    }
    this.root.dataset.state = state;
  }

  /// The operator commands the table takes in state (events named as the commands).
  commandsIn(state) {
    return new Set(this.table.transitions.filter((t) => t.from === state).map((t) => t.event));
  }
}
