// Figures for a paper: a plot and the scene as SVG (real <text> in a font family, vector paths,
// axis labels with units, a legend, the scene's time stamp) and PNG at a journal's column width
// and the chosen DPI, read back with parsers independent of the page (@xmldom/xmldom, fast-png);
// the figure dialog composes the scene, ‖e‖ and the torques in the paper's Fig. 6 layout.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { withServerAndBrowser, openPage, screenshot, until, api, loadPreset, repo } from './harness.mjs';

const require = createRequire(path.join(repo, 'web', 'package.json'));
const { DOMParser } = require('@xmldom/xmldom');
const { decode: decodePng } = await import(path.join(repo, 'web', 'node_modules', 'fast-png', 'lib', 'index.js'));

const env = withServerAndBrowser();

async function replayOf(viewport) {
  const { id } = await api(env.server.url, 'POST', '/api/runs', { scenario: loadPreset('paper-fig6'), mode: 'batch' });
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${id}`)).status === 'completed', 'the Fig. 6 run', 60_000);
  const opened = await openPage(env.browser, `${env.server.url}#run=${id}`, viewport);
  await until(() => opened.page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.data?.frames.length === 4701), 'the replay', 30_000);
  return { ...opened, id };
}

async function downloaded(page, click) {
  const [download] = await Promise.all([page.waitForEvent('download'), click()]);
  return { name: download.suggestedFilename(), bytes: fs.readFileSync(await download.path()) };
}

const texts = (doc) => [...doc.getElementsByTagName('text')].map((t) => t.textContent);
const byClass = (doc, name, cls) => [...doc.getElementsByTagName(name)].filter((e) => (e.getAttribute('class') || '').split(' ').includes(cls));

for (const viewport of [{ width: 1280, height: 720 }, { width: 1920, height: 1080 }]) {
  test(`a plot exports as a paper figure: SVG with text, size and the data's range, PNG at 300 dpi (${viewport.width}x${viewport.height})`, async () => {
    const { page, context, consoleErrors } = await replayOf(viewport);
    await page.click('#pause');
    const svg = await downloaded(page, () => page.click('.plot-export[data-plot=error] button[data-format=svg]'));
    const doc = new DOMParser().parseFromString(svg.bytes.toString('utf8'), 'image/svg+xml');
    const root = doc.documentElement;
    assert.equal(root.tagName, 'svg');
    // Double column by default: 7.16 in wide, the plot's aspect 0.62.
    assert.equal(root.getAttribute('width'), '7.16in');
    assert.equal(root.getAttribute('height'), '4.44in');
    assert.match(root.getAttribute('font-family'), /DejaVu Sans/);
    const all = texts(doc);
    assert.ok(all.includes('t [s]') && all.includes('‖e‖'), `axis labels with units: ${all.slice(0, 12)}`);
    assert.ok(all.includes('‖e‖ = Σ‖eᵢ‖') && all.includes('‖e₄‖'), 'the legend names the series');
    // The time axis covers the run (0 … 470 s), labelled from 0 to at least 450.
    const xTicks = byClass(doc, 'text', 'x').filter((t) => (t.getAttribute('class') || '').includes('tick')).map((t) => Number(t.textContent));
    const step = xTicks[1] - xTicks[0];
    assert.equal(xTicks[0], 0);
    assert.ok(xTicks.at(-1) <= 470 && xTicks.at(-1) + step > 470, `time ticks ${xTicks} cover 0 … 470 s`);
    // The y ticks span the data: ‖e‖ starts at the stored run's initial total and ends near 0.
    const yTicks = byClass(doc, 'text', 'y').filter((t) => (t.getAttribute('class') || '').includes('tick')).map((t) => Number(t.textContent));
    const total0 = await page.evaluate(() => window.guk.state.data.total[0]);
    assert.ok(yTicks.length >= 3 && yTicks[0] <= 0 + 1e-9 && yTicks.at(-1) >= total0 * 0.75 && yTicks.at(-1) <= total0 * 1.3, `y ticks ${yTicks} for ‖e‖(0) = ${total0}`);
    // Every frame is in the path (full resolution): 4701 points per series.
    const paths = byClass(doc, 'path', 'series');
    assert.equal(paths.length, 5, 'the total and four followers');
    for (const p of paths) assert.equal((p.getAttribute('d').match(/[ML]/g) || []).length, 4701, p.getAttribute('data-label'));
    // …from the left edge of the axes (t = 0) to the right one (t = 470 s).
    const frame = [...doc.getElementsByTagName('rect')].find((r) => r.getAttribute('stroke') === '#444');
    const [left, width] = ['x', 'width'].map((k) => Number(frame.getAttribute(k)));
    const xs = paths[0].getAttribute('d').split(/[ML]/).filter(Boolean).map((p) => Number(p.split(' ')[0]));
    assert.ok(Math.abs(xs[0] - left) < 0.01 && Math.abs(xs.at(-1) - (left + width)) < 0.01, `the path spans ${xs[0]} … ${xs.at(-1)} of ${left} … ${left + width}`);

    const png = await downloaded(page, () => page.click('.plot-export[data-plot=error] button[data-format=png]'));
    const image = decodePng(png.bytes);
    fs.mkdirSync(path.join(repo, 'build', 'screenshots'), { recursive: true });
    fs.writeFileSync(path.join(repo, 'build', 'screenshots', `figure-error-plot-${viewport.width}.png`), png.bytes);
    assert.equal(image.width, Math.round(7.16 * 300));
    assert.equal(image.height, Math.round(4.44 * 300));
    assert.equal(image.resolution.unit, 1, 'pixels per metre');
    assert.ok(Math.abs(image.resolution.x * 0.0254 - 300) < 0.5 && Math.abs(image.resolution.y * 0.0254 - 300) < 0.5, `pHYs ${JSON.stringify(image.resolution)}`);
    assert.deepEqual(consoleErrors, []);
    await context.close();
  });
}

test('the figure dialog composes the scene, ‖e‖ and the torques (Fig. 6 layout) at a chosen size and DPI', async () => {
  const { page, context, consoleErrors } = await replayOf({ width: 1920, height: 1080 });
  await page.$eval('#scrubber', (s) => { s.value = '1260'; s.dispatchEvent(new Event('input')); });
  await page.click('#figure-open');
  await page.waitForSelector('#figure-dialog[open]');
  await screenshot(page, 'figure-dialog-1920x1080');
  await page.selectOption('#figure-width', 'single');
  await page.fill('#figure-height', '3');
  await page.fill('#figure-dpi', '600');
  const svg = await downloaded(page, () => page.click('#figure-svg'));
  const doc = new DOMParser().parseFromString(svg.bytes.toString('utf8'), 'image/svg+xml');
  assert.equal(doc.documentElement.getAttribute('width'), '3.5in');
  assert.equal(doc.documentElement.getAttribute('height'), '3in');
  const panels = [...doc.getElementsByTagName('g')].filter((g) => (g.getAttribute('class') || '').startsWith('panel'));
  assert.deepEqual(panels.map((g) => g.getAttribute('class')), ['panel scene', 'panel plot', 'panel plot']);
  const all = texts(doc);
  assert.ok(all.includes('t = 126.00 s'), 'the scene\'s time stamp');
  assert.ok(all.includes('(a)') && all.includes('(b)') && all.includes('(c)'), 'panel letters');
  assert.ok(all.includes('Uᶜᵉ [N·m]') && all.includes('right wheel'), 'the torque panel\'s unit and legend');
  assert.ok(all.includes('x [m]') && all.includes('y [m]'), 'the scene\'s axis labels');
  assert.ok(all.includes('inner') && all.includes('outer boundary'), 'the scene\'s legend');
  const png = await downloaded(page, () => page.click('#figure-png'));
  const image = decodePng(png.bytes);
  assert.deepEqual([image.width, image.height], [2100, 1800]);
  assert.ok(Math.abs(image.resolution.x * 0.0254 - 600) < 0.5, `pHYs ${JSON.stringify(image.resolution)}`);
  fs.mkdirSync(path.join(repo, 'build', 'screenshots'), { recursive: true });
  fs.writeFileSync(path.join(repo, 'build', 'screenshots', 'figure-fig6-layout.png'), png.bytes);
  await page.click('#figure-close');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
