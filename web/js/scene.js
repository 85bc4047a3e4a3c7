// The scene canvas: region (inner solid, outer dashed, as in the paper's Figs. 3 and 6), the
// leader's reference path, trails, start positions (hollow dots), each follower's formation target
// q₀ + hᵢ(t) (a cross) and the robots as oriented wheeled triangles. Everything is drawn in a few batched paths, never per-robot DOM, and at most once per
// animation frame, so a run with 1000 robots stays smooth.

import { robotCount } from './run-data.js';
import { LEADER_COLOR, colorById, colorByError } from './palette.js';
import { installInput } from './scene-input.js';
import { drawGrid } from './scene-grid.js';
import { drawGraph, drawSelected, drawErrorLegend, errorRange, drawLevelSets } from './scene-overlays.js';

export { LEADER_COLOR };
const FEW_ROBOTS = 10;          // up to this many robots each gets its own trail and id label
const TRAIL_SEGMENTS = 50_000;  // segments of trail drawn per frame at most, over all robots

// The colour of a robot by id (the plots and legends use it too).
export function robotColor(id) {
  return colorById(id);
}

export class Scene {
  constructor(canvas) {
    this.canvas = canvas;
    this.context = canvas.getContext('2d');
    this.view = { cx: 0, cy: 0, scale: 20 }; // world point at the canvas centre, pixels per metre
    this.region = null;      // {enforce, outer: {x, y}, inner: {x, y}}
    this.robotCount = 0;
    this.starts = [];        // [[x, y]] initial positions
    this.leaderPath = null;  // [[x, y]] the leader's reference q0(t), when known
    this.offsets = null;     // t -> [[x, y]] formation offsets h_i(t) (trajectory.js), or null
    this.levelSets = null;   // t -> the constraints' drawn bounds (level-sets.js), or null
    this.fitPoints = [];     // [[x, y]] more to fit: the constraints' bounds (level-sets.js)
    this.showTargets = true;
    this.data = null;        // RunData
    this.frameIndex = null;  // null: the newest frame; else an index into data.frames
    this.trailSeconds = Infinity; // trail length in simulated seconds (0: none)
    this.drawCount = 0;
    this.scheduled = false;
    this.colorMode = 'id';   // 'id' | 'error' (‖eᵢ‖ of the frame shown, viridis, log scale)
    this.showGraph = false;  // the communication graph as arrows j → i
    this.edges = [];         // [[from, to]] of the topology (leader links: from 0)
    this.switching = null;   // diagnostics.switching of a topology with `active` entries, or null
    this.selected = null;    // id of the robot being inspected
    this.onPick = null;      // (id or null) => void, a click on the scene
    installInput(this);
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  setScenario(scenario) {
    const initial = scenario?.robots?.initial;
    this.robotCount = robotCount(scenario);
    this.starts = Array.isArray(initial) ? initial.map((q) => [q.x || 0, q.y || 0]) : [];
    this.region = scenario?.region && scenario.region.outer && scenario.region.inner ? scenario.region : null;
    const topology = scenario?.topology;
    this.edges = [
      ...(Array.isArray(topology?.edges) ? topology.edges.map((e) => [e.from, e.to]) : []),
      ...(Array.isArray(topology?.leader) ? topology.leader.map((l) => [0, l.to]) : []),
    ];
    this.leaderLinkCount = Array.isArray(topology?.leader) ? topology.leader.length : 0;
    this.switching = null;
    this.selected = null;
    this.leaderPath = null;
    this.offsets = null;
    this.fitPoints = [];
    this.data = null;
    this.frameIndex = null;
    this.userMoved = false;
    this.fit();
  }

  // Points the fit keeps in view besides the scenario's own (refit unless the user moved it).
  fitAlso(points) {
    this.fitPoints = points;
    if (!this.userMoved) this.fit();
  }

  // The path arrives from the server after the scenario: refit unless the user moved the view.
  setLeaderPath(points) {
    this.leaderPath = points;
    if (this.userMoved) this.requestDraw(); else this.fit();
  }
  setSwitching(switching) { this.switching = switching || null; this.requestDraw(); }
  // Whether edge k of this.edges (the topology's edges, then its leader links, the order of
  // diagnostics.switching's `inactive` lists) is in the graph held at time t.
  edgeActive(k, t) {
    const graph = this.switching?.graphs?.find((g) => g.intervals.some(([a, b]) => t >= a && t < b));
    if (!graph) return true;
    const edgeCount = this.edges.length - (this.leaderLinkCount || 0);
    return k < edgeCount ? !graph.inactive.edges.includes(k) : !graph.inactive.leader.includes(k - edgeCount);
  }
  setFormation(offsets) { this.offsets = offsets; this.requestDraw(); }
  setData(data) {
    this.data = data;
    this.frameIndex = null;
    if (data?.bounds) this.fit(); // a stored run: its whole extent is known
    this.requestDraw();
  }
  showFrame(index) { this.frameIndex = index; this.requestDraw(); }

  currentFrame() {
    if (!this.data) return null;
    if (this.frameIndex === null) return this.data.latest;
    return this.data.frames[this.frameIndex] || null;
  }

  // Fit into the canvas the outer region, the start positions, the leader's path and, once a run
  // is on screen, everywhere its robots went (Fig. 3's robots leave the region).
  fit() {
    const xs = [];
    const ys = [];
    const add = (x, y) => { xs.push(x); ys.push(y); };
    if (this.region) {
      add(this.region.outer.x[0], this.region.outer.y[0]);
      add(this.region.outer.x[1], this.region.outer.y[1]);
    }
    for (const [x, y] of this.starts) add(x, y);
    for (const [x, y] of this.leaderPath || []) add(x, y);
    for (const [x, y] of this.fitPoints) add(x, y);
    if (this.data?.bounds) {
      const [x0, x1, y0, y1] = this.data.bounds;
      add(x0, y0);
      add(x1, y1);
    }
    if (!xs.length) { add(-10, -10); add(10, 10); }
    const [x0, x1] = [Math.min(...xs), Math.max(...xs)];
    const [y0, y1] = [Math.min(...ys), Math.max(...ys)];
    const w = Math.max(x1 - x0, 1);
    const h = Math.max(y1 - y0, 1);
    this.view.cx = (x0 + x1) / 2;
    this.view.cy = (y0 + y1) / 2;
    this.view.scale = Math.min((this.width - 70) / w, (this.height - 60) / h);
    this.requestDraw();
  }

  resize() {
    const ratio = window.devicePixelRatio || 1;
    const rect = this.canvas.getBoundingClientRect();
    this.width = Math.max(rect.width, 10);
    this.height = Math.max(rect.height, 10);
    this.canvas.width = Math.round(this.width * ratio);
    this.canvas.height = Math.round(this.height * ratio);
    this.ratio = ratio;
    if (!this.fitted && rect.width > 10) {
      this.fitted = true;
      this.fit();
    }
    this.requestDraw();
  }

  toScreen(x, y) {
    return [(x - this.view.cx) * this.view.scale + this.width / 2, this.height / 2 - (y - this.view.cy) * this.view.scale];
  }

  toWorld(sx, sy) {
    return [(sx - this.width / 2) / this.view.scale + this.view.cx, this.view.cy - (sy - this.height / 2) / this.view.scale];
  }

  requestDraw() {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      this.draw();
    });
  }

  draw() {
    this.context.setTransform(this.ratio, 0, 0, this.ratio, 0, 0);
    this.drawInto(this.context);
    this.drawCount += 1;
  }

  // A path for the context being drawn into: the canvas's Path2D, or the SVG export's own.
  newPath() {
    return this.pathFactory ? this.pathFactory() : new Path2D();
  }

  // Draws the scene into a canvas context, or into scene-export.js's SvgContext.
  drawInto(g) {
    this.pathFactory = g.newPath ? () => g.newPath() : null;
    g.fillStyle = '#ffffff';
    g.fillRect(0, 0, this.width, this.height);
    drawGrid(this, g);
    const frame = this.currentFrame();
    this.drawRegion(g, frame ? frame.region_active : 0);
    if (this.levelSets) drawLevelSets(this, g, this.levelSets(frame ? frame.t : 0), frame?.constraints_active);
    this.drawLeaderPath(g);
    if (this.trailSeconds > 0) this.drawTrails(g);
    this.drawStarts(g);
    if (frame && this.showGraph) drawGraph(this, g, frame.pose, frame.t);
    if (frame && this.showTargets) this.drawTargets(g, frame);
    if (frame) this.drawRobots(g, frame);
    if (frame && this.selected !== null) drawSelected(this, g, frame.pose);
    if (this.colorMode === 'error') drawErrorLegend(this, g, frame);
    this.pathFactory = null;
  }

  rect(g, box) {
    const [ax, ay] = this.toScreen(box.x[0], box.y[1]);
    const [bx, by] = this.toScreen(box.x[1], box.y[0]);
    g.strokeRect(ax, ay, bx - ax, by - ay);
  }

  drawRegion(g, active) {
    if (!this.region) return;
    g.save();
    g.lineWidth = 1.5;
    g.strokeStyle = '#344054';
    g.setLineDash([8, 5]);
    this.rect(g, this.region.outer);
    g.setLineDash([]);
    g.lineWidth = active ? 2.5 : 1.5;
    g.strokeStyle = active ? '#f79009' : '#344054';
    this.rect(g, this.region.inner);
    g.restore();
  }

  drawLeaderPath(g) {
    if (!this.leaderPath || this.leaderPath.length < 2) return;
    g.save();
    g.strokeStyle = 'rgba(214, 39, 40, 0.35)';
    g.lineWidth = 3;
    g.beginPath();
    this.leaderPath.forEach(([x, y], k) => {
      const [sx, sy] = this.toScreen(x, y);
      if (k === 0) g.moveTo(sx, sy); else g.lineTo(sx, sy);
    });
    g.stroke();
    g.restore();
  }

  // Trails up to the shown frame: one path per robot when there are few, else one path for all.
  drawTrails(g) {
    const data = this.data;
    if (!data || !data.frames.length) return;
    const n1 = this.robotCount;
    let last = this.frameIndex === null ? data.frames.length - 1 : this.frameIndex;
    const perRobot = Math.max(20, Math.floor(TRAIL_SEGMENTS / Math.max(n1, 1)));
    let first = Math.max(0, last - perRobot);
    if (Number.isFinite(this.trailSeconds)) {
      const t0 = data.frames[last].t - this.trailSeconds;
      while (first < last && data.frames[first].t < t0) first++;
    }
    const extra = this.frameIndex === null && data.latest !== data.frames[last] ? data.latest : null;
    // World to screen inlined: this loop runs up to TRAIL_SEGMENTS times per frame.
    const { cx, cy, scale } = this.view;
    const ox = this.width / 2 - cx * scale;
    const oy = this.height / 2 + cy * scale;
    const frames = data.frames;
    const trace = (i) => {
      const ix = 3 * i;
      const iy = ix + 1;
      let p = frames[first].pose;
      g.moveTo(p[ix] * scale + ox, oy - p[iy] * scale);
      for (let k = first + 1; k <= last; k++) {
        p = frames[k].pose;
        g.lineTo(p[ix] * scale + ox, oy - p[iy] * scale);
      }
      if (extra) g.lineTo(extra.pose[ix] * scale + ox, oy - extra.pose[iy] * scale);
    };
    g.save();
    g.lineWidth = n1 > FEW_ROBOTS ? 0.7 : 1.2;
    g.lineJoin = 'round';
    if (n1 <= FEW_ROBOTS) {
      for (let i = 0; i < n1; i++) {
        g.strokeStyle = robotColor(i, n1);
        g.globalAlpha = 0.75;
        g.beginPath();
        trace(i);
        g.stroke();
      }
    } else {
      g.globalAlpha = 0.35;
      g.strokeStyle = robotColor(1, n1);
      g.beginPath();
      for (let i = 1; i < n1; i++) trace(i);
      g.stroke();
      g.globalAlpha = 0.8;
      g.strokeStyle = LEADER_COLOR;
      g.beginPath();
      trace(0);
      g.stroke();
    }
    g.restore();
  }

  // Where the formation wants each follower now: q₀ + hᵢ(t) (e = 0), a cross in its colour.
  drawTargets(g, frame) {
    if (!this.offsets) return;
    const offsets = this.offsets(frame.t); // null until the server's values for t arrived
    if (!offsets) return;
    const x0 = frame.pose[0];
    const y0 = frame.pose[1];
    const r = 4;
    g.save();
    g.lineWidth = 1.5;
    for (let i = 0; i < offsets.length && i + 1 < this.robotCount; i++) {
      const [sx, sy] = this.toScreen(x0 + offsets[i][0], y0 + offsets[i][1]);
      g.strokeStyle = robotColor(i + 1, this.robotCount);
      g.beginPath();
      g.moveTo(sx - r, sy - r);
      g.lineTo(sx + r, sy + r);
      g.moveTo(sx - r, sy + r);
      g.lineTo(sx + r, sy - r);
      g.stroke();
    }
    g.restore();
  }

  drawStarts(g) {
    if (this.robotCount > 200) return;
    g.save();
    g.lineWidth = 1.2;
    for (let i = 0; i < this.starts.length; i++) {
      const [sx, sy] = this.toScreen(...this.starts[i]);
      g.strokeStyle = robotColor(i, this.robotCount);
      g.beginPath();
      g.arc(sx, sy, 4, 0, 2 * Math.PI);
      g.stroke();
    }
    g.restore();
  }

  // The colour of robot i in the frame shown.
  colorOf(i, frame, range) {
    if (this.colorMode === 'error' && i > 0 && frame?.e) return colorByError(frame.e[i], range[0], range[1]);
    return colorById(i);
  }

  drawRobots(g, frame) {
    const pose = frame.pose;
    const range = this.colorMode === 'error' ? errorRange(frame) : null;
    const n1 = this.robotCount;
    const size = Math.min(Math.max(0.45 * this.view.scale, n1 > 200 ? 3.5 : 6), 26);
    const wheels = size >= 8;
    const paths = new Map(); // colour -> Path2D of bodies
    const wheelPath = this.newPath();
    const { cx, cy, scale } = this.view;
    const ox = this.width / 2 - cx * scale;
    const oy = this.height / 2 + cy * scale;
    for (let i = 0; i < n1; i++) {
      const sx = pose[3 * i] * scale + ox;
      const sy = oy - pose[3 * i + 1] * scale;
      if (sx < -size || sy < -size || sx > this.width + size || sy > this.height + size) continue;
      const c = Math.cos(pose[3 * i + 2]);
      const s = -Math.sin(pose[3 * i + 2]); // screen y points down
      const color = this.colorOf(i, frame, range);
      let path = paths.get(color);
      if (!path) paths.set(color, (path = this.newPath()));
      // Body frame (forward f, left l) to screen: (sx + f c − l s, sy + f s + l c).
      path.moveTo(sx + size * c, sy + size * s);
      path.lineTo(sx - 0.6 * size * c - 0.55 * size * s, sy - 0.6 * size * s + 0.55 * size * c);
      path.lineTo(sx - 0.6 * size * c + 0.55 * size * s, sy - 0.6 * size * s - 0.55 * size * c);
      path.closePath();
      if (wheels) {
        for (const side of [0.62, -0.62]) {
          const l = side * size;
          wheelPath.moveTo(sx - 0.35 * size * c - l * s, sy - 0.35 * size * s + l * c);
          wheelPath.lineTo(sx + 0.25 * size * c - l * s, sy + 0.25 * size * s + l * c);
        }
      }
    }
    g.save();
    if (wheels) {
      g.strokeStyle = '#1d2430';
      g.lineWidth = Math.max(2, size * 0.18);
      g.lineCap = 'round';
      g.stroke(wheelPath);
    }
    g.lineWidth = 1;
    g.strokeStyle = '#ffffff';
    for (const [color, path] of paths) {
      g.fillStyle = color;
      g.fill(path);
      if (n1 <= 200) g.stroke(path);
    }
    if (n1 <= FEW_ROBOTS * 5) {
      g.font = 'bold 11px "DejaVu Sans", sans-serif';
      g.textAlign = 'left';
      g.textBaseline = 'bottom';
      g.lineWidth = 3;
      g.strokeStyle = 'rgba(255,255,255,0.9)';
      for (let i = 0; i < n1; i++) {
        const [sx, sy] = this.toScreen(pose[3 * i], pose[3 * i + 1]);
        const text = i === 0 ? 'L' : String(i);
        g.fillStyle = this.colorMode === 'error' ? '#1d2430' : robotColor(i);
        g.strokeText(text, sx + size * 0.7, sy - size * 0.5);
        g.fillText(text, sx + size * 0.7, sy - size * 0.5);
      }
    }
    g.restore();
  }
}
