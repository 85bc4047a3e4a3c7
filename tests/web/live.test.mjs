// A live run as a user steers it: the Fig. 6 preset runs live, frames arrive and the canvas
// changes, pause stops time, a slider's `set` reaches the server (it is in the run's events), stop.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withServerAndBrowser, openPage, screenshot, until, api, editorText, setEditorText } from './harness.mjs';

const env = withServerAndBrowser();

const canvasDigest = (page) => page.evaluate(async () => {
  const blob = await new Promise((resolve) => document.getElementById('scene').toBlob(resolve));
  const bytes = new Uint8Array(await blob.arrayBuffer());
  const digest = await crypto.subtle.digest('SHA-256', bytes);
  return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
});
const latestT = (page) => page.evaluate(() => window.guk.state.data?.latest?.t ?? null);
const runStatus = (page) => page.evaluate(() => window.guk.state.run?.status ?? null);

test('a live run: frames arrive, the canvas changes, pause stops time, set reaches the server', async (t) => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await page.selectOption('#preset-select', 'paper-fig6');
  await until(async () => !(await page.isDisabled('#run-live')), 'the run button');
  await page.selectOption('#speed', '5');
  await page.click('#run-live');
  const runId = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run id');

  await t.test('frames arrive over the stream', async () => {
    await until(() => page.evaluate(() => window.guk.framesReceived > 10), 'ten frames', 20_000);
    assert.ok((await latestT(page)) > 0);
    const run = await api(env.server.url, 'GET', `/api/runs/${runId}`);
    if (run.live) assert.equal(run.live.speed, 5, 'the chosen speed reached the server');
    await until(async () => /t = \d/.test(await page.textContent('#hud-time')), 'the time in the HUD');
  });

  await t.test('the canvas pixels change between frames', async () => {
    const before = await canvasDigest(page);
    const t0 = await latestT(page);
    await until(async () => (await latestT(page)) > t0 + 0.5, 'time to move on');
    await page.waitForTimeout(100);
    const afterDigest = await canvasDigest(page);
    assert.notEqual(afterDigest, before);
    await screenshot(page, 'live-running');
  });

  await t.test('pause stops time', async () => {
    await page.click('#pause');
    await until(async () => (await runStatus(page)) === 'paused', 'the paused status');
    await page.waitForTimeout(400); // a frame already on its way may still land
    const t0 = await latestT(page);
    await page.waitForTimeout(1500);
    assert.equal(await latestT(page), t0, 'time stood still while paused');
    assert.equal((await api(env.server.url, 'GET', `/api/runs/${runId}`)).status, 'paused');
    assert.match(await page.textContent('#pause'), /Resume/);
    await screenshot(page, 'live-paused');
  });

  await t.test('step advances one frame while paused', async () => {
    const t0 = await latestT(page);
    await page.click('#step');
    await until(async () => (await latestT(page)) > t0, 'the stepped frame');
  });

  await t.test('an α slider set reaches the server and is stored as an event', async () => {
    await page.click('#pause'); // resume
    await until(async () => (await runStatus(page)) === 'running', 'the running status');
    await page.$eval('#gain-alpha', (input) => {
      input.value = '7.5';
      input.dispatchEvent(new Event('input'));
      input.dispatchEvent(new Event('change'));
    });
    const events = await until(async () => {
      const list = await api(env.server.url, 'GET', `/api/runs/${runId}/events`);
      const all = Array.isArray(list) ? list : list.events;
      return all.find((e) => e.cmd === 'set' && e.params && e.params.alpha === 7.5) ? all : null;
    }, 'the set event');
    const set = events.find((e) => e.cmd === 'set');
    assert.ok(set.t > 0, `event time ${set.t}`);
    // The page marks the set when the server's answer to it arrives, which may come after the
    // event is readable: wait for the mark, then check it is the only one.
    const marks = await until(async () => {
      const labels = await page.evaluate(() => window.guk.plots.error.events.map((e) => e.label));
      return labels.length ? labels : null;
    }, 'the set marked on the plots');
    assert.deepEqual(marks, ['α=7.5'], 'the set is marked on the plots');
    await screenshot(page, 'live-after-set');
  });

  await t.test('the region moves live and the scene draws the new box', async () => {
    await page.click('#region-control summary');
    await page.fill('#region-x1', '45');
    await page.fill('#region-y0', '-12');
    await page.click('#region-apply');
    await until(() => page.evaluate(() => window.guk.scene.region?.outer.x[1] === 45), 'the new region in the scene');
    // The set is applied before its event is committed by the writer: wait for the event.
    const sets = await until(async () => {
      const list = await api(env.server.url, 'GET', `/api/runs/${runId}/events`);
      const found = (Array.isArray(list) ? list : list.events).filter((e) => e.params?.region);
      return found.length ? found : null;
    }, 'the region set event');
    assert.deepEqual(sets[0].params.region.inner, { x: [-9.5, 44.5], y: [-11.5, 14.5] });
    await screenshot(page, 'live-region-moved');
  });

  await t.test('a region that cannot hold the robots is refused, and the page says so', async () => {
    await page.click('#region-control summary');
    await page.fill('#region-x1', '-8');
    await page.click('#region-apply');
    await page.waitForSelector('.error-banner', { timeout: 10_000 });
    assert.match(await page.textContent('.error-banner'), /region|not applied/i);
    assert.equal(await page.evaluate(() => window.guk.scene.region.outer.x[1]), 45, 'the scene keeps the region in force');
    await screenshot(page, 'live-region-refused');
    await page.click('.error-banner .close');
    await page.click('#region-control summary'); // close the form
  });

  await t.test('a viewer joining late gets the frames so far, then follows live', async () => {
    const late = await openPage(env.browser, `${env.server.url}#run=${runId}`);
    await until(() => late.page.evaluate(() => window.guk.state.mode === 'live' && window.guk.state.data?.frames.length > 20), 'the late viewer', 20_000);
    const first = await late.page.evaluate(() => window.guk.state.data.frames[0].t);
    assert.equal(first, 0, 'the history starts at t = 0');
    const t0 = await latestT(late.page);
    await until(async () => (await latestT(late.page)) > t0, 'live frames after the history');
    assert.equal(await late.page.inputValue('#gain-alpha'), '7.5', 'the late viewer sees the α set before it joined');
    await screenshot(late.page, 'live-late-viewer');
    assert.deepEqual(late.consoleErrors, []);
    await late.context.close();
  });

  await t.test('stop ends the run', async () => {
    await page.click('#stop');
    await until(async () => ['cancelled', 'completed'].includes(await runStatus(page)), 'the run to end', 20_000);
    const run = await api(env.server.url, 'GET', `/api/runs/${runId}`);
    assert.equal(run.status, 'cancelled');
    await until(async () => !(await page.isDisabled('#scrubber')), 'the scrubber of the ended run');
    await screenshot(page, 'live-stopped');
  });

  // The browser notes the refused region's POST …/control (409) itself; nothing else may be an error.
  assert.deepEqual(consoleErrors.filter((e) => !/status of 409/.test(e)), []);
  assert.deepEqual(await page.$$eval('.error-banner', (b) => b.map((x) => x.textContent)), [], 'no error banner');
  await context.close();
});

test('a live run that ends keeps every stored frame for scrubbing', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const scenario = JSON.parse(await editorText(page));
  scenario.sim.t_end = 2;
  scenario.name = 'short-live';
  await setEditorText(page, JSON.stringify(scenario, null, 1));
  await page.click('#validate-button');
  await until(async () => !(await page.isDisabled('#run-live')), 'the run button');
  await page.selectOption('#speed', '100');
  await page.click('#run-live');
  // 2 s at 100× real time end within a few frames of the stream, which skips frames.
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.data?.frames.length === 21), 'all 21 frames', 20_000);
  assert.equal(await page.evaluate(() => document.getElementById('scrubber').max), '20');
  assert.match(await page.textContent('#run-status'), /completed/);
  await screenshot(page, 'live-short-ended');
  assert.deepEqual(consoleErrors, []);
  assert.deepEqual(await page.$$eval('.error-banner', (b) => b.map((x) => x.textContent)), [], 'no error banner');
  await context.close();
});

test('a refused set leaves the sliders at the gains the run holds and no mark; an applied set is marked at its event\'s t', async (t) => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await page.selectOption('#preset-select', 'paper-fig6');
  await until(async () => JSON.parse(await editorText(page)).name === 'paper-fig6', 'the preset in the editor');
  const scenario = JSON.parse(await editorText(page));
  scenario.sim.t_end = 6000; // 60 s of wall time at 100×: still live when the marks are read
  await setEditorText(page, JSON.stringify(scenario, null, 1));
  await page.click('#validate-button');
  await until(async () => !(await page.isDisabled('#run-live')), 'the run button');
  // At 100× the server is many frames ahead of the newest one the page has drawn.
  await page.selectOption('#speed', '100');
  await page.click('#run-live');
  const runId = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run id');
  await until(() => page.evaluate(() => window.guk.framesReceived > 10), 'frames', 20_000);
  const marks = () => page.evaluate(() => window.guk.plots.error.events);
  const setAlpha = (value) => page.$eval('#gain-alpha', (input, v) => {
    input.value = v;
    input.dispatchEvent(new Event('input'));
    input.dispatchEvent(new Event('change'));
  }, value);

  await t.test('α = 0 is refused: the slider goes back to the α the run holds, no mark is drawn', async () => {
    await setAlpha('0');
    await page.waitForSelector('.error-banner', { timeout: 10_000 });
    assert.match(await page.textContent('.error-banner'), /must be > 0/);
    await until(async () => (await page.inputValue('#gain-alpha')) === '4', 'the slider back at α = 4', 10_000);
    assert.equal(await page.textContent('#gains .gain:first-child .val'), '4');
    const run = await api(env.server.url, 'GET', `/api/runs/${runId}`);
    assert.equal(run.live.controls.alpha, 4, 'the run holds α = 4');
    const sets = (await api(env.server.url, 'GET', `/api/runs/${runId}/events`)).filter((e) => e.cmd === 'set');
    assert.deepEqual(sets, [], 'no set was stored');
    assert.deepEqual(await marks(), [], 'no mark on the plots');
    await screenshot(page, 'live-set-refused');
    await page.click('.error-banner .close');
  });

  await t.test('an applied set is marked at the t its stored event has', async () => {
    await setAlpha('7.5');
    await until(async () => (await marks()).length === 1, 'the mark of the set');
    // The answer may come before the writer has stored the event.
    const events = await until(async () => {
      const sets = (await api(env.server.url, 'GET', `/api/runs/${runId}/events`)).filter((e) => e.cmd === 'set');
      return sets.length ? sets : null;
    }, 'the stored set');
    assert.equal(events.length, 1);
    assert.deepEqual(events[0].params, { alpha: 7.5 });
    assert.deepEqual(await marks(), [{ t: events[0].t, label: 'α=7.5' }]);
    assert.equal(await page.evaluate(() => window.guk.state.mode), 'live', 'marked while the run goes on');
    assert.equal(await page.inputValue('#gain-alpha'), '7.5');
  });

  await page.click('#stop');
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${runId}`)).status === 'cancelled', 'the run to stop', 20_000);
  // The browser notes the refused POST itself; nothing else may be an error.
  assert.deepEqual(consoleErrors.filter((e) => !/status of 400/.test(e)), []);
  assert.deepEqual(await page.$$eval('.error-banner', (b) => b.map((x) => x.textContent)), [], 'no other banner');
  await context.close();
});
