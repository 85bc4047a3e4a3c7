// Click a robot in the scene to inspect it: its state (x, y, θ, velocities), its formation
// error ‖eᵢ‖ and its wheel torques Uᶜᵉ, Uᶜⁱ at the time shown, and its own torque plots. A live
// run's newest frame carries all of it; a stored run's frame is read from its samples.

import { api } from './api.js';
import { TimePlot, subscript } from './plots.js';
import { robotColor } from './scene.js';

let errorPlot = null;
let page = null; // {store, scene, plots}, given to initInspector

// ‖eᵢ‖(t) of the inspected robot over the frames on screen (each keeps every robot's error).
let plotted = null; // {id, data, frames} the plot was drawn from: a later call moves its marker only
function plotError(id) {
  const { store: { state }, scene } = page;
  const host = el().querySelector('.inspector-plot');
  const data = state.data;
  host.hidden = id === 0 || !data?.frames.length;
  if (host.hidden) return;
  if (errorPlot && plotted?.id === id && plotted.data === data && plotted.frames === data.frames.length) {
    errorPlot.setMarker(scene.currentFrame()?.t ?? null);
    return;
  }
  plotted = { id, data, frames: data.frames.length };
  const series = [{ label: `‖e${subscript(id)}‖`, stroke: robotColor(id), width: 1.4 }];
  if (!errorPlot) errorPlot = new TimePlot(host, { series, yLabel: '‖eᵢ‖', title: `Formation error of robot ${id}` });
  else errorPlot.setSeries(series);
  errorPlot.title = `Formation error of robot ${id}`;
  errorPlot.setData([data.frames.map((f) => f.t), data.frames.map((f) => f.e?.[id] ?? null)]);
  errorPlot.setMarker(scene.currentFrame()?.t ?? null);
}

const el = () => document.getElementById('inspector');
const fmt = (v) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(2) : (+v.toPrecision(5)).toString());

// store: the page's (the run and data on screen); scene: where robots are picked; plots: whose
// torque plots show the inspected robot.
export function initInspector({ store, scene, plots }) {
  page = { store, scene, plots };
  scene.onPick = (id) => show(id);
  el().querySelector('.close').addEventListener('click', () => {
    scene.selected = null;
    scene.requestDraw();
    show(null);
  });
  el().querySelector('.plot-robot').addEventListener('click', () => {
    if (scene.selected !== null) plots.chooseRobots([scene.selected]);
  });
  // The inspector shows the time the scene shows: it follows a replay that plays or is scrubbed
  // and a live run's new frames, read again at most every FOLLOW_MS.
  let pending = null;
  store.subscribe((state, change) => {
    if (!FOLLOWS.has(change.type) || el().hidden || pending) return;
    pending = setTimeout(() => {
      pending = null;
      const id = Number(el().dataset.robot);
      if (!el().hidden && Number.isInteger(id) && scene.currentFrame()?.t !== shownT) show(id);
    }, FOLLOW_MS);
  });
}

const FOLLOW_MS = 250;
const FOLLOWS = new Set(['replayAdvanced', 'replayStopped', 'replayPlayed', 'frameReceived', 'helloFramesReceived', 'historyLoaded']);
let shownT = null; // the time of the frame the inspector shows

let seq = 0;
export async function show(id) {
  const box = el();
  box.hidden = id === null;
  if (id === null) return;
  const mine = ++seq;
  const { store: { state }, scene } = page;
  const frame = scene.currentFrame();
  shownT = frame?.t ?? null;
  box.querySelector('.title').textContent = id === 0 ? 'robot 0 (leader)' : `robot ${id}`;
  const body = box.querySelector('.body');
  let robot = null;
  if (frame && frame === state.data?.latest && state.data.latestRobots) robot = state.data.latestRobots[id];
  else if (frame && state.run && state.mode === 'replay') robot = await storedRobot(state.run.id, frame.t, id);
  if (mine !== seq) return;
  const pose = frame?.pose;
  const rows = [
    ['t', frame ? `${fmt(frame.t)} s` : '–'],
    ['x, y', robot ? `${fmt(robot.x)}, ${fmt(robot.y)} m` : pose ? `${fmt(pose[3 * id])}, ${fmt(pose[3 * id + 1])} m` : '–'],
    ['θ', robot ? `${fmt(robot.theta)} rad` : pose ? `${fmt(pose[3 * id + 2])} rad` : '–'],
    ['ẋ, ẏ', robot ? `${fmt(robot.vx)}, ${fmt(robot.vy)} m/s` : '–'],
    ['ω', robot ? `${fmt(robot.omega)} rad/s` : '–'],
    ['‖eᵢ‖', id === 0 ? '0 (leader)' : robot ? fmt(robot.e_norm) : frame?.e ? fmt(frame.e[id]) : '–'],
    ['Uᶜᵉ r, l', robot?.uce ? `${fmt(robot.uce[0])}, ${fmt(robot.uce[1])} N·m` : '–'],
    ['Uᶜⁱ r, l', robot?.uci ? `${fmt(robot.uci[0])}, ${fmt(robot.uci[1])} N·m` : '–'],
  ];
  body.replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = document.createElement('dt');
    dt.textContent = k;
    const dd = document.createElement('dd');
    dd.textContent = v;
    return [dt, dd];
  }));
  box.dataset.robot = String(id);
  plotError(id);
}

// One robot at one stored frame: GET samples from = to = t.
async function storedRobot(runId, t, id) {
  try {
    const samples = await api.samples(runId, { from: t, to: t });
    const col = Object.fromEntries(samples.columns.map((c, k) => [c, k]));
    const row = samples.rows.find((r) => r[col.robot] === id);
    if (!row) return null;
    return {
      x: row[col.x], y: row[col.y], theta: row[col.theta], vx: row[col.vx], vy: row[col.vy], omega: row[col.omega],
      e_norm: row[col.e_norm], uce: [row[col.uce_r], row[col.uce_l]], uci: [row[col.uci_r], row[col.uci_l]],
    };
  } catch {
    return null;
  }
}
