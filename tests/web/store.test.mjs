// The page store (web/js/store.js), in node without a browser: a transition the page's mode does
// not allow throws and changes nothing, every subscriber sees each change once and in order (also
// one made by a subscriber while it is being told), the state cannot be written from outside, and
// the transitions of a live run, its history and its end do what they say. Then the sources: no
// module but store.js writes the state, and every request of the page goes through api.js.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { repo } from './harness.mjs';
import { createStore, TransitionError, MODES } from '../../web/js/store.js';

// The part of RunData the store uses: frames appended in order, the newest one.
class FakeData {
  constructor(frames = []) { this.frames = [...frames]; }
  appendFrame(frame) { this.frames.push(frame); }
  get latest() { return this.frames.at(-1) ?? null; }
}

const SCENARIO = { name: 's', sim: { t_end: 10 } };

function liveStore() {
  const store = createStore();
  store.liveStarted({ id: 7, scenario: SCENARIO, data: new FakeData() });
  return store;
}

test('a transition the mode does not allow throws and changes nothing', () => {
  const store = createStore();
  const told = [];
  store.subscribe((state, change) => told.push(change.type));
  const before = JSON.stringify(store.state);
  for (const [name, ...args] of [
    ['liveFinished'], ['frameReceived', { t: 0 }], ['streamLost'], ['runClosed'], ['sweepEnded'],
    ['runStatusChanged', 'running'], ['replayStopped'], ['replayPlayed', { t: 0, last: 0 }], ['runEnded', {}],
  ]) {
    assert.throws(() => store[name](...args), TransitionError, `${name} in mode idle`);
    assert.equal(store.allows(name, ...args), false, `${name} is not allowed in mode idle`);
  }
  assert.equal(JSON.stringify(store.state), before, 'the state is as it was');
  assert.deepEqual(told, [], 'no subscriber was told of a refused transition');

  const live = liveStore();
  assert.throws(() => live.runClosed(), /refuses runClosed: not allowed in mode live/);
  assert.throws(() => live.sweepEnded(), TransitionError);
  assert.throws(() => live.replayStopped(), TransitionError);
  assert.equal(live.state.mode, 'live');
  // A change about a run that is no longer on screen is refused too.
  const shown = live.state.run;
  live.liveStarted({ id: 8, scenario: SCENARIO, data: new FakeData() });
  assert.throws(() => live.runNoted(shown, { note: 'x' }), /its condition does not hold/);
  assert.equal(shown.note, undefined);
  assert.throws(() => live.allows('noSuchTransition'), /no such transition/);
});

test('every subscriber sees each change once, in the order the changes were made', () => {
  const store = createStore();
  const first = [];
  const second = [];
  store.subscribe((state, change) => {
    first.push([change.type, state.mode]);
    // A subscriber that changes the state: the others see both changes, this one's after.
    if (change.type === 'liveStarted') store.streamOpened({ close() {} });
  });
  const unsubscribe = store.subscribe((state, change) => second.push(change.type));
  store.editorRead(SCENARIO, SCENARIO);
  store.liveStarted({ id: 1, scenario: SCENARIO, data: new FakeData() });
  store.frameReceived({ t: 0.1 });
  assert.deepEqual(first, [['editorRead', 'idle'], ['liveStarted', 'live'], ['streamOpened', 'live'], ['frameReceived', 'live']]);
  assert.deepEqual(second, ['editorRead', 'liveStarted', 'streamOpened', 'frameReceived']);
  unsubscribe();
  store.frameReceived({ t: 0.2 });
  assert.equal(second.length, 4, 'an unsubscribed listener is told nothing more');
  assert.equal(first.length, 5);
});

test('the state is written only by transitions', () => {
  const store = createStore();
  assert.throws(() => { store.state.mode = 'live'; }, /state\.mode changes only through a transition/);
  assert.throws(() => { delete store.state.run; }, TypeError);
  assert.equal(store.state.mode, 'idle');
  assert.deepEqual([...MODES], ['idle', 'live', 'batch', 'sweep', 'replay']);
});

test('a live run: frames held while its history loads follow it, its end leaves a paused replay', () => {
  const store = liveStore();
  const { state } = store;
  assert.deepEqual([state.mode, state.run.id, state.run.status, state.run.tEnd, state.streamLost], ['live', 7, 'running', 10, false]);
  store.frameReceived({ t: 0 });
  store.historyLoading();
  store.frameReceived({ t: 1 });
  store.frameReceived({ t: 2 });
  assert.deepEqual(state.data.frames.map((f) => f.t), [0], 'frames wait while the history loads');
  assert.equal(state.framesReceived, 3);
  // The history has the frames up to t = 1: only the later one that waited follows it.
  store.historyLoaded(new FakeData([{ t: 0 }, { t: 0.5 }, { t: 1 }]));
  store.historySettled();
  assert.deepEqual(state.data.frames.map((f) => f.t), [0, 0.5, 1, 2]);
  assert.equal(state.pendingFrames, null);

  store.runStatusChanged('paused');
  assert.equal(state.paused, true, 'a live run paused by the server pauses the page');
  store.runStatusChanged('running');
  store.streamOpened({ close() {} });
  store.streamLost();
  assert.deepEqual([state.stream, state.streamLost], [null, true]);
  store.runEnded({ summary: { frames: 4 }, error: null });
  store.liveFinished();
  assert.deepEqual([state.mode, state.paused, state.replay.playing, state.run.summary.frames], ['replay', true, false, 4]);
  store.replayPlayed({ t: 0, last: 5 });
  assert.deepEqual([state.paused, state.replay.playing], [false, true]);
  store.replayStopped(1.5);
  assert.deepEqual([state.paused, state.replay.playing, state.replay.t], [true, false, 1.5]);
  store.runClosed();
  assert.deepEqual([state.mode, state.run, state.data], ['idle', null, null]);
});

test('a batch run\'s status does not pause the page; a sweep ends in idle', () => {
  const store = createStore();
  store.batchStarted({ id: 3, scenario: SCENARIO, data: null });
  store.runStatusChanged('paused');
  assert.deepEqual([store.state.mode, store.state.run.status, store.state.paused], ['batch', 'paused', false]);
  store.sweepStarted({ id: 2, runIds: [4, 5] });
  store.sweepRunsKnown([4, 5, 6]);
  assert.deepEqual(store.state.sweep, { id: 2, runIds: [4, 5, 6] });
  store.sweepEnded();
  assert.equal(store.state.mode, 'idle');
});

// The page's modules, as text.
const jsDir = path.join(repo, 'web', 'js');
const sources = fs.readdirSync(jsDir).filter((f) => f.endsWith('.js')).map((f) => [f, fs.readFileSync(path.join(jsDir, f), 'utf8')]);

test('no module but store.js writes the page state', () => {
  // `state.x = …`, `state.x.y += …`, `state.x++`: an assignment, not a comparison.
  const write = /\bstate\.[\w.]+\s*(?:[-+*/]?=(?!=)|\+\+|--)/;
  const writers = sources.filter(([f]) => f !== 'store.js')
    .flatMap(([f, text]) => text.split('\n').map((line, k) => [`${f}:${k + 1}`, line]))
    .filter(([, line]) => write.test(line) && !/^\s*\/\//.test(line));
  assert.deepEqual(writers, []);
});

test('every request goes through api.js and no module reads the debug global', () => {
  for (const [f, text] of sources) {
    if (f !== 'api.js') {
      assert.doesNotMatch(text, /\bfetch\(/, `${f} calls fetch`);
      assert.doesNotMatch(text, /new WebSocket\b/, `${f} opens a WebSocket`);
    }
    // app.js sets window.guk for the tests and the console; nothing reads it.
    const uses = text.split('\n').filter((line) => /window\.guk\b/.test(line) && !/^window\.guk = /.test(line));
    assert.deepEqual(uses, [], `${f} reads window.guk`);
  }
});
