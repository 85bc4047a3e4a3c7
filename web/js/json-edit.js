// Edits of a JSON text in place: set the value at a JSON pointer by replacing just its
// characters, or add a missing member at the end of its object, so the user's layout survives a
// slider or a form edit (a whole-document reformat turned 44 lines into 56).

import { scanPointers } from './json-pointer.js';

// One line with a space after ',' and ':', as the editor's presets read ({"x": 0, "y": 1}).
export function inlineJson(value) {
  if (Array.isArray(value)) return `[${value.map(inlineJson).join(', ')}]`;
  if (value !== null && typeof value === 'object') {
    return `{${Object.entries(value).map(([k, v]) => `${JSON.stringify(k)}: ${inlineJson(v)}`).join(', ')}}`;
  }
  return JSON.stringify(value);
}

function unescapeToken(token) {
  return token.replace(/~1/g, '/').replace(/~0/g, '~');
}

// The text with `value` at `pointer`; null when neither it nor an object above it exists.
export function setAt(text, pointer, value) {
  const ranges = scanPointers(text).ranges;
  const r = ranges.get(pointer);
  if (r) return text.slice(0, r.start) + inlineJson(value) + text.slice(r.end);
  if (!pointer) return null;
  const cut = pointer.lastIndexOf('/');
  const parentPointer = pointer.slice(0, cut);
  const key = unescapeToken(pointer.slice(cut + 1));
  const parent = ranges.get(parentPointer);
  if (!parent) return setAt(text, parentPointer, { [key]: value });
  if (text[parent.start] !== '{') return null; // not an object: an array index we do not invent
  let close = parent.end - 1; // the object's '}'
  let last = close - 1;
  while (last > parent.start && /\s/.test(text[last])) last--;
  const member = `${JSON.stringify(key)}: ${inlineJson(value)}`;
  if (text[last] === '{') return `${text.slice(0, last + 1)}${member}${text.slice(close)}`;
  // After the last member, on its own line when the object is laid out over several lines.
  const multiline = text.slice(parent.start, close).includes('\n');
  const indent = multiline ? (/\n([ \t]*)[^\n]*$/.exec(text.slice(parent.start, last + 1))?.[1] ?? '  ') : '';
  close = last + 1;
  return `${text.slice(0, close)},${multiline ? `\n${indent}` : ' '}${member}${text.slice(close)}`;
}

// entries: [[pointer, value]]. Returns one CodeMirror change {from, to, insert} covering only the
// characters that differ, or null when an entry has nowhere to go.
export function inPlaceEdits(text, _ranges, entries) {
  let next = text;
  for (const [pointer, value] of entries) {
    const edited = setAt(next, pointer, value);
    if (edited === null) return null;
    next = edited;
  }
  let from = 0;
  while (from < text.length && from < next.length && text[from] === next[from]) from++;
  let a = text.length;
  let b = next.length;
  while (a > from && b > from && text[a - 1] === next[b - 1]) { a--; b--; }
  return { from, to: a, insert: next.slice(from, b) };
}
