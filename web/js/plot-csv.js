// The CSV of a plot at full resolution, its columns named in ASCII with the run and the robot
// they belong to: t, run12_e_norm (Σ‖eᵢ‖), run12_robot3_e_norm, run12_robot3_uce_r, …,
// run12_min_distance. A stored run's columns come from every stored frame (GET …/samples with
// stride 1), not from the page's copy, which a comparison or a large run thins.

import { api } from './api.js';
import { minDistance } from './run-data.js';

const FIELDS = { error: ['e_norm'], uce: ['uce_r', 'uce_l'], uci: ['uci_r', 'uci_l'] };

// {t: [...], robots: n + 1, value(robot, field, k), pose(k)} over the frames of {columns, rows}.
function framesOf(samples) {
  const col = Object.fromEntries(samples.columns.map((name, k) => [name, k]));
  const t = [];
  const starts = [];
  let robots = 0;
  samples.rows.forEach((row, k) => {
    if (!t.length || row[col.t] !== t[t.length - 1]) { t.push(row[col.t]); starts.push(k); }
    robots = Math.max(robots, row[col.robot] + 1);
  });
  const rowOf = (robot, k) => {
    const first = starts[k];
    const row = samples.rows[first + robot];
    if (row && row[col.robot] === robot && row[col.t] === t[k]) return row;
    for (let r = first; r < samples.rows.length && samples.rows[r][col.t] === t[k]; r++) if (samples.rows[r][col.robot] === robot) return samples.rows[r];
    return null;
  };
  return {
    t,
    robots,
    value: (robot, field, k) => rowOf(robot, k)?.[col[field]] ?? null,
    pose: (k) => {
      const pose = new Float64Array(3 * robots);
      for (let i = 0; i < robots; i++) {
        const row = rowOf(i, k);
        pose[3 * i] = row ? row[col.x] : NaN;
        pose[3 * i + 1] = row ? row[col.y] : NaN;
      }
      return pose;
    },
  };
}

// [[name, values]] of one run's frames for a plot: 'error' (the total and every follower),
// 'uce' / 'uci' (the wheels of the robots given), 'distance', or 'total' (the comparison's).
function runColumns(frames, runId, kind, robots = []) {
  const tag = `run${runId}_`;
  const k = frames.t.map((_, i) => i);
  const total = () => k.map((i) => {
    let sum = 0;
    for (let r = 1; r < frames.robots; r++) sum += frames.value(r, 'e_norm', i) ?? NaN;
    return Number.isFinite(sum) ? sum : null;
  });
  if (kind === 'total') return [[`${tag}e_norm`, total()]];
  if (kind === 'distance') return [[`${tag}min_distance`, k.map((i) => minDistance(frames.pose(i), frames.robots))]];
  if (kind === 'error') {
    const out = [[`${tag}e_norm`, total()]];
    for (let r = 1; r < frames.robots; r++) out.push([`${tag}robot${r}_e_norm`, k.map((i) => frames.value(r, 'e_norm', i))]);
    return out;
  }
  return robots.flatMap((r) => FIELDS[kind].map((field) => [`${tag}robot${r}_${field}`, k.map((i) => frames.value(r, field, i))]));
}

// CSV text: the time column, then each column on that time axis (empty where a run has no frame).
export function csvText(times, columns) {
  const lines = [['t', ...columns.map(([name]) => name)].join(',')];
  for (let i = 0; i < times.length; i++) lines.push([times[i], ...columns.map(([, values]) => values[i] ?? '')].join(','));
  return `${lines.join('\n')}\n`;
}

// Columns of several runs on the union of their times.
function merged(perRun) {
  const times = [...new Set(perRun.flatMap(({ frames }) => frames.t))].sort((a, b) => a - b);
  const index = new Map(times.map((t, k) => [t, k]));
  const columns = perRun.flatMap(({ frames, columns: cols }) => cols.map(([name, values]) => {
    const out = new Array(times.length).fill(null);
    frames.t.forEach((t, k) => { out[index.get(t)] = values[k]; });
    return [name, out];
  }));
  return csvText(times, columns);
}

// A run plot's CSV from the run's stored samples. kind: 'error' | 'uce' | 'uci' | 'distance'.
export async function runPlotCsv(runId, kind, robots) {
  const frames = framesOf(await api.samples(runId, { stride: 1 }));
  return merged([{ frames, columns: runColumns(frames, runId, kind, robots) }]);
}

// The comparison's CSV: per run its total ‖e‖ and every follower's ‖eᵢ‖, at every stored frame.
export async function compareCsv(runIds) {
  const perRun = [];
  for (const id of runIds) {
    const frames = framesOf(await api.samples(id, { stride: 1 }));
    perRun.push({ frames, columns: runColumns(frames, id, 'error') });
  }
  return merged(perRun);
}

// A header of the page's own labels in ASCII (‖e₃‖ → e_norm_3, Uᶜᵉ → uce): for plots of data
// that is not stored (a run still streaming with no id yet).
export function asciiName(label) {
  const digits = { '₀': '0', '₁': '1', '₂': '2', '₃': '3', '₄': '4', '₅': '5', '₆': '6', '₇': '7', '₈': '8', '₉': '9' };
  return String(label)
    .replace(/[₀-₉]+/g, (s) => `_${[...s].map((c) => digits[c]).join('')}`)
    .replace(/‖([^‖]*)‖/g, (m, inner) => inner.replace(/^(.*?)(_\d+)?$/, (x, base, index) => `${base}_norm${index || ''}`))
    .replace(/ᶜᵉ/g, 'ce').replace(/ᶜⁱ/g, 'ci').replace(/Σ/g, 'sum')
    .replace(/[αβγθω]/g, (c) => ({ α: 'alpha', β: 'beta', γ: 'gamma', θ: 'theta', ω: 'omega' }[c]))
    .normalize('NFKD').replace(/[^\x20-\x7e]/g, '')
    .replace(/[^A-Za-z0-9]+/g, '_').replace(/^_|_$/g, '')
    .toLowerCase() || 'value';
}
