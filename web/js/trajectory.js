// The leader's reference path q₀ʳ(t) and the formation offsets hᵢ(t) the scene draws, evaluated
// by the server's engine (POST /api/scenarios/trajectory) with the very expressions a run tracks:
// the page has no expression language of its own. The path covers the time window the plots
// show (the whole run until the user zooms a plot); the offsets come in chunks on the frame grid
// (k·dt_out) around the time the scene shows, so a target is the engine's value at that frame.

import { api } from './api.js';
import { showError } from './errors.js';
import { robotCount } from './run-data.js';

const PATH_SAMPLES = 4000;       // points of the leader path over the window shown
const TARGET_VALUES = 150_000;   // numbers per chunk of offsets (samples × 3n)
const MAX_TARGET_SAMPLES = 401;

export class Trajectory {
  constructor(scene) {
    this.scene = scene;
    this.scenario = null;
    this.seq = 0;
    this.chunk = null;       // {from, dt, h: [[x1, y1, θ1, …]]}
    this.loading = null;     // the [from, to] of a chunk on its way
    this.window = null;      // [from, to] of the path drawn
  }

  // A scenario on screen: its whole-run path, and targets looked up per shown frame.
  show(scenario) {
    this.scenario = scenario;
    this.seq += 1;
    this.chunk = null;
    this.loading = null;
    this.failed = false;
    this.window = null;
    this.scene.setFormation(hasFormation(scenario) ? (t) => this.offsetsAt(t) : null);
    this.setWindow(0, Number(scenario?.sim?.t_end) || 0);
  }

  // The plots' time axis changed (zoom): draw the path of just that window, sampled as finely.
  async setWindow(from, to) {
    const scenario = this.scenario;
    if (!(to >= from)) {
      this.scene.setLeaderPath(null);
      return;
    }
    if (this.window && this.window[0] === from && this.window[1] === to) return;
    this.window = [from, to];
    const seq = this.seq;
    let answer;
    try {
      const generated = !Array.isArray(scenario?.robots?.initial);
      answer = await api.trajectory(scenario, { from, to, samples: PATH_SAMPLES, formation: false, ...(generated ? { initial: true } : {}) });
    } catch (error) {
      if (seq === this.seq) showError(error, 'Evaluating the leader path');
      return;
    }
    if (seq !== this.seq || this.window?.[0] !== from || this.window?.[1] !== to) return;
    this.pathScenario = scenario; // whose path the scene draws (the tests wait for it)
    // A generated topology has no edge list in the text: take the engine's expansion.
    if (Array.isArray(answer.edges) && !Array.isArray(scenario.topology?.edges)) this.scene.edges = answer.edges;
    // Robots a generator placed have no list in the text either: their starts as the engine put them.
    if (Array.isArray(answer.initial)) this.scene.starts = answer.initial.map(([x, y]) => [x, y]);
    this.scene.setLeaderPath(hasLeaderPath(scenario) && answer.leader ? answer.leader.map(([x, y]) => [x, y]) : null);
  }

  // [[x, y]] per follower at time t, or null until the chunk holding t has arrived.
  offsetsAt(t) {
    const c = this.chunk;
    if (c) {
      const k = Math.round((t - c.from) / c.dt);
      if (k >= 0 && k < c.h.length && Math.abs(c.from + k * c.dt - t) <= c.dt / 2) {
        const row = c.h[k];
        const out = [];
        for (let j = 0; j + 1 < row.length; j += 3) out.push([row[j], row[j + 1]]);
        return out;
      }
    }
    this.load(t);
    return null;
  }

  async load(t) {
    const scenario = this.scenario;
    if (!scenario || this.loading || this.failed) return;
    const n = Math.max(1, robotCount(scenario) - 1);
    const dt = Number(scenario.sim?.dt_out) || 0.1;
    const tEnd = Number(scenario.sim?.t_end) || 0;
    const samples = Math.max(2, Math.min(MAX_TARGET_SAMPLES, Math.floor(TARGET_VALUES / (3 * n))));
    // Start a little before t (scrubbing back), on the frame grid.
    const k0 = Math.max(0, Math.round(t / dt) - Math.floor(samples / 8));
    const from = k0 * dt;
    const to = Math.min(tEnd, (k0 + samples - 1) * dt);
    if (to < from) return;
    const count = Math.round((to - from) / dt) + 1;
    const seq = this.seq;
    this.loading = [from, to];
    try {
      const answer = await api.trajectory(scenario, { from, to, samples: count, formation: true });
      if (seq !== this.seq) return;
      this.chunk = { from, dt: count > 1 ? (to - from) / (count - 1) : dt, h: answer.h || [] };
      this.scene.requestDraw();
    } catch (error) {
      // Asked again on every frame otherwise: one banner, then no targets for this scenario.
      if (seq === this.seq) {
        this.failed = true;
        showError(error, 'Evaluating the formation targets');
      }
    } finally {
      if (seq === this.seq) this.loading = null;
    }
  }
}

export function hasLeaderPath(scenario) {
  return Boolean(scenario?.leader && scenario.leader.mode !== 'network' && Array.isArray(scenario.leader.q));
}

export function hasFormation(scenario) {
  return Boolean(scenario?.formation?.h);
}
