// What the page knows about one run: poses for the scene (every stored frame, thinned when a big
// run would not fit in memory) and the time series the plots show. Fed by live frames (stream) or
// by the rows of /api/runs/ID/samples?format=json (replay); both end in appendFrame.

const POSE_BUDGET = 3_000_000;    // robot-frames of poses kept for trails and scrubbing
const MAX_ERROR_SERIES = 10;      // up to this many followers are drawn one by one in the error plot
const ALL_TORQUES_UP_TO = 64;     // robots whose torques are all kept; above, only the chosen one

export class RunData {
  constructor(robotCount) {
    this.robotCount = robotCount;          // n + 1, leader included
    this.frames = [];                       // [{t, region_active, pose: Float32Array(3(n+1))}]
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
    this.keepAllTorques = robotCount <= ALL_TORQUES_UP_TO;
    this.torqueRobot = Math.min(1, robotCount - 1);
    this.torques = new Map();               // robot -> {uce_r, uce_l, uci_r, uci_l} arrays
    this.bounds = null;                     // [xmin, xmax, ymin, ymax] over every frame and robot
    this.resetTorques();
  }

  resetTorques() {
    this.torques.clear();
    const ids = this.keepAllTorques ? [...Array(this.robotCount).keys()] : [this.torqueRobot];
    for (const id of ids) this.torques.set(id, { uce_r: [], uce_l: [], uci_r: [], uci_l: [] });
  }

  // Large runs keep one robot's torques. Picking another refills its series from the stored
  // samples when this run came from them; a live run's starts from the next frame.
  chooseTorqueRobot(id) {
    if (this.keepAllTorques || id === this.torqueRobot) {
      this.torqueRobot = id;
      return;
    }
    this.torqueRobot = id;
    this.resetTorques();
    if (!this.source) return;
    const { rows, col } = this.source;
    const s = this.torques.get(id);
    for (const row of rows) {
      if (row[col.robot] !== id) continue;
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
    const entry = { t: frame.t, region_active: frame.region_active ? 1 : 0, pose };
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
    for (let i = 0; i < this.errorRobots; i++) this.eNorm[i].push(robots[i + 1] ? robots[i + 1].e_norm : null);
    for (const [id, s] of this.torques) {
      const r = robots[id];
      s.uce_r.push(r ? r.uce[0] : null);
      s.uce_l.push(r ? r.uce[1] : null);
      s.uci_r.push(r ? r.uci[0] : null);
      s.uci_l.push(r ? r.uci[1] : null);
    }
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

// n + 1 robots of a scenario, whether `robots.initial` is a list or a generator (README-generators).
export function robotCount(scenario) {
  const initial = scenario?.robots?.initial;
  if (Array.isArray(initial)) return initial.length;
  const followers = Number(initial?.generator?.followers);
  return Number.isFinite(followers) && followers > 0 ? followers + 1 : 0;
}
