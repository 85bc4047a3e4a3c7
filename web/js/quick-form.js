// A small form for the edits a researcher makes most (gains, t_end, the region's boxes, the
// number of followers), written into the editor's JSON in place through ScenarioPanel.setValues:
// only the fields changed in the form change in the text. More followers are made with the
// scenario generators (README "Scenario generators"): a circle of robots, a ring topology and a
// circle formation of the radius given.

const $ = (id) => document.getElementById(id);
const GAINS = ['alpha', 'beta', 'gamma1', 'gamma2'];
const REGION = ['qf-x0', 'qf-x1', 'qf-y0', 'qf-y1', 'qf-margin'];

export class QuickForm {
  constructor(panel) {
    this.panel = panel;
    this.box = $('quick-form');
    this.box.addEventListener('toggle', () => { if (this.box.open) this.fill(); });
    $('qf-apply').addEventListener('click', () => this.apply());
  }

  current() {
    try {
      const value = this.panel.parsed();
      return value && value.kind !== 'sweep' ? value : null;
    } catch {
      return null;
    }
  }

  // The form shows what the text holds now.
  fill() {
    const s = this.current();
    if (!s) {
      $('qf-note').textContent = 'The editor does not hold a scenario that parses.';
      return;
    }
    // A field the text gives as an expression ("R") is shown, greyed, and left as written.
    this.expressions = new Map(); // input id -> the expression the text holds there
    const put = (id, value, fallback = '') => {
      const input = $(id);
      const expression = typeof value === 'string' ? value : null;
      input.disabled = expression !== null;
      input.placeholder = expression ?? '';
      input.title = expression === null ? '' : `${expression}: an expression, left as written`;
      input.value = expression === null ? value ?? fallback : '';
      if (expression !== null) this.expressions.set(id, expression);
    };
    for (const k of GAINS) put(`qf-${k}`, s.gains?.[k], k.startsWith('gamma') ? 1 : '');
    put('qf-t_end', s.sim?.t_end);
    const r = s.region;
    put('qf-x0', r?.outer?.x?.[0]);
    put('qf-x1', r?.outer?.x?.[1]);
    put('qf-y0', r?.outer?.y?.[0]);
    put('qf-y1', r?.outer?.y?.[1]);
    const margin = r ? r.inner?.x?.[0] - r.outer?.x?.[0] : 0.5;
    put('qf-margin', Number.isFinite(margin) ? +margin.toPrecision(6) : r?.inner?.x?.[0]);
    // The region is written as four boxes at once: one expression in it keeps all of it as written.
    this.locked = new Set(REGION.some((id) => this.expressions.has(id)) ? REGION : []);
    for (const id of this.locked) {
      $(id).disabled = true;
      $(id).title ||= 'the region holds an expression: all of it is left as written';
    }
    const initial = s.robots?.initial;
    put('qf-followers', Array.isArray(initial) ? initial.length - 1 : initial?.generator?.followers);
    put('qf-radius', s.formation?.h?.generator?.radius, 4);
    this.shown = this.values();
  }

  values() {
    const out = {};
    for (const id of [...GAINS.map((k) => `qf-${k}`), 'qf-t_end', ...REGION, 'qf-followers', 'qf-radius']) out[id] = $(id).value;
    return out;
  }

  // [[pointer, value]] of what the user changed in the form; an error names the field.
  edits() {
    const now = this.values();
    const changed = (id) => !this.expressions?.has(id) && !this.locked?.has(id) && now[id] !== this.shown?.[id];
    const num = (id) => {
      const v = Number(now[id]);
      if (now[id] === '' || !Number.isFinite(v)) throw new Error(`${$(id).dataset.name || id}: a number, please (got "${now[id]}")`);
      return v;
    };
    const out = [];
    for (const k of GAINS) if (changed(`qf-${k}`)) out.push([`/gains/${k}`, num(`qf-${k}`)]);
    if (changed('qf-t_end')) out.push(['/sim/t_end', num('qf-t_end')]);
    if (REGION.some(changed)) {
      const [x0, x1, y0, y1, m] = REGION.map(num);
      if (!(x1 - x0 > 2 * m && y1 - y0 > 2 * m && m >= 0)) throw new Error('region: the outer box needs x0 < x1 and y0 < y1, wider than twice the margin');
      out.push(['/region/outer/x', [x0, x1]], ['/region/outer/y', [y0, y1]],
        ['/region/inner/x', [x0 + m, x1 - m]], ['/region/inner/y', [y0 + m, y1 - m]]);
    }
    if (changed('qf-followers') || changed('qf-radius')) {
      const radius = this.expressions.get('qf-radius') ?? num('qf-radius');
      out.push(...this.followerEdits(num('qf-followers'), radius));
    }
    return out;
  }

  // radius: a number, or the expression the text holds (written back as it was).
  followerEdits(n, radius) {
    if (!Number.isInteger(n) || n < 1) throw new Error(`followers: a whole number ≥ 1, please (got ${n})`);
    const s = this.current();
    const initial = s.robots?.initial;
    // Already generated: the count changes in place.
    if (initial?.generator && s.formation?.h?.generator && s.topology?.generator) {
      const edits = [['/robots/initial/generator/followers', n]];
      if (typeof radius === 'number') edits.push(['/formation/h/generator/radius', radius]);
      return edits;
    }
    const leader = Array.isArray(initial) ? initial[0] : initial?.leader;
    return [
      ['/robots/initial', { leader: leader || { x: 0, y: 0, theta: 0 }, generator: { kind: 'circle', followers: n, radius: typeof radius === 'number' ? radius : 4 } }],
      ['/topology', { generator: { kind: 'ring', weight: 1, leader: [1], leader_weight: 1 } }],
      ['/formation/h', { generator: { kind: 'circle', radius, angular_velocity: 0 } }],
    ];
  }

  async apply() {
    let edits;
    try {
      edits = this.edits();
    } catch (error) {
      $('qf-note').textContent = error.message;
      return;
    }
    if (!edits.length) {
      $('qf-note').textContent = 'Nothing changed.';
      return;
    }
    const ok = await this.panel.setValues(edits);
    const kept = [...this.expressions].map(([id, expression]) => `${$(id).dataset.name} (${expression})`);
    const left = kept.length ? `; left as written, being expressions: ${kept.join(', ')}` : '';
    $('qf-note').textContent = ok ? `Written: ${edits.map(([p]) => p).join(', ')}${left}` : 'The text could not take these values.';
    this.fill();
  }
}
