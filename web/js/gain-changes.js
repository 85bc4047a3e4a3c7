// The gains a run ended with: its scenario's gains with every stored live `set` applied in
// order, and the list of those changes, so History and Compare label a run by what it ran with
// at the end and mark when that changed (the events are stored, GET /api/runs/ID/events).

export const GAIN_KEYS = ['alpha', 'beta', 'gamma1', 'gamma2'];
export const GAIN_NAMES = { alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂' };

// gains: the scenario's {alpha, beta, gamma1?, gamma2?}; events: [{t, cmd, params}].
// Returns {gains (at the end), changes: [{t, key, from, to}], regionChanges: [t]}.
export function gainsAtEnd(gains, events) {
  const now = { gamma1: 1, gamma2: 1, ...(gains || {}) };
  const changes = [];
  const regionChanges = [];
  for (const e of events || []) {
    if (e.cmd !== 'set' || !e.params) continue;
    for (const key of GAIN_KEYS) {
      if (!(key in e.params) || e.params[key] === now[key]) continue;
      changes.push({ t: Number(e.t), key, from: now[key], to: e.params[key] });
      now[key] = e.params[key];
    }
    if (e.params.region) regionChanges.push(Number(e.t));
  }
  return { gains: now, changes, regionChanges };
}

// "α 4 → 7.5 at t = 20.6 s; region moved at t = 31 s"
export function describeChanges({ changes, regionChanges }) {
  const parts = changes.map((c) => `${GAIN_NAMES[c.key]} ${c.from} → ${c.to} at t = ${+c.t.toFixed(2)} s`);
  for (const t of regionChanges) parts.push(`region moved at t = ${+t.toFixed(2)} s`);
  return parts.join('; ');
}

// "α=7.5* β=0.5" — a star on a gain changed during the run.
export function gainsLabel({ gains, changes }) {
  const changed = new Set(changes.map((c) => c.key));
  return ['alpha', 'beta'].map((k) => `${GAIN_NAMES[k]}=${gains[k]}${changed.has(k) ? '*' : ''}`).join(' ');
}
