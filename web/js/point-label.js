// A sweep point's parameter values as text (engine/scenario/sweep.h, PointParameters): a gain is
// a number; a Monte Carlo draw of initial.position is one [dx, dy] per follower, of
// initial.theta or initial.speed one number per follower.

export const PARAMETER_NAMES = {
  alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂',
  'initial.position': 'Δp', 'initial.theta': 'Δθ', 'initial.speed': 'Δv',
};

// digits: significant digits (all of them, as JSON writes the number, when omitted).
function number(v, digits) {
  if (typeof v !== 'number') return String(v);
  if (digits === undefined || Number.isInteger(v)) return String(v);
  return String(Number(v.toPrecision(digits)));
}

// "(0.123, -0.457) (0.91, 0.2)" for [[dx, dy], …], "0.1 -0.3" for [d, …], "2" for 2; past
// `followers` entries the rest is counted ("… +96").
export function formatValue(value, { digits, followers = Infinity } = {}) {
  if (value === null || value === undefined) return '';
  if (!Array.isArray(value)) return number(value, digits);
  const items = value.map((x) => (Array.isArray(x) ? `(${x.map((c) => number(c, digits)).join(', ')})` : number(x, digits)));
  const head = items.slice(0, followers).join(' ');
  return items.length > followers ? `${head} … +${items.length - followers}` : head;
}

// "α=2 β=1" or "Δp (0.123, -0.457) (0.91, 0.2)": every parameter of the point with its value,
// a number as given, a draw per follower with `options` (3 digits, 4 followers).
export function pointLabel(params, options = { digits: 3, followers: 4 }) {
  return Object.entries(params || {}).map(([key, value]) => {
    const name = PARAMETER_NAMES[key] || key;
    return Array.isArray(value) ? `${name} ${formatValue(value, options)}` : `${name}=${formatValue(value)}`;
  }).join(' ');
}
