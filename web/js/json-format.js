// Pretty-prints a scenario so that it reads like the paper's tables: an object or array whose
// members are all numbers/strings/booleans stays on one line when it fits, the rest is indented.

const WIDTH = 96;

// The order a reader expects (DESIGN §3); the server may hand documents back with sorted keys.
const KEY_ORDER = ['kind', 'version', 'name', 'title', 'scenario', 'points', 'robots', 'params', 'initial',
  'topology', 'edges', 'leader', 'generator', 'formation', 'let', 'h', 'gains', 'alpha', 'beta', 'gamma1', 'gamma2', 'region', 'enforce', 'outer',
  'inner', 'sim', 't_end', 'dt_out', 'control_dt', 'rtol', 'atol', 'actuation', 'mode', 'q', 'from', 'to', 'weight',
  'x', 'y', 'theta', 'vx', 'vy', 'omega', 'm', 'J', 'd', 'l', 'w'];
const rank = (key) => {
  const k = KEY_ORDER.indexOf(key);
  return k < 0 ? KEY_ORDER.length : k;
};

// A copy with every object's keys in KEY_ORDER (unknown keys after, in their own order).
export function ordered(value) {
  if (Array.isArray(value)) return value.map(ordered);
  if (value === null || typeof value !== 'object') return value;
  const keys = Object.keys(value).map((k, i) => [k, i]).sort((a, b) => rank(a[0]) - rank(b[0]) || a[1] - b[1]);
  return Object.fromEntries(keys.map(([k]) => [k, ordered(value[k])]));
}

export function formatJson(value, indent = '') {
  if (indent === '') value = ordered(value);
  const flat = JSON.stringify(value);
  if (value === null || typeof value !== 'object') return flat;
  const simple = Object.values(value).every((v) => v === null || typeof v !== 'object');
  if (simple && flat.length + indent.length <= WIDTH) return spaced(value);
  const inner = `${indent}  `;
  if (Array.isArray(value)) {
    if (!value.length) return '[]';
    return `[\n${value.map((v) => inner + formatJson(v, inner)).join(',\n')}\n${indent}]`;
  }
  const keys = Object.keys(value);
  if (!keys.length) return '{}';
  return `{\n${keys.map((k) => `${inner}${JSON.stringify(k)}: ${formatJson(value[k], inner)}`).join(',\n')}\n${indent}}`;
}

function spaced(value) {
  if (Array.isArray(value)) return `[${value.map((v) => JSON.stringify(v)).join(', ')}]`;
  const parts = Object.entries(value).map(([k, v]) => `${JSON.stringify(k)}: ${JSON.stringify(v)}`);
  return parts.length ? `{${parts.join(', ')}}` : '{}';
}
