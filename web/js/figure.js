// Figures for a paper: a plot or the scene, or several of them composed (the paper's Fig. 6:
// trajectories beside ‖e‖ and the torques), drawn as SVG in points at a journal's column width
// with real <text>, a font family, vector lines, axis labels with units, a legend and the scene's
// time stamp; the PNG is that SVG rasterised at the chosen DPI with a pHYs chunk saying so.
// The plots are drawn from their full data (not the screen's canvas), over the time window shown.

import { changeDpiBlob } from '/node_modules/changedpi/src/index.js';
import { linearTicks, tickLabels, tickLabel } from './plots.js';
import { SvgContext } from './scene-export.js';
import { LEADER_COLOR } from './palette.js';

export const FONT_FAMILY = 'DejaVu Sans, Arial, Helvetica, sans-serif';
const FONT_PT = 8;
const LEGEND_PT = 7;
const SCENE_ZOOM = 1.5;
// Column widths of common journals (IEEE: 3.5 in and 7.16 in; Elsevier: 90 and 190 mm).
export const WIDTHS = {
  single: { inches: 3.5, label: 'single column (3.5 in, 88.9 mm)' },
  double: { inches: 7.16, label: 'double column (7.16 in, 181.9 mm)' },
};
export const DEFAULT_DPI = 300;

const esc = (text) => String(text).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
const n2 = (v) => (Math.round(v * 100) / 100).toString();

// The columns a TimePlot shows over its time window: {t, series: [{label, stroke, dash, width, values}]}.
function plotColumns(plot) {
  const u = plot.plot;
  const data = plot.shownData();
  const t = data[0] || [];
  const min = u?.scales?.x?.min ?? t[0];
  const max = u?.scales?.x?.max ?? t[t.length - 1];
  const shown = [];
  for (let i = 0; i < t.length; i++) if (t[i] >= min && t[i] <= max) shown.push(i);
  const series = plot.seriesSpec.map((s, k) => ({ ...s, values: shown.map((i) => data[k + 1]?.[i] ?? null) }))
    .filter((s, k) => u?.series?.[k + 1]?.show !== false);
  return { t: shown.map((i) => t[i]), series, xRange: [min, max] };
}

// A text line's width in points, near enough for DejaVu Sans at `size` pt (legend layout).
const textWidth = (text, size = FONT_PT) => 0.58 * size * String(text).length;

// A legend of items {label, stroke, dash} in rows from (x, y) (the first row's baseline) within
// width: {out: SVG elements, rows}.
function legend(items, x, y, width) {
  const out = [];
  let lx = x;
  let ly = y;
  let rows = items.length ? 1 : 0;
  for (const item of items) {
    const w = 17 + textWidth(item.label, LEGEND_PT) + 7;
    if (lx + w > x + width && lx > x) { lx = x; ly += LEGEND_PT + 3; rows += 1; }
    const dash = Array.isArray(item.dash) ? ` stroke-dasharray="${item.dash.map((d) => d / 2).join(' ')}"` : item.dash ? ' stroke-dasharray="3 2"' : '';
    out.push(`<line x1="${n2(lx)}" y1="${n2(ly - 2.5)}" x2="${n2(lx + 14)}" y2="${n2(ly - 2.5)}" stroke="${esc(item.stroke)}" stroke-width="1.2"${dash}/>`);
    out.push(`<text class="legend" x="${n2(lx + 17)}" y="${n2(ly)}" font-size="${LEGEND_PT}">${esc(item.label)}</text>`);
    lx += w;
  }
  return { out, rows };
}
const legendHeight = (rows) => rows * (LEGEND_PT + 3);

// One plot as SVG elements inside the box {x, y, w, h} (points): legend at the top, then the
// axes with their labels, ticks labelled with the precision of their step, and the series.
export function plotPanel(plot, box) {
  const { t, series, xRange } = plotColumns(plot);
  const out = [`<g class="panel plot" data-title="${esc(plot.title)}">`];
  // Legend rows at the top.
  const key = legend(series, box.x + 12, box.y + LEGEND_PT, box.w - 12);
  out.push(...key.out);
  const area = { x: box.x + 38, y: box.y + legendHeight(key.rows) + 6, w: box.w - 38 - 6, h: 0 };
  area.h = box.y + box.h - area.y - 24;
  // Ranges: time over the window shown; the values over the series (a flat one gets ±1).
  let [y0, y1] = [Infinity, -Infinity];
  for (const s of series) for (const v of s.values) if (v !== null && Number.isFinite(v)) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
  if (!(y1 >= y0)) [y0, y1] = plot.log ? [1e-3, 1] : [0, 1];
  if (y0 === y1) [y0, y1] = [y0 - 1, y1 + 1];
  let yTicks;
  let Y;
  if (plot.log) {
    const [e0, e1] = [Math.floor(Math.log10(y0)), Math.ceil(Math.log10(y1))];
    [y0, y1] = [10 ** e0, 10 ** Math.max(e1, e0 + 1)];
    const every = Math.max(1, Math.ceil((e1 - e0 + 1) * 12 / area.h));
    yTicks = [];
    for (let e = e0; e <= Math.max(e1, e0 + 1); e++) if (e % every === 0) yTicks.push(10 ** e);
    Y = (v) => area.y + area.h * (1 - (Math.log10(v) - Math.log10(y0)) / (Math.log10(y1) - Math.log10(y0)));
  } else {
    const pad = (y1 - y0) * 0.05;
    [y0, y1] = [y0 - pad, y1 + pad];
    yTicks = linearTicks(y0, y1, area.h * 0.9);
    Y = (v) => area.y + area.h * (1 - (v - y0) / (y1 - y0));
  }
  const [x0, x1] = xRange[1] > xRange[0] ? xRange : [xRange[0] || 0, (xRange[0] || 0) + 1];
  const X = (v) => area.x + area.w * ((v - x0) / (x1 - x0));
  const xTicks = linearTicks(x0, x1, area.w / 2);
  const xLabels = tickLabels(xTicks);
  const yLabels = plot.log ? yTicks.map(tickLabel) : tickLabels(yTicks);
  out.push(`<rect x="${n2(area.x)}" y="${n2(area.y)}" width="${n2(area.w)}" height="${n2(area.h)}" fill="none" stroke="#444" stroke-width="0.6"/>`);
  xTicks.forEach((v, k) => {
    const x = X(v);
    out.push(`<line x1="${n2(x)}" y1="${n2(area.y)}" x2="${n2(x)}" y2="${n2(area.y + area.h)}" stroke="#e4e7ec" stroke-width="0.4"/>`);
    out.push(`<text class="tick x" x="${n2(x)}" y="${n2(area.y + area.h + FONT_PT + 2)}" text-anchor="middle">${esc(xLabels[k])}</text>`);
  });
  yTicks.forEach((v, k) => {
    const y = Y(v);
    out.push(`<line x1="${n2(area.x)}" y1="${n2(y)}" x2="${n2(area.x + area.w)}" y2="${n2(y)}" stroke="#e4e7ec" stroke-width="0.4"/>`);
    out.push(`<text class="tick y" x="${n2(area.x - 3)}" y="${n2(y + FONT_PT / 3)}" text-anchor="end">${esc(yLabels[k])}</text>`);
  });
  out.push(`<text class="axis-label x" x="${n2(area.x + area.w / 2)}" y="${n2(area.y + area.h + 2 * FONT_PT + 5)}" text-anchor="middle">${esc(plot.xLabel)}</text>`);
  out.push(`<text class="axis-label y" transform="translate(${n2(box.x + FONT_PT)} ${n2(area.y + area.h / 2)}) rotate(-90)" text-anchor="middle">${esc(plot.yLabel)}</text>`);
  // The series at full resolution, clipped to the axes, broken where a value is missing.
  const clip = `clip-${Math.random().toString(36).slice(2, 10)}`;
  out.push(`<clipPath id="${clip}"><rect x="${n2(area.x)}" y="${n2(area.y)}" width="${n2(area.w)}" height="${n2(area.h)}"/></clipPath>`);
  out.push(`<g clip-path="url(#${clip})" fill="none" stroke-linejoin="round">`);
  for (const s of series) {
    const d = [];
    let pen = false;
    for (let i = 0; i < t.length; i++) {
      const v = s.values[i];
      if (v === null || !Number.isFinite(v) || (plot.log && !(v > 0))) { pen = false; continue; }
      d.push(`${pen ? 'L' : 'M'}${n2(X(t[i]))} ${n2(Y(v))}`);
      pen = true;
    }
    const dash = s.dash ? ` stroke-dasharray="${s.dash.map((v) => v / 2).join(' ')}"` : '';
    out.push(`<path class="series" data-label="${esc(s.label)}" d="${d.join('')}" stroke="${esc(s.stroke)}" stroke-width="${n2((s.width || 1.3) * 0.6)}"${dash}/>`);
  }
  out.push('</g></g>');
  return out.join('\n');
}

// The scene as drawn (region, leader path, trails, robots) fitted into box, its time stamp in the
// corner and a legend underneath.
export function scenePanel(scene, box, legendItems = []) {
  const rows = legend(legendItems, box.x, 0, box.w).rows;
  const legendH = legendHeight(rows) + (rows ? 3 : 0);
  const w = box.w;
  const h = box.h - legendH;
  // Drawn SCENE_ZOOM times larger than the box and scaled down into it: the scene's pixel sizes
  // (robots, lines, 11 px labels) come out in proportion to the figure's 8 pt text.
  const [vw, vh] = [w * SCENE_ZOOM, h * SCENE_ZOOM];
  const saved = { width: scene.width, height: scene.height, view: { ...scene.view } };
  const svg = new SvgContext(vw, vh);
  try {
    scene.width = vw;
    scene.height = vh;
    scene.fit();
    scene.drawInto(svg);
  } finally {
    Object.assign(scene, { width: saved.width, height: saved.height, view: saved.view });
    scene.requestDraw();
  }
  const frame = scene.currentFrame();
  const out = [`<g class="panel scene">`, `<svg x="${n2(box.x)}" y="${n2(box.y)}" width="${n2(w)}" height="${n2(h)}" viewBox="0 0 ${n2(vw)} ${n2(vh)}" overflow="hidden">`,
    ...svg.out, '</svg>',
    `<rect x="${n2(box.x)}" y="${n2(box.y)}" width="${n2(w)}" height="${n2(h)}" fill="none" stroke="#444" stroke-width="0.6"/>`];
  if (frame) out.push(`<text class="time-stamp" x="${n2(box.x + w - 4)}" y="${n2(box.y + FONT_PT + 3)}" text-anchor="end">t = ${frame.t.toFixed(2)} s</text>`);
  // The legend under the scene (its rows counted above to size the scene).
  out.push(...legend(legendItems, box.x, box.y + h + 3 + LEGEND_PT, box.w).out);
  out.push('</g>');
  return out.join('\n');
}

// What the scene's legend says, for a figure: the leader, the followers, the region's boundaries.
export function sceneLegend(scene) {
  const items = [{ label: 'leader', stroke: LEADER_COLOR }];
  if (scene.robotCount > 1) items.push({ label: `${scene.robotCount - 1} followers`, stroke: '#1f77b4' });
  if (scene.leaderPath) items.push({ label: 'reference q₀ʳ(t)', stroke: 'rgba(214,39,40,.5)' });
  if (scene.region) items.push({ label: 'inner', stroke: '#344054' }, { label: 'outer boundary', stroke: '#344054', dash: true });
  return items;
}

// The panels in a figure of widthIn × heightIn inches. layout 'fig6': the first panel (the scene)
// across the top, the others side by side under it; 'stack': all stacked. Panels are lettered (a), (b)….
// panels: [{kind: 'scene', scene} | {kind: 'plot', plot}]. Returns the SVG text.
export function composeFigure(panels, { widthIn, heightIn, layout = 'stack' }) {
  const W = widthIn * 72;
  const H = heightIn * 72;
  const boxes = [];
  const gap = 6;
  if (layout === 'fig6' && panels.length > 1) {
    const topH = H * 0.52;
    boxes.push({ x: 0, y: 0, w: W, h: topH - gap });
    const rest = panels.length - 1;
    const each = (W - gap * (rest - 1)) / rest;
    for (let k = 0; k < rest; k++) boxes.push({ x: k * (each + gap), y: topH, w: each, h: H - topH });
  } else {
    const each = (H - gap * (panels.length - 1)) / panels.length;
    panels.forEach((p, k) => boxes.push({ x: 0, y: k * (each + gap), w: W, h: each }));
  }
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" width="${widthIn}in" height="${heightIn}in" viewBox="0 0 ${n2(W)} ${n2(H)}" font-family="${FONT_FAMILY}" font-size="${FONT_PT}" fill="#111">`,
    `<rect width="${n2(W)}" height="${n2(H)}" fill="#fff"/>`];
  panels.forEach((p, k) => {
    const box = boxes[k];
    const inner = panels.length > 1 ? { x: box.x + 12, y: box.y, w: box.w - 12, h: box.h } : box;
    out.push(p.kind === 'scene' ? scenePanel(p.scene, inner, sceneLegend(p.scene)) : plotPanel(p.plot, inner));
    if (panels.length > 1) out.push(`<text class="panel-letter" x="${n2(box.x)}" y="${n2(box.y + FONT_PT + 1)}" font-weight="bold">(${String.fromCharCode(97 + k)})</text>`);
  });
  out.push('</svg>');
  return `${out.join('\n')}\n`;
}

// The SVG rasterised at dpi: (widthIn·dpi) × (heightIn·dpi) pixels, with pHYs saying dpi.
export async function figurePng(svgText, { widthIn, heightIn, dpi = DEFAULT_DPI }) {
  const width = Math.round(widthIn * dpi);
  const height = Math.round(heightIn * dpi);
  const url = URL.createObjectURL(new Blob([svgText], { type: 'image/svg+xml' }));
  try {
    const image = new Image(width, height);
    image.src = url;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = width;
    canvas.height = height;
    canvas.getContext('2d').drawImage(image, 0, 0, width, height);
    const blob = await new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
    return changeDpiBlob(blob, dpi);
  } finally {
    URL.revokeObjectURL(url);
  }
}
