// Exports of a uPlot plot: PNG (its canvas with a title and the series names), SVG (the same
// plot drawn as vector paths from the data and uPlot's own scales and ticks, for papers) and
// CSV (the plotted columns, the time first). Nothing leaves the page: the file is a download.

export function download(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

import { asciiName } from './plot-csv.js';

const esc = (text) => String(text).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
const shownSeries = (u) => u.series.map((s, k) => [s, k]).slice(1).filter(([s]) => s.show !== false);
const strokeOf = (s) => (typeof s.stroke === 'function' ? s._stroke || '#000' : s.stroke || '#000');

// The plotted columns as the page holds them, headed by their labels in ASCII.
export function plotCsv(u) {
  const cols = shownSeries(u);
  const head = ['t', ...cols.map(([s]) => asciiName(s.label))];
  const lines = [head.join(',')];
  const t = u.data[0];
  for (let i = 0; i < t.length; i++) {
    lines.push([t[i], ...cols.map(([, k]) => (u.data[k][i] ?? ''))].join(','));
  }
  return new Blob([`${lines.join('\n')}\n`], { type: 'text/csv' });
}

export async function plotPng(u, title) {
  const ratio = u.ctx.canvas.width / u.width;
  const head = 22 * ratio;
  const canvas = document.createElement('canvas');
  canvas.width = u.ctx.canvas.width;
  canvas.height = u.ctx.canvas.height + 2 * head;
  const g = canvas.getContext('2d');
  g.fillStyle = '#fff';
  g.fillRect(0, 0, canvas.width, canvas.height);
  g.fillStyle = '#1d2430';
  g.font = `${12 * ratio}px "DejaVu Sans", sans-serif`;
  g.textBaseline = 'middle';
  g.fillText(title, 8 * ratio, head / 2);
  g.drawImage(u.ctx.canvas, 0, head);
  let x = 8 * ratio;
  for (const [s] of shownSeries(u)) {
    g.strokeStyle = strokeOf(s);
    g.lineWidth = 2 * ratio;
    g.beginPath();
    g.moveTo(x, canvas.height - head / 2);
    g.lineTo(x + 16 * ratio, canvas.height - head / 2);
    g.stroke();
    g.fillText(s.label, x + 20 * ratio, canvas.height - head / 2);
    x += (28 + g.measureText(s.label).width / ratio) * ratio;
  }
  return new Promise((resolve) => canvas.toBlob(resolve, 'image/png'));
}

export function plotSvg(u, title) {
  const W = u.width;
  const H = u.height + 44;
  const ratio = u.ctx.canvas.width / u.width;
  const box = { left: u.bbox.left / ratio, top: u.bbox.top / ratio, width: u.bbox.width / ratio, height: u.bbox.height / ratio };
  const oy = 22; // title strip
  const X = (v) => box.left + u.valToPos(v, 'x');
  const Y = (v, scale) => oy + box.top + u.valToPos(v, scale);
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="DejaVu Sans, sans-serif" font-size="11">`,
    `<rect width="${W}" height="${H}" fill="#fff"/>`, `<text x="8" y="15" font-size="12">${esc(title)}</text>`,
    `<rect x="${box.left}" y="${oy + box.top}" width="${box.width}" height="${box.height}" fill="none" stroke="#d0d5dd"/>`];
  // Ticks and labels where uPlot put them.
  u.axes.forEach((axis, k) => {
    const splits = axis._splits || [];
    const values = axis._values || [];
    const scale = axis.scale || (k === 0 ? 'x' : 'y');
    splits.forEach((v, i) => {
      const label = values[i];
      if (k === 0) {
        const x = X(v);
        if (x < box.left - 0.5 || x > box.left + box.width + 0.5) return;
        out.push(`<line x1="${x}" y1="${oy + box.top}" x2="${x}" y2="${oy + box.top + box.height}" stroke="#eef0f3"/>`);
        if (label !== null && label !== undefined) out.push(`<text x="${x}" y="${oy + box.top + box.height + 13}" text-anchor="middle">${esc(label)}</text>`);
      } else {
        const y = Y(v, scale);
        if (y < oy + box.top - 0.5 || y > oy + box.top + box.height + 0.5) return;
        out.push(`<line x1="${box.left}" y1="${y}" x2="${box.left + box.width}" y2="${y}" stroke="#eef0f3"/>`);
        if (label !== null && label !== undefined) out.push(`<text x="${box.left - 4}" y="${y + 4}" text-anchor="end">${esc(label)}</text>`);
      }
    });
    if (axis.label) {
      out.push(k === 0
        ? `<text x="${box.left + box.width / 2}" y="${oy + box.top + box.height + 27}" text-anchor="middle">${esc(axis.label)}</text>`
        : `<text transform="translate(12 ${oy + box.top + box.height / 2}) rotate(-90)" text-anchor="middle">${esc(axis.label)}</text>`);
    }
  });
  // One path per series, broken at gaps, clipped to the plot area.
  out.push(`<clipPath id="area"><rect x="${box.left}" y="${oy + box.top}" width="${box.width}" height="${box.height}"/></clipPath><g clip-path="url(#area)" fill="none">`);
  for (const [s, k] of shownSeries(u)) {
    const d = [];
    let pen = false;
    const t = u.data[0];
    for (let i = 0; i < t.length; i++) {
      const v = u.data[k][i];
      if (v === null || v === undefined || !Number.isFinite(v)) { pen = s.spanGaps ? pen : false; continue; }
      d.push(`${pen ? 'L' : 'M'}${X(t[i]).toFixed(2)} ${Y(v, s.scale || 'y').toFixed(2)}`);
      pen = true;
    }
    const dash = Array.isArray(s.dash) ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    out.push(`<path d="${d.join('')}" stroke="${esc(strokeOf(s))}" stroke-width="${s.width || 1}"${dash}><title>${esc(s.label)}</title></path>`);
  }
  out.push('</g>');
  let x = 8;
  for (const [s] of shownSeries(u)) {
    out.push(`<line x1="${x}" y1="${H - 8}" x2="${x + 16}" y2="${H - 8}" stroke="${esc(strokeOf(s))}" stroke-width="2"/><text x="${x + 20}" y="${H - 4}">${esc(s.label)}</text>`);
    x += 28 + 6.5 * String(s.label).length;
  }
  out.push('</svg>');
  return new Blob([out.join('\n')], { type: 'image/svg+xml' });
}
