// Smooth trails at high speed: the stream sends the newest frame at the viewer's rate, so at
// 50× a trail is drawn through frames seconds apart. In the background the frames in between
// are read from the stored samples (the server stores every frame as it goes) and merged into
// the poses the scene draws; the plots keep the frames that were streamed.

import { api } from './api.js';

const EVERY_MS = 1500;
const ROWS_PER_FETCH = 60_000;  // frames × robots read at a time
const ROBOTS_AT_MOST = 200;     // bigger formations keep the streamed frames only

// store: the page's; scene: redrawn once frames are merged.
export function startTrailFill(id, { store, scene }) {
  const { state } = store;
  const data = state.data;
  if (!data || data.robotCount > ROBOTS_AT_MOST) return;
  let filledTo = -Infinity;   // every stored frame up to here is merged
  let busy = false;
  const timer = setInterval(async () => {
    if (state.run?.id !== id || state.data !== data || !['live', 'replay'].includes(state.mode)) {
      if (state.data !== data || state.run?.id !== id) clearInterval(timer);
      return;
    }
    if (busy || data.poseStride !== 1 || !data.latest) return;
    const dt = Number(state.run.scenario?.sim?.dt_out) || 0.1;
    const from = Number.isFinite(filledTo) ? filledTo + dt / 2 : 0;
    const frames = Math.floor((ROWS_PER_FETCH / data.robotCount));
    const to = Math.min(data.latest.t, from + frames * dt);
    if (!(to > from)) {
      if (state.mode === 'replay') clearInterval(timer);
      return;
    }
    busy = true;
    try {
      const samples = await api.samples(id, { from, to });
      if (state.data !== data) return;
      const last = store.posesMerged(data, samples);
      if (last !== null) filledTo = last;
      scene.requestDraw();
    } catch {
      // The next tick tries again; the trail simply stays as streamed meanwhile.
    } finally {
      busy = false;
    }
  }, EVERY_MS);
}
