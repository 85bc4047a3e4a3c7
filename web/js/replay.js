// A stored run on screen: its samples fetched once, played back at the chosen speed in the page,
// scrubbed to any frame; its `set` events and breach named in the status line.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { isActive } from './history.js';
import { escapeHtml } from './view.js';

const REPLAY_ROW_BUDGET = 600_000; // rows (frame × robot) fetched for a replay at most

export function createReplay({ store, view, scene, plots, controls, history, panel, live, batch }) {
  const { state } = store;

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
      live.watchLive(id, run.scenario);
      return;
    }
    // A batch run still computing (opened from the history): its scenario and progress, then
    // its replay once it has finished.
    if (isActive(run.status)) {
      batch.followBatch(id, run.scenario).then((finished) => finished && openRun(id));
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
    view.leaveRun();
    let data;
    try {
      data = RunData.fromSamples(samples, n1);
    } catch (error) {
      showError(error, `Reading the samples of run #${id}`);
      return;
    }
    // A run that ended early (cancelled, breached, failed) is scrubbed over the time it reached.
    const tEnd = run.scenario?.sim?.t_end;
    const reached = data.latest?.t;
    const early = run.status !== 'completed' && Number.isFinite(reached) && reached < tEnd;
    store.replayOpened({ run: { id, scenario: run.scenario, status: run.status, summary: run.summary, tEnd: early ? reached : tEnd }, data });
    const shown = state.run;
    view.attachData(run.scenario, data);
    if (run.summary?.diagnostics) panel.showRunDiagnostics(run.summary.diagnostics, `run #${id}`);
    history.setCurrent(id);
    // The status line says at once which run this is and how it ended; the events come after.
    const endedAt = early ? ` · ended at t = ${+reached.toFixed(1)} s of t_end = ${tEnd} s` : '';
    store.runNoted(shown, { note: endedAt + summaryText(run) });
    controls.status(view.statusText(shown));
    const events = await reported(`Events of run #${id}`, () => api.events(id));
    // Another run (or mode) took the screen while the events loaded: this one is not shown.
    if (state.run !== shown || state.mode !== 'replay') return;
    store.runNoted(shown, { eventsText: describeEvents(events) });
    plots.setEvents(events || []);
    const count = data.frames.length;
    controls.setScrubber({ count, index: 0, enabled: count > 0 });
    scrubTo(0);
    store.replayStarted({ playing: count > 1, t: data.frames[0]?.t || 0, last: performance.now() });
    store.runNoted(shown, { note: endedAt + summaryText(run) + shown.eventsText });
    controls.status(view.statusText(shown));
    requestAnimationFrame(replayTick);
  }

  function replayTick(now) {
    const r = state.replay;
    if (state.mode !== 'replay' || !r.playing || !state.data) return;
    const dt = Math.min((now - r.last) / 1000, 0.1);
    const t = r.t + dt * controls.speed;
    store.replayAdvanced({ t, last: now });
    const frames = state.data.frames;
    let index = state.data.frameIndexAt(t);
    if (index >= frames.length - 1) {
      index = frames.length - 1;
      store.replayStopped();
    }
    showReplayFrame(index);
    if (state.replay.playing) requestAnimationFrame(replayTick);
  }

  function showReplayFrame(index) {
    const frame = state.data?.frames[index];
    if (!frame) return;
    scene.showFrame(index);
    controls.setScrubber({ count: state.data.frames.length, index, enabled: true });
    controls.scrubTime(frame.t, state.run?.tEnd);
    view.updateHud(frame);
    plots.setMarker(frame.t);
  }

  function scrubTo(index) {
    if (state.mode !== 'replay') return;
    const frame = state.data?.frames[index];
    store.replayStopped(frame ? frame.t : state.replay.t);
    showReplayFrame(index);
  }

  // Play from where the scrubber stands (from the start again once at the end), or pause.
  function toggleReplay() {
    const r = state.replay;
    if (r.playing) {
      store.replayStopped();
    } else {
      const frames = state.data.frames;
      const t = state.data.frameIndexAt(r.t) >= frames.length - 1 ? frames[0].t : r.t;
      store.replayPlayed({ t, last: performance.now() });
      requestAnimationFrame(replayTick);
    }
  }

  function stepReplay() {
    scrubTo(Math.min(state.data.frameIndexAt(state.replay.t) + 1, state.data.frames.length - 1));
  }

  return { openRun, scrubTo, toggleReplay, stepReplay };
}

function summaryText(run) {
  const s = run.summary;
  let text = '';
  if (s?.breach) text += ` · breach at t = ${+Number(s.breach.t).toPrecision(6)} s (robot ${s.breach.robot})`;
  if (run.error) text += ` · ${escapeHtml(String(run.error))}`;
  return text;
}

// The status line's account of a run's stored events: its `set`s, else how many there are.
export function describeEvents(events) {
  const list = events || [];
  if (!list.length) return '';
  const sets = list.filter((e) => e.cmd === 'set').map((e) => {
    const p = e.params || {};
    const parts = Object.entries(p).filter(([k]) => k !== 'region').map(([k, v]) => `${gainName(k)}=${v}`);
    return `${parts.join(' ')} at t=${Number(e.t).toFixed(2)}`;
  });
  return sets.length ? ` · set: ${sets.join('; ')}` : ` · ${list.length} ${list.length === 1 ? 'event' : 'events'}`;
}

function gainName(key) {
  return { alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂' }[key] || key;
}
