// The sweep view (web/js/sweep-view.js): a grid and a Monte Carlo study built from the editor's
// scenario run to the end, the results table sorts, the 2-D grid's heat map has a legend and
// opens a run on click, the fraction inside the region is shown, and ‖e‖(t) of ticked points
// is compared at full size. The heat map starts on the settling time (a figure that varies over
// gains), results built from an editor text that has changed since say so, and a refused study
// says why where its status is. A server with a token takes a study from the view (every request
// goes through api.js), and a Monte Carlo study shows each point's draws in its table and in the
// legends that compare its runs.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withServerAndBrowser, startServer, openPage, screenshot, until, setEditorText, loadPreset, api } from './harness.mjs';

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

// paper-fig6 (4 followers) cut short: a Monte Carlo study of its initial positions.
const FIG6_SHORT = { ...loadPreset('paper-fig6'), sim: { ...loadPreset('paper-fig6').sim, t_end: 20 } };
const sweepId = async (page) => Number(/sweep #(\d+)/.exec(await page.textContent('#sv-status'))[1]);
// Every number in a text ("(0.123, -0.457) (0.91, 0.2)" → [0.123, -0.457, 0.91, 0.2]).
const numbers = (text) => (text.match(/-?\d+(?:\.\d+)?(?:e[+-]?\d+)?/g) || []).map(Number);
// A point's draws as the table shows them: 3 significant digits.
const shown = (draws) => draws.flat().map((v) => Number(v.toPrecision(3)));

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

test('a Monte Carlo study shows each point\'s draws in its table and labels each compared run with its own', async (t) => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await setEditorText(page, JSON.stringify(FIG6_SHORT, null, 1));
  await page.click('#sweep-open');
  await page.selectOption('#sv-kind', 'random');
  await page.fill('#sv-count', '4');
  await page.click('#sv-run');
  await until(async () => /4 of 4 finished/.test(await page.textContent('#sv-status')), 'the study to finish', 60_000);
  const summary = await api(env.server.url, 'GET', `/api/sweeps/${await sweepId(page)}/summary?format=json`);
  assert.deepEqual(summary.parameters, ['initial.position']);
  const draws = new Map(summary.rows.map((r) => [r.run, r.params['initial.position']]));
  for (const d of draws.values()) assert.equal(d.length, 4, 'one [dx, dy] per follower');

  await t.test('the table shows every follower\'s drawn displacement of each point', async () => {
    const cells = await page.$$eval('#sv-table tbody tr', (rows) => rows.map((r) => ({
      run: Number(r.children[3].textContent), text: r.children[2].textContent, title: r.children[2].title })));
    assert.equal(cells.length, 4);
    for (const cell of cells) {
      assert.deepEqual(numbers(cell.text), shown(draws.get(cell.run)), `run #${cell.run}: ${cell.text}`);
      assert.deepEqual(numbers(cell.title), draws.get(cell.run).flat(), `run #${cell.run}'s title: every digit`);
    }
    await page.setViewportSize({ width: 1280, height: 720 });
    await screenshot(page, 'sweep-monte-carlo-1280');
    await page.setViewportSize({ width: 1920, height: 1080 });
    await screenshot(page, 'sweep-monte-carlo-1920');
    await page.setViewportSize({ width: 1440, height: 900 });
  });

  await t.test('the view\'s comparison labels each run with its own draws', async () => {
    await page.click('#sv-table tbody tr:nth-child(1) input');
    await page.click('#sv-table tbody tr:nth-child(2) input');
    await page.click('#sv-compare');
    await until(() => page.$('#sv-compare-plot .uplot'), 'the comparison plot');
    const labels = await page.$$eval('#sv-compare-plot .u-legend .u-series th', (th) => th.slice(1).map((x) => x.textContent));
    assert.equal(labels.length, 2);
    for (const label of labels) {
      const run = Number(/#(\d+)/.exec(label)[1]);
      assert.deepEqual(numbers(label.slice(label.indexOf('Δp'))), shown(draws.get(run)), `the label of run #${run}: ${label}`);
    }
    await screenshot(page, 'sweep-monte-carlo-compare');
  });

  await t.test('the comparison in History labels each run with its own draws', async () => {
    await page.click('#sv-close');
    await page.click('.tab[data-tab=history]');
    const runs = [...draws.keys()];
    for (const run of runs.slice(0, 2)) {
      await page.waitForSelector(`tr[data-run-id="${run}"]`);
      await page.check(`tr[data-run-id="${run}"] input[type=checkbox]`);
    }
    await page.click('#history-compare');
    await until(async () => (await page.$$('#compare-plot .u-legend .u-series')).length === 2, 'the history comparison');
    const labels = await page.$$eval('#compare-plot .u-legend .u-series th', (th) => th.map((x) => x.textContent));
    for (const run of runs.slice(0, 2)) {
      const label = labels.find((l) => l.startsWith(`#${run} `));
      assert.ok(label, `run #${run} in ${labels}`);
      assert.match(label, /α=4 β=0\.5/);
      assert.deepEqual(numbers(label.slice(label.indexOf('Δp'))), shown(draws.get(run)), `the label of run #${run}: ${label}`);
    }
    await screenshot(page, 'history-compare-monte-carlo');
  });

  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a Monte Carlo sweep document in the editor runs as a Monte Carlo study', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const doc = { kind: 'sweep', name: 'mc-editor', scenario: FIG6_SHORT, random: { count: 3, seed: 5, 'initial.theta': { normal: [0, 0.1] } } };
  await setEditorText(page, JSON.stringify(doc, null, 1));
  await until(async () => (await page.textContent('#run-batch')) === 'Run sweep' && !(await page.isDisabled('#run-batch')), 'the sweep button');
  await page.click('#run-batch');
  await until(async () => (await page.$$('#compare-plot .u-legend .u-series')).length === 3, 'the comparison of its 3 runs', 60_000);
  const labels = await page.$$eval('#compare-plot .u-legend .u-series th', (th) => th.map((x) => x.textContent));
  assert.equal(labels.length, 3);
  assert.ok(labels.every((l) => /Δθ( -?\d[\d.e-]*){4}$/.test(l)), `each with its 4 drawn θ: ${labels}`);
  assert.equal(new Set(labels.map((l) => l.slice(l.indexOf('Δθ')))).size, 3, 'three different draws');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
