// The scene's metric grid: lines about 80 px apart at 1, 2 or 5 × 10^k m, labelled in metres.

export function drawGrid(scene, g) {
  const s = scene.view.scale;
  const target = 80 / s; // about 80 px between grid lines
  const p = 10 ** Math.floor(Math.log10(target));
  const step = [1, 2, 5, 10].map((k) => k * p).find((v) => v >= target);
  const [x0, y1] = scene.toWorld(0, 0);
  const [x1, y0] = scene.toWorld(scene.width, scene.height);
  g.lineWidth = 1;
  g.strokeStyle = '#eef0f3';
  g.fillStyle = '#98a2b3';
  g.font = '11px "DejaVu Sans", sans-serif';
  g.beginPath();
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
    const [sx] = scene.toScreen(x, 0);
    g.moveTo(Math.round(sx) + 0.5, 0);
    g.lineTo(Math.round(sx) + 0.5, scene.height);
  }
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
    const [, sy] = scene.toScreen(0, y);
    g.moveTo(0, Math.round(sy) + 0.5);
    g.lineTo(scene.width, Math.round(sy) + 0.5);
  }
  g.stroke();
  const label = (v) => (Math.abs(v) < 1e-9 ? '0' : +v.toPrecision(6)).toString();
  g.textAlign = 'center';
  g.textBaseline = 'bottom';
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
    const [sx] = scene.toScreen(x, 0);
    g.fillText(label(x), sx, scene.height - 2);
  }
  g.textAlign = 'left';
  g.textBaseline = 'middle';
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
    const [, sy] = scene.toScreen(0, y);
    if (sy > 46 && sy < scene.height - 16) g.fillText(label(y), 3, sy);
  }
  g.textAlign = 'right';
  g.textBaseline = 'bottom';
  g.fillText('x [m]', scene.width - 4, scene.height - 14);
  g.textAlign = 'left';
  g.textBaseline = 'top';
  g.fillText('y [m]', 3, 30);
}
