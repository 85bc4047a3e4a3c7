// A stored run on screen: its samples fetched once, played back at the chosen speed in the page,
// scrubbed to any frame; its `set` events and breach named in the status line.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { isActive } from './history.js';
import { state, ui, refreshControls, statusText, leaveRun, attachData, updateHud, escapeHtml } from './view.js';
import { watchLive } from './live.js';
import { followBatch } from './batch.js';

const REPLAY_ROW_BUDGET = 600_000; // rows (frame × robot) fetched for a replay at most

// Opens a run from the history: follows it live when it is still going, else replays its samples.
export async function openRun(id) {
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
  // A batch run still computing (opened from the history): its scenario and progress, then
  // its replay once it has finished.
  if (isActive(run.status)) {
    followBatch(id, run.scenario);
    return;
  }
  const n1 = robotCount(run.scenario) || run.robots || 0;
  // A cancelled or interrupted run may have no summary: the stored frame count sizes the fetch.
  const frames = run.summary?.frames || run.frames || 0;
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
  // A run that ended early (cancelled, breached, failed) is scrubbed over the time it reached.
  const tEnd = run.scenario?.sim?.t_end;
  const reached = data.latest?.t;
  const early = run.status !== 'completed' && Number.isFinite(reached) && reached < tEnd;
  state.run = { id, scenario: run.scenario, status: run.status, summary: run.summary, tEnd: early ? reached : tEnd };
  attachData(run.scenario, data);
  if (run.summary?.diagnostics) ui.panel.showRunDiagnostics(run.summary.diagnostics, `run #${id}`);
  ui.history.setCurrent(id);
  // The status line says at once which run this is and how it ended; the events come after.
  const endedAt = early ? ` · ended at t = ${+reached.toFixed(1)} s of t_end = ${tEnd} s` : '';
  state.run.note = endedAt + summaryText(run);
  ui.controls.status(statusText(state.run));
  const events = await reported(`Events of run #${id}`, () => api.events(id));
  state.run.eventsText = describeEvents(events);
  ui.plots.setEvents(events || []);
  const count = data.frames.length;
  ui.controls.setScrubber({ count, index: 0, enabled: count > 0 });
  scrubTo(0);
  state.paused = false;
  state.replay = { playing: count > 1, t: data.frames[0]?.t || 0, last: performance.now() };
  refreshControls();
  state.run.note = endedAt + summaryText(run) + state.run.eventsText;
  ui.controls.status(statusText(state.run));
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
  const list = events || [];
  if (!list.length) return '';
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

export function replayTick(now) {
  const r = state.replay;
  if (state.mode !== 'replay' || !r.playing || !state.data) return;
  const dt = Math.min((now - r.last) / 1000, 0.1);
  r.last = now;
  r.t += dt * ui.controls.speed;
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

export function showReplayFrame(index) {
  const frame = state.data?.frames[index];
  if (!frame) return;
  ui.scene.showFrame(index);
  ui.controls.setScrubber({ count: state.data.frames.length, index, enabled: true });
  ui.controls.scrubTime(frame.t, state.run?.tEnd);
  updateHud(frame);
  ui.plots.setMarker(frame.t);
}

export function scrubTo(index) {
  if (state.mode !== 'replay') return;
  state.replay.playing = false;
  state.paused = true;
  const frame = state.data?.frames[index];
  if (frame) state.replay.t = frame.t;
  showReplayFrame(index);
  refreshControls();
}

// Play from where the scrubber stands (from the start again once at the end), or pause.
export function toggleReplay() {
  const r = state.replay;
  if (r.playing) {
    r.playing = false;
    state.paused = true;
  } else {
    const frames = state.data.frames;
    if (state.data.frameIndexAt(r.t) >= frames.length - 1) r.t = frames[0].t;
    r.playing = true;
    r.last = performance.now();
    state.paused = false;
    requestAnimationFrame(replayTick);
  }
  refreshControls();
}

export function stepReplay() {
  scrubTo(Math.min(state.data.frameIndexAt(state.replay.t) + 1, state.data.frames.length - 1));
}
