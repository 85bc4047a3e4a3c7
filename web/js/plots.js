// A time plot with uPlot (Figs. 4, 5, 7, 8 of the paper): sized to its box, marks of live `set`s
// and of the time the scene shows, a readout of the values under the cursor, log axes, and
// export as PNG, SVG and CSV (plot-export.js). run-plots.js puts four of them under the scene.

import uPlot from '/node_modules/uplot/dist/uPlot.esm.js';
import { download, plotCsv, plotPng, plotSvg } from './plot-export.js';

// Keeps a uPlot sized to its container, legend included.
export class TimePlot {
  constructor(container, { series, yLabel, log = false, xLabel = 't [s]', title = yLabel, readout = null }) {
    this.container = container;
    this.title = title;
    this.readout = readout; // element for "t = … · series value …" under the cursor
    this.seriesSpec = series;
    this.yLabel = yLabel;
    this.xLabel = xLabel;
    this.log = log;
    this.data = [[], ...series.map(() => [])];
    this.marker = null;
    this.events = []; // [{t, label}] drawn as dashed lines: the live `set`s of the run
    this.onXRange = null; // ([min, max] when zoomed in on time, else null) => void
    this.csvSource = null; // async () => CSV text at full resolution, or null (then the data shown)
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
      // A log scale with no positive value yet (before the first frame) gets a fixed decade
      // range: uPlot's own would be [null, null] and its grid drawing throws on that.
      scales: { x: { time: false }, y: this.log ? { distr: 3, log: 10, range: logSafeRange } : { auto: true, range: flatSafeRange } },
      axes: [
        { label: this.xLabel, labelSize: 14, size: 32, font: '11px "DejaVu Sans"', labelFont: '11px "DejaVu Sans"' },
        {
          label: this.yLabel, labelSize: 16, size: 58, font: '11px "DejaVu Sans"', labelFont: '11px "DejaVu Sans"',
          // uPlot writes log ticks with a fixed number of decimals, so 1e-4 read "0".
          // Grid and ticks at the labelled decades only: nine lines a decade made a grey band.
          ...(this.log
            ? { values: (u, splits) => splits.map(tickLabel), filter: logTickFilter, grid: { filter: logTickFilter }, ticks: { filter: logTickFilter } }
            : { splits: (u, axis, min, max) => linearTicks(min, max, u.bbox.height / (window.devicePixelRatio || 1)), values: (u, splits) => tickLabels(splits) }),
        },
      ],
      series: [{ label: 't', value: (u, v) => (v === null || v === undefined ? '–' : v.toFixed(1)) }, ...this.seriesSpec.map((s) => ({
        label: s.label, stroke: s.stroke, width: s.width || 1.3, dash: s.dash, points: { show: false }, spanGaps: Boolean(s.spanGaps),
        value: (u, v) => (v === null || v === undefined ? '–' : formatValue(v)),
      }))],
      hooks: {
        draw: [events, marker],
        setCursor: [(u) => this.showReadout(u)],
        // Zoom on time: tells whoever listens (the leader path follows the plots' window).
        setScale: [(u, key) => {
          if (key !== 'x' || !this.onXRange) return;
          const t = u.data[0];
          const zoomed = t.length > 1 && (u.scales.x.min > t[0] || u.scales.x.max < t[t.length - 1]);
          this.onXRange(zoomed ? [u.scales.x.min, u.scales.x.max] : null);
        }],
      },
    };
    this.plot?.destroy();
    this.container.replaceChildren();
    this.plot = new uPlot(opts, this.shownData(), this.container);
    // The legend's height changes with its content (values on hover, wrapping): refit then too.
    const legend = this.container.querySelector('.u-legend');
    if (legend) new ResizeObserver(() => this.fitSize()).observe(legend);
    this.fitSize();
  }

  showReadout(u) {
    if (!this.readout) return;
    const i = u.cursor.idx;
    if (i === null || i === undefined || !u.data[0].length) {
      this.readout.textContent = '';
      return;
    }
    const parts = [`t = ${(+u.data[0][i].toFixed(3)).toString()} s`];
    u.series.forEach((s, k) => {
      if (k === 0 || s.show === false) return;
      const v = u.data[k][i];
      parts.push(`${s.label} ${v === null || v === undefined ? '–' : formatValue(v)}`);
    });
    this.readout.textContent = parts.join(' · ');
  }

  // Downloads: what: 'png' | 'svg' | 'csv'; name: the file name without extension. PNG and SVG
  // are figures for a paper (figure.js) once the page has set TimePlot.figureExport.
  async export(what, name) {
    if (what === 'csv') {
      // Full resolution from the stored samples when the plot has a source, else what it holds.
      const text = this.csvSource ? await this.csvSource().catch(() => null) : null;
      download(text ? new Blob([text], { type: 'text/csv' }) : plotCsv(this.plot), `${name}.csv`);
    }
    else if (TimePlot.figureExport) await TimePlot.figureExport(this, what, name);
    else if (what === 'svg') download(plotSvg(this.plot, this.title), `${name}.svg`);
    else download(await plotPng(this.plot, this.title), `${name}.png`);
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

// (plot, 'png' | 'svg', name) => Promise: how a plot becomes a figure (set by app.js), or null.
TimePlot.figureExport = null;

export function formatValue(v) {
  return Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(2) : v.toPrecision(4);
}

// Powers of ten only, and only every k-th decade when they would not fit the axis's height
// (‖e‖ of a converged run spans 12 decades in a panel 150 px tall).
function logTickFilter(u, splits) {
  const height = u.bbox.height / (window.devicePixelRatio || 1);
  const exponent = (v) => Math.log10(v);
  const powers = splits.filter((v) => v > 0 && Math.abs(exponent(v) - Math.round(exponent(v))) < 1e-9);
  const every = Math.max(1, Math.ceil((powers.length * 14) / Math.max(height, 1)));
  return splits.map((v) => {
    if (!(v > 0)) return null;
    const e = exponent(v);
    return Math.abs(e - Math.round(e)) < 1e-9 && Math.round(e) % every === 0 ? v : null;
  });
}

function logSafeRange(u, min, max) {
  if (!(min > 0) || !(max > 0)) return [1e-3, 1];
  return uPlot.rangeLog(min, max, 10, true);
}

// A tick of a log axis: powers of ten as 1e-4 … 1e3 around 1, plain numbers in between.
export function tickLabel(v) {
  if (v === null || v === undefined) return null;
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e4) return String(+v.toPrecision(3));
  const [mantissa, exponent] = v.toExponential(2).split('e');
  return `${+mantissa}e${Number(exponent)}`;
}

const TICK_STEPS = [1, 2, 2.5, 5];
const MIN_TICKS = 3;
const TICK_SPACING = 28; // px between labelled ticks the axis aims for

// Ticks of a linear axis over [min, max] drawn `pixels` tall: steps of 1, 2, 2.5 or 5 × 10ᵏ, as
// few as keep about TICK_SPACING px between them, and never fewer than MIN_TICKS (a ±0.4 range
// over 88 px reads −0.4, −0.2, 0, 0.2, 0.4, not a lone "0").
export function linearTicks(min, max, pixels) {
  if (!(Number.isFinite(min) && Number.isFinite(max)) || !(max > min)) return Number.isFinite(min) ? [min] : [];
  const want = Math.max(MIN_TICKS, Math.floor(pixels / TICK_SPACING));
  const ticksOf = (step) => {
    const out = [];
    for (let k = Math.ceil(min / step - 1e-9); k * step <= max + step * 1e-9; k++) out.push(+(k * step).toPrecision(12));
    return out;
  };
  // Candidate steps from coarse to fine; the count of ticks is not monotone in the step (2.5 may
  // give three where 2 gives two), so the choice is among all: the most ticks up to `want`, or
  // else the fewest above it.
  let best = null;
  let above = null;
  for (let exponent = Math.floor(Math.log10(max - min)) + 1; !above; exponent--) {
    for (let m = TICK_STEPS.length - 1; m >= 0; m--) {
      const ticks = ticksOf(TICK_STEPS[m] * 10 ** exponent);
      if (ticks.length > want) above ??= ticks;
      else if (ticks.length >= MIN_TICKS && (!best || ticks.length > best.length)) best = ticks;
    }
  }
  return best || above;
}

// Labels of linear ticks, all with the decimals their step needs (0.25 → two, −0.4 … 0.4 → one).
export function tickLabels(splits) {
  if (splits.length < 2) return splits.map((v) => String(+v.toPrecision(6)));
  const step = Math.abs(splits[1] - splits[0]);
  const largest = Math.max(...splits.map(Math.abs));
  if (largest >= 1e6 || step < 1e-4) {
    const digits = Math.max(1, Math.min(6, Math.ceil(Math.log10(largest / step) + 1e-9) + 1));
    return splits.map((v) => (v === 0 ? '0' : tickLabel(+v.toPrecision(digits))));
  }
  let decimals = 0;
  while (decimals < 8 && Math.abs(step * 10 ** decimals - Math.round(step * 10 ** decimals)) > 1e-6) decimals++;
  return splits.map((v) => {
    const text = v.toFixed(decimals);
    return /^-0(\.0*)?$/.test(text) ? text.slice(1) : text;
  });
}

function flatSafeRange(u, min, max) {
  if (min === null || max === null) return [0, 1];
  if (min === max) return [min - 1, max + 1];
  return uPlot.rangeNum(min, max, 0.1, true);
}

export function subscript(i) {
  return String(i).replace(/\d/g, (c) => '₀₁₂₃₄₅₆₇₈₉'[c]);
}
