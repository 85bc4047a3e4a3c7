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
    for (const k of GAINS) $(`qf-${k}`).value = s.gains?.[k] ?? (k.startsWith('gamma') ? 1 : '');
    $('qf-t_end').value = s.sim?.t_end ?? '';
    const r = s.region;
    $('qf-x0').value = r?.outer?.x?.[0] ?? '';
    $('qf-x1').value = r?.outer?.x?.[1] ?? '';
    $('qf-y0').value = r?.outer?.y?.[0] ?? '';
    $('qf-y1').value = r?.outer?.y?.[1] ?? '';
    $('qf-margin').value = r ? +(r.inner.x[0] - r.outer.x[0]).toPrecision(6) : 0.5;
    const initial = s.robots?.initial;
    $('qf-followers').value = Array.isArray(initial) ? initial.length - 1 : initial?.generator?.followers ?? '';
    $('qf-radius').value = s.formation?.h?.generator?.radius ?? 4;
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
    const changed = (id) => now[id] !== this.shown?.[id];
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
    if (changed('qf-followers') || changed('qf-radius')) out.push(...this.followerEdits(num('qf-followers'), num('qf-radius')));
    return out;
  }

  followerEdits(n, radius) {
    if (!Number.isInteger(n) || n < 1) throw new Error(`followers: a whole number ≥ 1, please (got ${n})`);
    const s = this.current();
    const initial = s.robots?.initial;
    // Already generated: the count changes in place.
    if (initial?.generator && s.formation?.h?.generator && s.topology?.generator) {
      return [['/robots/initial/generator/followers', n], ['/formation/h/generator/radius', radius]];
    }
    const leader = Array.isArray(initial) ? initial[0] : initial?.leader;
    return [
      ['/robots/initial', { leader: leader || { x: 0, y: 0, theta: 0 }, generator: { kind: 'circle', followers: n, radius } }],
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
    $('qf-note').textContent = ok ? `Written: ${edits.map(([p]) => p).join(', ')}` : 'The text could not take these values.';
    this.fill();
  }
}
