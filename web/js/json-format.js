// Pretty-prints a scenario so that it reads like the paper's tables: an object or array whose
// members are all numbers/strings/booleans stays on one line when it fits, the rest is indented.

const WIDTH = 96;

export function formatJson(value, indent = '') {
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
