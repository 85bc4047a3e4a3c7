// Sweeps, the one way the page follows them: a sweep's summary table (GET /api/sweeps/ID/summary)
// read until no point is open. The sweep view shows every read in its table and heat map; a
// sweep document run from the editor (createSweepRun) puts the page in sweep mode, says how far
// it has got in the status line and, once it has finished, compares its runs in the History.

import { api } from './api.js';
import { showError, reported } from './errors.js';
import { isActive } from './history.js';
import { sleep } from './view.js';

const OPEN = ['queued', 'running', 'pending', 'paused'];

// A point whose run has not finished (pending: a Slurm point not yet imported).
export const isOpen = (row) => OPEN.includes(row.status);

// The runs of a summary's points, in point order (a point whose run was deleted has none).
export const sweepRunIds = (summary) => summary.rows.map((row) => row.run).filter((id) => id !== null && id !== undefined);

// Reads sweep id's summary every `every` ms, handing each to onSummary, until no point is open;
// resolves to the last summary, or to null once still() is false (the sweep is no longer shown).
// A request that fails rejects.
export async function followSweep(id, { every, onSummary, still = () => true }) {
  for (;;) {
    const summary = await api.sweepSummary(id);
    if (!still()) return null;
    onSummary(summary);
    if (!summary.rows.some(isOpen)) return summary;
    await sleep(every);
    if (!still()) return null;
  }
}

const POLL_MS = 300;

// showHistory(): brings the History tab forward.
export function createSweepRun({ store, view, controls, history, showHistory }) {
  const { state } = store;

  // A sweep document in the editor: its points, grid or Monte Carlo draws over its base scenario.
  async function runSweep(scenario, doc) {
    const definition = Object.fromEntries(['points', 'grid', 'random'].filter((k) => k in doc).map((k) => [k, doc[k]]));
    let sweep;
    try {
      sweep = await api.createSweep(scenario, definition, doc.name ? { name: doc.name } : {});
    } catch (error) {
      showError(error, 'Starting the sweep');
      return;
    }
    view.leaveRun();
    let ids = Array.isArray(sweep.runs) ? sweep.runs : [];
    store.sweepStarted({ id: sweep.id, runIds: ids });
    const mine = () => state.mode === 'sweep' && state.sweep.id === sweep.id;
    try {
      await followSweep(sweep.id, {
        every: POLL_MS,
        onSummary: (summary) => {
          if (sweepRunIds(summary).length) ids = sweepRunIds(summary);
          if (mine()) store.sweepRunsKnown(ids);
          controls.status(`sweep <b>#${sweep.id}</b> · ${summary.finished} of ${summary.points} runs done`);
        },
      });
    } catch (error) {
      showError(error, `Sweep #${sweep.id}`);
    }
    if (mine()) store.sweepEnded();
    await history.refresh();
    history.select(ids);
    showHistory();
    await history.compare(ids);
  }

  // Cancels the sweep's runs that are still going; DELETE on a finished run would delete it.
  async function stopSweep() {
    for (const id of state.sweep?.runIds || []) {
      const run = await reported(`Sweep run #${id}`, () => api.run(id));
      if (run && isActive(run.status)) await reported(`Cancelling run #${id}`, () => api.deleteRun(id));
    }
  }

  return { runSweep, stopSweep };
}
