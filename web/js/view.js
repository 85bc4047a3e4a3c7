// What the parts of the page share: the page state, the UI objects app.js creates, and the
// small view helpers every mode uses (controls' enabled state, legend, HUD, status line).

import { robotCount } from './run-data.js';
import { robotColor, LEADER_COLOR } from './scene.js';
import { hasLeaderPath, hasFormation } from './trajectory.js';

export const state = {
  scenario: null,     // the editor's valid scenario (for a sweep: its base scenario)
  editorValue: null,  // what the editor holds, parsed (scenario or sweep definition)
  mode: 'idle',       // idle | live | batch | sweep | replay
  paused: false,
  run: null,          // {id, scenario, status, tEnd}
  stream: null,
  data: null,         // RunData of the run on screen
  replay: { playing: false, t: 0, last: 0 },
  framesReceived: 0,
  pendingFrames: null, // frames held back while a late viewer loads the history
  liveEvents: [],      // events of the live run on screen, marked on the plots
};

// Filled once by app.js: {scene, trajectory, plots, history, panel, controls}.
export const ui = {};

export function refreshControls() {
  const region = (state.run?.scenario || state.scenario)?.region;
  const apply = document.getElementById('region-apply');
  if (apply) {
    const usable = state.mode === 'live' && Boolean(state.run?.scenario?.region);
    apply.disabled = !usable;
    apply.title = usable ? '' : 'Only for a live run with a region';
  }
  ui.controls.setMode({
    mode: state.mode,
    paused: state.paused,
    canRun: Boolean(state.scenario),
    sweep: state.editorValue?.kind === 'sweep',
    regionEnforced: Boolean(region) && region.enforce !== false,
  });
}

export function showScenario(scenario) {
  ui.scene.setScenario(scenario);
  ui.trajectory.show(scenario);
  ui.controls.showGains(scenario.gains);
  renderLegend(scenario);
  updateHud(null, scenario);
}

export function renderLegend(scenario) {
  const n1 = robotCount(scenario);
  const legend = document.getElementById('scene-legend');
  const items = [`<span><i style="border-color:${LEADER_COLOR}"></i>leader (L)</span>`];
  if (ui.scene?.colorMode === 'error') items.push(`<span>followers coloured by ‖eᵢ‖ (scale in the scene)</span>`);
  else if (n1 <= 10) for (let i = 1; i < n1; i++) items.push(`<span><i style="border-color:${robotColor(i, n1)}"></i>${i}</span>`);
  else items.push(`<span>${[1, 2, 3, 4, 5, 6].map((i) => `<i style="border-color:${robotColor(i)}"></i>`).join('')}${n1 - 1} followers, colour by id (24 colours)</span>`);
  if (hasLeaderPath(scenario)) items.push('<span><i style="border-color:rgba(214,39,40,.35);border-top-width:3px"></i>leader reference q₀ʳ(t)</span>');
  if (scenario?.region) {
    items.push('<span><i style="border-color:#344054"></i>inner boundary</span>');
    items.push('<span><i class="dashed" style="border-color:#344054"></i>outer boundary</span>');
  }
  if (hasFormation(scenario)) items.push('<span>× target q₀ + hᵢ(t)</span>');
  items.push('<span>○ start</span>');
  legend.innerHTML = items.join('');
}

export function updateHud(frame, scenario = state.run?.scenario || state.scenario) {
  const idle = state.run ? 'waiting for the first frame…' : 'ready: ▶ Run live, or open a run (History)';
  document.getElementById('hud-time').textContent = frame ? `t = ${frame.t.toFixed(2)} s` : idle;
  const badge = document.getElementById('hud-region');
  const region = scenario?.region;
  if (!region) {
    badge.className = 'region-badge none';
    badge.textContent = 'no region';
  } else if (region.enforce === false) {
    badge.className = 'region-badge none';
    badge.textContent = 'region drawn, not enforced';
  } else if (frame && frame.region_active) {
    badge.className = 'region-badge on';
    badge.textContent = 'region force active';
  } else {
    badge.className = 'region-badge off';
    badge.textContent = 'region force off';
  }
}

// run.note (breach, reason, changes) stays on the line: redraws of the HUD keep it.
export function statusText(run, extra = run.note || '') {
  // While live, the newest simulated time; a stored run shows its time on the scrubber instead.
  const t = state.mode === 'live' && state.data?.latest ? ` · t = ${state.data.latest.t.toFixed(1)} s` : '';
  const waiting = run.status === 'queued' ? ' — waiting for a free worker' : '';
  const text = `run <b>#${run.id}</b> <span class="status">${run.status}</span>${waiting}${t}${extra}`;
  // The line is cut to one line on screen; its whole text is the tooltip.
  const el = document.getElementById('run-status');
  if (el) el.title = text.replace(/<[^>]+>/g, '');
  return text;
}

// Leaves whatever the page was showing: closes a stream, stops a replay.
export function leaveRun() {
  if (state.stream) state.stream.close();
  state.stream = null;
  state.replay.playing = false;
  state.paused = false;
}

export function attachData(scenario, data) {
  state.data = data;
  ui.scene.setScenario(scenario);
  ui.trajectory.show(scenario);
  ui.scene.setData(data);
  ui.plots.attach(data);
  renderLegend(scenario);
  updateHud(null, scenario);
  ui.controls.showGains(scenario.gains);
}

export function escapeHtml(text) {
  return text.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}
