// The sweep view (web/js/sweep-view.js): a grid and a Monte Carlo study built from the editor's
// scenario run to the end, the results table sorts, the 2-D grid's heat map has a legend and
// opens a run on click, the fraction inside the region is shown, and ‖e‖(t) of ticked points
// is compared at full size. The heat map starts on the settling time (a figure that varies over
// gains), results built from an editor text that has changed since say so, and a refused study
// says why where its status is. A server with a token takes a study from the view (every request
// goes through api.js).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withServerAndBrowser, startServer, openPage, screenshot, until, setEditorText, api } from './harness.mjs';

const env = withServerAndBrowser();

const SMALL = {
  version: 1, name: 'small',
  robots: { initial: [{ x: 0, y: 0 }, { x: 1, y: 1, vx: 0.5 }] },
  topology: { leader: [{ to: 1, weight: 1 }] },
  leader: { q: ['0.2*t', '0', '0'] },
  formation: { h: [['2*cos(t)', '2*sin(t)', 't']] },
  gains: { alpha: 2, beta: 1 },
  region: { enforce: true, outer: { x: [-10, 10], y: [-10, 10] }, inner: { x: [-9, 9], y: [-9, 9] } },
  // Long enough for every point of the 3 × 3 gain grid to settle (the slowest, α = 4, β = 0.5, at
  // about 55 s), so that the default figure has a value in every cell.
  sim: { t_end: 80, dt_out: 0.1 },
};

test('a sweep study from the editor: progress, table, heat map, compare, open a run', async (t) => {
  const { page, consoleErrors } = await openPage(env.browser, env.server.url);
  await setEditorText(page, JSON.stringify(SMALL, null, 1));
  await page.click('#sweep-open');
  assert.equal(await page.isVisible('#sweep-view'), true);

  await t.test('a 3 × 3 grid runs to the end with a heat map and its legend', async () => {
    await page.click('#sv-run');
    await until(async () => /9 of 9 finished/.test(await page.textContent('#sv-status')), 'the grid to finish', 60_000);
    assert.equal(await page.locator('#sv-table tbody tr').count(), 9);
    assert.equal(await page.isVisible('#sv-heat'), true);
    const coloured = await page.$eval('#sv-heat', (c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      for (let k = 0; k < d.length; k += 4 * 97) if (d[k + 3]) colours.add(`${d[k]},${d[k + 1]},${d[k + 2]}`);
      return colours.size;
    });
    assert.ok(coloured >= 4, `the cells differ in colour (${coloured} colours)`);
    assert.equal(await page.inputValue('#sv-figure'), 'settling_time');
    const legend = await page.textContent('#sv-legend');
    assert.match(legend, /settling_time/);
    // Every cell has a settling time, and they span more than a factor of 2 over the gains.
    const settling = await page.evaluate(() => window.guk.sweepView.summary.rows.map((r) => r.settling_time));
    assert.ok(settling.every((v) => typeof v === 'number'), `settled everywhere: ${settling}`);
    assert.ok(Math.max(...settling) > 2 * Math.min(...settling), `varies over the gains: ${settling}`);
    await screenshot(page, 'sweep-grid-settling');
    await page.selectOption('#sv-figure', 'max_e_norm_total');
    assert.match(await page.textContent('#sv-legend'), /max_e_norm_total/);
    assert.match(await page.textContent('#sv-inside'), /100\.0 % \(9 of 9\)/);
    await screenshot(page, 'sweep-grid');
  });

  await t.test('results say so once the editor text has changed since they were built', async () => {
    assert.equal(await page.isVisible('#sv-stale'), false);
    const edited = { ...SMALL, gains: { alpha: 3, beta: 3 } };
    await setEditorText(page, JSON.stringify(edited, null, 1));
    await until(() => page.isVisible('#sv-stale'), 'the stale note');
    assert.match(await page.textContent('#sv-stale'), /editor has changed/);
    await setEditorText(page, JSON.stringify(SMALL, null, 1)); // the very text they were built from
    await until(async () => !(await page.isVisible('#sv-stale')), 'the stale note to go');
  });

  await t.test('the table sorts by a column, both ways', async () => {
    const column = async () => page.$$eval('#sv-table tbody tr', (rows) => rows.map((r) => Number(r.children[6].textContent)));
    await page.click('#sv-table th:nth-child(7)');
    const up = await column();
    assert.deepEqual(up, [...up].sort((a, b) => a - b));
    await page.click('#sv-table th:nth-child(7)');
    const down = await column();
    assert.deepEqual(down, [...up].reverse());
  });

  await t.test('ticked points are compared at full size', async () => {
    await page.click('#sv-table tbody tr:nth-child(1) input');
    await page.click('#sv-table tbody tr:nth-child(2) input');
    await page.click('#sv-compare');
    await until(() => page.$('#sv-compare-plot .uplot'), 'the comparison plot');
    const width = await page.$eval('#sv-compare-plot .uplot', (el) => el.getBoundingClientRect().width);
    assert.ok(width > 600, `full size, not the sidebar (${width} px)`);
    assert.equal(await page.locator('#sv-compare-plot .u-legend .u-series').count(), 3, 't and two runs');
    await screenshot(page, 'sweep-compare');
  });

  await t.test('a click on a row opens its run', async () => {
    const run = Number(await page.$eval('#sv-table tbody tr:nth-child(3)', (r) => r.children[4].textContent));
    await page.click('#sv-table tbody tr:nth-child(3) td:nth-child(2)');
    assert.equal(await page.isVisible('#sweep-view'), false);
    await until(() => page.evaluate((id) => window.guk.state.run?.id === id, run), 'the run to open');
  });

  await t.test('a Monte Carlo study shows the fraction inside the region', async () => {
    await page.click('#sweep-open');
    await page.selectOption('#sv-kind', 'random');
    await page.fill('#sv-count', '6');
    await page.click('#sv-run');
    await until(async () => /6 of 6 finished/.test(await page.textContent('#sv-status')), 'the study to finish', 60_000);
    assert.match(await page.textContent('#sv-inside'), /inside the region: \d+\.\d % \(\d of 6\)/);
    assert.equal(await page.isVisible('#sv-heat'), false, 'no heat map without a 2-D grid');
    await screenshot(page, 'sweep-monte-carlo');
  });

  assert.deepEqual(consoleErrors, []);
});

test('a refused study says why in the view, with its path once', async () => {
  const { page, consoleErrors } = await openPage(env.browser, env.server.url);
  await setEditorText(page, JSON.stringify({ ...SMALL, sim: { t_end: -1 } }, null, 1));
  await page.click('#sweep-open');
  await page.click('#sv-run');
  await until(async () => /not started/.test(await page.textContent('#sv-status')), 'the refusal');
  const status = await page.textContent('#sv-status');
  assert.match(status, /^not started: \/scenario\/sim\/t_end: /);
  assert.equal(status.split('/scenario/sim/t_end').length, 2, `the path once: ${status}`);
  assert.equal(await page.$eval('#sv-status', (e) => e.classList.contains('sv-error')), true);
  // The only console error is the browser's note of the refused POST.
  assert.deepEqual(consoleErrors.filter((e) => !/status of 400/.test(e)), []);
});

const sweepId = async (page) => Number(/sweep #(\d+)/.exec(await page.textContent('#sv-status'))[1]);

test('with a token, a study is started from the sweep view and its runs appear', async () => {
  const token = 'sweep-view-token-7f3a';
  const server = await startServer({ env: { GUK_TOKEN: token, GUK_TOKEN_READS: 'true' } });
  try {
    const requests = [];
    const { page, context, consoleErrors } = await openPage(env.browser, server.url, undefined, async (p) => {
      p.on('dialog', (dialog) => dialog.accept(token)); // the page asks for the token once
      p.on('request', (r) => { if (new URL(r.url()).pathname.startsWith('/api/sweeps')) requests.push(r); });
    });
    await setEditorText(page, JSON.stringify({ ...SMALL, sim: { t_end: 5, dt_out: 0.1 } }, null, 1));
    await page.click('#sweep-open');
    await page.click('#sv-run');
    await until(async () => /9 of 9 finished/.test(await page.textContent('#sv-status')), 'the grid to finish', 60_000);
    const id = await sweepId(page);
    const sweep = await api(server.url, 'GET', `/api/sweeps/${id}`, undefined, { token });
    const runs = sweep.runs.map((r) => r.id).sort((a, b) => a - b);
    assert.equal(runs.length, 9);
    const listed = await page.$$eval('#sv-table tbody tr', (rows) => rows.map((r) => Number(r.children[4].textContent)));
    assert.deepEqual(listed.sort((a, b) => a - b), runs, 'the table lists the study\'s runs');
    assert.ok(requests.length >= 2, 'the study was posted and its summary read');
    for (const r of requests) assert.equal(r.headers().authorization, `Bearer ${token}`, `${r.method()} ${r.url()} carries the token`);
    assert.deepEqual(consoleErrors.filter((e) => !/status of 401/.test(e)), []);
    assert.deepEqual(await page.$$eval('.error-banner', (b) => b.map((x) => x.textContent)), [], 'no error banner');
    await context.close();
  } finally {
    await server.stop();
  }
});
