// The leader's reference path q₀ʳ(t) for the scene, computed in the page from the scenario's
// `leader.q` expressions (the time-expression language of DESIGN §1/§3: numbers, t, params, lets,
// + - * / ^, comparisons, && || !, c ? a : b, the usual functions, pi and e). Only for drawing: the
// engine's values are the truth, and a path that cannot be evaluated here is simply not drawn.

const FUNCTIONS = {
  sin: Math.sin, cos: Math.cos, tan: Math.tan, asin: Math.asin, acos: Math.acos, atan: Math.atan,
  atan2: Math.atan2, sinh: Math.sinh, cosh: Math.cosh, tanh: Math.tanh, exp: Math.exp, log: Math.log,
  sqrt: Math.sqrt, abs: Math.abs, min: Math.min, max: Math.max, pow: Math.pow,
};

function tokenize(text) {
  const tokens = [];
  const re = /\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|([A-Za-z_]\w*)|(<=|>=|==|!=|&&|\|\||[-+*/^()<>!?:,]))/y;
  let m;
  re.lastIndex = 0;
  while (re.lastIndex < text.length && (m = re.exec(text))) {
    if (m[1] !== undefined) tokens.push({ kind: 'num', value: Number(m[1]) });
    else if (m[2] !== undefined) tokens.push({ kind: 'name', value: m[2] });
    else tokens.push({ kind: 'op', value: m[3] });
    if (/^\s*$/.test(text.slice(re.lastIndex))) break;
  }
  if (re.lastIndex < text.length && !/^\s*$/.test(text.slice(re.lastIndex))) throw new Error(`cannot read '${text.slice(re.lastIndex)}'`);
  return tokens;
}

// Precedence climbing; returns a function (env) => number, env maps names to thunks.
function parse(text) {
  const tokens = tokenize(text);
  let k = 0;
  const peek = () => tokens[k];
  const isOp = (v) => peek() && peek().kind === 'op' && peek().value === v;
  const expect = (v) => { if (!isOp(v)) throw new Error(`expected '${v}'`); k++; };
  const binary = { '||': 1, '&&': 2, '==': 3, '!=': 3, '<': 4, '<=': 4, '>': 4, '>=': 4, '+': 5, '-': 5, '*': 6, '/': 6 };
  const apply = {
    '||': (a, b) => (a || b ? 1 : 0), '&&': (a, b) => (a && b ? 1 : 0), '==': (a, b) => +(a === b), '!=': (a, b) => +(a !== b),
    '<': (a, b) => +(a < b), '<=': (a, b) => +(a <= b), '>': (a, b) => +(a > b), '>=': (a, b) => +(a >= b),
    '+': (a, b) => a + b, '-': (a, b) => a - b, '*': (a, b) => a * b, '/': (a, b) => a / b,
  };
  const conditional = () => {
    const c = climb(1);
    if (!isOp('?')) return c;
    k++;
    const a = conditional();
    expect(':');
    const b = conditional();
    return (env) => (c(env) ? a(env) : b(env));
  };
  const climb = (min) => {
    let left = unary();
    while (peek() && peek().kind === 'op' && binary[peek().value] >= min) {
      const op = peek().value;
      k++;
      const right = climb(binary[op] + 1);
      const l = left;
      const f = apply[op];
      left = (env) => f(l(env), right(env));
    }
    return left;
  };
  // Unary minus binds looser than ^ (−2^2 = −4).
  const unary = () => {
    if (isOp('-')) { k++; const a = unary(); return (env) => -a(env); }
    if (isOp('+')) { k++; return unary(); }
    if (isOp('!')) { k++; const a = unary(); return (env) => (a(env) ? 0 : 1); }
    return power();
  };
  const power = () => {
    const base = primary();
    if (!isOp('^')) return base;
    k++;
    const exponent = unary(); // right-associative
    return (env) => base(env) ** exponent(env);
  };
  const primary = () => {
    const tok = peek();
    if (!tok) throw new Error('unexpected end');
    k++;
    if (tok.kind === 'num') return () => tok.value;
    if (tok.kind === 'op' && tok.value === '(') { const a = conditional(); expect(')'); return a; }
    if (tok.kind === 'name') {
      if (isOp('(')) {
        k++;
        const f = FUNCTIONS[tok.value];
        if (!f) throw new Error(`unknown function ${tok.value}`);
        const args = [];
        if (!isOp(')')) for (;;) { args.push(conditional()); if (isOp(',')) { k++; continue; } break; }
        expect(')');
        return (env) => f(...args.map((a) => a(env)));
      }
      const name = tok.value;
      return (env) => env(name);
    }
    throw new Error(`unexpected '${tok.value}'`);
  };
  const result = conditional();
  if (k !== tokens.length) throw new Error('trailing input');
  return result;
}

// The scenario's `formation.params` and `formation.let`, as an environment at time t.
function environment(scenario) {
  const params = { ...(scenario.formation?.params || {}) };
  const compiledLets = Object.fromEntries(Object.entries(scenario.formation?.let || {}).map(([k, v]) => [k, parse(String(v))]));
  return (t) => {
    const cache = new Map();
    const env = (name) => {
      if (name === 't') return t;
      if (name === 'pi') return Math.PI;
      if (name in params) return Number(params[name]);
      if (name in compiledLets) {
        if (cache.has(name)) {
          const v = cache.get(name);
          if (v === undefined) throw new Error(`let cycle at ${name}`);
          return v;
        }
        cache.set(name, undefined);
        const v = compiledLets[name](env);
        cache.set(name, v);
        return v;
      }
      if (name === 'e') return Math.E;
      throw new Error(`unknown name ${name}`);
    };
    return env;
  };
}

// Returns [[x, y]] of q₀ʳ at `count` times over [0, t_end], or null when there is no reference.
export function leaderReferencePath(scenario, count = 600) {
  const leader = scenario?.leader;
  if (!leader || (leader.mode && leader.mode !== 'reference') || !Array.isArray(leader.q)) return null;
  try {
    const at = environment(scenario);
    const [qx, qy] = leader.q.map((s) => parse(String(s)));
    const tEnd = Number(scenario.sim?.t_end) || 0;
    if (!(tEnd > 0)) return null;
    const points = [];
    for (let j = 0; j <= count; j++) {
      const env = at((tEnd * j) / count);
      const x = qx(env);
      const y = qy(env);
      if (Number.isFinite(x) && Number.isFinite(y)) points.push([x, y]);
    }
    return points;
  } catch {
    return null;
  }
}

// The formation offsets hᵢ(t) (x, y) of the followers, as a function of t giving [[x, y]] for
// robots 1..n; null when `formation.h` is a generator or cannot be evaluated here. Robot i is
// where the formation wants it when qᵢ − hᵢ = q₀ (e = 0), so q₀ + hᵢ is drawn as its target.
export function formationOffsets(scenario) {
  const h = scenario?.formation?.h;
  if (!Array.isArray(h) || h.length > 200) return null;
  try {
    const at = environment(scenario);
    const compiled = h.map((row) => [parse(String(row[0])), parse(String(row[1]))]);
    const offsets = (t) => {
      const env = at(t);
      return compiled.map(([hx, hy]) => [hx(env), hy(env)]);
    };
    offsets(0); // fails here, not while drawing, when a name is unknown
    return offsets;
  } catch {
    return null;
  }
}
