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

// The samples endpoint's CSV of a run: rows of (t, robot, …) keyed by "t|robot".
async function storedRows(id) {
  const text = await (await fetch(new URL(`/api/runs/${id}/samples?format=csv`, env.server.url))).text();
  const [head, ...lines] = text.trim().split('\n');
  const names = head.split(',');
  const rows = new Map();
  for (const line of lines) {
    const cells = line.split(',');
    const row = Object.fromEntries(names.map((n, k) => [n, Number(cells[k])]));
    rows.set(`${row.t}|${row.robot}`, row);
  }
  return rows;
}
const parseCsv = (bytes) => {
  const [head, ...lines] = bytes.toString('utf8').trim().split('\n');
  return { head: head.split(','), rows: lines.map((l) => l.split(',').map((c) => (c === '' ? null : Number(c)))) };
};

test('plot and comparison CSVs: every stored frame, ASCII columns named by run and robot', async () => {
  const { page, context, consoleErrors, id } = await replayOf({ width: 1280, height: 720 });
  await page.click('#pause');
  // The torques of robot 3 and 1: their four wheels, each stored frame.
  await page.selectOption('#torque-robot', '3');
  await page.fill('#torque-more', '1');
  await page.press('#torque-more', 'Enter');
  const uce = parseCsv((await downloaded(page, () => page.click('.plot-export[data-plot=uce] button[data-format=csv]'))).bytes);
  assert.deepEqual(uce.head, ['t', `run${id}_robot3_uce_r`, `run${id}_robot3_uce_l`, `run${id}_robot1_uce_r`, `run${id}_robot1_uce_l`]);
  assert.equal(uce.rows.length, 4701, 'every frame of 470 s at dt_out 0.1');
  const stored = await storedRows(id);
  for (const k of [0, 1, 1234, 4700]) {
    const [t, r3, l3, r1] = uce.rows[k];
    const s3 = stored.get(`${t}|3`);
    assert.ok(Math.abs(r3 - s3.uce_r) <= 1e-12 * Math.max(1, Math.abs(s3.uce_r)) && Math.abs(l3 - s3.uce_l) <= 1e-12 * Math.max(1, Math.abs(s3.uce_l)), `robot 3 at t = ${t}`);
    assert.ok(Math.abs(r1 - stored.get(`${t}|1`).uce_r) <= 1e-12 * Math.max(1, Math.abs(r1)), `robot 1 at t = ${t}`);
  }
  const error = parseCsv((await downloaded(page, () => page.click('.plot-export[data-plot=error] button[data-format=csv]'))).bytes);
  assert.deepEqual(error.head, ['t', `run${id}_e_norm`, ...[1, 2, 3, 4].map((i) => `run${id}_robot${i}_e_norm`)]);
  const distance = parseCsv((await downloaded(page, () => page.click('.plot-export[data-plot=distance] button[data-format=csv]'))).bytes);
  assert.deepEqual(distance.head, ['t', `run${id}_min_distance`]);
  assert.equal(distance.rows.length, 4701);

  // The comparison of this run and another: Σ‖eᵢ‖ of each at every stored frame (it plots 2500).
  const other = await api(env.server.url, 'POST', '/api/runs', { scenario: { ...loadPreset('paper-fig6'), gains: { alpha: 2, beta: 4, gamma1: 4, gamma2: 4 } }, mode: 'batch' });
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${other.id}`)).status === 'completed', 'the second run', 60_000);
  await page.click('.tab[data-tab=history]');
  await page.waitForSelector(`tr[data-run-id="${other.id}"]`);
  await page.check(`tr[data-run-id="${id}"] input[type=checkbox]`);
  await page.check(`tr[data-run-id="${other.id}"] input[type=checkbox]`);
  await page.click('#history-compare');
  await page.waitForSelector('#compare-plot .u-legend');
  const bytes = (await downloaded(page, () => page.click('.compare-head button[data-format=csv]'))).bytes;
  assert.ok(/^[\x20-\x7e\n]*$/.test(bytes.toString('latin1')), 'ASCII only');
  const compare = parseCsv(bytes);
  assert.deepEqual(compare.head.slice(0, 3), ['t', `run${id}_e_norm`, `run${id}_robot1_e_norm`]);
  assert.ok(compare.head.includes(`run${other.id}_e_norm`) && compare.head.includes(`run${other.id}_robot4_e_norm`), compare.head.join(','));
  assert.equal(compare.rows.length, 4701, 'full resolution, not thinned to the plotted points');
  const otherRows = await storedRows(other.id);
  const col = compare.head.indexOf(`run${other.id}_e_norm`);
  for (const k of [0, 17, 2222, 4700]) {
    const t = compare.rows[k][0];
    const sum = [1, 2, 3, 4].reduce((a, i) => a + otherRows.get(`${t}|${i}`).e_norm, 0);
    assert.ok(Math.abs(compare.rows[k][col] - sum) <= 1e-12 * Math.max(1, sum), `Σ‖eᵢ‖ of run ${other.id} at t = ${t}: ${compare.rows[k][col]} vs ${sum}`);
  }
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
