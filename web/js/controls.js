// The control bar: run live / batch, pause-resume, step, speed, stop, the gain sliders (α, β, γ₁,
// γ₂, sending `set` to a live run when released, else editing the scenario's gains) and the time scrubber for stored runs. It holds
// no run state of its own: app.js tells it which mode the page is in.

const GAINS = [
  { key: 'alpha', label: 'α', max: 20, step: 0.1, title: 'α: damping gain of the formation (ζ = −α(q̇−ḣ) − β(q−h))' },
  { key: 'beta', label: 'β', max: 10, step: 0.05, title: 'β: stiffness gain of the formation' },
  { key: 'gamma1', label: 'γ₁', max: 20, step: 0.1, title: 'γ₁: region gain on ξ̇' },
  { key: 'gamma2', label: 'γ₂', max: 20, step: 0.1, title: 'γ₂: region gain on ξ' },
];

export class Controls {
  constructor(handlers) {
    this.handlers = handlers;
    this.el = Object.fromEntries(['run-live', 'run-batch', 'pause', 'step', 'speed', 'stop', 'run-status', 'scrubber', 'scrub-time']
      .map((id) => [id, document.getElementById(id)]));
    this.el['run-live'].addEventListener('click', () => handlers.onRunLive());
    this.el['run-batch'].addEventListener('click', () => handlers.onRunBatch());
    this.el.pause.addEventListener('click', () => handlers.onPauseToggle());
    this.el.step.addEventListener('click', () => handlers.onStep());
    this.el.stop.addEventListener('click', () => handlers.onStop());
    this.el.speed.addEventListener('change', () => handlers.onSpeed(this.speed));
    this.el.scrubber.addEventListener('input', () => handlers.onScrub(Number(this.el.scrubber.value)));
    this.sliders = new Map();
    const box = document.getElementById('gains');
    for (const g of GAINS) {
      const wrap = document.createElement('span');
      wrap.className = 'gain';
      wrap.title = g.title;
      const label = document.createElement('label');
      label.textContent = g.label;
      label.htmlFor = `gain-${g.key}`;
      const input = document.createElement('input');
      input.type = 'range';
      input.id = `gain-${g.key}`;
      input.min = '0';
      input.max = String(g.max);
      input.step = String(g.step);
      input.disabled = true;
      const value = document.createElement('span');
      value.className = 'val';
      value.textContent = '–';
      input.addEventListener('input', () => { value.textContent = fmt(Number(input.value)); });
      input.addEventListener('change', () => handlers.onSet({ [g.key]: Number(input.value) }));
      wrap.append(label, input, value);
      box.append(wrap);
      this.sliders.set(g.key, { input, value, spec: g });
    }
  }

  get speed() { return Number(this.el.speed.value); }

  // gains: {alpha, beta, gamma1, gamma2}; values outside a slider's range widen it.
  showGains(gains) {
    for (const [key, { input, value, spec }] of this.sliders) {
      const v = gains?.[key] ?? (key.startsWith('gamma') ? 1 : undefined);
      if (v === undefined) { value.textContent = '–'; continue; }
      input.max = String(Math.max(spec.max, Math.ceil(v * 1.5)));
      input.value = String(v);
      value.textContent = fmt(v);
    }
  }

  // mode: 'idle' | 'live' | 'batch' | 'replay' | 'sweep'; paused: boolean; canRun: scenario valid.
  setMode({ mode, paused = false, canRun = true, sweep = false, regionEnforced = true }) {
    const busy = mode === 'live' || mode === 'batch' || mode === 'sweep';
    this.el['run-live'].disabled = !canRun || busy || sweep;
    this.el['run-batch'].disabled = !canRun || busy;
    this.el['run-batch'].textContent = sweep ? 'Run sweep' : 'Run batch';
    this.el['run-live'].title = sweep ? 'A sweep runs as batch runs' : 'Start a live run paced at real time × speed';
    const playable = mode === 'live' || mode === 'replay';
    this.el.pause.disabled = !playable;
    this.el.pause.textContent = paused ? (mode === 'replay' ? '▶ Play' : '▶ Resume') : '❚❚ Pause';
    this.el.step.disabled = !playable || !paused;
    this.el.speed.disabled = false; // chosen before a run too: it is sent once the stream says hello
    this.el.stop.disabled = !busy;
    // Live: a slider sends `set`. Otherwise it edits the gains of the scenario in the editor.
    const editable = mode === 'live' || (mode === 'idle' && canRun && !sweep);
    for (const [key, { input }] of this.sliders) input.disabled = !editable || (key.startsWith('gamma') && !regionEnforced);
  }

  status(html) { this.el['run-status'].innerHTML = html; }

  // fraction in [0, 1] of a batch run's t_end computed so far; null hides the bar.
  progress(fraction) {
    const bar = document.getElementById('run-progress');
    bar.hidden = fraction === null || fraction === undefined;
    if (!bar.hidden) bar.value = fraction;
  }

  setScrubber({ count, index, enabled }) {
    const s = this.el.scrubber;
    s.max = String(Math.max(count - 1, 0));
    s.value = String(index);
    s.disabled = !enabled;
  }

  scrubTime(t, tEnd) {
    this.el['scrub-time'].textContent = t === null || t === undefined ? '–' : `${t.toFixed(1)} / ${tEnd !== undefined ? Number(tEnd).toFixed(0) : '?'} s`;
  }
}

function fmt(v) {
  return Number.isInteger(v) ? String(v) : v.toFixed(2).replace(/0$/, '');
}
