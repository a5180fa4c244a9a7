// The uPlot charts: live spectra (log magnitude), traces, the theta schedule with its stable
// band and the operating point, and a trip capture. Each sizes itself to its panel.
import uPlot from 'uplot';

export const AXIS_COLOURS = ['#2f7ed8', '#e8743b', '#19a979', '#9e5fd6'];
const GRID = { stroke: '#e4e7eb', width: 1 };
const AXIS = { stroke: '#555', grid: GRID, ticks: GRID, font: '11px system-ui, sans-serif' };

function size(container, height) {
  return { width: Math.max(200, container.clientWidth - 4), height };
}

function autoResize(plot, container, height) {
  new ResizeObserver(() => plot.setSize(size(container, height))).observe(container);
}

function seriesFor(axes, unit, scale = 'y') {
  return axes.map((a, i) => ({ label: `${a} [${unit}]`, stroke: AXIS_COLOURS[i % AXIS_COLOURS.length], width: 1.25, scale, points: { show: false } }));
}

/// Amplitude spectra per axis, y logarithmic.
export class SpectrumChart {
  constructor(container, height = 170) {
    this.container = container;
    this.height = height;
    this.key = '';
  }

  update(msg) {
    const axes = Object.keys(msg.axes);
    const key = `${msg.signal}|${axes.join(',')}|${msg.unit}`;
    const n = Math.max(...axes.map((a) => msg.axes[a].length));
    const x = Array.from({ length: n }, (_, i) => i * msg.df_hz);
    // Log scale: 0 and negative amplitudes have no place on it.
    const floor = (v) => (v > 0 ? v : null);
    const data = [x, ...axes.map((a) => msg.axes[a].map(floor))];
    if (key !== this.key) {
      this.plot?.destroy();
      this.key = key;
      this.plot = new uPlot({
        ...size(this.container, this.height),
        legend: { live: false },
        cursor: { drag: { x: true, y: false } },
        scales: { x: { time: false }, y: { distr: 3 } },
        axes: [{ ...AXIS, label: 'Hz', size: 30, labelSize: 14 }, { ...AXIS, size: 56, values: (u, v) => v.map((t) => (t === null ? '' : t.toExponential(0))) }],
        series: [{ label: 'f [Hz]' }, ...seriesFor(axes, msg.unit)],
      }, data, this.container);
      autoResize(this.plot, this.container, this.height);
    } else {
      this.plot.setData(data);
    }
  }
}

/// The last window_s of the decimated traces: displacement [um] left, current [A] right.
export class TraceChart {
  constructor(container, height = 170, windowS = 2) {
    this.container = container;
    this.height = height;
    this.windowS = windowS;
    this.t = [];
    this.cols = {};
    this.key = '';
  }

  update(msg) {
    const disp = msg.signals.displacement_m ?? {};
    const cur = msg.signals.current_A ?? {};
    const names = [...Object.keys(disp).map((a) => `x:${a}`), ...Object.keys(cur).map((a) => `i:${a}`)];
    const key = names.join(',');
    if (key !== this.key) {
      this.t = [];
      this.cols = Object.fromEntries(names.map((n) => [n, []]));
    }
    const n = Math.max(0, ...Object.values(disp).map((v) => v.length), ...Object.values(cur).map((v) => v.length));
    const last = this.t.length ? this.t[this.t.length - 1] : -Infinity;
    for (let k = 0; k < n; ++k) {
      const t = msg.t0_s + k * msg.dt_s;
      if (t <= last) continue;  // frames may overlap: keep each sample once
      this.t.push(t);
      for (const a of Object.keys(disp)) this.cols[`x:${a}`].push(disp[a][k] * 1e6);
      for (const a of Object.keys(cur)) this.cols[`i:${a}`].push(cur[a][k]);
    }
    const cut = this.t.findIndex((t) => t >= this.t[this.t.length - 1] - this.windowS);
    if (cut > 0) {
      this.t.splice(0, cut);
      for (const c of Object.values(this.cols)) c.splice(0, cut);
    }
    const data = [this.t, ...names.map((nm) => this.cols[nm])];
    if (key !== this.key) {
      this.key = key;
      this.plot?.destroy();
      const series = [{ label: 't [s]' }];
      names.forEach((nm, i) => {
        const [kind, axis] = nm.split(':');
        series.push({ label: kind === 'x' ? `${axis} [um]` : `i ${axis} [A]`, stroke: AXIS_COLOURS[i % Object.keys(disp).length || 0], dash: kind === 'i' ? [4, 3] : undefined, width: 1.25, scale: kind === 'x' ? 'um' : 'A', points: { show: false } });
      });
      this.plot = new uPlot({
        ...size(this.container, this.height),
        legend: { live: false },
        scales: { x: { time: false }, um: {}, A: {} },
        axes: [{ ...AXIS, label: 's', size: 30, labelSize: 14 }, { ...AXIS, scale: 'um', label: 'um', size: 48, labelSize: 14 }, { ...AXIS, scale: 'A', side: 1, label: 'A', size: 44, labelSize: 14, grid: { show: false } }],
        series,
      }, data, this.container);
      autoResize(this.plot, this.container, this.height);
    } else {
      this.plot.setData(data);
    }
  }
}

/// The theta schedule over speed: its stable band (filled), the scheduled theta, and the
/// operating point (speed, theta) drawn on it.
export class ThetaChart {
  constructor(container, schedule, height = 170) {
    this.point = null;
    const x = schedule.map((p) => p.speed_hz);
    const lo = schedule.map((p) => p.stable_deg?.[0] ?? null);
    const hi = schedule.map((p) => p.stable_deg?.[1] ?? null);
    const theta = schedule.map((p) => p.theta_deg);
    const hasBand = lo.some((v) => v !== null);
    this.plot = new uPlot({
      ...size(container, height),
      legend: { show: false },
      scales: { x: { time: false } },
      axes: [{ ...AXIS, label: 'speed [Hz]', size: 30, labelSize: 14 }, { ...AXIS, label: 'theta [deg]', size: 48, labelSize: 14 }],
      series: [
        { label: 'speed' },
        { label: 'stable from', stroke: '#9cc9a4', width: 1, show: hasBand, points: { show: false } },
        { label: 'stable to', stroke: '#9cc9a4', width: 1, show: hasBand, points: { show: false } },
        { label: 'scheduled theta', stroke: '#333', width: 1.5, points: { show: false } },
      ],
      bands: hasBand ? [{ series: [2, 1], fill: 'rgba(25,169,121,0.16)' }] : [],
      hooks: {
        draw: [(u) => {
          if (!this.point) return;
          const { ctx } = u;
          const px = u.valToPos(this.point.speed_hz, 'x', true);
          const py = u.valToPos(this.point.theta_deg, 'y', true);
          if (!Number.isFinite(px) || !Number.isFinite(py)) return;
          ctx.save();
          ctx.fillStyle = this.point.inside ? '#d62728' : '#999';
          ctx.strokeStyle = '#fff';
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.arc(px, py, 6 * devicePixelRatio, 0, 2 * Math.PI);
          ctx.fill();
          ctx.stroke();
          ctx.restore();
        }],
      },
    }, [x, lo, hi, theta], container);
    autoResize(this.plot, container, height);
  }

  /// point: {speed_hz, theta_deg, inside: on the schedule}; null hides it.
  show(point) {
    this.point = point;
    this.plot.redraw(false);
  }
}

/// A trip capture's CSV: every numeric column against the first (time).
export function plotCsv(container, csvText, height = 150) {
  const lines = csvText.trim().split(/\r?\n/).filter((l) => l && !l.startsWith('#'));
  const header = lines[0].split(',').map((h) => h.trim());
  const cols = header.map(() => []);
  for (const line of lines.slice(1)) {
    line.split(',').forEach((v, i) => cols[i]?.push(Number(v)));
  }
  const shown = header.map((h, i) => i).filter((i) => i > 0 && cols[i].some(Number.isFinite)).slice(0, 8);
  container.replaceChildren();
  return new uPlot({
    ...size(container, height),
    legend: { live: false },
    scales: { x: { time: false } },
    axes: [{ ...AXIS, label: header[0], size: 30, labelSize: 14 }, { ...AXIS, size: 56 }],
    series: [{ label: header[0] }, ...shown.map((i, k) => ({ label: header[i], stroke: AXIS_COLOURS[k % AXIS_COLOURS.length], width: 1, points: { show: false } }))],
  }, [cols[0], ...shown.map((i) => cols[i])], container);
}
