// What the scene draws over the robots on request: the communication graph as arrows from the
// robot heard (j) to the one hearing it (i, a_ij > 0; the leader's links from robot 0), a ring
// around the robot being inspected, and the colour scale when robots are coloured by ‖eᵢ‖.

import { ERROR_COLORS } from './palette.js';

const MAX_ARROWS = 5000;

// Only the edges active at t (a switching topology, scene.edgeActive).
export function drawGraph(scene, g, pose, t) {
  const n1 = scene.robotCount;
  const head = 7;
  g.save();
  g.strokeStyle = 'rgba(71, 84, 103, 0.55)';
  g.fillStyle = 'rgba(71, 84, 103, 0.75)';
  g.lineWidth = 1.1;
  const lines = scene.newPath();
  const heads = scene.newPath();
  for (const [k, [from, to]] of scene.edges.slice(0, MAX_ARROWS).entries()) {
    if (from >= n1 || to >= n1 || !scene.edgeActive(k, t)) continue;
    const [ax, ay] = scene.toScreen(pose[3 * from], pose[3 * from + 1]);
    const [bx, by] = scene.toScreen(pose[3 * to], pose[3 * to + 1]);
    const len = Math.hypot(bx - ax, by - ay);
    if (len < 12) continue;
    const ux = (bx - ax) / len;
    const uy = (by - ay) / len;
    // Stop short of the robots' bodies so the head stays visible.
    const [sx, sy, ex, ey] = [ax + 9 * ux, ay + 9 * uy, bx - 10 * ux, by - 10 * uy];
    lines.moveTo(sx, sy);
    lines.lineTo(ex, ey);
    heads.moveTo(ex, ey);
    heads.lineTo(ex - head * ux - 0.5 * head * uy, ey - head * uy + 0.5 * head * ux);
    heads.lineTo(ex - head * ux + 0.5 * head * uy, ey - head * uy - 0.5 * head * ux);
    heads.closePath();
  }
  g.stroke(lines);
  g.fill(heads);
  g.restore();
}

export function drawSelected(scene, g, pose) {
  const i = scene.selected;
  if (i === null || i >= scene.robotCount) return;
  const [sx, sy] = scene.toScreen(pose[3 * i], pose[3 * i + 1]);
  g.save();
  g.strokeStyle = '#f79009';
  g.lineWidth = 2.5;
  g.beginPath();
  g.arc(sx, sy, 15, 0, 2 * Math.PI);
  g.stroke();
  g.restore();
}

// [lo, hi] of ‖eᵢ‖ over the followers of the frame shown (a log scale needs lo > 0).
export function errorRange(frame) {
  let lo = Infinity;
  let hi = 0;
  const e = frame?.e;
  if (e) {
    for (let i = 1; i < e.length; i++) {
      if (e[i] > 0 && e[i] < lo) lo = e[i];
      if (e[i] > hi) hi = e[i];
    }
  }
  if (!(hi > 0)) return [1e-6, 1];
  if (!(lo < hi)) lo = hi / 10;
  return [lo, hi];
}

export function drawErrorLegend(scene, g, frame) {
  const [lo, hi] = errorRange(frame);
  const w = 160;
  const h = 10;
  const x = 12;
  const y = scene.height - 46;
  g.save();
  g.fillStyle = 'rgba(255,255,255,0.85)';
  g.fillRect(x - 6, y - 18, w + 12, 44);
  ERROR_COLORS.forEach((c, k) => {
    g.fillStyle = c;
    g.fillRect(x + (k * w) / ERROR_COLORS.length, y, w / ERROR_COLORS.length + 0.5, h);
  });
  g.fillStyle = '#1d2430';
  g.font = '11px "DejaVu Sans", sans-serif';
  g.textBaseline = 'bottom';
  g.textAlign = 'left';
  g.fillText('‖eᵢ‖ (log scale)', x, y - 3);
  g.textBaseline = 'top';
  g.fillText(lo.toExponential(1), x, y + h + 2);
  g.textAlign = 'right';
  g.fillText(hi.toExponential(1), x + w, y + h + 2);
  g.restore();
}

// The bounds of the constraints that are regions in the plane (level-sets.js), as the box is
// drawn: outer dashed, inner solid, the inner one orange and thicker while the constraint acts
// (`active`: the names the frame's constraints_active lists).
export function drawLevelSets(scene, g, sets, active) {
  if (!Array.isArray(sets)) return;
  const acting = new Set(Array.isArray(active) ? active : []);
  g.save();
  for (const set of sets) {
    for (const curve of set.curves || []) {
      const outer = curve.bound === 'outer';
      const on = !outer && acting.has(set.name);
      const path = scene.newPath();
      for (const [ax, ay, bx, by] of curve.segments || []) {
        const [sx, sy] = scene.toScreen(ax, ay);
        const [ex, ey] = scene.toScreen(bx, by);
        path.moveTo(sx, sy);
        path.lineTo(ex, ey);
      }
      g.setLineDash(outer ? [8, 5] : []);
      g.lineWidth = on ? 2.5 : 1.5;
      g.strokeStyle = on ? '#f79009' : '#344054';
      g.stroke(path);
    }
  }
  g.restore();
}
