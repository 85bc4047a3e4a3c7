// The scene's mouse: drag to pan, wheel to zoom about the cursor, double-click to fit, and a
// click (a press that did not move) picks the robot under the cursor for the inspector.

const CLICK_SLOP = 4;  // px a press may move and still be a click
const PICK_RADIUS = 14; // px around a robot that count as a click on it

export function installInput(scene) {
  const canvas = scene.canvas;
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, cx: scene.view.cx, cy: scene.view.cy, moved: false };
    canvas.setPointerCapture(e.pointerId);
    canvas.classList.add('dragging');
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    if (!drag.moved && Math.hypot(e.clientX - drag.x, e.clientY - drag.y) < CLICK_SLOP) return;
    drag.moved = true;
    scene.userMoved = true;
    scene.view.cx = drag.cx - (e.clientX - drag.x) / scene.view.scale;
    scene.view.cy = drag.cy + (e.clientY - drag.y) / scene.view.scale;
    scene.requestDraw();
  });
  const end = (e) => {
    if (drag && !drag.moved && e.type === 'pointerup') {
      const rect = canvas.getBoundingClientRect();
      pick(scene, e.clientX - rect.left, e.clientY - rect.top);
    }
    drag = null;
    canvas.classList.remove('dragging');
  };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    scene.userMoved = true;
    const rect = canvas.getBoundingClientRect();
    const [wx, wy] = scene.toWorld(e.clientX - rect.left, e.clientY - rect.top);
    const factor = Math.exp(-e.deltaY * 0.0015);
    scene.view.scale = Math.min(Math.max(scene.view.scale * factor, 0.01), 1e5);
    // Keep the world point under the cursor where it is.
    const [sx, sy] = scene.toScreen(wx, wy);
    scene.view.cx += (sx - (e.clientX - rect.left)) / scene.view.scale;
    scene.view.cy -= (sy - (e.clientY - rect.top)) / scene.view.scale;
    scene.requestDraw();
  }, { passive: false });
  canvas.addEventListener('dblclick', () => scene.fit());
}

// The robot nearest to (sx, sy) within PICK_RADIUS, or none (a click on empty space clears).
export function pick(scene, sx, sy) {
  const frame = scene.currentFrame();
  let best = null;
  let bestD = PICK_RADIUS;
  if (frame) {
    const pose = frame.pose;
    for (let i = 0; i < scene.robotCount; i++) {
      const [px, py] = scene.toScreen(pose[3 * i], pose[3 * i + 1]);
      const d = Math.hypot(px - sx, py - sy);
      if (d < bestD) {
        bestD = d;
        best = i;
      }
    }
  }
  scene.selected = best;
  scene.requestDraw();
  scene.onPick?.(best);
  return best;
}
