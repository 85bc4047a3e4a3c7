// The scene draws the communication graph's edges only while they are active (web/js/scene.js
// edgeActive, from diagnostics.switching): in node, on the switching-graph preset's graphs.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Scene } from '../../web/js/scene.js';

// paper-fig3's six edges and one leader link, the leader link cut over [100, 150.01).
const scene = {
  edges: [[4, 1], [1, 2], [3, 2], [2, 3], [1, 4], [3, 4], [0, 1]],
  leaderLinkCount: 1,
  switching: {
    graphs: [
      { intervals: [[0, 100], [150.01, 470]], inactive: { edges: [], leader: [] } },
      { intervals: [[100, 150.01]], inactive: { edges: [], leader: [0] } },
    ],
    truncated: false,
  },
};
const active = (k, t) => Scene.prototype.edgeActive.call(scene, k, t);

test('an inactive leader link is not drawn inside its interval and is drawn outside it', () => {
  assert.equal(active(6, 99.99), true);
  assert.equal(active(6, 100), false);
  assert.equal(active(6, 150), false);
  assert.equal(active(6, 150.01), true);
  for (let k = 0; k < 6; k++) assert.equal(active(k, 120), true, `edge ${k}`);
});

test('an inactive edge is found by its index among the edges, and a fixed graph draws all', () => {
  const cut = { ...scene, switching: { graphs: [{ intervals: [[0, 10]], inactive: { edges: [2], leader: [] } }] } };
  assert.equal(Scene.prototype.edgeActive.call(cut, 2, 5), false);
  assert.equal(Scene.prototype.edgeActive.call(cut, 6, 5), true);
  assert.equal(Scene.prototype.edgeActive.call({ ...scene, switching: null }, 6, 120), true);
});
