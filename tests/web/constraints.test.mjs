// Constraints given as data on the scene: circle-arena's disc is drawn where its g says (the
// engine's level sets of g = hypot(x − 10, y) at 16 and 15.5, checked against the circles and
// in the canvas's pixels), and the view fits the whole disc.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withServerAndBrowser, openPage, screenshot, until } from './harness.mjs';

const env = withServerAndBrowser();

// The canvas pixels at world points, as [r, g, b] (device pixels of the scene's own scale), null
// off the canvas.
const pixelsAt = (page, points) => page.evaluate((pts) => {
  const scene = window.guk.scene;
  const canvas = scene.canvas;
  const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
  return pts.map(([x, y]) => {
    const [sx, sy] = scene.toScreen(x, y);
    const px = Math.round(sx * scene.ratio);
    const py = Math.round(sy * scene.ratio);
    if (px < 1 || py < 1 || px >= canvas.width - 1 || py >= canvas.height - 1) return null;
    // The darkest pixel of the 3 × 3 around it: a 1.5 px antialiased line may fall between two.
    let best = null;
    for (let dy = -1; dy <= 1; dy++) {
      for (let dx = -1; dx <= 1; dx++) {
        const k = 4 * ((py + dy) * canvas.width + px + dx);
        const p = [data[k], data[k + 1], data[k + 2]];
        if (best === null || p[0] + p[1] + p[2] < best[0] + best[1] + best[2]) best = p;
      }
    }
    return best;
  });
}, points);

// A line colour (#344054, or #f79009 while it acts), not the white background or the grid's #eef0f3.
const inked = (p) => p !== null && p[0] + p[1] + p[2] < 600;

async function showArena(page) {
  await page.selectOption('#preset-select', 'circle-arena');
  return until(() => page.evaluate(() => {
    const sets = window.guk.levelSets.sets;
    return Array.isArray(sets) && sets.length && window.guk.scene.drawCount > 0 ? sets : null;
  }), 'the arena level sets');
}

for (const viewport of [{ width: 1280, height: 720 }, { width: 1920, height: 1080 }]) {
  test(`circle-arena's disc is drawn as its two circles (${viewport.width}×${viewport.height})`, async () => {
    const { page, context, consoleErrors } = await openPage(env.browser, env.server.url, viewport);
    const sets = await showArena(page);
    assert.equal(sets.length, 1);
    assert.equal(sets[0].name, 'arena');
    const radii = { outer: 16, inner: 15.5 };
    assert.deepEqual(sets[0].curves.map((c) => c.bound).sort(), ['inner', 'outer']);
    for (const curve of sets[0].curves) {
      const r = radii[curve.bound];
      assert.ok(curve.segments.length > 100, `${curve.bound}: ${curve.segments.length} segments`);
      for (const [ax, ay, bx, by] of curve.segments) {
        // On the circle up to the chord error of the sampled grid, h²/(8r) < 1e-2 m for its
        // cells of up to 1 m (three views of 80 m on 241 points).
        assert.ok(Math.abs(Math.hypot(ax - 10, ay) - r) < 2e-2, `${curve.bound} point ${ax}, ${ay}`);
        assert.ok(Math.abs(Math.hypot(bx - 10, by) - r) < 2e-2, `${curve.bound} point ${bx}, ${by}`);
      }
    }
    // In the pixels: the solid inner circle is inked at nearly every point of it on the canvas
    // (a robot or a label may cover a few; the view fits the robots, not the disc), and a ring
    // half a metre inside it is not.
    await page.waitForTimeout(200);
    await screenshot(page, `circle-arena-${viewport.width}x${viewport.height}`);
    const around = (r) => Array.from({ length: 360 }, (_, k) => [10 + r * Math.cos(k * Math.PI / 180), r * Math.sin(k * Math.PI / 180)]);
    const onInner = (await pixelsAt(page, around(15.5))).filter((p) => p !== null);
    const inside = (await pixelsAt(page, around(14.8))).filter((p) => p !== null);
    assert.equal(onInner.length, 360, 'the whole disc is in view');
    assert.ok(onInner.filter(inked).length >= 0.9 * onInner.length, `inner circle inked at ${onInner.filter(inked).length} of ${onInner.length} points`);
    assert.ok(inside.filter(inked).length <= 0.1 * inside.length, `inside the disc inked at ${inside.filter(inked).length} of ${inside.length} points`);
    assert.deepEqual(consoleErrors, []);
    await context.close();
  });
}
