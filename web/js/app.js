// Wires the page together: scenario panel -> runs (live over the stream, batch, sweeps) -> scene,
// plots and history; a stored run replays from its samples. The page is in one mode at a time:
// idle, live, batch, sweep or replay.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { Scene } from './scene.js';
import { RunPlots } from './plots.js';
import { ScenarioPanel } from './scenario-panel.js';
import { Controls } from './controls.js';
import { History, isActive } from './history.js';
import { state, ui, refreshControls, showScenario, statusText, leaveRun, sleep } from './view.js';
import { watchLive, send, markSet } from './live.js';
import { openRun, scrubTo, toggleReplay, stepReplay } from './replay.js';
import { initRegionControl } from './region-control.js';

const POLL_MS = 300;

const scene = new Scene(document.getElementById('scene'));
const plots = new RunPlots();
const history = new History({
  onOpen: (run) => openRun(run.id),
  onEdit: async (run) => {
    const detail = await reported(`Loading run #${run.id}`, () => api.run(run.id));
    if (!detail?.scenario) return;
    panel.showScenarioText(detail.scenario, `run #${run.id}`);
    selectTab('scenario');
  },
});
const panel = new ScenarioPanel({
  onScenario: (scenario, diagnostics, editorValue, fromPreset) => {
    state.scenario = scenario;
    state.editorValue = editorValue;
    // Picking a preset after a run has ended shows the new set-up instead of the old run.
    if (fromPreset && state.mode === 'replay') {
      leaveRun();
      state.mode = 'idle';
      state.run = null;
      state.data = null;
      history.setCurrent(null);
      controls.setScrubber({ count: 0, index: 0, enabled: false });
      controls.scrubTime(null);
      controls.status('no run');
      plots.attach(new RunData(Math.max(robotCount(scenario), 1)));
    }
    if (scenario && state.mode === 'idle') showScenario(scenario);
    refreshControls();
  },
});
const controls = new Controls({
  onRunLive: () => startRun('live'),
  onRunBatch: () => startRun('batch'),
  onPauseToggle: togglePause,
  onStep: step,
  onSpeed: (speed) => { if (state.mode === 'live') send({ cmd: 'speed', value: speed }); },
  onSet: (params) => {
    if (state.mode === 'live') {
      send({ cmd: 'set', ...params });
      markSet({ cmd: 'set', ...params });
    } else {
      panel.setGains(params);
    }
  },
  onStop: stop,
  onScrub: (index) => scrubTo(index),
});
Object.assign(ui, { scene, plots, history, panel, controls });

async function startRun(mode) {
  let scenario;
  try {
    scenario = await panel.scenarioForRun();
  } catch (error) {
    showError(error, 'Reading the scenario');
    return;
  }
  if (state.editorValue?.kind === 'sweep') return runSweep(scenario, state.editorValue.points || []);
  let created;
  try {
    created = await api.createRun(scenario, mode);
  } catch (error) {
    showError(error, `Starting a ${mode} run`);
    return;
  }
  history.refresh();
  if (mode === 'live') watchLive(created.id, scenario);
  else waitForBatch(created.id, scenario);
}

async function waitForBatch(id, scenario) {
  leaveRun();
  state.mode = 'batch';
  state.run = { id, scenario, status: 'queued', tEnd: scenario.sim?.t_end };
  history.setCurrent(id);
  refreshControls();
  for (;;) {
    let run;
    try {
      run = await api.run(id);
    } catch (error) {
      showError(error, `Batch run #${id}`);
      break;
    }
    if (state.mode !== 'batch' || state.run?.id !== id) return;
    state.run.status = run.status;
    controls.status(statusText(state.run, ' · computing…'));
    if (!isActive(run.status)) break;
    await sleep(POLL_MS);
  }
  history.refresh();
  if (state.mode === 'batch' && state.run?.id === id) await openRun(id);
}

async function runSweep(scenario, points) {
  let sweep;
  try {
    sweep = await api.createSweep(scenario, points);
  } catch (error) {
    showError(error, 'Starting the sweep');
    return;
  }
  leaveRun();
  state.mode = 'sweep';
  refreshControls();
  const sweepId = sweep.id;
  let ids = sweepRunIds(sweep);
  state.sweepIds = ids;
  for (;;) {
    let answer;
    try {
      answer = await api.sweep(sweepId);
    } catch (error) {
      showError(error, `Sweep #${sweepId}`);
      break;
    }
    ids = sweepRunIds(answer).length ? sweepRunIds(answer) : ids;
    const runs = answer.runs || [];
    const done = runs.filter((r) => !isActive(r.status)).length;
    controls.status(`sweep <b>#${sweepId}</b> · ${done} of ${runs.length || points.length} runs done`);
    if (runs.length && done === runs.length) break;
    await sleep(POLL_MS);
  }
  state.mode = 'idle';
  refreshControls();
  await history.refresh();
  history.select(ids);
  selectTab('history');
  await history.compare(ids);
}

function sweepRunIds(sweep) {
  if (Array.isArray(sweep.run_ids)) return sweep.run_ids;
  if (Array.isArray(sweep.runs)) return sweep.runs.map((r) => (typeof r === 'object' ? r.id ?? r.run_id : r));
  return [];
}

function togglePause() {
  if (state.mode === 'live') send({ cmd: state.paused ? 'resume' : 'pause' });
  else if (state.mode === 'replay') toggleReplay();
}

function step() {
  if (state.mode === 'live') send({ cmd: 'step' });
  else if (state.mode === 'replay') stepReplay();
}

async function stop() {
  if (state.mode === 'sweep') {
    // Cancel the sweep's runs that are still going; DELETE on a finished run would delete it.
    for (const id of state.sweepIds || []) {
      const run = await reported(`Sweep run #${id}`, () => api.run(id));
      if (run && isActive(run.status)) await reported(`Cancelling run #${id}`, () => api.deleteRun(id));
    }
    return;
  }
  if (!state.run) return;
  if (state.mode === 'live') send({ cmd: 'stop' });
  else if (state.mode === 'batch') {
    await reported(`Cancelling run #${state.run.id}`, () => api.deleteRun(state.run.id));
  }
}

function selectTab(name) {
  for (const tab of document.querySelectorAll('.tab')) tab.classList.toggle('active', tab.dataset.tab === name);
  for (const panelEl of document.querySelectorAll('.tab-panel')) panelEl.classList.toggle('active', panelEl.id === `tab-${name}`);
  if (name === 'history') history.refresh();
}

async function checkHealth() {
  const el = document.getElementById('server-status');
  try {
    const health = await api.health();
    el.textContent = `server ${health.status}${health.version ? ` · v${health.version}` : ''}`;
    el.className = 'server-status ok';
  } catch (error) {
    el.textContent = 'server unreachable';
    el.className = 'server-status bad';
    showError(error, 'Server health');
  }
}

for (const tab of document.querySelectorAll('.tab')) tab.addEventListener('click', () => selectTab(tab.dataset.tab));
document.getElementById('fit-view').addEventListener('click', () => scene.fit());
document.getElementById('show-targets').addEventListener('change', (e) => {
  scene.showTargets = e.target.checked;
  scene.requestDraw();
});
document.getElementById('trail-length').addEventListener('change', (e) => {
  scene.trailSeconds = e.target.value === 'all' ? Infinity : Number(e.target.value);
  scene.requestDraw();
});
// Space pauses or resumes, → steps one frame while paused (not while typing in a field).
document.addEventListener('keydown', (e) => {
  if (e.target.closest('textarea, input, select, button, a') || e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.key === ' ' && (state.mode === 'live' || state.mode === 'replay')) {
    e.preventDefault();
    togglePause();
  } else if (e.key === 'ArrowRight' && state.paused) {
    e.preventDefault();
    step();
  }
});
window.addEventListener('unhandledrejection', (event) => showError(event.reason, 'Unexpected'));

// For the browser tests and for poking around in the console.
window.guk = { state, scene, plots, history, panel, openRun, get framesReceived() { return state.framesReceived; } };

initRegionControl();
refreshControls();
checkHealth();
panel.loadPresets();
history.refresh().then(() => {
  const m = /run=(\d+)/.exec(location.hash);
  if (m) openRun(Number(m[1]));
});
