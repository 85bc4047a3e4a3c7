// Moving the region of a live run: the outer box and a margin (inner = outer shrunk by it, as the
// paper's 0.5 m) sent as `set {region}`. The server refuses a region that cannot hold the robots
// (an `error` message, shown as a banner); the scene takes the new box once the stored events
// show it was applied.

import { api } from './api.js';
import { showError } from './errors.js';
import { state, ui } from './view.js';
import { send, markSet } from './live.js';

const field = (id) => document.getElementById(id);

export function initRegionControl() {
  const box = field('region-control');
  box.addEventListener('toggle', () => {
    if (box.open) fill();
  });
  field('region-apply').addEventListener('click', apply);
}

function currentRegion() {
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
  const id = state.run.id;
  send({ cmd: 'set', region });
  // The event appears once the engine applied it at its next control instant.
  for (let attempt = 0; attempt < 20; attempt++) {
    await new Promise((resolve) => setTimeout(resolve, 200));
    if (state.run?.id !== id) return;
    let events;
    try {
      events = await api.events(id);
    } catch (error) {
      showError(error, `Events of run #${id}`);
      return;
    }
    const list = Array.isArray(events) ? events : events.events || [];
    const applied = list.some((e) => e.cmd === 'set' && e.params?.region && JSON.stringify(e.params.region.outer) === JSON.stringify(region.outer));
    if (applied) {
      state.run.scenario = { ...state.run.scenario, region };
      ui.scene.region = region;
      ui.scene.requestDraw();
      markSet({ cmd: 'set', region });
      field('region-control').open = false;
      return;
    }
  }
}
