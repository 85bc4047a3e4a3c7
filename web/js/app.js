// Wires the page together: scenario panel -> runs (live over the stream, batch, sweeps) -> scene,
// plots and history; a stored run replays from its samples. The page's state is the store's
// (store.js), in one mode at a time: idle, live, batch, sweep or replay. The views are made here
// and handed to the modules that use them.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { Scene } from './scene.js';
import { RunPlots } from './run-plots.js';
import { ScenarioPanel } from './scenario-panel.js';
import { Controls } from './controls.js';
import { History, isActive } from './history.js';
import { createStore } from './store.js';
import { createView, sleep } from './view.js';
import { createLive } from './live.js';
import { createReplay } from './replay.js';
import { createBatch } from './batch.js';
import { createSweepRun } from './sweep.js';
import { initRegionControl } from './region-control.js';
import { Trajectory } from './trajectory.js';
import { LevelSets } from './level-sets.js';
import { Connection } from './connection.js';
import { QuickForm } from './quick-form.js';
import { initInspector } from './inspector.js';
import { SceneRecorder, download } from './scene-export.js';
import { TimePlot } from './plots.js';
import { initFigureDialog } from './figure-dialog.js';
import { initSidebarResize, initPlotsResize } from './sidebar-resize.js';
import { SweepView } from './sweep-view.js';

const store = createStore();
const { state } = store;

const scene = new Scene(document.getElementById('scene'));
const trajectory = new Trajectory(scene);
const levelSets = new LevelSets(scene);
const plots = new RunPlots({ runId: () => state.run?.id ?? null });
// The leader path drawn is that of the time window the plots show (the whole run unless zoomed).
plots.error.onXRange = (range) => {
  const tEnd = Number((state.run?.scenario || state.scenario)?.sim?.t_end) || 0;
  const [from, to] = range ? [Math.max(0, range[0]), Math.min(tEnd, range[1])] : [0, tEnd];
  trajectory.setWindow(from, to);
};
const history = new History({
  onOpen: (run) => replay.openRun(run.id),
  onEdit: async (run) => {
    const detail = await reported(`Loading run #${run.id}`, () => api.run(run.id));
    if (!detail?.scenario) return;
    panel.showScenarioText(detail.scenario, `run #${run.id}`);
    selectTab('scenario');
  },
});
const panel = new ScenarioPanel({
  onScenario: (scenario, diagnostics, editorValue, fromPreset) => {
    store.editorRead(scenario, editorValue);
    // Picking a preset after a run has ended shows the new set-up instead of the old run.
    if (fromPreset && state.mode === 'replay') {
      view.leaveRun();
      store.runClosed();
      history.setCurrent(null);
      controls.setScrubber({ count: 0, index: 0, enabled: false });
      controls.scrubTime(null);
      controls.status('no run');
      plots.attach(new RunData(Math.max(robotCount(scenario), 1)));
    }
    if (scenario && state.mode === 'idle') {
      view.showScenario(scenario);
      scene.setSwitching(diagnostics?.switching);
    }
  },
});
const controls = new Controls({
  onRunLive: () => startRun('live'),
  onRunBatch: () => startRun('batch'),
  onPauseToggle: togglePause,
  onStep: step,
  onSpeed: (speed) => { if (state.mode === 'live') live.send({ cmd: 'speed', value: speed }); },
  onSet: (params) => {
    if (state.mode === 'live') live.setControls(params);
    else panel.setGains(params);
  },
  onStop: stop,
  onScrub: (index) => replay.scrubTo(index),
});
const view = createView({ store, scene, trajectory, levelSets, plots, controls });
const live = createLive({ store, view, scene, plots, controls, history });
const batch = createBatch({ store, view, controls, history });
const replay = createReplay({ store, view, scene, plots, controls, history, panel, live, batch });
const sweeps = createSweepRun({ store, view, controls, history, showHistory: () => selectTab('history') });

async function startRun(mode) {
  let scenario;
  try {
    scenario = await panel.scenarioForRun();
  } catch (error) {
    showError(error, 'Reading the scenario');
    return;
  }
  if (state.editorValue?.kind === 'sweep') return sweeps.runSweep(scenario, state.editorValue);
  let created;
  try {
    created = await api.createRun(scenario, mode);
  } catch (error) {
    showError(error, `Starting a ${mode} run`);
    return;
  }
  history.refresh();
  if (mode === 'live') live.watchLive(created.id, scenario);
  else if (await batch.followBatch(created.id, scenario)) await replay.openRun(created.id);
}

function togglePause() {
  if (state.mode === 'live') live.send({ cmd: state.paused ? 'resume' : 'pause' });
  else if (state.mode === 'replay') replay.toggleReplay();
}

function step() {
  if (state.mode === 'live') live.send({ cmd: 'step' });
  else if (state.mode === 'replay') replay.stepReplay();
}

async function stop() {
  if (state.mode === 'sweep') {
    await sweeps.stopSweep();
    return;
  }
  if (!state.run) return;
  if (state.mode === 'live') live.send({ cmd: 'stop' });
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
          if (isActive(run.status) && run.mode === 'live') live.watchLive(id, run.scenario);
          else await replay.openRun(id);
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
      controls.status(`${view.statusText(state.run)} · <span class="lost">server unreachable — retrying</span>`);
    }
  },
  onBack: () => {
    if (state.mode === 'live' && state.streamLost) followAgain(state.run.id);
    history.refresh();
  },
});
store.subscribe((current, change) => {
  if (change.type === 'streamLost') followAgain(current.run.id);
});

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
  view.renderLegend(state.run?.scenario || state.scenario);
});
const sceneName = () => `guk-scene${state.run ? `-run${state.run.id}` : ''}`;
// Figures: the scene's and every plot's PNG / SVG at a journal's column width (figure-dialog.js).
const figures = initFigureDialog({ plots, scene, name: () => `guk${state.run ? `-run${state.run.id}` : ''}` });
TimePlot.figureExport = (plot, format, name) => figures.single(plot, format, name);
document.getElementById('scene-png').addEventListener('click', () => figures.single('scene', 'png', sceneName()));
document.getElementById('scene-svg').addEventListener('click', () => figures.single('scene', 'svg', sceneName()));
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
// Trails over the window chosen (the last 20 s unless the user picks another or the whole run).
const trailSelect = document.getElementById('trail-length');
const showTrailChoice = () => {
  scene.trailSeconds = trailSelect.value === 'all' ? Infinity : Number(trailSelect.value);
  scene.requestDraw();
};
trailSelect.addEventListener('change', showTrailChoice);
showTrailChoice();
// Space pauses or resumes, → steps one frame while paused (not while typing in a field). On the
// Pause and Step buttons too: Space after a click on Step resumes rather than pressing Step again.
document.addEventListener('keydown', (e) => {
  if (e.ctrlKey || e.metaKey || e.altKey || e.target.closest('textarea, input, select, a, [contenteditable=true]')) return;
  const button = e.target.closest('button');
  if (button && !button.matches('#pause, #step')) return;
  if (e.key === ' ' && (state.mode === 'live' || state.mode === 'replay')) {
    e.preventDefault();
    togglePause();
  } else if (e.key === 'ArrowRight' && state.paused) {
    e.preventDefault();
    step();
  }
});
window.addEventListener('unhandledrejection', (event) => showError(event.reason, 'Unexpected'));

const sweepView = new SweepView(document.querySelector('.workspace'), { editorText: () => panel.editor.text, openRun: replay.openRun });
document.getElementById('sweep-open').addEventListener('click', () => sweepView.open());

// For the browser tests and for poking around in the console; no module reads it.
window.guk = { state, store, connection, scene, trajectory, levelSets, plots, recorder, history, panel, sweepView, openRun: replay.openRun, get framesReceived() { return state.framesReceived; } };

initRegionControl({ store, scene, setControls: live.setControls });
new QuickForm(panel);
initInspector({ store, scene, plots });
initSidebarResize();
initPlotsResize();
connection.start();
panel.loadPresets();
history.refresh().then(() => {
  const m = /run=(\d+)/.exec(location.hash);
  if (m) replay.openRun(Number(m[1]));
});
