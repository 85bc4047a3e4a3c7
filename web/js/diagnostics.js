// The diagnostics of DESIGN §5 (validate, hello, summary.diagnostics) in words a user reads.

const fmt = (v, digits = 4) => {
  if (v === null || v === undefined || Number.isNaN(v)) return '–';
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '−∞';
  if (v === 0) return '0';
  const a = Math.abs(v);
  const s = a >= 1e4 || a < 1e-3 ? v.toExponential(digits - 1) : (+v.toPrecision(digits)).toString();
  return s.replace('-', '−');
};

const complex = ([re, im]) => {
  if (!im || Math.abs(im) < 1e-12) return fmt(re);
  return `${fmt(re)} ${im < 0 ? '−' : '+'} ${fmt(Math.abs(im))}i`;
};

function el(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

function yesNo(ok, yes = 'yes', no = 'no') {
  return el('span', ok ? 'yes' : 'no', ok ? yes : no);
}

// `of` names what they belong to when it is not the editor's scenario ("run #12").
export function renderDiagnostics(container, diag, of = null) {
  container.replaceChildren();
  if (!diag) return;
  container.append(el('h3', null, of ? `Diagnostics of ${of}` : 'Diagnostics'));
  if (of) container.append(el('p', 'hint', 'The run on screen; editing the scenario shows the editor\'s again.'));
  // An invalid scenario may come with graph facts that were never computed (no eigenvalues):
  // showing them as "no spanning tree" or "violated" would be wrong, so say what is missing.
  const computed = Array.isArray(diag.eigenvalues) && diag.eigenvalues.length > 0;
  if (diag.valid === false && !computed) {
    container.append(el('p', 'hint', 'The graph diagnostics appear once the errors above are fixed.'));
    for (const w of diag.warnings || []) container.append(el('p', 'hint', `⚠ ${typeof w === 'string' ? w : w.message}`));
    return;
  }
  const dl = el('dl');
  const row = (label, ...content) => {
    const dd = el('dd');
    dd.append(...content);
    dl.append(el('dt', null, label), dd);
  };

  if ('spanning_tree' in diag) {
    const unreachable = diag.unreachable || [];
    const text = diag.spanning_tree
      ? ' every robot hears the leader through the graph'
      : unreachable.length
        ? ` robot${unreachable.length === 1 ? '' : 's'} ${unreachable.join(', ')} cannot be reached from the leader`
        : ' not every robot can be reached from the leader';
    row('Spanning tree', yesNo(diag.spanning_tree), text);
  }
  if (Array.isArray(diag.eigenvalues) && diag.eigenvalues.length) {
    // The leader's row of L̄ is zero: its eigenvalue 0 is left out of the bound (DESIGN §2).
    const list = diag.eigenvalues.map(complex);
    const shown = list.length > 12 ? `${list.slice(0, 12).join(', ')}, … (${list.length} in all)` : list.join(', ');
    const zero = diag.eigenvalues.some(([re, im]) => Math.abs(re) < 1e-12 && Math.abs(im || 0) < 1e-12);
    row('Eigenvalues of L̄', el('span', 'num', shown), zero ? ' (the 0 is the leader\'s row, left out of Theorem 1)' : '');
  }
  if (diag.theorem1 && (diag.theorem1.ratio === null || diag.theorem1.ratio === undefined)) {
    row('Theorem 1', el('span', null, 'not checked'), ' (α and β must be positive numbers)');
  } else if (diag.theorem1 && (diag.theorem1.bound === null || diag.theorem1.bound === undefined)) {
    row('Theorem 1', el('span', null, 'not checked'), ` (α²/β = ${fmt(diag.theorem1.ratio)}; the spectrum was not computed)`);
  } else if (diag.theorem1) {
    const t = diag.theorem1;
    const margin = t.margin ?? (t.ratio - t.bound);
    row('Theorem 1', yesNo(t.satisfied, 'satisfied', 'violated'),
      el('span', 'num', ` α²/β = ${fmt(t.ratio)} ${t.satisfied ? '>' : '≤'} bound ${fmt(t.bound)}, margin ${fmt(margin)}`));
  }
  if (Array.isArray(diag.slowest_root)) {
    const [re] = diag.slowest_root;
    const tau = re < 0 ? ` — errors decay like e^(${fmt(re)}·t), time constant ≈ ${fmt(-1 / re, 3)} s` : ' — not decaying';
    row('Slowest root', el('span', 'num', complex(diag.slowest_root)), tau);
  }
  if ('null_space_dim' in diag) {
    const d = diag.null_space_dim;
    const text = d > 0
      ? ` dimensions left for the region force (rank A = ${diag.rank_A})`
      : ` — the region cannot act without breaking the formation (rank A = ${diag.rank_A})`;
    row('Null space', el('span', d > 0 ? 'num' : 'no', String(d)), text);
  }
  if ('initial_inside_region' in diag && diag.initial_inside_region !== null) {
    row('Starts inside region', yesNo(diag.initial_inside_region));
  }
  if (dl.children.length) container.append(dl);
  else container.replaceChildren();
  for (const w of diag.warnings || []) {
    const text = typeof w === 'string' ? w : `${w.path ? `${w.path}: ` : ''}${w.message}`;
    container.append(el('p', 'hint', `⚠ ${text}`));
  }
}
