// The bounds of the scenario's interval constraints that are regions in the plane (g of a robot's
// own x, y and t), traced by the engine on the canvas's view (POST /api/scenarios/trajectory with
// `level_sets`, engine/constraint_level_sets.h): the page evaluates no g itself, so what it draws
// is the g the run enforces. One request at a time; the answer for the newest (t, view) asked is
// kept. A g that names neither t nor a let is the same at every t: fetched once per view. The
// rectangle sampled is the view widened by its own size on every side, and the first answer for
// a scenario joins what the scene fits into the canvas (a disc larger than the robots' extent).

import { api } from './api.js';

const GRID = 241; // points per side of the sampled rectangle (three views wide): cells of a few pixels

export class LevelSets {
  constructor(scene) {
    this.scene = scene;
    this.scenario = null;
    this.sets = null;    // [{constraint, name, curves: [{bound, level, segments: [[xa, ya, xb, yb]]}]}]
    this.key = null;     // the (t, view) of this.sets
    this.pending = null; // the (t, view) of the request on its way
    this.seq = 0;
    scene.levelSets = (t) => this.at(t);
  }

  show(scenario) {
    const constraints = Array.isArray(scenario?.constraints) ? scenario.constraints : [];
    const intervals = constraints.filter((c) => c && c.kind === 'interval' && typeof c.g === 'string');
    this.scenario = intervals.length ? scenario : null;
    const lets = Object.keys(scenario?.formation?.let || {});
    const names = (g) => new Set(g.match(/[A-Za-z_][A-Za-z0-9_]*/g) || []);
    this.timeDependent = intervals.some((c) => {
      const used = names(c.g);
      return used.has('t') || lets.some((name) => used.has(name));
    });
    this.seq += 1;
    this.sets = null;
    this.key = null;
    this.pending = null;
    this.scene.requestDraw();
  }

  // The sets to draw at time t (the last answer until the one for t arrives), or null.
  at(t) {
    if (!this.scenario || !(this.scene.width > 10)) return null;
    const [vx0, vy1] = this.scene.toWorld(0, 0);
    const [vx1, vy0] = this.scene.toWorld(this.scene.width, this.scene.height);
    const [x0, x1, y0, y1] = [2 * vx0 - vx1, 2 * vx1 - vx0, 2 * vy0 - vy1, 2 * vy1 - vy0];
    const time = this.timeDependent && Number.isFinite(t) ? t : 0;
    const key = [time, x0, x1, y0, y1].join('|');
    if (key !== this.key && key !== this.pending && this.pending === null) this.load(key, time, [x0, x1], [y0, y1]);
    return this.sets;
  }

  async load(key, t, x, y) {
    const seq = this.seq;
    this.pending = key;
    try {
      const answer = await api.trajectory(this.scenario, { samples: 1, formation: false, level_sets: { t, x, y, n: GRID } });
      if (seq === this.seq) {
        const first = this.sets === null;
        this.sets = answer.level_sets || null;
        if (first && this.sets) this.scene.fitAlso(this.sets.flatMap((set) => set.curves.flatMap((c) => c.segments.flatMap(([ax, ay, bx, by]) => [[ax, ay], [bx, by]]))));
      }
    } catch {
      // A scenario the engine refuses draws no bounds; the editor shows why.
    }
    if (seq !== this.seq) return;
    this.key = key;
    this.pending = null;
    this.scene.requestDraw();
  }
}
