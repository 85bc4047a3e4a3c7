// Moving the region of a live run: the outer box and a margin (inner = outer shrunk by it, as the
// paper's 0.5 m) sent as `set {region}`. The server refuses a region that cannot hold the robots
// (shown as a banner); the scene takes the new box once the run's answer says it was applied.

import { showError } from './errors.js';

const field = (id) => document.getElementById(id);
let page = null; // {store, scene, setControls}, given to initRegionControl

// store: the page's (the run on screen); scene: draws the region in force; setControls(params):
// the live run's `set`, resolving to its verdict.
export function initRegionControl({ store, scene, setControls }) {
  page = { store, scene, setControls };
  const box = field('region-control');
  box.addEventListener('toggle', () => {
    if (box.open) fill();
  });
  field('region-apply').addEventListener('click', apply);
}

function currentRegion() {
  const { state } = page.store;
  return state.run?.scenario?.region || state.scenario?.region || null;
}

function fill() {
  const region = currentRegion();
  if (!region) return;
  field('region-x0').value = region.outer.x[0];
  field('region-x1').value = region.outer.x[1];
  field('region-y0').value = region.outer.y[0];
  field('region-y1').value = region.outer.y[1];
  const margin = region.inner.x[0] - region.outer.x[0];
  if (Number.isFinite(margin) && margin >= 0) field('region-margin').value = +margin.toPrecision(6);
}

async function apply() {
  const [x0, x1, y0, y1, margin] = ['region-x0', 'region-x1', 'region-y0', 'region-y1', 'region-margin'].map((id) => Number(field(id).value));
  if (![x0, x1, y0, y1, margin].every(Number.isFinite) || !(x1 - x0 > 2 * margin) || !(y1 - y0 > 2 * margin) || margin < 0) {
    showError(new Error('the outer box needs x0 < x1 and y0 < y1, wider than twice the margin'), 'Region');
    return;
  }
  const old = currentRegion();
  const region = {
    enforce: old ? old.enforce !== false : true,
    outer: { x: [x0, x1], y: [y0, y1] },
    inner: { x: [x0 + margin, x1 - margin], y: [y0 + margin, y1 - margin] },
  };
  const { store, scene, setControls } = page;
  const run = store.state.run;
  const verdict = await setControls({ region });
  if (!verdict?.applied || store.state.run !== run) return;
  store.regionApplied(run, region);
  scene.region = region;
  scene.requestDraw();
  field('region-control').open = false;
}
