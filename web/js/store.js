// The page's state and its one owner. The shape is declared in initialState(); it changes only
// through the named transitions below. Each transition first checks that the page's mode allows
// it (one that does not is a programming error: it throws and changes nothing), then changes the
// state, tells every subscriber once, in the order the changes were made, and returns what the
// change gives back (posesMerged: the last t merged). Modules read `store.state`; a write to it
// from outside a transition throws.

export const MODES = Object.freeze(['idle', 'live', 'batch', 'sweep', 'replay']);
const ANY = MODES;

export function initialState() {
  return {
    scenario: null,      // the editor's valid scenario (for a sweep: its base scenario)
    editorValue: null,   // what the editor holds, parsed (scenario or sweep definition)
    mode: 'idle',        // idle | live | batch | sweep | replay
    paused: false,
    // The run on screen: {id, scenario, status, tEnd}, then as it becomes known its summary,
    // error, changes (the gains it ended with) and eventsText, and note: the status line's tail.
    run: null,
    stream: null,        // the live run's RunStream
    streamLost: false,   // the live run's stream closed before the run ended
    data: null,          // RunData of the run on screen
    replay: { playing: false, t: 0, last: 0 },
    framesReceived: 0,
    pendingFrames: null, // frames held back while a late viewer loads the history
    liveEvents: [],      // events of the live run on screen, marked on the plots
    sweep: null,         // the sweep the page follows: {id, runIds}
  };
}

// name: {from: the modes it is allowed in, when: a further condition (the reason it is refused
// otherwise), apply(state, ...args)}.
const TRANSITIONS = {
  // The editor's text was read: its valid scenario (or null) and its parsed value.
  editorRead: { from: ANY, apply(s, scenario, editorValue) {
    s.scenario = scenario;
    s.editorValue = editorValue;
  } },
  // Whatever was on screen is left: its stream is closed by the caller, a replay stops.
  runLeft: { from: ANY, apply(s) {
    s.stream = null;
    s.replay.playing = false;
    s.paused = false;
  } },
  // A stored run's view is closed: back to the editor's scenario.
  runClosed: { from: ['replay'], apply(s) {
    s.mode = 'idle';
    s.run = null;
    s.data = null;
  } },

  liveStarted: { from: ANY, apply(s, { id, scenario, data }) {
    s.mode = 'live';
    s.streamLost = false;
    s.run = { id, scenario, status: 'running', tEnd: scenario.sim?.t_end };
    s.data = data;
    s.liveEvents = [];
    s.pendingFrames = null;
  } },
  streamOpened: { from: ['live'], apply(s, stream) {
    s.stream = stream;
  } },
  // The frames a stream's hello carries.
  helloFramesReceived: { from: ['live'], apply(s, frames) {
    for (const frame of frames) s.data.appendFrame(frame);
  } },
  // A frame of the live stream: held back while the history loads, else appended to the data.
  frameReceived: { from: ['live'], apply(s, frame) {
    s.framesReceived += 1;
    if (s.pendingFrames) s.pendingFrames.push(frame);
    else s.data.appendFrame(frame);
  } },
  runStatusChanged: { from: ['live', 'batch'], when: (s) => s.run !== null, apply(s, status) {
    s.run.status = status;
    if (s.mode === 'live') s.paused = status === 'paused';
  } },
  runEnded: { from: ['live'], apply(s, { summary, error }) {
    s.run.summary = summary;
    s.run.error = error;
  } },
  streamLost: { from: ['live'], apply(s) {
    s.stream = null;
    s.streamLost = true;
  } },
  // A live run that ended stays on screen as a replay, paused at its last frame.
  liveFinished: { from: ['live'], apply(s) {
    s.stream = null;
    s.mode = 'replay';
    s.paused = true;
    s.replay.playing = false;
  } },
  // The frames so far of a live run (a late viewer's, or every frame once it ended) are loading;
  // frames that stream in meanwhile wait.
  historyLoading: { from: ANY, apply(s) {
    s.pendingFrames = [];
  } },
  // They arrived: data replaces what was seen, followed by the frames that waited.
  historyLoaded: { from: ANY, apply(s, data) {
    const lastT = data.latest ? data.latest.t : -Infinity;
    for (const frame of s.pendingFrames || []) if (frame.t > lastT) data.appendFrame(frame);
    s.data = data;
  } },
  // They did not: the frames that waited follow what was seen.
  historyFailed: { from: ANY, apply(s) {
    for (const frame of s.pendingFrames || []) s.data.appendFrame(frame);
  } },
  historySettled: { from: ANY, apply(s) {
    s.pendingFrames = null;
  } },
  liveEventsShown: { from: ANY, apply(s, events) {
    s.liveEvents = events;
  } },
  liveEventAdded: { from: ANY, apply(s, event) {
    s.liveEvents = [...(s.liveEvents || []), event];
  } },
  // run: the run object the change is about; refused when another run is on screen by then.
  runNoted: { from: ANY, when: (s, run) => s.run === run, apply(s, run, fields) {
    Object.assign(run, fields);
  } },
  regionApplied: { from: ANY, when: (s, run) => s.run === run, apply(s, run, region) {
    run.scenario = { ...run.scenario, region };
  } },

  // Stored frames read in the background merged into the poses of data (while it is on screen).
  posesMerged: { from: ANY, when: (s, data) => s.data === data, apply(s, data, samples) {
    return data.mergePoses(samples);
  } },

  batchStarted: { from: ANY, apply(s, { id, scenario, data }) {
    s.mode = 'batch';
    s.run = { id, scenario, status: 'queued', tEnd: scenario?.sim?.t_end };
    if (data) s.data = data;
  } },

  replayOpened: { from: ANY, apply(s, { run, data }) {
    s.mode = 'replay';
    s.run = run;
    s.data = data;
  } },
  replayStarted: { from: ['replay'], apply(s, { playing, t, last }) {
    s.paused = false;
    s.replay = { playing, t, last };
  } },
  replayAdvanced: { from: ['replay'], apply(s, { t, last }) {
    s.replay.t = t;
    s.replay.last = last;
  } },
  // Played to the end, paused by the user, or scrubbed (to the frame at t).
  replayStopped: { from: ['replay'], apply(s, t = s.replay.t) {
    s.replay.playing = false;
    s.replay.t = t;
    s.paused = true;
  } },
  replayPlayed: { from: ['replay'], apply(s, { t, last }) {
    s.replay.playing = true;
    s.replay.t = t;
    s.replay.last = last;
    s.paused = false;
  } },

  sweepStarted: { from: ANY, apply(s, { id, runIds }) {
    s.mode = 'sweep';
    s.sweep = { id, runIds };
  } },
  sweepRunsKnown: { from: ['sweep'], apply(s, runIds) {
    s.sweep = { ...s.sweep, runIds };
  } },
  sweepEnded: { from: ['sweep'], apply(s) {
    s.mode = 'idle';
  } },
};

export class TransitionError extends Error {
  constructor(name, why) {
    super(`the page state refuses ${name}: ${why}`);
    this.name = 'TransitionError';
  }
}

// The store: `state` (read-only outside the transitions), one method per transition, subscribe.
export function createStore(state = initialState()) {
  const listeners = new Set();
  const queue = [];   // changes made while subscribers were being told of an earlier one
  let telling = false;

  const refuse = (key) => {
    throw new TypeError(`state.${String(key)} changes only through a transition of the store`);
  };
  const readOnly = new Proxy(state, { set: (target, key) => refuse(key), deleteProperty: (target, key) => refuse(key) });

  function tell() {
    if (telling) return;
    telling = true;
    try {
      while (queue.length) {
        const change = queue.shift();
        for (const listener of [...listeners]) listener(readOnly, change);
      }
    } finally {
      telling = false;
    }
  }

  const store = {
    state: readOnly,
    // listener(state, {type, args}) after each change; returns a function that unsubscribes.
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
  };
  for (const [name, t] of Object.entries(TRANSITIONS)) {
    store[name] = (...args) => {
      if (!t.from.includes(state.mode)) throw new TransitionError(name, `not allowed in mode ${state.mode}`);
      if (t.when && !t.when(state, ...args)) throw new TransitionError(name, 'its condition does not hold');
      const result = t.apply(state, ...args);
      queue.push({ type: name, args });
      tell();
      return result;
    };
  }
  // Whether a transition is allowed now (for callers whose change may have been overtaken).
  store.allows = (name, ...args) => {
    const t = TRANSITIONS[name];
    if (!t) throw new TransitionError(name, 'no such transition');
    return t.from.includes(state.mode) && (!t.when || t.when(state, ...args));
  };
  return store;
}
