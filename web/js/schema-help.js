// Completion and hover help in the scenario editor from the scenario's JSON Schema, read the
// first time help is asked for from the server's OpenAPI document (api.openapi) holding the
// scenario schema, or the schema itself. Where the cursor is comes from CodeMirror's JSON
// syntax tree: the chain of property names and array indices from the root, which is walked
// through the schema ($ref, allOf/anyOf/oneOf, items, additionalProperties).

import { syntaxTree } from '@codemirror/language';
import { hoverTooltip } from '@codemirror/view';
import { api } from './api.js';

let loading = null;

// {root, schema}: the document the refs point into and the scenario schema in it; null if
// there is none (yet): help then offers nothing, editing works as before.
export function loadSchema() {
  loading ??= api.openapi()
    .then((doc) => (doc && typeof doc === 'object' ? { root: doc, schema: scenarioSchemaIn(doc) } : null))
    .then((found) => (found?.schema ? found : null))
    .catch(() => null);
  return loading;
}

// For the tests: forget what was loaded.
export function resetSchema() { loading = null; }

function scenarioSchemaIn(doc) {
  const isScenario = (s) => s && typeof s === 'object' && s.properties && s.properties.robots && s.properties.formation;
  if (isScenario(doc)) return doc;
  const schemas = doc.components?.schemas || doc.$defs || {};
  for (const [name, s] of Object.entries(schemas)) if (/scenario/i.test(name) && isScenario(s)) return s;
  return Object.values(schemas).find(isScenario) || null;
}

function pointerGet(doc, pointer) {
  let v = doc;
  for (const raw of pointer.replace(/^#\/?/, '').split('/').filter(Boolean)) {
    const key = decodeURIComponent(raw).replace(/~1/g, '/').replace(/~0/g, '~');
    v = v?.[key];
  }
  return v;
}

// Follows $ref (against the scenario schema first: its own "#/$defs/…", then the document).
function deref(ctx, schema, depth = 0) {
  while (schema && schema.$ref && depth++ < 32) {
    const ref = schema.$ref;
    const local = ref.startsWith('#') ? pointerGet(ctx.schema, ref) ?? pointerGet(ctx.root, ref) : null;
    schema = local ? { ...schema, ...local, $ref: local.$ref } : null;
  }
  return schema;
}

// The alternatives a value may take (allOf/anyOf/oneOf flattened), each dereferenced.
function variants(ctx, schema, depth = 0) {
  const s = deref(ctx, schema);
  if (!s || depth > 8) return [];
  const subs = [...(s.allOf || []), ...(s.anyOf || []), ...(s.oneOf || [])];
  return [s, ...subs.flatMap((x) => variants(ctx, x, depth + 1))];
}

function child(ctx, schema, segment) {
  const out = [];
  for (const s of variants(ctx, schema)) {
    if (typeof segment === 'number') {
      if (Array.isArray(s.prefixItems) && s.prefixItems[segment]) out.push(s.prefixItems[segment]);
      else if (s.items && typeof s.items === 'object') out.push(s.items);
    } else if (s.properties && s.properties[segment]) {
      out.push(s.properties[segment]);
    } else if (s.additionalProperties && typeof s.additionalProperties === 'object') {
      out.push(s.additionalProperties);
    }
  }
  return out.length ? { anyOf: out } : null;
}

export function schemaAt(ctx, path) {
  let s = ctx.schema;
  for (const segment of path) {
    s = child(ctx, s, segment);
    if (!s) return null;
  }
  return s;
}

// {name: schema} of the properties an object at this schema may have.
function propertiesOf(ctx, schema) {
  const props = {};
  for (const s of variants(ctx, schema)) for (const [k, v] of Object.entries(s.properties || {})) props[k] ??= v;
  return props;
}

function describe(ctx, schema) {
  const vs = variants(ctx, schema);
  const text = vs.map((s) => s.description).find(Boolean) || '';
  const types = [...new Set(vs.flatMap((s) => (s.type ? [].concat(s.type) : s.const !== undefined ? ['const'] : [])))];
  const def = vs.map((s) => s.default).find((d) => d !== undefined);
  const enums = vs.flatMap((s) => s.enum || (s.const !== undefined ? [s.const] : []));
  const bounds = [];
  for (const s of vs) {
    if (s.exclusiveMinimum !== undefined) bounds.push(`> ${s.exclusiveMinimum}`);
    if (s.minimum !== undefined) bounds.push(`≥ ${s.minimum}`);
    if (s.maximum !== undefined) bounds.push(`≤ ${s.maximum}`);
  }
  return { text, types, def, enums, bounds: [...new Set(bounds)] };
}

// The JSON path of the node at the syntax-tree position: property names and array indices.
function pathOf(state, node) {
  const path = [];
  for (let n = node; n; n = n.parent) {
    const parent = n.parent;
    if (!parent) break;
    if (parent.name === 'Property' && n.name !== 'PropertyName') {
      const key = parent.getChild('PropertyName');
      if (key) path.unshift(readKey(state, key));
    } else if (parent.name === 'Array') {
      let index = 0;
      for (let c = parent.firstChild; c && c.from < n.from; c = c.nextSibling) if (!['[', ']', ','].includes(c.name) && !c.type.isError) index++;
      path.unshift(index);
    }
  }
  return path;
}

function readKey(state, node) {
  const raw = state.sliceDoc(node.from, node.to);
  try {
    return JSON.parse(raw);
  } catch {
    return raw.replace(/^"|"$/g, '');
  }
}

// Completion of property names inside an object (with what each is), and of the values an
// enum or const allows.
export async function schemaCompletion(context) {
  const { state, pos } = context;
  const tree = syntaxTree(state);
  const node = tree.resolveInner(pos, -1);
  const word = context.matchBefore(/"?[\w$]*/);
  // A key is being typed when the text before the word ends in '{' or ',' (a half-typed key
  // has no ':' yet, so the parser sees an error node there, not a PropertyName).
  const start = word ? word.from : pos;
  const keyPosition = /[{,]$/.test(state.sliceDoc(Math.max(0, start - 400), start).replace(/\s+$/, ''));
  let object = null;
  if (keyPosition) for (let n = node; n; n = n.parent) if (n.name === 'Object') { object = n; break; }
  const valueNode = !keyPosition && ['String', 'Number', 'True', 'False', 'Null'].includes(node.name) ? node : null;
  if (!object && !valueNode) return null;
  if (!context.explicit && (!word || word.from === word.to)) return null;
  const ctx = await loadSchema();
  if (!ctx) return null;
  // Options are matched against what follows the opening quote; applying one replaces the
  // quote too (and a closing quote the editor added) with the full "key": .
  const quoted = Boolean(word && state.sliceDoc(word.from, word.from + 1) === '"');
  const from = word ? word.from + (quoted ? 1 : 0) : pos;
  if (valueNode) {
    const { enums } = describe(ctx, schemaAt(ctx, pathOf(state, valueNode)) || {});
    if (!enums.length) return null;
    return { from: valueNode.from, to: valueNode.to, options: enums.map((v) => ({ label: JSON.stringify(v), type: 'enum' })) };
  }
  const path = pathOf(state, object);
  const schema = schemaAt(ctx, path);
  if (!schema) return null;
  const present = new Set();
  for (let c = object.firstChild; c; c = c.nextSibling) {
    const key = c.name === 'Property' ? c.getChild('PropertyName') : null;
    if (key && !(pos >= key.from && pos <= key.to)) present.add(readKey(state, key));
  }
  const closing = state.sliceDoc(pos, pos + 1) === '"' ? 1 : 0; // a quote the editor closed
  const options = Object.entries(propertiesOf(ctx, schema)).filter(([k]) => !present.has(k)).map(([k, s]) => {
    const d = describe(ctx, s);
    return {
      label: k,
      type: 'property',
      detail: d.types.join(' | '),
      info: d.text + (d.def !== undefined ? ` (default ${JSON.stringify(d.def)})` : ''),
      apply: (view, completion, start, end) => {
        const at = start - (quoted ? 1 : 0);
        view.dispatch({ changes: { from: at, to: end + closing, insert: `"${k}": ` }, selection: { anchor: at + k.length + 4 } });
      },
    };
  });
  return { from, to: pos, options, validFor: /^[\w$]*$/ };
}

// Hover over a property name: what the schema says about it.
export const schemaHover = hoverTooltip(async (view, pos) => {
  const node = syntaxTree(view.state).resolveInner(pos, 1);
  if (node.name !== 'PropertyName') return null;
  const ctx = await loadSchema();
  if (!ctx) return null;
  const path = [...pathOf(view.state, node.parent.parent), readKey(view.state, node)];
  const schema = schemaAt(ctx, path);
  if (!schema) return null;
  const d = describe(ctx, schema);
  // A field the schema describes only by its type (gains/beta: a positive number) is explained
  // by the object it belongs to.
  const parent = d.text ? null : describe(ctx, schemaAt(ctx, path.slice(0, -1)) || {});
  return {
    pos: node.from,
    end: node.to,
    above: true,
    create: () => {
      const dom = document.createElement('div');
      dom.className = 'schema-hover';
      const head = document.createElement('b');
      head.textContent = `${path.join('/')}${d.types.length ? ` : ${d.types.join(' | ')}` : ''}`;
      const text = document.createElement('div');
      text.textContent = [
        d.text || (parent?.text ? `In ${path.slice(0, -1).join('/') || 'the scenario'}: ${parent.text}` : ''),
        d.bounds.length ? `Must be ${d.bounds.join(' and ')}.` : '',
        d.def !== undefined ? `Default: ${JSON.stringify(d.def)}.` : '',
        d.enums.length ? `One of: ${d.enums.map((v) => JSON.stringify(v)).join(', ')}.` : '',
      ].filter(Boolean).join(' ');
      dom.append(head, text);
      return { dom };
    },
  };
});
