// Run history from the server's SQLite (GET /api/runs): status, scenario name, gains, final error;
// open one to replay, tick several to overlay their total error ‖e‖(t) (the paper's Fig. 9), and
// download a run's CSV.

import { api } from './api.js';
import { showError } from './errors.js';
import { TimePlot } from './plots.js';
import { gainsAtEnd, describeChanges, gainsLabel, GAIN_NAMES } from './gain-changes.js';
import { pointLabel } from './point-label.js';
import { compareCsv } from './plot-csv.js';

const COMPARE_COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2'];
const COMPARE_POINTS = 2500; // frames per run fetched for the overlay at most

export function runName(run) {
  return run.scenario?.name || run.scenario_name || run.name || '(unnamed)';
}

// GET /api/runs lists runs without their scenario, so the gains come from each run's detail,
// fetched once per finished run (it never changes) and kept here.
const details = new Map(); // id -> run with scenario

export function runGains(run) {
  return run.scenario?.gains || run.gains || details.get(run.id)?.scenario?.gains || null;
}

// The gains at the end of the run with its live changes (a batch run has none).
export function runGainsAtEnd(run) {
  const gains = runGains(run);
  if (!gains) return null;
  return gainsAtEnd(gains, details.get(run.id)?.events || []);
}

export function finalTotalError(run) {
  const s = run.summary;
  if (!s) return null;
  if (typeof s.final_e_norm_total === 'number') return s.final_e_norm_total;
  if (Array.isArray(s.final_e_norm)) return s.final_e_norm.reduce((a, b) => a + b, 0);
  return null;
}

const fmtE = (v) => (v === null || v === undefined ? '–' : v === 0 ? '0' : Math.abs(v) < 1e-2 || Math.abs(v) >= 1e4 ? v.toExponential(1) : v.toPrecision(3));

export class History {
  constructor({ onOpen, onEdit }) {
    this.onOpen = onOpen;
    this.onEdit = onEdit;
    this.list = document.getElementById('history-list');
    this.count = document.getElementById('history-count');
    this.compareButton = document.getElementById('history-compare');
    this.clearButton = document.getElementById('history-clear');
    this.selected = new Set();
    this.runs = [];
    this.current = null;
    this.comparePlot = null;
    this.compareData = null;
    document.getElementById('history-refresh').addEventListener('click', () => this.refresh());
    this.compareButton.addEventListener('click', () => this.compare([...this.selected]));
    this.clearButton.addEventListener('click', () => { this.selected.clear(); this.render(); });
    // While the list is on screen and a run in it is still going, keep its status current.
    // While it is hidden, its count in the tab still follows the server (runs a sweep creates).
    setInterval(() => {
      const visible = document.getElementById('tab-history').classList.contains('active');
      if (visible && this.runs.some((r) => isActive(r.status))) this.refresh();
      else if (!visible) this.refreshCount();
    }, 3000);
    for (const button of document.querySelectorAll('.compare-head .plot-export button')) {
      button.addEventListener('click', () => this.comparePlot?.export(button.dataset.format, 'guk-compare'));
    }
    document.getElementById('compare-log').addEventListener('change', (e) => {
      if (this.comparePlot) { this.comparePlot.setLog(e.target.checked); this.comparePlot.setData(this.compareData); }
    });
  }

  async refresh() {
    let answer;
    try {
      answer = await api.runs(200, 0);
    } catch (error) {
      showError(error, 'Loading the run history');
      return;
    }
    this.runs = Array.isArray(answer) ? answer : answer.runs || [];
    this.total = answer.total ?? this.runs.length;
    this.count.textContent = `(${this.total})`;
    this.render();
    this.fetchDetails();
  }

  // The number of stored runs alone (one row asked for): the tab's count.
  async refreshCount() {
    if (this.counting) return; // one question at a time: a server that hangs is not asked again
    this.counting = true;
    let answer;
    try {
      answer = await api.runs(1, 0);
    } catch {
      return; // the top bar tells a server that is away; the count waits for it
    } finally {
      this.counting = false;
    }
    if (typeof answer?.total === 'number') {
      this.total = answer.total;
      this.count.textContent = `(${this.total})`;
    }
  }

  async fetchDetails() {
    const missing = this.runs.filter((r) => !r.scenario && !r.gains && (!details.has(r.id) || details.get(r.id).provisional)).slice(0, 60);
    if (!missing.length) return;
    const queue = [...missing];
    const worker = async () => {
      while (queue.length) {
        const run = queue.shift();
        try {
          const detail = await api.run(run.id);
          // A live run may have been steered: its stored `set`s give the gains it ended with.
          if (detail.mode === 'live') detail.events = await api.events(run.id);
          // Only a finished run's detail is final; an active one is asked again next time.
          if (!isActive(detail.status)) details.set(run.id, detail);
          else details.set(run.id, { ...detail, provisional: true });
        } catch (error) {
          showError(error, `Loading run #${run.id}`);
        }
      }
    };
    await Promise.all([worker(), worker(), worker(), worker()]);
    this.render();
  }

  setCurrent(id) {
    this.current = id;
    this.render();
  }

  render() {
    if (!this.runs.length) {
      this.list.innerHTML = '<p class="hint" style="padding:6px">No runs yet. Run a preset from the Scenario tab.</p>';
      this.updateButtons();
      return;
    }
    const table = document.createElement('table');
    table.addEventListener('click', (event) => {
      const link = event.target.closest('.sweep-link');
      if (!link) return;
      event.preventDefault();
      const ids = this.runs.filter((r) => String(r.sweep_id) === link.dataset.sweepId).map((r) => r.id);
      this.select(ids);
      this.compare(ids);
    });
    table.innerHTML = '<colgroup><col class="c-check"><col class="c-id"><col><col class="c-gains"><col class="c-err"><col class="c-actions"></colgroup><thead><tr><th></th><th>#</th><th>scenario, status</th><th title="gains α, β of the run">gains</th><th title="final total error Σ‖eᵢ‖">‖e‖ end</th><th></th></tr></thead>';
    const body = document.createElement('tbody');
    for (const run of this.runs) {
      const tr = document.createElement('tr');
      tr.dataset.runId = String(run.id);
      if (run.id === this.current) tr.className = 'current';
      const gains = runGainsAtEnd(run);
      const check = document.createElement('input');
      check.type = 'checkbox';
      check.checked = this.selected.has(run.id);
      check.title = 'Select for the comparison';
      check.addEventListener('change', () => {
        if (check.checked) this.selected.add(run.id); else this.selected.delete(run.id);
        this.updateButtons();
      });
      const cells = [
        check,
        text(String(run.id), 'num'),
        nameAndStatus(run),
        gainsCell(gains),
        text(fmtE(finalTotalError(run)), 'num'),
      ];
      const actions = document.createElement('span');
      const open = document.createElement('button');
      open.textContent = 'Open';
      open.title = isActive(run.status) ? 'Watch this run' : 'Replay this run';
      open.className = 'open-run';
      open.addEventListener('click', () => this.onOpen(run));
      const csv = document.createElement('a');
      csv.href = api.csvUrl(run.id);
      csv.textContent = 'CSV';
      csv.className = 'csv-link';
      csv.download = `run-${run.id}-samples.csv`;
      csv.title = 'Download samples.csv of this run';
      const edit = document.createElement('button');
      edit.textContent = '✎';
      edit.title = 'Put the scenario of this run into the editor, to change and run it again';
      edit.className = 'edit-run';
      edit.addEventListener('click', () => this.onEdit(run));
      const remove = document.createElement('button');
      remove.textContent = '✕';
      remove.className = 'delete-run';
      remove.title = isActive(run.status) ? 'Cancel this run' : 'Delete this run with its samples and events';
      remove.addEventListener('click', () => this.remove(run));
      actions.append(open, ' ', edit, ' ', csv, ' ', remove);
      cells.push(actions);
      for (const c of cells) {
        const td = document.createElement('td');
        td.append(c);
        if (c.classList?.contains('name-cell')) td.className = 'name';
        tr.append(td);
      }
      tr.children[2].className = 'name';
      tr.children[2].title = runName(run);
      body.append(tr);
    }
    table.append(body);
    this.list.replaceChildren(table);
    this.updateButtons();
  }

  async remove(run) {
    const verb = isActive(run.status) ? 'Cancel' : 'Delete';
    if (!window.confirm(`${verb} run #${run.id} (${runName(run)})?`)) return;
    try {
      await api.deleteRun(run.id);
    } catch (error) {
      showError(error, `${verb} run #${run.id}`);
      return;
    }
    this.selected.delete(run.id);
    details.delete(run.id);
    await this.refresh();
  }

  updateButtons() {
    this.compareButton.disabled = this.selected.size === 0;
    this.clearButton.disabled = this.selected.size === 0;
  }

  select(ids) {
    this.selected = new Set(ids);
    this.render();
  }

  // Overlays Σ‖eᵢ‖(t) of the given runs on one time axis (union of their sample times).
  async compare(ids) {
    const curves = [];
    for (const id of ids) {
      try {
        // The list's entry has the current status and summary; the detail adds the scenario.
        const listed = this.runs.find((r) => r.id === id);
        if (!details.has(id) || details.get(id).provisional) {
          const detail = await api.run(id);
          if (detail.mode === 'live') detail.events = await api.events(id);
          details.set(id, isActive(detail.status) ? { ...detail, provisional: true } : detail);
        }
        const run = listed ? { ...details.get(id), ...listed } : details.get(id);
        const frames = run.summary?.frames;
        const stride = frames ? Math.max(1, Math.ceil(frames / COMPARE_POINTS)) : 1;
        const samples = await api.samples(id, { stride });
        curves.push({ run, points: totalError(samples) });
      } catch (error) {
        showError(error, `Comparing run ${id}`);
      }
    }
    if (!curves.length) return;
    const points = await sweepPoints(curves.map((c) => c.run.sweep_id).filter((id) => id !== null && id !== undefined));
    const times = [...new Set(curves.flatMap((c) => c.points.map((p) => p[0])))].sort((a, b) => a - b);
    const index = new Map(times.map((t, k) => [t, k]));
    const columns = curves.map((c) => {
      const column = new Array(times.length).fill(null);
      for (const [t, e] of c.points) column[index.get(t)] = e;
      return column;
    });
    const series = curves.map((c, k) => {
      const g = runGainsAtEnd(c.run);
      // A sweep's point adds what else it was run with (a Monte Carlo draw, γ₁, …).
      const other = Object.fromEntries(Object.entries(points.get(c.run.id) || {}).filter(([k]) => k !== 'alpha' && k !== 'beta'));
      const label = [`#${c.run.id}`, g ? gainsLabel(g) : '', pointLabel(other)].filter(Boolean).join(' ');
      // Runs sampled on different grids leave gaps in each other's columns: draw across them.
      return { label, stroke: COMPARE_COLORS[k % COMPARE_COLORS.length], width: 1.6, spanGaps: true };
    });
    const container = document.getElementById('compare-plot');
    const log = document.getElementById('compare-log').checked;
    if (!this.comparePlot) {
      container.replaceChildren();
      this.comparePlot = new TimePlot(container, { series, yLabel: '‖e‖ = Σ‖eᵢ‖', log, title: 'Compare: total error ‖e‖(t) = Σ‖eᵢ‖' });
    } else {
      this.comparePlot.setSeries(series);
    }
    this.comparePlot.csvSource = () => compareCsv(curves.map((c) => c.run.id));
    this.compareData = [times, ...columns];
    this.comparePlot.setData(this.compareData);
    // Where a run's gains changed live: a dashed line with the change, as on the live plots.
    this.comparePlot.setEvents(curves.flatMap((c) => (runGainsAtEnd(c.run)?.changes || [])
      .map((ch) => ({ t: ch.t, label: `#${c.run.id} ${GAIN_NAMES[ch.key]}=${ch.to}` }))));
    // Open on the transient, where the runs differ (Fig. 9): up to twice the slowest settling time.
    const settling = curves.map((c) => c.run.summary?.settling_time).filter((v) => Number.isFinite(v));
    if (settling.length && times.length) {
      const end = Math.min(times[times.length - 1], 2 * Math.max(...settling));
      if (end > times[0]) this.comparePlot.zoomX(times[0], end);
    }
  }
}

// The parameters of the points of the given sweeps, by run id (GET /api/sweeps/ID lists each
// run with its point's values as `gains`).
async function sweepPoints(sweepIds) {
  const points = new Map();
  for (const id of new Set(sweepIds)) {
    try {
      for (const run of (await api.sweep(id)).runs || []) points.set(run.id, run.gains);
    } catch (error) {
      showError(error, `Sweep #${id}`);
    }
  }
  return points;
}

// [[t, Σ‖eᵢ‖]] from a samples answer {columns, rows}.
function totalError(samples) {
  const ct = samples.columns.indexOf('t');
  const cr = samples.columns.indexOf('robot');
  const ce = samples.columns.indexOf('e_norm');
  const sums = new Map();
  for (const row of samples.rows) {
    if (row[cr] === 0) { if (!sums.has(row[ct])) sums.set(row[ct], 0); continue; }
    sums.set(row[ct], (sums.get(row[ct]) || 0) + row[ce]);
  }
  return [...sums.entries()];
}

export function isActive(status) {
  return status === 'queued' || status === 'running' || status === 'paused';
}

function text(value, className) {
  const span = document.createElement('span');
  span.textContent = value;
  if (className) span.className = className;
  return span;
}

// The gains the run ended with; one changed live carries a star, the changes are in the title.
function gainsCell(end) {
  const box = document.createElement('span');
  box.className = 'gains-cell num';
  if (!end) {
    box.textContent = '–';
    return box;
  }
  const changed = new Set(end.changes.map((c) => c.key));
  for (const key of ['alpha', 'beta']) {
    const item = text(`${GAIN_NAMES[key]} ${end.gains[key]}${changed.has(key) ? '*' : ''}`);
    if (changed.has(key)) item.className = 'changed';
    box.append(item);
  }
  const all = Object.entries(end.gains).map(([k, v]) => `${GAIN_NAMES[k] || k} = ${v}`).join(', ');
  const history = describeChanges(end);
  box.title = history ? `at the end: ${all}\nchanged live: ${history}` : all;
  return box;
}

function nameAndStatus(run) {
  const box = document.createElement('span');
  box.className = 'name-status';
  const name = text(runName(run), 'run-name');
  const line = document.createElement('span');
  line.append(chip(run.status));
  if (run.sweep_id) {
    const sweep = document.createElement('a');
    sweep.href = '#';
    sweep.className = 'sweep-link';
    sweep.textContent = `sweep ${run.sweep_id}`;
    sweep.title = 'Tick every run of this sweep and compare them';
    sweep.dataset.sweepId = String(run.sweep_id);
    line.append(' ', sweep);
  }
  box.append(name, line);
  return box;
}

function chip(status) {
  const span = document.createElement('span');
  span.className = `chip ${status}`;
  span.textContent = status;
  return span;
}
