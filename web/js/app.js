// Wires the page together: scenario panel -> runs (live over the stream, batch, sweeps) -> scene,
// plots and history; a stored run replays from its samples. The page is in one mode at a time:
// idle, live, batch, sweep or replay.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { Scene } from './scene.js';
import { RunPlots } from './run-plots.js';
import { ScenarioPanel } from './scenario-panel.js';
import { Controls } from './controls.js';
import { History, isActive } from './history.js';
import { state, ui, refreshControls, showScenario, statusText, leaveRun, sleep, renderLegend } from './view.js';
import { watchLive, send, setControls } from './live.js';
import { openRun, scrubTo, toggleReplay, stepReplay } from './replay.js';
import { initRegionControl } from './region-control.js';
import { Trajectory } from './trajectory.js';
import { Connection } from './connection.js';
import { followBatch } from './batch.js';
import { QuickForm } from './quick-form.js';
import { initInspector } from './inspector.js';
import { sceneSvg, scenePng, SceneRecorder, download } from './scene-export.js';
import { initSidebarResize, initPlotsResize } from './sidebar-resize.js';
import { SweepView } from './sweep-view.js';

const POLL_MS = 300;

const scene = new Scene(document.getElementById('scene'));
const trajectory = new Trajectory(scene);
const plots = new RunPlots();
// The leader path drawn is that of the time window the plots show (the whole run unless zoomed).
plots.error.onXRange = (range) => {
  const tEnd = Number((state.run?.scenario || state.scenario)?.sim?.t_end) || 0;
  const [from, to] = range ? [Math.max(0, range[0]), Math.min(tEnd, range[1])] : [0, tEnd];
  trajectory.setWindow(from, to);
};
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
    if (state.mode === 'live') setControls(params);
    else panel.setGains(params);
  },
  onStop: stop,
  onScrub: (index) => scrubTo(index),
});
Object.assign(ui, { scene, trajectory, plots, history, panel, controls });

async function startRun(mode) {
  let scenario;
  try {
    scenario = await panel.scenarioForRun();
  } catch (error) {
    showError(error, 'Reading the scenario');
    return;
  }
  if (state.editorValue?.kind === 'sweep') return runSweep(scenario, state.editorValue);
  let created;
  try {
    created = await api.createRun(scenario, mode);
  } catch (error) {
    showError(error, `Starting a ${mode} run`);
    return;
  }
  history.refresh();
  if (mode === 'live') watchLive(created.id, scenario);
  else followBatch(created.id, scenario);
}

// A sweep document in the editor: its points, grid or Monte Carlo draws over its base scenario.
async function runSweep(scenario, doc) {
  const definition = Object.fromEntries(['points', 'grid', 'random'].filter((k) => k in doc).map((k) => [k, doc[k]]));
  let sweep;
  try {
    sweep = await api.createSweep(scenario, definition, doc.name ? { name: doc.name } : {});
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
    controls.status(`sweep <b>#${sweepId}</b> · ${done} of ${runs.length || sweep.points} runs done`);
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

// The server went away or the stream dropped: once the server answers again, the run is
// followed live if it still goes on (as a late viewer: frames so far, then live), else replayed.
let following = null;
function followAgain(id) {
  connection.suspect();
  following ??= (async () => {
    try {
      while (state.mode === 'live' && state.run?.id === id && state.streamLost) {
        let run = null;
        if (connection.ok !== false) run = await api.run(id).catch(() => null);
        if (state.mode !== 'live' || state.run?.id !== id || !state.streamLost) return;
        if (run) {
          if (isActive(run.status) && run.mode === 'live') watchLive(id, run.scenario);
          else await openRun(id);
          history.refresh();
          return;
        }
        await sleep(1000);
      }
    } finally {
      following = null;
    }
  })();
}

const connection = new Connection({
  onLost: () => {
    if (state.run && (state.mode === 'live' || state.mode === 'batch')) {
      controls.status(`${statusText(state.run)} · <span class="lost">server unreachable — retrying</span>`);
    }
  },
  onBack: () => {
    if (state.mode === 'live' && state.streamLost) followAgain(state.run.id);
    history.refresh();
  },
});
ui.onStreamLost = followAgain;

for (const tab of document.querySelectorAll('.tab')) tab.addEventListener('click', () => selectTab(tab.dataset.tab));
document.getElementById('fit-view').addEventListener('click', () => scene.fit());
document.getElementById('show-targets').addEventListener('change', (e) => {
  scene.showTargets = e.target.checked;
  scene.requestDraw();
});
document.getElementById('show-graph').addEventListener('change', (e) => {
  scene.showGraph = e.target.checked;
  scene.requestDraw();
});
document.getElementById('color-mode').addEventListener('change', (e) => {
  scene.colorMode = e.target.value;
  scene.requestDraw();
  renderLegend(state.run?.scenario || state.scenario);
});
const sceneName = () => `guk-scene${state.run ? `-run${state.run.id}` : ''}`;
document.getElementById('scene-png').addEventListener('click', async () => download(await scenePng(scene), `${sceneName()}.png`));
document.getElementById('scene-svg').addEventListener('click', () => download(sceneSvg(scene), `${sceneName()}.svg`));
const recorder = new SceneRecorder(scene);
document.getElementById('record').addEventListener('click', async (e) => {
  const button = e.currentTarget;
  if (!recorder.recording) {
    try {
      recorder.start();
    } catch (error) {
      showError(error, 'Recording the scene');
      return;
    }
    button.classList.add('recording');
    button.textContent = '■ Stop rec';
    return;
  }
  const clip = await recorder.stop();
  button.classList.remove('recording');
  button.textContent = '● Rec';
  if (clip) download(clip, `${sceneName()}.webm`);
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

const sweepView = new SweepView(document.querySelector('.workspace'), { editorText: () => panel.editor.text, openRun });
document.getElementById('sweep-open').addEventListener('click', () => sweepView.open());

// For the browser tests and for poking around in the console.
window.guk = { state, connection, scene, trajectory, plots, recorder, history, panel, sweepView, openRun, get framesReceived() { return state.framesReceived; } };

initRegionControl();
new QuickForm(panel);
initInspector();
initSidebarResize();
initPlotsResize();
refreshControls();
connection.start();
panel.loadPresets();
history.refresh().then(() => {
  const m = /run=(\d+)/.exec(location.hash);
  if (m) openRun(Number(m[1]));
});
