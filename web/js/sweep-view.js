// The sweep view in the main panel: build a grid or a Monte Carlo study from the scenario in the
// editor, watch its progress, sort its summary table, see a heat map of any figure over a 2-D
// grid (with a colour legend) or the fraction of a Monte Carlo study that stayed inside the
// region, open a point's run with a click, and compare the ‖e‖(t) of chosen points at full size.
// Every request goes through api.js (POST /api/sweeps, GET /api/sweeps/ID/summary, the samples
// of the runs compared), so a server's token covers it too; a study is followed as every sweep
// of the page is (sweep.js). app.js makes it with what it needs: the editor's text and a way to
// open a run.

import uPlot from '/node_modules/uplot/dist/uPlot.esm.js';
import { api } from './api.js';
import { showError } from './errors.js';
import { formatValue, pointLabel } from './point-label.js';
import { followSweep } from './sweep.js';

const PARAMETERS = ['alpha', 'beta', 'gamma1', 'gamma2', 'initial.position', 'initial.theta', 'initial.speed'];
const FIGURES = ['final_e_norm_total', 'max_e_norm_total', 'settling_time', 'min_boundary_distance',
  'breach_t', 'region_active_frames', 'max_abs_uce', 'max_abs_uci', 'steps', 'wall_s'];
// The heat map's figure at first: the settling time varies over a gain grid the way Theorem 1's
// slowest root does (an α × β grid of paper-fig6 spans 5 s to 55 s), whereas the peak ‖e‖ is the
// initial error whatever the gains (≈ 20 in every cell) and the final ‖e‖ after a long run is at
// the integrator's tolerance (1e-10 … 1e-8: noise on a linear colour scale).
export const DEFAULT_FIGURE = 'settling_time';
const POLL_MS = 500;
const STALE_CHECK_MS = 700;

const STYLE = `
.workspace { position: relative; }
.sweep-view { position: absolute; inset: 0; z-index: 5; background: var(--bg, #fff); overflow: auto;
  padding: 8px 12px; display: flex; flex-direction: column; gap: 8px; font-size: 13px; }
.sweep-view[hidden] { display: none; }
.sweep-view .sv-row { display: flex; flex-wrap: wrap; gap: 8px; align-items: center; }
.sweep-view input[type=text] { width: 11em; }
.sweep-view input[type=number] { width: 6em; }
.sweep-view .sv-results { display: grid; grid-template-columns: minmax(0, 3fr) minmax(430px, 2fr); gap: 12px; min-height: 0; }
.sweep-view .sv-results.sv-table-only { grid-template-columns: minmax(0, 1fr); }
.sweep-view .sv-table-wrap { overflow: auto; max-height: 46vh; border: 1px solid #ccc; }
.sweep-view table { border-collapse: collapse; width: 100%; }
.sweep-view th, .sweep-view td { padding: 2px 6px; border-bottom: 1px solid #eee; text-align: right; white-space: nowrap; }
.sweep-view th { position: sticky; top: 0; background: #f4f4f4; cursor: pointer; user-select: none; }
.sweep-view tbody tr { cursor: pointer; }
.sweep-view tbody tr:hover { background: #eef4ff; }
.sweep-view td.sv-breached { color: #b00020; }
.sweep-view .sv-progress { flex: 1; min-width: 160px; height: 10px; }
.sweep-view .sv-heat { display: flex; gap: 6px; align-items: flex-start; }
.sweep-view .sv-legend { display: flex; flex-direction: column; align-items: center; font-size: 11px;
  max-width: 90px; overflow-wrap: anywhere; text-align: center; }
.sweep-view .sv-error { color: #b00020; }
.sweep-view .sv-stale { color: #8a5a00; background: #fff4d6; padding: 1px 6px; border-radius: 3px; }
.sweep-view .sv-stale[hidden] { display: none; }
.sweep-view .sv-compare { min-height: 320px; }
.sweep-view .sv-inside { font-weight: bold; }
`;

// A perceptual ramp (viridis, 5 stops), linear in between.
const RAMP = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
export function colour(u) {
  const x = Math.min(Math.max(Number.isFinite(u) ? u : 0, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(x), RAMP.length - 2);
  const f = x - i;
  const c = RAMP[i].map((v, k) => Math.round(v + f * (RAMP[i + 1][k] - v)));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

// "1, 2, 4" or "1:4:7" (from:to:count) → numbers.
export function parseValues(text) {
  const range = /^\s*(-?[\d.eE+-]+)\s*:\s*(-?[\d.eE+-]+)\s*:\s*(\d+)\s*$/.exec(text);
  if (range) {
    const [a, b, n] = [Number(range[1]), Number(range[2]), Number(range[3])];
    if (n < 2) return [a];
    return Array.from({ length: n }, (_, k) => Number((a + (b - a) * k / (n - 1)).toPrecision(12)));
  }
  return text.split(/[\s,]+/).filter(Boolean).map(Number);
}

function el(tag, props = {}, ...children) {
  const node = Object.assign(document.createElement(tag), props);
  node.append(...children);
  return node;
}

function fmt(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'number') return Number.isInteger(v) ? String(v) : String(Number(v.toPrecision(5)));
  return String(v);
}

// A point's drawn value in its cell: 3 digits, the first 4 followers; the title has them all.
const CELL = { digits: 3, followers: 4 };

function select(options, value) {
  const s = el('select');
  for (const o of options) s.append(el('option', { value: o, textContent: o }));
  if (value) s.value = value;
  return s;
}

export class SweepView {
  // editorText(): the scenario editor's text now; openRun(id): shows run id on the page.
  constructor(workspace, { editorText, openRun }) {
    this.editorText = editorText;
    this.openPageRun = openRun;
    document.head.append(el('style', { textContent: STYLE }));
    this.root = el('section', { id: 'sweep-view', className: 'sweep-view', hidden: true });
    workspace.append(this.root);
    this.sort = { column: 'point', descending: false };
    this.summary = null;
    this.chosen = new Set();
    this.following = 0; // the study followed: a newer one, or closing the view, ends the last
    this.build();
  }

  build() {
    this.kind = select(['grid', 'random']);
    this.executor = select(['local', 'slurm']);
    this.name = el('input', { type: 'text', value: 'study', title: 'the sweep\'s name' });
    this.rows = el('div', { className: 'sv-params' });
    this.count = el('input', { type: 'number', value: 20, min: 1, id: 'sv-count' });
    this.seed = el('input', { type: 'number', value: 1, min: 0, id: 'sv-seed' });
    this.randomBox = el('span', { hidden: true }, 'count ', this.count, ' seed ', this.seed);
    const run = el('button', { className: 'primary', id: 'sv-run', textContent: 'Run sweep' });
    const close = el('button', { id: 'sv-close', textContent: 'Close' });
    const more = el('button', { textContent: '+ parameter' });
    this.kind.id = 'sv-kind';
    this.executor.id = 'sv-executor';
    this.kind.addEventListener('change', () => this.resetRows());
    more.addEventListener('click', () => this.addRow());
    run.addEventListener('click', () => this.start().catch((e) => this.refused(e)));
    close.addEventListener('click', () => this.close());
    this.progress = el('progress', { className: 'sv-progress', max: 1, value: 0 });
    this.status = el('span', { id: 'sv-status', textContent: 'Build a study from the scenario in the editor.' });
    this.inside = el('span', { className: 'sv-inside', id: 'sv-inside' });
    // The results shown were built from an editor text that has changed since (checked while open).
    this.stale = el('span', { className: 'sv-stale', id: 'sv-stale', hidden: true,
      textContent: 'the editor has changed since this study was built: these results are of the earlier scenario' });
    this.figure = select(FIGURES, DEFAULT_FIGURE);
    this.figure.id = 'sv-figure';
    this.figure.addEventListener('change', () => this.renderHeat());
    this.table = el('table', { id: 'sv-table' });
    this.heat = el('canvas', { id: 'sv-heat', width: 320, height: 240 });
    this.heat.addEventListener('click', (e) => this.heatClick(e));
    this.legend = el('div', { className: 'sv-legend', id: 'sv-legend' });
    this.heatBox = el('div', { className: 'sv-heat-box', hidden: true },
      el('div', {}, 'heat map of ', this.figure), el('div', { className: 'sv-heat' }, this.heat, this.legend));
    const compare = el('button', { id: 'sv-compare', textContent: 'Compare ‖e‖(t) of ticked' });
    compare.addEventListener('click', () => this.compare().catch((e) => showError(e, 'Comparing runs')));
    this.comparePlot = el('div', { className: 'sv-compare', id: 'sv-compare-plot' });
    this.results = el('div', { className: 'sv-results' },
      el('div', { className: 'sv-table-wrap' }, this.table), el('div', {}, this.heatBox));
    this.root.append(
      el('div', { className: 'sv-row' }, el('strong', { textContent: 'Sweep study' }), 'kind ', this.kind,
        this.randomBox, 'executor ', this.executor, 'name ', this.name, run, close),
      this.rows, el('div', { className: 'sv-row' }, more),
      el('div', { className: 'sv-row' }, this.progress, this.status, this.inside),
      el('div', { className: 'sv-row' }, this.stale),
      this.results,
      el('div', { className: 'sv-row' }, compare),
      this.comparePlot);
    this.resetRows();
  }

  resetRows() {
    this.rows.replaceChildren();
    const random = this.kind.value === 'random';
    this.randomBox.hidden = !random;
    if (random) {
      this.addRow('initial.position', '-1', '1');
    } else {
      this.addRow('alpha', '1, 2, 4');
      this.addRow('beta', '0.5, 1, 2');
    }
  }

  addRow(parameter = 'gamma1', a = '1, 2', b = '') {
    const name = select(PARAMETERS, parameter);
    const row = el('div', { className: 'sv-row sv-param' }, name);
    if (this.kind.value === 'random') {
      const dist = select(['uniform', 'normal']);
      const lo = el('input', { type: 'number', value: a, step: 'any' });
      const hi = el('input', { type: 'number', value: b || '1', step: 'any' });
      row.append(dist, lo, hi);
      row.read = () => [name.value, { [dist.value]: [Number(lo.value), Number(hi.value)] }];
    } else {
      const values = el('input', { type: 'text', value: a, title: 'values: 1, 2, 4 or from:to:count' });
      row.append('values ', values);
      row.read = () => [name.value, parseValues(values.value)];
    }
    const remove = el('button', { textContent: '×', title: 'remove this parameter' });
    remove.addEventListener('click', () => row.remove());
    row.append(remove);
    this.rows.append(row);
  }

  // The editor's scenario (a sweep in the editor lends its base scenario).
  async baseScenario(text) {
    let doc;
    try {
      doc = JSON.parse(text);
    } catch (error) {
      throw new Error(`the editor does not hold valid JSON: ${error.message}`);
    }
    if (doc?.kind !== 'sweep') return doc;
    if (typeof doc.scenario === 'string') return (await api.preset(doc.scenario)) ?? doc.scenario;
    return doc.scenario;
  }

  async start() {
    // Read once: the study, and what staleness is judged against, are this text.
    const text = this.editorText();
    const scenario = await this.baseScenario(text);
    const params = Object.fromEntries([...this.rows.querySelectorAll('.sv-param')].map((r) => r.read()));
    const definition = this.kind.value === 'random'
      ? { random: { count: Number(this.count.value), seed: Number(this.seed.value), ...params } }
      : { grid: params };
    const created = await api.createSweep(scenario, definition, { executor: this.executor.value, name: this.name.value || 'study' });
    this.show(created.id, text);
  }

  // A study the server refused: said where the study's status is, so the results of an earlier
  // study below are not taken for this one's.
  refused(error) {
    // The server's message may already start with the path it names.
    const message = error.path && !error.message.startsWith(error.path) ? `${error.path}: ${error.message}` : error.message;
    this.status.textContent = `not started: ${message}`;
    this.status.classList.add('sv-error');
    this.inside.textContent = '';
    this.checkStale();
    showError(error, 'Starting the sweep');
  }

  open() {
    this.root.hidden = false;
    clearInterval(this.staleTimer);
    this.staleTimer = setInterval(() => this.checkStale(), STALE_CHECK_MS);
    this.checkStale();
  }

  close() {
    this.root.hidden = true;
    this.following += 1;
    clearInterval(this.staleTimer);
  }

  // Results built from the editor say so once its text differs from what they were built from.
  checkStale() {
    this.stale.hidden = !this.summary || this.builtText === null || this.builtText === undefined ||
      this.editorText() === this.builtText;
  }

  // Follows sweep ID until every point has finished; builtText: the editor text it was built
  // from (none for a sweep opened otherwise).
  show(id, builtText = null) {
    this.builtText = builtText;
    this.summary = null;
    this.status.classList.remove('sv-error');
    this.status.textContent = `sweep #${id}: starting…`;
    this.open();
    this.chosen.clear();
    this.comparePlot.replaceChildren();
    const following = ++this.following;
    followSweep(id, {
      every: POLL_MS,
      // Until a newer study is shown or the view is closed.
      still: () => following === this.following && !this.root.hidden,
      onSummary: (summary) => {
        this.summary = summary;
        this.render();
        this.checkStale();
      },
    }).catch((error) => showError(error, `Sweep #${id}`));
  }

  render() {
    const s = this.summary;
    this.progress.max = s.points;
    this.progress.value = s.finished;
    const counts = Object.entries(s.counts).map(([k, v]) => `${v} ${k}`).join(', ');
    this.status.classList.remove('sv-error');
    this.status.textContent = `sweep #${s.id} (${s.executor}): ${s.finished} of ${s.points} finished — ${counts}`;
    this.inside.textContent = s.finished
      ? `inside the region: ${(100 * s.inside_fraction).toFixed(1)} % (${s.inside} of ${s.finished})`
      : '';
    this.renderTable();
    this.renderHeat();
  }

  renderTable() {
    const s = this.summary;
    const columns = ['✓', 'point', ...s.parameters, 'run', 'status', ...FIGURES];
    const head = el('tr');
    for (const c of columns) {
      const th = el('th', { textContent: c + (this.sort.column === c ? (this.sort.descending ? ' ▼' : ' ▲') : '') });
      if (c !== '✓') th.addEventListener('click', () => {
        this.sort = { column: c, descending: this.sort.column === c ? !this.sort.descending : false };
        this.renderTable();
      });
      head.append(th);
    }
    const value = (row, c) => (s.parameters.includes(c) ? row.params[c] : row[c]);
    const rows = [...s.rows].sort((a, b) => {
      const [x, y] = [value(a, this.sort.column), value(b, this.sort.column)];
      const order = x === y ? 0 : x === null || x === undefined ? 1 : y === null || y === undefined ? -1 : x < y ? -1 : 1;
      return this.sort.descending ? -order : order;
    });
    const body = el('tbody');
    for (const row of rows) {
      const tr = el('tr', { title: row.run ? `open run #${row.run}` : row.status });
      tr.dataset.point = row.point;
      const tick = el('input', { type: 'checkbox', checked: this.chosen.has(row.run), disabled: !row.run });
      tick.addEventListener('click', (e) => {
        e.stopPropagation();
        if (tick.checked) this.chosen.add(row.run); else this.chosen.delete(row.run);
      });
      tr.append(el('td', {}, tick));
      for (const c of columns.slice(1)) {
        const parameter = s.parameters.includes(c);
        const v = value(row, c);
        const td = el('td', { textContent: Array.isArray(v) ? formatValue(v, CELL) : fmt(v) });
        if (parameter && Array.isArray(v)) td.title = `${c}: ${formatValue(v)}`;
        if (c === 'status' && row.status === 'breached') td.className = 'sv-breached';
        tr.append(td);
      }
      tr.addEventListener('click', () => this.openRun(row.run));
      body.append(tr);
    }
    this.table.replaceChildren(el('thead', {}, head), body);
  }

  // A 2-D grid: cells over the two parameters, coloured by the chosen figure.
  renderHeat() {
    const s = this.summary;
    const numeric = s?.parameters.filter((p) => s.rows.every((r) => typeof r.params[p] === 'number')) ?? [];
    this.heatBox.hidden = !s || numeric.length !== 2 || s.parameters.length !== 2;
    // Without a heat map the table has the width (a Monte Carlo study's draws are wide).
    this.results.classList.toggle('sv-table-only', this.heatBox.hidden);
    if (this.heatBox.hidden) return;
    const [px, py] = numeric;
    const xs = [...new Set(s.rows.map((r) => r.params[px]))].sort((a, b) => a - b);
    const ys = [...new Set(s.rows.map((r) => r.params[py]))].sort((a, b) => a - b);
    const figure = this.figure.value;
    const values = s.rows.map((r) => r[figure]).filter((v) => typeof v === 'number');
    const [lo, hi] = values.length ? [Math.min(...values), Math.max(...values)] : [0, 1];
    const ctx = this.heat.getContext('2d');
    const [w, h, left, bottom] = [this.heat.width, this.heat.height, 44, 28];
    const cw = (w - left) / xs.length, ch = (h - bottom) / ys.length;
    ctx.clearRect(0, 0, w, h);
    ctx.font = '11px sans-serif';
    this.cells = [];
    for (const r of s.rows) {
      const i = xs.indexOf(r.params[px]), j = ys.indexOf(r.params[py]);
      const v = r[figure];
      const x = left + i * cw, y = (ys.length - 1 - j) * ch;
      ctx.fillStyle = typeof v === 'number' ? colour(hi > lo ? (v - lo) / (hi - lo) : 0.5) : '#ddd';
      ctx.fillRect(x, y, cw - 1, ch - 1);
      this.cells.push({ x, y, w: cw, h: ch, run: r.run });
    }
    ctx.fillStyle = '#222';
    ctx.textAlign = 'center';
    xs.forEach((v, i) => ctx.fillText(fmt(v), left + (i + 0.5) * cw, h - bottom + 12));
    ctx.fillText(px, left + (w - left) / 2, h - 4);
    ctx.textAlign = 'right';
    ys.forEach((v, j) => ctx.fillText(fmt(v), left - 4, (ys.length - 1 - j + 0.5) * ch + 4));
    ctx.save();
    ctx.translate(10, (h - bottom) / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText(py, 0, 0);
    ctx.restore();
    const bar = el('canvas', { width: 16, height: 160 });
    const bctx = bar.getContext('2d');
    for (let k = 0; k < 160; ++k) {
      bctx.fillStyle = colour(1 - k / 159);
      bctx.fillRect(0, k, 16, 1);
    }
    this.legend.replaceChildren(el('span', { textContent: fmt(hi) }), bar, el('span', { textContent: fmt(lo) }),
      el('span', { textContent: figure }));
  }

  heatClick(event) {
    const rect = this.heat.getBoundingClientRect();
    const x = (event.clientX - rect.left) * (this.heat.width / rect.width);
    const y = (event.clientY - rect.top) * (this.heat.height / rect.height);
    const cell = this.cells?.find((c) => x >= c.x && x < c.x + c.w && y >= c.y && y < c.y + c.h);
    if (cell) this.openRun(cell.run);
  }

  openRun(run) {
    if (!run) return;
    this.close();
    this.openPageRun(run);
  }

  // ‖e‖(t) = Σ‖eᵢ‖ of the ticked points, at full size in the view.
  async compare() {
    const ids = [...this.chosen];
    if (!ids.length) throw new Error('tick one or more finished points first');
    const curves = await Promise.all(ids.map(async (id) => {
      const samples = await api.samples(id, { stride: 5 });
      const [ct, ce] = [samples.columns.indexOf('t'), samples.columns.indexOf('e_norm')];
      const total = new Map();
      for (const row of samples.rows) total.set(row[ct], (total.get(row[ct]) ?? 0) + row[ce]);
      return total;
    }));
    const times = [...curves[0].keys()];
    const data = [times, ...curves.map((c) => times.map((t) => c.get(t) ?? null))];
    // Each run by its own point's values: a Monte Carlo study's points share their gains.
    const point = new Map((this.summary?.rows || []).map((r) => [r.run, r.params]));
    const label = (id) => `#${id}${point.has(id) ? ` ${pointLabel(point.get(id))}` : ''}`;
    const series = [{}, ...ids.map((id, k) => ({ label: label(id), stroke: colour(ids.length > 1 ? k / (ids.length - 1) : 0.2), width: 1.5 }))];
    this.comparePlot.replaceChildren();
    const width = Math.max(this.comparePlot.clientWidth, 400);
    this.plot = new uPlot({ width, height: 300, series, scales: { x: { time: false } },
      axes: [{ label: 't (s)' }, { label: '‖e‖ = Σ‖eᵢ‖' }] }, data, this.comparePlot);
  }
}

