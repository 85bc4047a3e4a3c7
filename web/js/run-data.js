// What the page knows about one run: poses for the scene (every stored frame, thinned when a big
// run would not fit in memory) and the time series the plots show. Fed by live frames (stream) or
// by the rows of /api/runs/ID/samples?format=json (replay); both end in appendFrame.

const POSE_BUDGET = 3_000_000;    // robot-frames of poses kept for trails and scrubbing
const MAX_ERROR_SERIES = 10;      // up to this many followers are drawn one by one in the error plot
const ALL_TORQUES_UP_TO = 64;     // robots whose torques are all kept; above, only the chosen one

export class RunData {
  constructor(robotCount) {
    this.robotCount = robotCount;          // n + 1, leader included
    this.frames = [];                       // [{t, region_active, pose: Float32Array(3(n+1)), e: Float32Array(n+1)}]
    this.poseStride = 1;                    // every poseStride-th frame is kept in this.frames
    this.received = 0;                      // frames appended in all
    this.latest = null;                     // newest frame (always kept, also when thinned)
    this.t = [];                            // plot time axis
    this.total = [];                        // ‖e‖ = Σ‖eᵢ‖
    // Few followers: one curve each. Many: the largest ‖eᵢ‖ stands for them all.
    this.errorRobots = robotCount - 1 <= MAX_ERROR_SERIES ? robotCount - 1 : 0;
    this.maxE = [];                         // max over followers of ‖eᵢ‖
    this.eNorm = Array.from({ length: this.errorRobots }, () => []);  // follower i+1
    this.regionActive = [];
    this.minDistance = [];                  // min over pairs of robots of ‖pᵢ − pⱼ‖ per frame
    this.eLatest = new Float32Array(robotCount); // ‖eᵢ‖ at the newest frame
    this.latestRobots = null;               // the newest frame's robots as sent (inspector)
    this.keepAllTorques = robotCount <= ALL_TORQUES_UP_TO;
    this.torqueRobot = Math.min(1, robotCount - 1);
    this.torqueRobots = [this.torqueRobot]; // robots whose torques are plotted
    this.torques = new Map();               // robot -> {uce_r, uce_l, uci_r, uci_l} arrays
    this.bounds = null;                     // [xmin, xmax, ymin, ymax] over every frame and robot
    this.resetTorques();
  }

  resetTorques() {
    this.torques.clear();
    const ids = this.keepAllTorques ? [...Array(this.robotCount).keys()] : this.torqueRobots;
    for (const id of ids) this.torques.set(id, { uce_r: [], uce_l: [], uci_r: [], uci_l: [] });
  }

  // Large runs keep one robot's torques. Picking another refills its series from the stored
  // samples when this run came from them; a live run's starts from the next frame.
  chooseTorqueRobot(id) {
    this.chooseTorqueRobots([id]);
  }

  // Several robots' torques side by side (the first is the one the inspector and select show).
  chooseTorqueRobots(ids) {
    ids = [...new Set(ids.filter((i) => Number.isInteger(i) && i >= 0 && i < this.robotCount))];
    if (!ids.length) return;
    const same = ids.length === this.torqueRobots.length && ids.every((v, k) => v === this.torqueRobots[k]);
    this.torqueRobot = ids[0];
    this.torqueRobots = ids;
    if (this.keepAllTorques || same) return;
    this.resetTorques();
    if (!this.source) return;
    const { rows, col } = this.source;
    for (const row of rows) {
      const s = this.torques.get(row[col.robot]);
      if (!s) continue;
      s.uce_r.push(row[col.uce_r]);
      s.uce_l.push(row[col.uce_l]);
      s.uci_r.push(row[col.uci_r]);
      s.uci_l.push(row[col.uci_l]);
    }
  }

  torqueSeries(id) {
    return this.torques.get(id) || null;
  }

  // frame: {t, region_active, robots: [{x, y, theta, e_norm, uce: [r, l], uci: [r, l]}]}
  appendFrame(frame) {
    const robots = frame.robots;
    const n1 = Math.min(robots.length, this.robotCount);
    const pose = new Float32Array(3 * this.robotCount);
    let total = 0;
    let largest = 0;
    for (let i = 0; i < n1; i++) {
      const r = robots[i];
      if (!r) continue;
      pose[3 * i] = r.x;
      pose[3 * i + 1] = r.y;
      pose[3 * i + 2] = r.theta;
      if (i > 0 && Number.isFinite(r.e_norm)) {
        total += r.e_norm;
        if (r.e_norm > largest) largest = r.e_norm;
      }
    }
    const e = new Float32Array(this.robotCount); // ‖eᵢ‖ per robot: colour by error at any frame
    for (let i = 0; i < n1; i++) e[i] = robots[i]?.e_norm ?? 0;
    this.eLatest = e;
    this.latestRobots = robots;
    const entry = { t: frame.t, region_active: frame.region_active ? 1 : 0, pose, e };
    if (frame.constraints_active) entry.constraints_active = frame.constraints_active; // by name

    this.grow(pose);
    this.latest = entry;
    if (this.received % this.poseStride === 0) {
      this.frames.push(entry);
      if (this.frames.length * this.robotCount > POSE_BUDGET) this.thin();
    }
    this.received += 1;

    this.t.push(frame.t);
    this.total.push(total);
    this.maxE.push(largest);
    this.regionActive.push(entry.region_active);
    // The engine's closest pair, which every streamed frame carries; else (rows of the samples
    // endpoint) from the poses.
    this.minDistance.push(Number.isFinite(frame.min_robot_distance) ? frame.min_robot_distance : minDistance(pose, this.robotCount));
    for (let i = 0; i < this.errorRobots; i++) this.eNorm[i].push(robots[i + 1] ? robots[i + 1].e_norm : null);
    for (const [id, s] of this.torques) {
      const r = robots[id];
      s.uce_r.push(r ? r.uce[0] : null);
      s.uce_l.push(r ? r.uce[1] : null);
      s.uci_r.push(r ? r.uci[0] : null);
      s.uci_l.push(r ? r.uci[1] : null);
    }
  }

  // Adds the stored frames the stream skipped ({columns, rows} of the samples endpoint) to the
  // poses, in time order; returns the newest time merged (null when nothing came).
  mergePoses(samples) {
    const col = Object.fromEntries(samples.columns.map((name, k) => [name, k]));
    const n1 = this.robotCount;
    const byT = new Map();
    for (const row of samples.rows) {
      const t = row[col.t];
      let entry = byT.get(t);
      if (!entry) byT.set(t, (entry = { t, region_active: 0, pose: new Float32Array(3 * n1), e: new Float32Array(n1) }));
      const i = row[col.robot];
      if (i >= n1) continue;
      entry.pose[3 * i] = row[col.x];
      entry.pose[3 * i + 1] = row[col.y];
      entry.pose[3 * i + 2] = row[col.theta];
      entry.e[i] = row[col.e_norm];
      if (row[col.region_active]) entry.region_active = 1;
    }
    if (!byT.size) return null;
    const have = new Set(this.frames.map((f) => f.t));
    const added = [...byT.values()].filter((f) => !have.has(f.t));
    if (added.length) this.frames = [...this.frames, ...added].sort((a, b) => a.t - b.t);
    return Math.max(...byT.keys());
  }

  grow(pose) {
    let [x0, x1, y0, y1] = this.bounds || [Infinity, -Infinity, Infinity, -Infinity];
    for (let k = 0; k < pose.length; k += 3) {
      const x = pose[k];
      const y = pose[k + 1];
      if (x < x0) x0 = x;
      if (x > x1) x1 = x;
      if (y < y0) y0 = y;
      if (y > y1) y1 = y;
    }
    if (Number.isFinite(x0)) this.bounds = [x0, x1, y0, y1];
  }

  thin() {
    this.frames = this.frames.filter((_, k) => k % 2 === 0);
    this.poseStride *= 2;
  }

  // Index into this.frames of the last stored frame with time <= t.
  frameIndexAt(t) {
    let lo = 0;
    let hi = this.frames.length - 1;
    if (hi < 0) return -1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.frames[mid].t <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  // Builds a RunData from {columns, rows} of the samples endpoint (one row per frame and robot).
  static fromSamples(samples, robotCount) {
    const col = Object.fromEntries(samples.columns.map((name, k) => [name, k]));
    for (const name of ['t', 'robot', 'x', 'y', 'theta', 'e_norm', 'uce_r', 'uce_l', 'uci_r', 'uci_l', 'region_active']) {
      if (!(name in col)) throw new Error(`samples have no column '${name}' (got ${samples.columns.join(',')})`);
    }
    let n1 = robotCount;
    if (!n1) {
      n1 = 0;
      for (const row of samples.rows) n1 = Math.max(n1, row[col.robot] + 1);
    }
    const data = new RunData(n1);
    let current = null;
    const flush = () => { if (current) data.appendFrame(current); };
    for (const row of samples.rows) {
      const t = row[col.t];
      if (!current || current.t !== t) {
        flush();
        current = { t, region_active: 0, robots: [] };
      }
      if (row[col.region_active]) current.region_active = 1;
      current.robots[row[col.robot]] = {
        x: row[col.x], y: row[col.y], theta: row[col.theta], e_norm: row[col.e_norm],
        uce: [row[col.uce_r], row[col.uce_l]], uci: [row[col.uci_r], row[col.uci_l]],
      };
    }
    flush();
    if (!data.keepAllTorques) data.source = { rows: samples.rows, col };
    return data;
  }
}

// The smallest distance between two robots of a pose (x, y, θ per robot): all pairs for a few
// hundred robots, else a grid of cells as wide as the best distance so far.
export function minDistance(pose, n1) {
  if (n1 < 2) return null;
  let best = Infinity;
  if (n1 <= 300) {
    for (let i = 0; i < n1; i++) {
      const xi = pose[3 * i];
      const yi = pose[3 * i + 1];
      for (let j = i + 1; j < n1; j++) {
        const d = (pose[3 * j] - xi) ** 2 + (pose[3 * j + 1] - yi) ** 2;
        if (d < best) best = d;
      }
    }
    return Math.sqrt(best);
  }
  // A first guess from neighbours in input order bounds the cell size.
  for (let i = 1; i < n1; i++) best = Math.min(best, Math.hypot(pose[3 * i] - pose[3 * i - 3], pose[3 * i + 1] - pose[3 * i - 2]));
  const cell = Math.max(best, 1e-9);
  const grid = new Map();
  const key = (cx, cy) => `${cx},${cy}`;
  for (let i = 0; i < n1; i++) {
    const cx = Math.floor(pose[3 * i] / cell);
    const cy = Math.floor(pose[3 * i + 1] / cell);
    for (let dx = -1; dx <= 1; dx++) {
      for (let dy = -1; dy <= 1; dy++) {
        for (const j of grid.get(key(cx + dx, cy + dy)) || []) {
          const d = Math.hypot(pose[3 * j] - pose[3 * i], pose[3 * j + 1] - pose[3 * i + 1]);
          if (d < best) best = d;
        }
      }
    }
    const k = key(cx, cy);
    if (!grid.has(k)) grid.set(k, []);
    grid.get(k).push(i);
  }
  return best;
}

// n + 1 robots of a scenario, whether `robots.initial` is a list or a generator (README-generators).
export function robotCount(scenario) {
  const initial = scenario?.robots?.initial;
  if (Array.isArray(initial)) return initial.length;
  const followers = Number(initial?.generator?.followers);
  return Number.isFinite(followers) && followers > 0 ? followers + 1 : 0;
}
