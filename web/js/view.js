// The view helpers every mode uses, made once by app.js for the page's store and views:
// controls' enabled state (kept in step with the store), legend, HUD, status line.

import { robotCount } from './run-data.js';
import { robotColor, LEADER_COLOR } from './scene.js';
import { hasLeaderPath, hasFormation } from './trajectory.js';

export function createView({ store, scene, trajectory, levelSets, plots, controls }) {
  const { state } = store;

  // What the control bar shows follows the state: set again whenever one of its inputs changes.
  let shown = null;
  function refreshControls() {
    const region = (state.run?.scenario || state.scenario)?.region;
    const usable = state.mode === 'live' && Boolean(state.run?.scenario?.region);
    const modeOf = {
      mode: state.mode,
      paused: state.paused,
      canRun: Boolean(state.scenario),
      sweep: state.editorValue?.kind === 'sweep',
      regionEnforced: Boolean(region) && region.enforce !== false,
    };
    const key = JSON.stringify([modeOf, usable]);
    if (key === shown) return;
    shown = key;
    const apply = document.getElementById('region-apply');
    if (apply) {
      apply.disabled = !usable;
      apply.title = usable ? '' : 'Only for a live run with a region';
    }
    controls.setMode(modeOf);
  }
  store.subscribe(refreshControls);
  refreshControls();

  function showScenario(scenario) {
    scene.setScenario(scenario);
    trajectory.show(scenario);
    levelSets?.show(scenario);
    controls.showGains(scenario.gains);
    renderLegend(scenario);
    updateHud(null, scenario);
  }

  function renderLegend(scenario) {
    legend(scenario, scene.colorMode);
  }

  function updateHud(frame, scenario = state.run?.scenario || state.scenario) {
    hud(state, frame, scenario);
  }

  // run.note (breach, reason, changes) stays on the line: redraws of the HUD keep it.
  function statusText(run, extra = run.note || '') {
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
  function leaveRun() {
    state.stream?.close();
    store.runLeft();
  }

  // The views show scenario and data (the data the store holds for the run on screen).
  function attachData(scenario, data) {
    scene.setScenario(scenario);
    trajectory.show(scenario);
    levelSets?.show(scenario);
    scene.setData(data);
    plots.attach(data);
    renderLegend(scenario);
    updateHud(null, scenario);
    controls.showGains(scenario.gains);
  }

  return { refreshControls, showScenario, renderLegend, updateHud, statusText, leaveRun, attachData };
}

function legend(scenario, colorMode) {
  const n1 = robotCount(scenario);
  const box = document.getElementById('scene-legend');
  const items = [`<span><i style="border-color:${LEADER_COLOR}"></i>leader (L)</span>`];
  if (colorMode === 'error') items.push(`<span>followers coloured by ‖eᵢ‖ (scale in the scene)</span>`);
  else if (n1 <= 10) for (let i = 1; i < n1; i++) items.push(`<span><i style="border-color:${robotColor(i, n1)}"></i>${i}</span>`);
  else items.push(`<span>${[1, 2, 3, 4, 5, 6].map((i) => `<i style="border-color:${robotColor(i)}"></i>`).join('')}${n1 - 1} followers, colour by id (24 colours)</span>`);
  if (hasLeaderPath(scenario)) items.push('<span><i style="border-color:rgba(214,39,40,.35);border-top-width:3px"></i>leader reference q₀ʳ(t)</span>');
  if (scenario?.region) {
    items.push('<span><i style="border-color:#344054"></i>inner boundary</span>');
    items.push('<span><i class="dashed" style="border-color:#344054"></i>outer boundary</span>');
  }
  if (hasFormation(scenario)) items.push('<span>× target q₀ + hᵢ(t)</span>');
  items.push('<span>○ start</span>');
  box.innerHTML = items.join('');
}

function hud(state, frame, scenario) {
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

export function escapeHtml(text) {
  return text.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}
