// A live run on screen: the stream's hello (with the history of a viewer joining late), frames,
// status and end, and the commands sent back (over the stream, or REST when it is gone; a set
// always by REST, whose answer is the run's verdict on it). A stream that closes before its run
// ended is the store's `streamLost`: whoever follows the run again subscribes to that.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { RunStream } from './stream.js';
import { streamQuery } from './frame-decoder.js';
import { startTrailFill } from './trail-fill.js';
import { gainsAtEnd, describeChanges } from './gain-changes.js';
import { RunData, robotCount } from './run-data.js';
import { escapeHtml } from './view.js';

// Frames asked of the server per second: the screen's 60 for small formations, fewer for big
// ones, whose frames are large (the scene still redraws at most once per animation frame).
const liveFps = (robots) => (robots <= 100 ? 60 : 30);
const STORED_ROW_BUDGET = 600_000; // rows fetched at the end of a live run at most

export function createLive({ store, view, scene, plots, controls, history }) {
  const { state } = store;

  function watchLive(id, scenario) {
    view.leaveRun();
    store.liveStarted({ id, scenario, data: new RunData(Math.max(robotCount(scenario), 1)) });
    view.attachData(scenario, state.data);
    historySeq += 1; // a history still loading for another run is not this run's
    controls.setScrubber({ count: 0, index: 0, enabled: false });
    history.setCurrent(id);
    controls.status(view.statusText(state.run));
    store.streamOpened(new RunStream(id, {
      onHello: (hello) => {
        const status = hello.run?.status || hello.status;
        if (status) setLiveStatus(status);
        if (Array.isArray(hello.frames)) store.helloFramesReceived(hello.frames);
        // A viewer joining late fetches the frames so far, then follows live (DESIGN §4).
        const past = hello.history;
        if (past && past.frames > 0 && past.samples_url) {
          loadHistory(id, past.samples_url);
          showCurrentGains(id, hello.scenario || scenario);
        }
        // The chosen speed, for a run still going (a finished one has nothing to pace).
        if (!status || ['queued', 'running', 'paused'].includes(status)) send({ cmd: 'speed', value: controls.speed });
      },
      onFrame: (frame) => {
        const held = Boolean(state.pendingFrames);
        store.frameReceived(frame);
        if (held) return;
        scene.requestDraw();
        plots.changed();
        scheduleHud();
      },
      onStatus: (message) => setLiveStatus(message.status),
      onEnd: (message) => {
        const error = message.error || message.summary?.error || null;
        store.runEnded({ summary: message.summary, error });
        if (error && (message.status || message.summary?.status) === 'failed') showError(new Error(error), `Run #${id} failed`);
        setLiveStatus(message.summary?.status || message.status || 'completed');
        finishLive();
      },
      onError: (error) => showError({ name: 'ApiError', status: 'ws', code: error.code || 'stream', message: error.message || JSON.stringify(error), path: error.path || null }, `Run #${id}`),
      onClose: (event, unexpected) => {
        if (state.mode !== 'live' || state.run?.id !== id) return;
        if (!unexpected) {
          finishLive();
          return;
        }
        // The run may well go on: say so; the store's streamLost lets its follower take it up.
        controls.status(`${view.statusText(state.run)} · <span class="lost">connection lost (code ${event.code}) — reconnecting…</span>`);
        store.streamLost();
      },
    }, liveFps(state.data.robotCount), streamQuery()));
    startTrailFill(id, { store, scene });
  }

  // The sliders of a run joined late show the gains its `set` events left in force.
  async function showCurrentGains(id, scenario) {
    const events = await reported(`Events of run #${id}`, () => api.events(id));
    if (!events || state.run?.id !== id) return;
    controls.showGains(gainsAtEnd(scenario?.gains, events).gains);
    store.liveEventsShown(events);
    plots.setEvents(events);
  }

  // Frames that stream in while the history loads wait in state.pendingFrames and follow it. A
  // later call (the full reload at the end) supersedes an earlier one still on its way.
  let historySeq = 0;
  async function loadHistory(id, url) {
    const seq = ++historySeq;
    const current = () => seq === historySeq && state.run?.id === id;
    store.historyLoading();
    try {
      const body = await api.samplesAt(url);
      if (!current()) return;
      store.historyLoaded(RunData.fromSamples(body, state.data.robotCount));
      scene.setData(state.data);
      plots.attach(state.data);
      plots.setEvents(state.liveEvents);
      // A short run may have ended before its history arrived: it can be scrubbed now.
      if (state.mode === 'replay') {
        const count = state.data.frames.length;
        controls.setScrubber({ count, index: count - 1, enabled: count > 0 });
      }
    } catch (error) {
      if (!current()) return;
      showError(error, `Loading the frames so far of run #${id}`);
      store.historyFailed();
    } finally {
      if (seq === historySeq) {
        store.historySettled();
        scene.requestDraw();
        scheduleHud();
      }
    }
  }

  let hudScheduled = false;
  function scheduleHud() {
    if (hudScheduled) return;
    hudScheduled = true;
    requestAnimationFrame(() => {
      hudScheduled = false;
      const frame = scene.currentFrame();
      view.updateHud(frame);
      if (state.run) controls.status(view.statusText(state.run));
      if (frame) controls.scrubTime(frame.t, state.run?.tEnd);
    });
  }

  function setLiveStatus(status) {
    if (!state.run) return;
    store.runStatusChanged(status);
    controls.status(view.statusText(state.run));
  }

  // A live run that ended stays on screen and can be scrubbed like a stored one.
  function finishLive() {
    if (state.mode !== 'live') return;
    state.stream?.close();
    store.liveFinished();
    const count = state.data.frames.length;
    controls.setScrubber({ count, index: count - 1, enabled: count > 0 });
    const run = state.run;
    const s = run.summary;
    const note = () => {
      let extra = s && s.breach ? ` · breach at t = ${+Number(s.breach.t).toPrecision(6)} s (robot ${s.breach.robot})` : '';
      if (run.error) extra += ` · ${escapeHtml(String(run.error))}`;
      return extra + (run.changes || '');
    };
    store.runNoted(run, { note: note() });
    controls.status(view.statusText(run));
    // The end message carries no reason; the stored run does (as a batch run's shows it).
    if (!run.error && run.status !== 'completed') {
      api.run(run.id).then((stored) => {
        if (!stored?.error || state.run !== run) return;
        store.runNoted(run, { error: stored.error });
        store.runNoted(run, { note: note() });
        controls.status(view.statusText(run));
      }).catch(() => {});
    }
    plots.redraw();
    history.refresh();
    reported(`Events of run #${run.id}`, () => api.events(run.id)).then((events) => {
      if (!events || state.run !== run) return;
      store.liveEventsShown(events);
      plots.setEvents(state.liveEvents);
      // The gains it ended with and when they changed, as History and Compare label it.
      const changes = describeChanges(gainsAtEnd(run.scenario?.gains, state.liveEvents));
      if (changes) {
        store.runNoted(run, { changes: ` · ${changes}` });
        store.runNoted(run, { note: note() });
        controls.status(view.statusText(run));
      }
    });
    // The stream sends the newest frame at the viewer's rate, so frames were skipped: now that the
    // run is stored, its every frame replaces what was seen (unless it would be too big to fetch).
    const frames = s?.frames || run.frames || 0;
    const n1 = state.data.robotCount;
    if (frames > state.data.received && frames * n1 <= STORED_ROW_BUDGET) {
      loadHistory(run.id, api.samplesUrl(run.id));
    }
  }

  // A live `set` goes by POST …/control, whose answer is the run's verdict (the stream answers an
  // applied set with nothing): applied, with the t of the control instant it took effect at, where
  // its mark is drawn as its stored event has it; or refused, and the sliders show again the gains
  // the run holds. Resolves to the verdict ({applied, t}; {accepted} when a queued run holds it
  // until it starts), or null when it was refused or the run on screen is another by then.
  async function setControls(params) {
    const run = state.run;
    if (!run) return null;
    const command = { cmd: 'set', ...params };
    let verdict;
    try {
      verdict = await api.control(run.id, command);
    } catch (error) {
      if (state.run !== run) return null;
      // A set the engine refused (409) reaches every viewer as the stream's `error`, this one too.
      if (!(error.status === 409 && error.code === 'invalid_command' && state.stream)) showError(error, `Run #${run.id}: set`);
      await showHeldGains(run);
      return null;
    }
    if (state.run !== run) return null;
    if (verdict?.applied) {
      store.liveEventAdded({ t: verdict.t, cmd: 'set', params });
      plots.setEvents(state.liveEvents);
    }
    return verdict;
  }

  // The gains the run holds: its published controls while it goes on, else those its scenario
  // and stored events leave.
  async function showHeldGains(run) {
    const stored = await reported(`Run #${run.id}`, () => api.run(run.id));
    if (state.run !== run || !stored) return;
    if (stored.live?.controls) {
      controls.showGains(stored.live.controls);
      return;
    }
    const events = await reported(`Events of run #${run.id}`, () => api.events(run.id));
    if (state.run === run && events) controls.showGains(gainsAtEnd(stored.scenario?.gains, events).gains);
  }

  function send(command) {
    if (!state.stream || !state.stream.send(command)) {
      // The stream is gone: the same command goes over REST (DESIGN §5: POST …/control).
      if (state.run) reported(`Run #${state.run.id}: ${command.cmd}`, () => api.control(state.run.id, command));
    }
  }

  return { watchLive, setControls, send };
}
