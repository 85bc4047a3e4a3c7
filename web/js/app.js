// Wires the page together: scenario panel -> runs (live over the stream, batch, sweeps) -> scene,
// plots and history; a stored run replays from its samples. The page is in one mode at a time:
// idle, live, batch, sweep or replay.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunStream } from './stream.js';
import { RunData, robotCount } from './run-data.js';
import { Scene, robotColor, LEADER_COLOR } from './scene.js';
import { RunPlots } from './plots.js';
import { ScenarioPanel } from './scenario-panel.js';
import { Controls } from './controls.js';
import { History, isActive, runName, runGains } from './history.js';
import { leaderReferencePath } from './leader-path.js';

const LIVE_FPS = 30;
const REPLAY_ROW_BUDGET = 600_000; // rows (frame × robot) fetched for a replay at most
const POLL_MS = 300;

const state = {
  scenario: null,     // the editor's valid scenario (for a sweep: its base scenario)
  editorValue: null,  // what the editor holds, parsed (scenario or sweep definition)
  mode: 'idle',       // idle | live | batch | sweep | replay
  paused: false,
  run: null,          // {id, scenario, status, tEnd}
  stream: null,
  data: null,         // RunData of the run on screen
  replay: { playing: false, t: 0, last: 0 },
  framesReceived: 0,
  pendingFrames: null, // frames held back while a late viewer loads the history
};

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
  onSet: (params) => { if (state.mode === 'live') send({ cmd: 'set', ...params }); },
  onStop: stop,
  onScrub: (index) => scrubTo(index),
});

function refreshControls() {
  const region = (state.run?.scenario || state.scenario)?.region;
  controls.setMode({
    mode: state.mode,
    paused: state.paused,
    canRun: Boolean(state.scenario),
    sweep: state.editorValue?.kind === 'sweep',
    regionEnforced: Boolean(region) && region.enforce !== false,
  });
}

function showScenario(scenario) {
  scene.setScenario(scenario);
  scene.setLeaderPath(leaderReferencePath(scenario));
  controls.showGains(scenario.gains);
  renderLegend(scenario);
  updateHud(null, scenario);
}

function renderLegend(scenario) {
  const n1 = robotCount(scenario);
  const legend = document.getElementById('scene-legend');
  const items = [`<span><i style="border-color:${LEADER_COLOR}"></i>leader (L)</span>`];
  if (n1 <= 10) for (let i = 1; i < n1; i++) items.push(`<span><i style="border-color:${robotColor(i, n1)}"></i>${i}</span>`);
  else items.push(`<span><i style="border-color:${robotColor(1, n1)}"></i>${n1 - 1} followers</span>`);
  if (leaderReferencePath(scenario, 2)) items.push('<span><i style="border-color:rgba(214,39,40,.35);border-top-width:3px"></i>leader reference q₀ʳ(t)</span>');
  if (scenario?.region) {
    items.push('<span><i style="border-color:#344054"></i>inner boundary</span>');
    items.push('<span><i class="dashed" style="border-color:#344054"></i>outer boundary</span>');
  }
  items.push('<span>○ start</span>');
  legend.innerHTML = items.join('');
}

function updateHud(frame, scenario = state.run?.scenario || state.scenario) {
  document.getElementById('hud-time').textContent = frame ? `t = ${frame.t.toFixed(2)} s` : 't = –';
  const badge = document.getElementById('hud-region');
  const region = scenario?.region;
  if (!region) {
    badge.className = 'region-badge none';
    badge.textContent = 'no region';
  } else if (region.enforce === false) {
    badge.className = 'region-badge none';
    badge.textContent = 'region drawn, not enforced';
  } else if (frame && frame.region_active) {
    badge.className = 'region-badge on';
    badge.textContent = 'region force active';
  } else {
    badge.className = 'region-badge off';
    badge.textContent = 'region force off';
  }
}

function statusText(run, extra = '') {
  // While live, the newest simulated time; a stored run shows its time on the scrubber instead.
  const t = state.mode === 'live' && state.data?.latest ? ` · t = ${state.data.latest.t.toFixed(1)} s` : '';
  const waiting = run.status === 'queued' ? ' — waiting for a free worker' : '';
  return `run <b>#${run.id}</b> <span class="status">${run.status}</span>${waiting}${t}${extra}`;
}

// Leaves whatever the page was showing: closes a stream, stops a replay.
function leaveRun() {
  if (state.stream) state.stream.close();
  state.stream = null;
  state.replay.playing = false;
  state.paused = false;
}

function attachData(scenario, data) {
  state.data = data;
  scene.setScenario(scenario);
  scene.setLeaderPath(leaderReferencePath(scenario));
  scene.setData(data);
  plots.attach(data);
  renderLegend(scenario);
  controls.showGains(scenario.gains);
}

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

function watchLive(id, scenario) {
  leaveRun();
  state.mode = 'live';
  state.run = { id, scenario, status: 'running', tEnd: scenario.sim?.t_end };
  attachData(scenario, new RunData(Math.max(robotCount(scenario), 1)));
  controls.setScrubber({ count: 0, index: 0, enabled: false });
  history.setCurrent(id);
  refreshControls();
  controls.status(statusText(state.run));
  state.stream = new RunStream(id, {
    onHello: (hello) => {
      const status = hello.run?.status || hello.status;
      if (status) setLiveStatus(status);
      if (Array.isArray(hello.frames)) for (const f of hello.frames) state.data.appendFrame(f);
      // A viewer joining late fetches the frames so far, then follows live (DESIGN §4).
      const past = hello.history;
      if (past && past.frames > 0 && past.samples_url) {
        loadHistory(id, past.samples_url);
        showCurrentGains(id, hello.scenario || scenario);
      }
      send({ cmd: 'speed', value: controls.speed });
    },
    onFrame: (frame) => {
      state.framesReceived += 1;
      if (state.pendingFrames) {
        state.pendingFrames.push(frame);
        return;
      }
      state.data.appendFrame(frame);
      scene.requestDraw();
      plots.changed();
      scheduleHud();
    },
    onStatus: (message) => setLiveStatus(message.status),
    onEnd: (message) => {
      state.run.summary = message.summary;
      state.run.error = message.error || message.summary?.error || null;
      if (state.run.error && (message.status || message.summary?.status) === 'failed') showError(new Error(state.run.error), `Run #${id} failed`);
      setLiveStatus(message.summary?.status || message.status || 'completed');
      finishLive();
    },
    onError: (error) => showError({ name: 'ApiError', status: 'ws', code: error.code || 'stream', message: error.message || JSON.stringify(error), path: error.path || null }, `Run #${id}`),
    onClose: () => {
      if (state.mode === 'live' && state.run?.id === id) finishLive();
    },
  }, LIVE_FPS);
}

// The sliders of a run joined late show the gains its `set` events left in force.
async function showCurrentGains(id, scenario) {
  const events = await reported(`Events of run #${id}`, () => api.events(id));
  const list = Array.isArray(events) ? events : events?.events || [];
  const gains = { ...(scenario?.gains || {}) };
  for (const e of list) if (e.cmd === 'set' && e.params) for (const k of ['alpha', 'beta', 'gamma1', 'gamma2']) if (k in e.params) gains[k] = e.params[k];
  if (state.run?.id === id) controls.showGains(gains);
}

// Frames that stream in while the history loads wait in state.pendingFrames and follow it.
async function loadHistory(id, url) {
  state.pendingFrames = [];
  try {
    const response = await fetch(url);
    const body = await response.json();
    if (!response.ok) throw Object.assign(new Error(body?.error?.message || response.statusText), { name: 'ApiError', status: response.status, code: body?.error?.code || 'http_error', path: body?.error?.path || null });
    if (state.run?.id !== id || state.mode !== 'live') return;
    const data = RunData.fromSamples(body, state.data.robotCount);
    const lastT = data.latest ? data.latest.t : -Infinity;
    for (const frame of state.pendingFrames) if (frame.t > lastT) data.appendFrame(frame);
    state.data = data;
    scene.setData(data);
    plots.attach(data);
  } catch (error) {
    showError(error, `Loading the frames so far of run #${id}`);
    for (const frame of state.pendingFrames || []) state.data.appendFrame(frame);
  } finally {
    state.pendingFrames = null;
    scene.requestDraw();
    scheduleHud();
  }
}

let hudScheduled = false;
function scheduleHud() {
  if (hudScheduled) return;
  hudScheduled = true;
  requestAnimationFrame(() => {
    hudScheduled = false;
    const frame = scene.currentFrame();
    updateHud(frame);
    if (state.run) controls.status(statusText(state.run));
    if (frame) controls.scrubTime(frame.t, state.run?.tEnd);
  });
}

function setLiveStatus(status) {
  if (!state.run) return;
  state.run.status = status;
  state.paused = status === 'paused';
  refreshControls();
  controls.status(statusText(state.run));
}

// A live run that ended stays on screen and can be scrubbed like a stored one.
function finishLive() {
  if (state.mode !== 'live') return;
  state.stream?.close();
  state.stream = null;
  state.mode = 'replay';
  state.paused = true;
  state.replay.playing = false;
  const count = state.data.frames.length;
  controls.setScrubber({ count, index: count - 1, enabled: count > 0 });
  refreshControls();
  const s = state.run.summary;
  let extra = s && s.breach ? ` · breach at t = ${+Number(s.breach.t).toPrecision(6)} s (robot ${s.breach.robot})` : '';
  if (state.run.error) extra += ` · ${escapeHtml(String(state.run.error))}`;
  controls.status(statusText(state.run, extra));
  plots.redraw();
  history.refresh();
}

function send(command) {
  if (!state.stream || !state.stream.send(command)) {
    // The stream is gone: the same command goes over REST (DESIGN §5: POST …/control).
    if (state.run) reported(`Run #${state.run.id}: ${command.cmd}`, () => api.control(state.run.id, command));
  }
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

// Opens a run from the history: follows it live when it is still going, else replays its samples.
async function openRun(id) {
  let run;
  try {
    run = await api.run(id);
  } catch (error) {
    showError(error, `Opening run #${id}`);
    return;
  }
  if (isActive(run.status) && run.mode === 'live') {
    watchLive(id, run.scenario);
    return;
  }
  const n1 = robotCount(run.scenario) || run.robots || 0;
  const frames = run.summary?.frames || 0;
  const stride = frames && n1 ? Math.max(1, Math.ceil((frames * n1) / REPLAY_ROW_BUDGET)) : 1;
  let samples;
  try {
    samples = await api.samples(id, { stride });
  } catch (error) {
    showError(error, `Loading the samples of run #${id}`);
    return;
  }
  leaveRun();
  let data;
  try {
    data = RunData.fromSamples(samples, n1);
  } catch (error) {
    showError(error, `Reading the samples of run #${id}`);
    return;
  }
  state.mode = 'replay';
  state.run = { id, scenario: run.scenario, status: run.status, summary: run.summary, tEnd: run.scenario?.sim?.t_end };
  attachData(run.scenario, data);
  history.setCurrent(id);
  const events = await reported(`Events of run #${id}`, () => api.events(id));
  state.run.eventsText = describeEvents(events);
  const count = data.frames.length;
  controls.setScrubber({ count, index: 0, enabled: count > 0 });
  scrubTo(0);
  state.paused = false;
  state.replay = { playing: count > 1, t: data.frames[0]?.t || 0, last: performance.now() };
  refreshControls();
  controls.status(statusText(state.run, summaryText(run) + state.run.eventsText));
  requestAnimationFrame(replayTick);
}

function summaryText(run) {
  const s = run.summary;
  let text = '';
  if (s?.breach) text += ` · breach at t = ${+Number(s.breach.t).toPrecision(6)} s (robot ${s.breach.robot})`;
  if (run.error) text += ` · ${escapeHtml(String(run.error))}`;
  return text;
}

function describeEvents(events) {
  const list = Array.isArray(events) ? events : events?.events;
  if (!list || !list.length) return '';
  const sets = list.filter((e) => e.cmd === 'set').map((e) => {
    const p = e.params || {};
    const parts = Object.entries(p).filter(([k]) => k !== 'region').map(([k, v]) => `${gainName(k)}=${v}`);
    return `${parts.join(' ')} at t=${Number(e.t).toFixed(2)}`;
  });
  return sets.length ? ` · set: ${sets.join('; ')}` : ` · ${list.length} events`;
}

function gainName(key) {
  return { alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂' }[key] || key;
}

function replayTick(now) {
  const r = state.replay;
  if (state.mode !== 'replay' || !r.playing || !state.data) return;
  const dt = Math.min((now - r.last) / 1000, 0.1);
  r.last = now;
  r.t += dt * controls.speed;
  const frames = state.data.frames;
  let index = state.data.frameIndexAt(r.t);
  if (index >= frames.length - 1) {
    index = frames.length - 1;
    r.playing = false;
    state.paused = true;
    refreshControls();
  }
  showReplayFrame(index);
  if (r.playing) requestAnimationFrame(replayTick);
}

function showReplayFrame(index) {
  const frame = state.data?.frames[index];
  if (!frame) return;
  scene.showFrame(index);
  controls.setScrubber({ count: state.data.frames.length, index, enabled: true });
  controls.scrubTime(frame.t, state.run?.tEnd);
  updateHud(frame);
  plots.setMarker(frame.t);
}

function scrubTo(index) {
  if (state.mode !== 'replay') return;
  state.replay.playing = false;
  state.paused = true;
  const frame = state.data?.frames[index];
  if (frame) state.replay.t = frame.t;
  showReplayFrame(index);
  refreshControls();
}

function togglePause() {
  if (state.mode === 'live') {
    send({ cmd: state.paused ? 'resume' : 'pause' });
  } else if (state.mode === 'replay') {
    const r = state.replay;
    if (r.playing) {
      r.playing = false;
      state.paused = true;
    } else {
      const frames = state.data.frames;
      if (state.data.frameIndexAt(r.t) >= frames.length - 1) r.t = frames[0].t; // from the start again
      r.playing = true;
      r.last = performance.now();
      state.paused = false;
      requestAnimationFrame(replayTick);
    }
    refreshControls();
  }
}

function step() {
  if (state.mode === 'live') send({ cmd: 'step' });
  else if (state.mode === 'replay') {
    const index = Math.min(state.data.frameIndexAt(state.replay.t) + 1, state.data.frames.length - 1);
    scrubTo(index);
  }
}

async function stop() {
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

function escapeHtml(text) {
  return text.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}

function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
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
document.getElementById('trail-length').addEventListener('change', (e) => {
  scene.trailSeconds = e.target.value === 'all' ? Infinity : Number(e.target.value);
  scene.requestDraw();
});
window.addEventListener('unhandledrejection', (event) => showError(event.reason, 'Unexpected'));

// For the browser tests and for poking around in the console.
window.guk = { state, scene, plots, history, panel, openRun, get framesReceived() { return state.framesReceived; } };

refreshControls();
checkHealth();
panel.loadPresets();
history.refresh().then(() => {
  const m = /run=(\d+)/.exec(location.hash);
  if (m) openRun(Number(m[1]));
});
void runName; void runGains;
