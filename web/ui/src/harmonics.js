// The 1x..7x bars (the stream's harmonics messages, dB per order, signal and axis). Each bar
// carries its value in data-db (the browser test reads the 3x force bar from it).
import { el, fmt } from './dom.js';
import { AXIS_COLOURS } from './charts.js';

const UNITS = { displacement: 'dB re 1 m', current: 'dB re 1 A', force: 'dB re 1 N' };

export class HarmonicBars {
  constructor(container, select) {
    this.container = container;
    this.select = select;
    this.range = null;
    this.last = null;
    select.addEventListener('change', () => { this.range = null; if (this.last) this.update(this.last); });
  }

  update(msg) {
    this.last = msg;
    const signal = this.select.value;
    const perAxis = msg.signals?.[signal];
    if (!perAxis) {
      this.container.replaceChildren(el('div', { class: 'note', text: `no ${signal} harmonics in the stream` }));
      return;
    }
    const axes = Object.keys(perAxis);
    const values = axes.flatMap((a) => perAxis[a]).filter(Number.isFinite);
    // The scale widens to what it has seen of this signal, in 10 dB steps, and stays there,
    // so a bar that falls is seen to fall.
    const lo = Math.floor((Math.min(...values) - 5) / 10) * 10;
    const hi = Math.ceil((Math.max(...values) + 5) / 10) * 10;
    this.range = this.range ? [Math.min(this.range[0], lo), Math.max(this.range[1], hi)] : [lo, hi];
    const [min, max] = this.range;
    const groups = msg.orders.map((order, k) => el('div', { class: 'order' },
      el('div', { class: 'stack' }, ...axes.map((a, i) => {
        const db = perAxis[a][k];
        const h = Number.isFinite(db) ? Math.max(1, (100 * (db - min)) / (max - min)) : 0;
        return el('div', {
          class: 'bar', 'data-signal': signal, 'data-axis': a, 'data-order': order, 'data-db': Number.isFinite(db) ? db.toFixed(2) : '',
          title: `${order}x ${a}: ${fmt(db)} ${UNITS[signal]}`,
          style: `height:${h}%;background:${AXIS_COLOURS[i % AXIS_COLOURS.length]}`,
        });
      })),
      el('div', { class: 'label', text: `${order}x` })));
    const legend = el('div', { class: 'legend' },
      ...axes.map((a, i) => el('span', {}, el('i', { style: `background:${AXIS_COLOURS[i % AXIS_COLOURS.length]}` }), a)),
      el('span', { class: 'note', text: `${min}..${max} ${UNITS[signal]}, at ${fmt(msg.speed_hz)} Hz` }));
    this.container.replaceChildren(el('div', { class: 'orders' }, ...groups), legend);
  }
}
