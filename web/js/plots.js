// Time plots with uPlot (Figs. 4, 5, 7, 8 of the paper): ‖eᵢ‖(t) per follower with the total
// ‖e‖(t) = Σ‖eᵢ‖, and the wheel torques Uᶜᵉ and Uᶜⁱ of one chosen robot. Redrawn a few times a
// second while streaming; a vertical marker shows the time the scene shows.

import uPlot from '/node_modules/uplot/dist/uPlot.esm.js';
import { robotColor } from './scene.js';

const REDRAW_MS = 250;

// Keeps a uPlot sized to its container, legend included.
export class TimePlot {
  constructor(container, { series, yLabel, log = false, xLabel = 't [s]' }) {
    this.container = container;
    this.seriesSpec = series;
    this.yLabel = yLabel;
    this.xLabel = xLabel;
    this.log = log;
    this.data = [[], ...series.map(() => [])];
    this.marker = null;
    this.events = []; // [{t, label}] drawn as dashed lines: the live `set`s of the run
    this.create();
    new ResizeObserver(() => this.fitSize()).observe(container);
  }

  create() {
    const events = (u) => {
      if (!this.events.length || !u.data[0].length) return;
      const g = u.ctx;
      g.save();
      g.strokeStyle = 'rgba(247, 144, 9, 0.9)';
      g.fillStyle = '#b54708';
      g.lineWidth = devicePixelRatio;
      g.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
      g.font = `${10 * devicePixelRatio}px "DejaVu Sans", sans-serif`;
      for (const e of this.events) {
        const x = u.valToPos(e.t, 'x', true);
        if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
        g.beginPath();
        g.moveTo(x, u.bbox.top);
        g.lineTo(x, u.bbox.top + u.bbox.height);
        g.stroke();
        g.fillText(e.label, x + 3 * devicePixelRatio, u.bbox.top + 10 * devicePixelRatio);
      }
      g.restore();
    };
    const marker = (u) => {
      if (this.marker === null || !u.data[0].length) return;
      const x = u.valToPos(this.marker, 'x', true);
      if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) return;
      const g = u.ctx;
      g.save();
      g.strokeStyle = 'rgba(31, 95, 191, 0.6)';
      g.lineWidth = 1.5 * devicePixelRatio;
      g.beginPath();
      g.moveTo(x, u.bbox.top);
      g.lineTo(x, u.bbox.top + u.bbox.height);
      g.stroke();
      g.restore();
    };
    const opts = {
      width: Math.max(this.container.clientWidth, 100),
      height: Math.max(this.container.clientHeight - 30, 60),
      // Labels only: values on hover would make the legend wrap in these small boxes.
      legend: { show: true, live: false },
      cursor: { drag: { x: true, y: false } },
      // A flat series (Uᶜⁱ is zero while the region rests) gets a ±1 range around it, not 0..100.
      scales: { x: { time: false }, y: this.log ? { distr: 3 } : { auto: true, range: flatSafeRange } },
      axes: [
        { label: this.xLabel, labelSize: 14, size: 32, font: '11px "DejaVu Sans"', labelFont: '11px "DejaVu Sans"' },
        { label: this.yLabel, labelSize: 16, size: 52, font: '11px "DejaVu Sans"', labelFont: '11px "DejaVu Sans"' },
      ],
      series: [{ label: 't', value: (u, v) => (v === null || v === undefined ? '–' : v.toFixed(1)) }, ...this.seriesSpec.map((s) => ({
        label: s.label, stroke: s.stroke, width: s.width || 1.3, dash: s.dash, points: { show: false }, spanGaps: Boolean(s.spanGaps),
        value: (u, v) => (v === null || v === undefined ? '–' : Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(2) : v.toPrecision(4)),
      }))],
      hooks: { draw: [events, marker] },
    };
    this.plot?.destroy();
    this.container.replaceChildren();
    this.plot = new uPlot(opts, this.shownData(), this.container);
    // The legend's height changes with its content (values on hover, wrapping): refit then too.
    const legend = this.container.querySelector('.u-legend');
    if (legend) new ResizeObserver(() => this.fitSize()).observe(legend);
    this.fitSize();
  }

  shownData() {
    if (!this.log) return this.data;
    return this.data.map((column, k) => (k === 0 ? column : column.map((v) => (v > 0 ? v : null))));
  }

  fitSize() {
    if (!this.plot) return;
    const legend = this.container.querySelector('.u-legend');
    const legendHeight = legend ? legend.offsetHeight : 0;
    const width = Math.max(this.container.clientWidth, 100);
    const height = Math.max(this.container.clientHeight - legendHeight - 2, 60);
    if (width !== this.plot.width || height !== this.plot.height) this.plot.setSize({ width, height });
  }

  setSeries(series) {
    this.seriesSpec = series;
    this.data = [[], ...series.map(() => [])];
    this.create();
  }

  setLog(log) {
    this.log = log;
    this.create();
  }

  setData(data) {
    this.data = data;
    this.container.parentElement?.classList.toggle('has-data', data[0].length > 0);
    // Keep the user's zoom while data grows only if they zoomed; otherwise rescale to all.
    this.plot.setData(this.shownData(), true);
    this.fitSize();
    requestAnimationFrame(() => this.fitSize());
  }

  // Shows [min, max] of the time axis; a double-click on the plot goes back to all of it.
  zoomX(min, max) {
    this.plot.setScale('x', { min, max });
  }

  setMarker(t) {
    this.marker = t;
    this.plot.redraw(false, false);
  }

  setEvents(events) {
    this.events = events;
    this.plot.redraw(false, false);
  }
}

// The three plots under the scene, fed from one RunData.
export class RunPlots {
  constructor() {
    this.error = new TimePlot(document.getElementById('plot-error'), { series: [], yLabel: '‖e‖' });
    this.uce = new TimePlot(document.getElementById('plot-uce'), { series: torqueSeries('Uᶜᵉ'), yLabel: 'Uᶜᵉ [N·m]' });
    this.uci = new TimePlot(document.getElementById('plot-uci'), { series: torqueSeries('Uᶜⁱ'), yLabel: 'Uᶜⁱ [N·m]' });
    this.robotSelect = document.getElementById('torque-robot');
    this.data = null;
    this.lastDraw = 0;
    this.timer = null;
    document.getElementById('error-log').addEventListener('change', (e) => {
      this.error.setLog(e.target.checked);
      this.redraw();
    });
    this.robotSelect.addEventListener('change', () => {
      if (!this.data) return;
      this.data.chooseTorqueRobot(Number(this.robotSelect.value));
      this.redraw();
    });
  }

  // A new run: series per follower (up to the RunData's limit) and the robot choice.
  attach(data) {
    this.data = data;
    const series = [{ label: '‖e‖ = Σ‖eᵢ‖', stroke: '#111827', width: 2 }];
    for (let i = 1; i <= data.errorRobots; i++) series.push({ label: `‖e${subscript(i)}‖`, stroke: robotColor(i, data.robotCount) });
    if (!data.errorRobots && data.robotCount > 1) series.push({ label: `max ‖eᵢ‖ of ${data.robotCount - 1}`, stroke: robotColor(1, data.robotCount) });
    this.error.setSeries(series);
    const chosen = data.robotCount > 1 ? 1 : 0;
    this.robotSelect.replaceChildren(...Array.from({ length: data.robotCount }, (_, i) => new Option(i === 0 ? '0 (leader)' : String(i), String(i))));
    this.robotSelect.value = String(chosen);
    data.chooseTorqueRobot(chosen);
    this.setEvents([]);
    this.redraw();
  }

  // Called on every new frame: redraws at most every REDRAW_MS.
  changed() {
    const now = performance.now();
    if (now - this.lastDraw >= REDRAW_MS) {
      this.redraw();
    } else if (!this.timer) {
      this.timer = setTimeout(() => this.redraw(), REDRAW_MS - (now - this.lastDraw));
    }
  }

  redraw() {
    clearTimeout(this.timer);
    this.timer = null;
    this.lastDraw = performance.now();
    const d = this.data;
    if (!d) return;
    this.error.setData(d.errorRobots ? [d.t, d.total, ...d.eNorm] : [d.t, d.total, d.maxE]);
    const s = d.torqueSeries(Number(this.robotSelect.value));
    const empty = d.t.map(() => null);
    this.uce.setData([d.t, s ? s.uce_r : empty, s ? s.uce_l : empty]);
    this.uci.setData([d.t, s ? s.uci_r : empty, s ? s.uci_l : empty]);
  }

  setMarker(t) {
    for (const p of [this.error, this.uce, this.uci]) p.setMarker(t);
  }

  // events: the run's stored events [{t, cmd, params}]; the `set`s are marked on every plot.
  setEvents(events) {
    const names = { alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂' };
    const marks = (events || []).filter((e) => e.cmd === 'set').map((e) => ({
      t: Number(e.t),
      label: Object.entries(e.params || {}).map(([k, v]) => (k === 'region' ? 'region' : `${names[k] || k}=${v}`)).join(' '),
    }));
    for (const p of [this.error, this.uce, this.uci]) p.setEvents(marks);
  }
}

function torqueSeries(name) {
  return [
    { label: 'right wheel', stroke: '#1f5fbf', width: 1.4 },
    { label: 'left wheel', stroke: '#d92d20', width: 1.4, dash: [6, 3] },
  ];
}

function flatSafeRange(u, min, max) {
  if (min === null || max === null) return [0, 1];
  if (min === max) return [min - 1, max + 1];
  return uPlot.rangeNum(min, max, 0.1, true);
}

export function subscript(i) {
  return String(i).replace(/\d/g, (c) => '₀₁₂₃₄₅₆₇₈₉'[c]);
}
