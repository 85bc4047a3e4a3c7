// Stored runs: a batch run from the page replays, runs are found in the history and reopened,
// two runs are overlaid in the comparison plot (Fig. 9), and the CSV downloads with its header.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { withServerAndBrowser, openPage, screenshot, until, api, loadPreset, CSV_HEADER } from './harness.mjs';

const env = withServerAndBrowser();

const scrubIndex = (page) => page.evaluate(() => Number(document.getElementById('scrubber').value));

test('stored runs replay, are compared and download as CSV', async (t) => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await page.selectOption('#preset-select', 'paper-fig6');
  await until(async () => !(await page.isDisabled('#run-batch')), 'the batch button');
  await page.click('#run-batch');
  const runId = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run id');

  await t.test('a batch run replays when it is done', async () => {
    await until(() => page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.data?.frames.length > 100), 'the replay', 60_000);
    const frames = await page.evaluate(() => window.guk.state.data.frames.length);
    assert.equal(frames, 4701, 'every frame of 470 s at dt_out 0.1');
    const i0 = await scrubIndex(page);
    await until(async () => (await scrubIndex(page)) > i0 + 5, 'the replay to advance');
    await screenshot(page, 'replay-playing');
  });

  await t.test('the scrubber moves the scene to a chosen time', async () => {
    await page.$eval('#scrubber', (s) => { s.value = '2000'; s.dispatchEvent(new Event('input')); });
    assert.match(await page.textContent('#scrub-time'), /^200\.0 \//);
    assert.match(await page.textContent('#hud-time'), /t = 200\.00 s/);
    await page.$eval('#scrubber', (s) => { s.value = '4700'; s.dispatchEvent(new Event('input')); });
    await screenshot(page, 'replay-end-fig6');
  });

  const second = await api(env.server.url, 'POST', '/api/runs', { scenario: { ...loadPreset('paper-fig6'), gains: { alpha: 2, beta: 4, gamma1: 4, gamma2: 4 } }, mode: 'batch' });
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${second.id}`)).status === 'completed', 'the second run', 60_000);

  await t.test('the history lists the runs and reopens one', async () => {
    await page.click('.tab[data-tab=history]');
    await page.waitForSelector(`tr[data-run-id="${second.id}"]`);
    const row = await page.textContent(`tr[data-run-id="${runId}"]`);
    assert.match(row, /paper-fig6/);
    assert.match(row, /completed/);
    await page.click(`tr[data-run-id="${second.id}"] .open-run`);
    await until(() => page.evaluate((id) => window.guk.state.run?.id === id && window.guk.state.mode === 'replay', second.id), 'the reopened run');
    // The sidebar tells the reopened run's diagnostics (α = 2, β = 4: α²/β = 1), not the editor's.
    await page.click('.tab[data-tab=scenario]');
    assert.equal(await page.textContent('#diagnostics h3'), `Diagnostics of run #${second.id}`);
    assert.match(await page.textContent('#diagnostics'), /α²\/β = 1 /);
    await screenshot(page, 'history-run-diagnostics');
    await page.click('.tab[data-tab=history]');
  });

  await t.test('two runs are overlaid in the comparison plot', async () => {
    await page.check(`tr[data-run-id="${runId}"] input[type=checkbox]`);
    await page.check(`tr[data-run-id="${second.id}"] input[type=checkbox]`);
    await page.click('#history-compare');
    await page.waitForSelector('#compare-plot .u-legend');
    const labels = await page.$$eval('#compare-plot .u-legend .u-series th', (th) => th.map((x) => x.textContent));
    assert.ok(labels.some((l) => l.includes(`#${runId}`)) && labels.some((l) => l.includes(`#${second.id}`)), `legend: ${labels}`);
    const counts = await page.evaluate(() => window.guk.history.compareData.slice(1).map((c) => c.filter((v) => v !== null).length));
    assert.ok(counts.every((n) => n > 1000), `points per curve: ${counts}`);
    const xMax = await page.evaluate(() => window.guk.history.comparePlot.plot.scales.x.max);
    assert.ok(xMax > 100 && xMax < 120, `opens on the transient: twice fig6's settling time 54.8 s, got ${xMax}`);
    await screenshot(page, 'history-compare');
  });

  await t.test('the CSV downloads with the samples header', async () => {
    const [download] = await Promise.all([
      page.waitForEvent('download'),
      page.click(`tr[data-run-id="${runId}"] .csv-link`),
    ]);
    const file = await download.path();
    const text = fs.readFileSync(file, 'utf8');
    assert.equal(text.split('\n')[0], CSV_HEADER);
    assert.equal(text.trim().split('\n').length, 1 + 4701 * 5);
    await screenshot(page, 'history-csv-downloaded');
  });

  await t.test('the Fig. 9 sweep preset runs and its runs are overlaid', async () => {
    await page.click('.tab[data-tab=scenario]');
    await page.selectOption('#preset-select', 'paper-fig9');
    await until(async () => (await page.textContent('#run-batch')) === 'Run sweep' && !(await page.isDisabled('#run-batch')), 'the sweep button');
    assert.ok(await page.isDisabled('#run-live'), 'a sweep has no live mode');
    await page.click('#run-batch');
    await until(() => page.evaluate(() => [...document.querySelectorAll('#compare-plot .u-legend .u-series th')].filter((th) => th.textContent.includes('α=')).length >= 3), 'the sweep comparison', 60_000);
    const labels = await page.$$eval('#compare-plot .u-legend .u-series th', (th) => th.map((x) => x.textContent));
    for (const gains of ['α=2 β=1', 'α=4 β=1', 'α=2 β=4']) assert.ok(labels.some((l) => l.includes(gains)), `no ${gains} in ${labels}`);
    await screenshot(page, 'sweep-fig9-compare');
    // The sweep's runs can be compared again from the list: its link ticks all three.
    await page.click('#history-clear');
    await page.click('.sweep-link');
    await until(() => page.evaluate(() => document.querySelectorAll('.history-list input:checked').length === 3), 'the sweep ticked');
  });

  await t.test('a finished run is deleted from the history after a confirmation', async () => {
    page.once('dialog', (dialog) => dialog.accept());
    await page.click(`tr[data-run-id="${second.id}"] .delete-run`);
    await until(async () => !(await page.$(`tr[data-run-id="${second.id}"]`)), 'the row to go');
    const response = await fetch(new URL(`/api/runs/${second.id}`, env.server.url));
    assert.equal(response.status, 404);
  });

  assert.deepEqual(consoleErrors, []);
  await context.close();
});
