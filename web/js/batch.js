// A batch run while it computes: its own scenario on the scene, a progress bar from the
// server's t of the run (GET /api/runs/ID → live.t, out of sim.t_end), then its replay.
// Used for a batch run just started and for one opened from the History while it runs.

import { api } from './api.js';
import { showError } from './errors.js';
import { RunData, robotCount } from './run-data.js';
import { isActive } from './history.js';
import { sleep } from './view.js';

const POLL_MS = 300;

export function createBatch({ store, view, controls, history }) {
  const { state } = store;

  // Resolves to true when the run has finished and is still the one on screen: its replay is
  // then the caller's to open.
  async function followBatch(id, scenario) {
    view.leaveRun();
    store.batchStarted({ id, scenario, data: scenario ? new RunData(Math.max(robotCount(scenario), 1)) : null });
    if (scenario) view.attachData(scenario, state.data);
    history.setCurrent(id);
    controls.setScrubber({ count: 0, index: 0, enabled: false });
    controls.scrubTime(null);
    for (;;) {
      let run;
      try {
        run = await api.run(id);
      } catch (error) {
        // The server away: the top bar says so; keep waiting for it instead of giving up.
        if (error.code !== 'network') {
          showError(error, `Batch run #${id}`);
          break;
        }
        await sleep(1000);
        continue;
      }
      if (state.mode !== 'batch' || state.run?.id !== id) return false;
      store.runStatusChanged(run.status);
      if (!isActive(run.status)) break;
      showProgress(run);
      await sleep(POLL_MS);
    }
    controls.progress(null);
    history.refresh();
    return state.mode === 'batch' && state.run?.id === id;
  }

  function showProgress(run) {
    const tEnd = Number(run.scenario?.sim?.t_end ?? state.run.tEnd);
    const t = Number(run.live?.t);
    const known = run.status !== 'queued' && Number.isFinite(t) && tEnd > 0;
    const fraction = known ? Math.min(1, Math.max(0, t / tEnd)) : null;
    controls.progress(fraction);
    const where = known ? ` · computing… ${(100 * fraction).toFixed(fraction < 0.1 ? 1 : 0)} % (t = ${fmtT(t)} of ${fmtT(tEnd)} s)` : ' · computing…';
    controls.status(view.statusText(state.run, where));
  }

  return { followBatch };
}

const fmtT = (v) => (Math.abs(v) >= 1000 ? v.toFixed(0) : (+v.toPrecision(4)).toString());
