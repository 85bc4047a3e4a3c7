// The scene out of the page: PNG (the canvas as drawn), SVG (the same drawing replayed into a
// small SVG-writing stand-in for the canvas 2D context, so papers get vector figures) and a WebM
// clip of the animation (the browser's MediaRecorder on the canvas: no server involved).

import { download } from './plot-export.js';

const esc = (text) => String(text).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
const num = (v) => (Math.round(v * 100) / 100).toString();

// A path being written: what Path2D is for the canvas.
export class SvgPath {
  constructor() { this.d = []; }
  moveTo(x, y) { this.d.push(`M${num(x)} ${num(y)}`); }
  lineTo(x, y) { this.d.push(`L${num(x)} ${num(y)}`); }
  closePath() { this.d.push('Z'); }
  arc(x, y, r, a0, a1) {
    if (a1 - a0 >= 2 * Math.PI - 1e-9) {
      this.d.push(`M${num(x + r)} ${num(y)}A${num(r)} ${num(r)} 0 1 0 ${num(x - r)} ${num(y)}A${num(r)} ${num(r)} 0 1 0 ${num(x + r)} ${num(y)}`);
    } else {
      const [sx, sy, ex, ey] = [x + r * Math.cos(a0), y + r * Math.sin(a0), x + r * Math.cos(a1), y + r * Math.sin(a1)];
      this.d.push(`M${num(sx)} ${num(sy)}A${num(r)} ${num(r)} 0 ${a1 - a0 > Math.PI ? 1 : 0} 1 ${num(ex)} ${num(ey)}`);
    }
  }
  toString() { return this.d.join(''); }
}

// The part of CanvasRenderingContext2D the scene uses, writing SVG elements.
export class SvgContext {
  constructor(width, height) {
    this.width = width;
    this.height = height;
    this.out = [];
    this.stack = [];
    Object.assign(this, { fillStyle: '#000', strokeStyle: '#000', lineWidth: 1, globalAlpha: 1, font: '11px sans-serif', textAlign: 'left', textBaseline: 'alphabetic', lineCap: 'butt', lineJoin: 'miter' });
    this.dash = [];
    this.path = new SvgPath();
  }
  setTransform() {}
  newPath() { return new SvgPath(); }
  save() { this.stack.push({ fillStyle: this.fillStyle, strokeStyle: this.strokeStyle, lineWidth: this.lineWidth, globalAlpha: this.globalAlpha, font: this.font, textAlign: this.textAlign, textBaseline: this.textBaseline, dash: this.dash, lineCap: this.lineCap, lineJoin: this.lineJoin }); }
  restore() { Object.assign(this, this.stack.pop() || {}); }
  setLineDash(dash) { this.dash = [...dash]; }
  beginPath() { this.path = new SvgPath(); }
  moveTo(x, y) { this.path.moveTo(x, y); }
  lineTo(x, y) { this.path.lineTo(x, y); }
  closePath() { this.path.closePath(); }
  arc(...args) { this.path.arc(...args); }
  strokeAttrs() {
    const dash = this.dash.length ? ` stroke-dasharray="${this.dash.join(' ')}"` : '';
    return `fill="none" stroke="${esc(this.strokeStyle)}" stroke-width="${num(this.lineWidth)}" stroke-linecap="${this.lineCap}" stroke-linejoin="${this.lineJoin}"${dash}${this.alpha()}`;
  }
  alpha() { return this.globalAlpha < 1 ? ` opacity="${num(this.globalAlpha)}"` : ''; }
  stroke(path = this.path) {
    const d = String(path);
    if (d) this.out.push(`<path d="${d}" ${this.strokeAttrs()}/>`);
  }
  fill(path = this.path) {
    const d = String(path);
    if (d) this.out.push(`<path d="${d}" fill="${esc(this.fillStyle)}"${this.alpha()}/>`);
  }
  fillRect(x, y, w, h) { this.out.push(`<rect x="${num(x)}" y="${num(y)}" width="${num(w)}" height="${num(h)}" fill="${esc(this.fillStyle)}"${this.alpha()}/>`); }
  strokeRect(x, y, w, h) { this.out.push(`<rect x="${num(x)}" y="${num(y)}" width="${num(w)}" height="${num(h)}" ${this.strokeAttrs()}/>`); }
  textAttrs() {
    const anchor = { left: 'start', start: 'start', center: 'middle', right: 'end', end: 'end' }[this.textAlign] || 'start';
    const baseline = { top: 'hanging', middle: 'middle', bottom: 'text-after-edge', alphabetic: 'auto' }[this.textBaseline] || 'auto';
    const m = /(bold )?(\d+(?:\.\d+)?)px (.*)/.exec(this.font) || [];
    return `font-size="${m[2] || 11}" font-family="${esc(m[3] || 'sans-serif')}"${m[1] ? ' font-weight="bold"' : ''} text-anchor="${anchor}" dominant-baseline="${baseline}"`;
  }
  fillText(text, x, y) { this.out.push(`<text x="${num(x)}" y="${num(y)}" ${this.textAttrs()} fill="${esc(this.fillStyle)}"${this.alpha()}>${esc(text)}</text>`); }
  strokeText(text, x, y) { this.out.push(`<text x="${num(x)}" y="${num(y)}" ${this.textAttrs()} fill="none" stroke="${esc(this.strokeStyle)}" stroke-width="${num(this.lineWidth)}">${esc(text)}</text>`); }
  measureText(text) { return { width: 6.5 * String(text).length }; }
  svg() {
    return `<svg xmlns="http://www.w3.org/2000/svg" width="${num(this.width)}" height="${num(this.height)}" viewBox="0 0 ${num(this.width)} ${num(this.height)}">\n${this.out.join('\n')}\n</svg>\n`;
  }
}

export function sceneSvg(scene) {
  const svg = new SvgContext(scene.width, scene.height);
  scene.drawInto(svg);
  return new Blob([svg.svg()], { type: 'image/svg+xml' });
}

export function scenePng(scene) {
  scene.draw();
  return new Promise((resolve) => scene.canvas.toBlob(resolve, 'image/png'));
}

// Start/stop a WebM recording of the canvas; stop resolves with the clip.
export class SceneRecorder {
  constructor(scene) {
    this.scene = scene;
    this.recorder = null;
    this.chunks = [];
  }

  get recording() { return Boolean(this.recorder); }

  start(fps = 30) {
    const types = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'];
    const mimeType = types.find((t) => window.MediaRecorder?.isTypeSupported?.(t));
    if (!mimeType) throw new Error('this browser cannot record WebM (no MediaRecorder for video/webm)');
    const stream = this.scene.canvas.captureStream(fps);
    this.chunks = [];
    this.recorder = new MediaRecorder(stream, { mimeType, videoBitsPerSecond: 6_000_000 });
    this.recorder.addEventListener('dataavailable', (e) => { if (e.data.size) this.chunks.push(e.data); });
    this.recorder.start(250);
    // A paused scene draws nothing new: redraw now and then so the clip has frames.
    this.keepAlive = setInterval(() => this.scene.requestDraw(), 1000 / fps);
  }

  stop() {
    const recorder = this.recorder;
    clearInterval(this.keepAlive);
    this.recorder = null;
    if (!recorder) return Promise.resolve(null);
    return new Promise((resolve) => {
      recorder.addEventListener('stop', () => resolve(new Blob(this.chunks, { type: 'video/webm' })), { once: true });
      recorder.stop();
      recorder.stream.getTracks().forEach((t) => t.stop());
    });
  }
}

export { download };
