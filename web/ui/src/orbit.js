// The orbit of each bearing plane (the stream's orbit messages): y against x in um, one
// colour per plane, on a square scale that widens to the largest excursion seen lately.
import { AXIS_COLOURS } from './charts.js';

export class OrbitView {
  constructor(canvas) {
    this.canvas = canvas;
    this.scaleUm = 5;
  }

  update(msg) {
    const c = this.canvas;
    const ctx = c.getContext('2d');
    const w = c.width;
    const h = c.height;
    let peak = 0;
    for (const p of msg.planes) for (const v of [...p.x_m, ...p.y_m]) if (Number.isFinite(v)) peak = Math.max(peak, Math.abs(v) * 1e6);
    // A scale in 1-2-5 steps, shrinking slowly so the picture does not jump.
    const steps = [1, 2, 5];
    let target = 0.1;
    for (let k = 0; target < peak * 1.1; ++k) target = steps[k % 3] * 10 ** (Math.floor(k / 3) - 1);
    this.scaleUm = target > this.scaleUm ? target : Math.max(target, this.scaleUm * 0.98);
    const r = Math.min(w, h) / 2 - 16;
    const cx = w / 2;
    const cy = h / 2;
    ctx.clearRect(0, 0, w, h);
    ctx.strokeStyle = '#e4e7eb';
    ctx.beginPath();
    ctx.moveTo(cx - r, cy); ctx.lineTo(cx + r, cy); ctx.moveTo(cx, cy - r); ctx.lineTo(cx, cy + r);
    ctx.stroke();
    ctx.beginPath();
    ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillStyle = '#555';
    ctx.font = '11px system-ui, sans-serif';
    ctx.fillText(`${this.scaleUm.toPrecision(2)} um`, cx + r * 0.72, cy - r * 0.72);
    msg.planes.forEach((p, i) => {
      ctx.strokeStyle = AXIS_COLOURS[i % AXIS_COLOURS.length];
      ctx.lineWidth = 1.2;
      ctx.beginPath();
      p.x_m.forEach((x, k) => {
        const px = cx + (x * 1e6 / this.scaleUm) * r;
        const py = cy - (p.y_m[k] * 1e6 / this.scaleUm) * r;
        if (k === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
      });
      ctx.stroke();
      ctx.fillStyle = ctx.strokeStyle;
      ctx.fillText(`${p.x_axis}-${p.y_axis}`, 6, 14 + 13 * i);
    });
  }
}
