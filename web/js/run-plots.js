// The plots under the scene, fed from one RunData: ‖eᵢ‖(t) per follower with the total
// ‖e‖(t) = Σ‖eᵢ‖, the wheel torques Uᶜᵉ and Uᶜⁱ of one or several chosen robots, and the
// smallest distance between two robots. Redrawn a few times a second while streaming. Each box
// has a readout of the values under the cursor and PNG / SVG / CSV export.

import { TimePlot, subscript } from './plots.js';
import { robotColor } from './scene.js';
import { runPlotCsv } from './plot-csv.js';

const REDRAW_MS = 250;
const MAX_TORQUE_ROBOTS = 6;

export class RunPlots {
  // runId(): the id of the run on screen (null without one), named in exported files.
  constructor({ runId = () => null } = {}) {
    this.runId = runId;
    const readout = (id) => document.querySelector(`#${id}`).closest('.plot-box').querySelector('.readout');
    this.error = new TimePlot(document.getElementById('plot-error'), { series: [], yLabel: '‖e‖', title: 'Formation error ‖eᵢ‖(t), total ‖e‖(t)', readout: readout('plot-error') });
    this.uce = new TimePlot(document.getElementById('plot-uce'), { series: [], yLabel: 'Uᶜᵉ [N·m]', title: 'Uᶜᵉ (formation) wheel torques', readout: readout('plot-uce') });
    this.uci = new TimePlot(document.getElementById('plot-uci'), { series: [], yLabel: 'Uᶜⁱ [N·m]', title: 'Uᶜⁱ (region) wheel torques', readout: readout('plot-uci') });
    this.distance = new TimePlot(document.getElementById('plot-distance'), {
      series: [{ label: 'min ‖pᵢ − pⱼ‖', stroke: '#6941c6', width: 1.6 }], yLabel: 'distance [m]', title: 'Smallest distance between two robots', readout: readout('plot-distance'),
    });
    this.all = { error: this.error, uce: this.uce, uci: this.uci, distance: this.distance };
    // CSV: every stored frame of the run on screen, its columns named by run and robot.
    for (const [kind, plot] of Object.entries(this.all)) {
      plot.csvSource = async () => (this.runId() ? runPlotCsv(this.runId(), kind, this.torqueRobots()) : null);
    }
    this.robotSelect = document.getElementById('torque-robot');
    this.moreInput = document.getElementById('torque-more');
    this.data = null;
    this.lastDraw = 0;
    this.timer = null;
    document.getElementById('error-log').addEventListener('change', (e) => {
      this.error.setLog(e.target.checked);
      this.redraw();
    });
    this.robotSelect.addEventListener('change', () => this.chooseRobots());
    this.moreInput.addEventListener('change', () => this.chooseRobots());
    for (const button of document.querySelectorAll('.plots .plot-export button')) {
      button.addEventListener('click', () => {
        const plot = this.all[button.closest('.plot-export').dataset.plot];
        plot.export(button.dataset.format, `guk-${button.closest('.plot-export').dataset.plot}${this.runTag()}`);
      });
    }
  }

  runTag() {
    const id = this.runId();
    return id ? `-run${id}` : '';
  }

  // The robots whose torques are plotted: the select's, then the "+" list ("2, 5").
  torqueRobots() {
    const ids = [Number(this.robotSelect.value)];
    for (const part of this.moreInput.value.split(/[\s,;]+/)) {
      if (part !== '' && Number.isInteger(Number(part))) ids.push(Number(part));
    }
    const n1 = this.data?.robotCount ?? 0;
    return [...new Set(ids.filter((i) => i >= 0 && i < n1))].slice(0, MAX_TORQUE_ROBOTS);
  }

  chooseRobots(ids = null) {
    if (!this.data) return;
    if (ids) {
      this.robotSelect.value = String(ids[0]);
      this.moreInput.value = ids.slice(1).join(', ');
    }
    const chosen = this.torqueRobots();
    this.data.chooseTorqueRobots(chosen);
    this.uce.setSeries(torqueSeries(chosen, this.data.robotCount));
    this.uci.setSeries(torqueSeries(chosen, this.data.robotCount));
    this.setEvents(this.eventsShown);
    this.redraw();
  }

  // A new run: series per follower (up to the RunData's limit) and the robot choice.
  attach(data) {
    this.data = data;
    const series = [{ label: '‖e‖ = Σ‖eᵢ‖', stroke: '#111827', width: 2 }];
    for (let i = 1; i <= data.errorRobots; i++) series.push({ label: `‖e${subscript(i)}‖`, stroke: robotColor(i, data.robotCount) });
    if (!data.errorRobots && data.robotCount > 1) series.push({ label: `max ‖eᵢ‖ of ${data.robotCount - 1}`, stroke: robotColor(1, data.robotCount) });
    this.error.setSeries(series);
    const chosen = data.robotCount > 1 ? 1 : 0;
    this.robotSelect.replaceChildren(...Array.from({ length: Math.min(data.robotCount, 5000) }, (_, i) => new Option(i === 0 ? '0 (leader)' : String(i), String(i))));
    this.robotSelect.value = String(chosen);
    this.moreInput.value = '';
    this.eventsShown = [];
    this.chooseRobots();
  }

  // Called on every new frame: redraws at most every REDRAW_MS.
  changed() {
    const now = performance.now();
    if (now - this.lastDraw >= REDRAW_MS) {
      this.redraw();
    } else if (!this.timer) {
      this.timer = setTimeout(() => this.redraw(), REDRAW_MS - (now - this.lastDraw));
    }
  }

  redraw() {
    clearTimeout(this.timer);
    this.timer = null;
    this.lastDraw = performance.now();
    const d = this.data;
    if (!d) return;
    this.error.setData(d.errorRobots ? [d.t, d.total, ...d.eNorm] : [d.t, d.total, d.maxE]);
    const empty = d.t.map(() => null);
    const uce = [d.t];
    const uci = [d.t];
    for (const id of d.torqueRobots) {
      const s = d.torqueSeries(id);
      uce.push(s ? s.uce_r : empty, s ? s.uce_l : empty);
      uci.push(s ? s.uci_r : empty, s ? s.uci_l : empty);
    }
    this.uce.setData(uce);
    this.uci.setData(uci);
    this.distance.setData([d.t, d.minDistance]);
  }

  setMarker(t) {
    for (const p of Object.values(this.all)) p.setMarker(t);
  }

  // events: the run's stored events [{t, cmd, params}]; the `set`s are marked on every plot.
  setEvents(events) {
    this.eventsShown = events || [];
    const names = { alpha: 'α', beta: 'β', gamma1: 'γ₁', gamma2: 'γ₂' };
    const marks = this.eventsShown.filter((e) => e.cmd === 'set').map((e) => ({
      t: Number(e.t),
      label: Object.entries(e.params || {}).map(([k, v]) => (k === 'region' ? 'region' : `${names[k] || k}=${v}`)).join(' '),
    }));
    for (const p of Object.values(this.all)) p.setEvents(marks);
  }
}

// Right (solid) and left (dashed) wheel of each chosen robot, in the robot's colour.
function torqueSeries(ids, n1) {
  if (ids.length === 1) {
    return [
      { label: 'right wheel', stroke: '#1f5fbf', width: 1.4 },
      { label: 'left wheel', stroke: '#d92d20', width: 1.4, dash: [6, 3] },
    ];
  }
  return ids.flatMap((id) => {
    const name = id === 0 ? 'L' : `r${id}`;
    return [
      { label: `${name} right`, stroke: robotColor(id, n1), width: 1.4 },
      { label: `${name} left`, stroke: robotColor(id, n1), width: 1.4, dash: [6, 3] },
    ];
  });
}
