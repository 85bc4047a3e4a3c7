// Maps JSON pointers (RFC 6901, as the server's validation errors name fields) to line numbers of
// the text in the editor. A small scanner records where every value starts; a pointer to a field
// that is missing falls back to its nearest existing parent, so "required" errors land on the
// object that lacks the field.

function escapeToken(token) {
  return String(token).replace(/~/g, '~0').replace(/\//g, '~1');
}

// Returns a Map pointer -> offset of the value (or of its key, for object members). The map also
// carries `ranges`: pointer -> {key, start, end}, the key's offset (null for array items) and
// the value's [start, end) — what an edit in place replaces and what an error underlines.
export function scanPointers(text) {
  const where = new Map();
  const ranges = new Map();
  where.ranges = ranges;
  let i = 0;
  const ws = () => { while (i < text.length && /\s/.test(text[i])) i++; };
  const string = () => {
    const start = i;
    i++;
    while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
    i++;
    return JSON.parse(text.slice(start, i));
  };
  const value = (pointer, at) => {
    ws();
    if (!where.has(pointer)) where.set(pointer, at ?? i);
    const range = { key: at ?? null, start: i, end: i };
    if (!ranges.has(pointer)) ranges.set(pointer, range);
    try {
      member(pointer);
    } finally {
      range.end = i;
    }
  };
  const member = (pointer) => {
    const ch = text[i];
    if (ch === '{') {
      i++;
      ws();
      if (text[i] === '}') { i++; return; }
      for (;;) {
        ws();
        const keyAt = i;
        const key = string();
        ws();
        i++; // ':'
        value(`${pointer}/${escapeToken(key)}`, keyAt);
        ws();
        if (text[i] === ',') { i++; continue; }
        i++; // '}'
        return;
      }
    } else if (ch === '[') {
      i++;
      ws();
      if (text[i] === ']') { i++; return; }
      for (let k = 0; ; k++) {
        value(`${pointer}/${k}`);
        ws();
        if (text[i] === ',') { i++; continue; }
        i++; // ']'
        return;
      }
    } else if (ch === '"') {
      string();
    } else {
      while (i < text.length && /[^,\]}\s]/.test(text[i])) i++;
    }
  };
  try {
    value('');
  } catch {
    // Text that does not parse gives what was found so far; JSON syntax errors are reported apart.
  }
  return where;
}

export function lineOfOffset(text, offset) {
  let line = 1;
  for (let k = 0; k < offset && k < text.length; k++) if (text.charCodeAt(k) === 10) line++;
  return line;
}

// The 1-based line a pointer names, falling back to the nearest parent that exists.
export function lineOfPointer(text, pointer, where = scanPointers(text)) {
  let p = pointer || '';
  if (p && !p.startsWith('/')) p = `/${p}`;
  for (;;) {
    if (where.has(p)) return lineOfOffset(text, where.get(p));
    if (!p) return 1;
    p = p.slice(0, p.lastIndexOf('/'));
  }
}

// JSON.parse's message names a position in V8 ("... at position 123" or "(line 4 column 2)").
export function lineOfSyntaxError(text, error) {
  const m = /line (\d+) column/.exec(error.message);
  if (m) return Number(m[1]);
  const p = /position (\d+)/.exec(error.message);
  if (p) return lineOfOffset(text, Number(p[1]));
  return null;
}
