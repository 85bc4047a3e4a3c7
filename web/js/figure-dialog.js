// The "Figure" dialog: which panels (the scene, ‖e‖, the torques, the distance), their layout
// (the paper's Fig. 6: trajectories left, plots stacked right), the width (a journal's single or
// double column), the height and the PNG's DPI; and the single-panel exports of each plot's and
// the scene's PNG / SVG buttons, which take the dialog's width and DPI.

import { composeFigure, figurePng, WIDTHS, DEFAULT_DPI } from './figure.js';
import { download } from './plot-export.js';
import { showError, showSuccess } from './errors.js';

const $ = (id) => document.getElementById(id);
const PLOT_ASPECT = 0.62;  // height / width of a single plot's figure
const SCENE_ASPECT = 0.75; // of the scene's

// plots: RunPlots (its `all` by name); scene: Scene; name(): the file name's stem.
export function initFigureDialog({ plots, scene, name }) {
  const dialog = $('figure-dialog');
  $('figure-width').replaceChildren(...Object.entries(WIDTHS).map(([key, w]) => new Option(w.label, key, key === 'double', key === 'double')));
  $('figure-dpi').value = String(DEFAULT_DPI);
  $('figure-open').addEventListener('click', () => dialog.showModal());
  $('figure-close').addEventListener('click', () => dialog.close());

  const settings = () => {
    const dpi = Number($('figure-dpi').value);
    const heightIn = Number($('figure-height').value);
    if (!(dpi >= 30 && dpi <= 2400)) throw new Error(`resolution: a number of dpi from 30 to 2400, please (got "${$('figure-dpi').value}")`);
    if (!(heightIn >= 0.5 && heightIn <= 20)) throw new Error(`height: inches from 0.5 to 20, please (got "${$('figure-height').value}")`);
    return { widthIn: WIDTHS[$('figure-width').value].inches, heightIn, dpi, layout: $('figure-layout').value };
  };
  const panelOf = (key) => (key === 'scene' ? { kind: 'scene', scene } : { kind: 'plot', plot: typeof key === 'string' ? plots.all[key] : key });

  async function save(panels, format, { widthIn, heightIn, dpi, layout }, stem) {
    const svg = composeFigure(panels, { widthIn, heightIn, layout });
    if (format === 'svg') download(new Blob([svg], { type: 'image/svg+xml' }), `${stem}.svg`);
    else download(await figurePng(svg, { widthIn, heightIn, dpi }), `${stem}.png`);
    const size = format === 'svg' ? `${widthIn} × ${heightIn} in` : `${Math.round(widthIn * dpi)} × ${Math.round(heightIn * dpi)} px at ${dpi} dpi`;
    showSuccess(`${stem}.${format}, ${size}`, 'Figure');
  }
  const reportedSave = (...args) => save(...args).catch((error) => showError(error, 'Exporting the figure'));

  for (const format of ['svg', 'png']) {
    $(`figure-${format}`).addEventListener('click', (e) => {
      e.preventDefault();
      const keys = [...dialog.querySelectorAll('input[name=panel]:checked')].map((c) => c.value);
      if (!keys.length) return showError(new Error('tick at least one panel'), 'Exporting the figure');
      let chosen;
      try { chosen = settings(); } catch (error) { return showError(error, 'Exporting the figure'); }
      return reportedSave(keys.map(panelOf), format, chosen, `${name()}-figure`);
    });
  }
  // One panel alone, from its own buttons: the dialog's width and DPI, a height to suit it.
  // key: 'scene' or a TimePlot; stem: the file name without extension.
  const single = (key, format, stem) => {
    let chosen;
    try { chosen = settings(); } catch (error) { return showError(error, 'Exporting the figure'); }
    const heightIn = +(chosen.widthIn * (key === 'scene' ? SCENE_ASPECT : PLOT_ASPECT)).toFixed(2);
    return reportedSave([panelOf(key)], format, { ...chosen, heightIn, layout: 'stack' }, stem);
  };
  return { single };
}
