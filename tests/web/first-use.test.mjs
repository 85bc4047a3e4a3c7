// What a new user meets first, each checked so that it fails if it breaks:
// log ticks, log before a run, the leader path from the server, slider edits in place, the
// scrubber's width, a breached live run's status, labels of a steered run, a running batch run
// opened from the History and its cancel.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { withServerAndBrowser, openPage, screenshot, until, api, loadPreset, editorText, setEditorText } from './harness.mjs';

const env = withServerAndBrowser();

const waitValid = (page) => until(async () => !(await page.isDisabled('#run-live')), 'a valid scenario', 20_000);
const framesIn = (page) => page.evaluate(() => window.guk.framesReceived);

// A stored Fig. 6 run (its ‖e‖ falls from ~10 to 1e-9: many decades for a log axis).
async function storedFig6() {
  const run = await api(env.server.url, 'POST', '/api/runs', { preset: 'paper-fig6', mode: 'batch' });
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${run.id}`)).status === 'completed', 'the Fig. 6 run', 60_000);
  return run.id;
}

// The tick labels a uPlot axis drew last, with the values they stand for.
const ticks = (page, plot) => page.evaluate((which) => {
  const u = which === 'compare' ? window.guk.history.comparePlot.plot : window.guk.plots[which].plot;
  const axis = u.axes[1];
  return { labels: axis._values, splits: axis._splits };
}, plot);

function assertLogTicks({ labels, splits }, where) {
  const shown = labels.map((l, k) => [l, splits[k]]).filter(([l]) => l !== null && l !== '');
  assert.ok(shown.length >= 3, `${where}: ticks ${JSON.stringify(labels)}`);
  assert.ok(splits.some((v) => v < 1e-3), `${where}: the axis reaches below 1e-3: ${splits}`);
  for (const [label, value] of shown) {
    assert.notEqual(label, '0', `${where}: a log tick of ${value} reads 0 (${JSON.stringify(labels)})`);
    const read = Number(label);
    assert.ok(Math.abs(read - value) <= 0.01 * value, `${where}: tick ${value} reads ${label}`);
  }
}

test('log ticks below 1e-3 read as their value, not 0 (error plot and Compare)', async () => {
  const id = await storedFig6();
  const { page, context, consoleErrors } = await openPage(env.browser, `${env.server.url}#run=${id}`);
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.data?.frames.length > 4000), 'the replay');
  await page.check('#error-log');
  await until(async () => (await ticks(page, 'error')).labels?.length > 0, 'log ticks');
  assertLogTicks(await ticks(page, 'error'), 'error plot');
  await page.click('.tab[data-tab=history]');
  await page.check(`tr[data-run-id="${id}"] input[type=checkbox]`);
  await page.check('#compare-log');
  await page.click('#history-compare');
  await until(() => page.evaluate(() => window.guk.history.comparePlot?.plot.axes[1]._values?.length > 0), 'compare ticks');
  await page.evaluate(() => window.guk.history.comparePlot.plot.setScale('x', { min: 0, max: 470 }));
  assertLogTicks(await ticks(page, 'compare'), 'compare');
  await screenshot(page, 'bug1-log-ticks');
  // The comparison exports too, its ASCII columns named after the run and its robots.
  const [file] = await Promise.all([page.waitForEvent('download'), page.click('.compare-head .plot-export button[data-format=csv]')]);
  const csv = fs.readFileSync(await file.path(), 'utf8').split('\n');
  assert.equal(csv[0], `t,run${id}_e_norm,${[1, 2, 3, 4].map((i) => `run${id}_robot${i}_e_norm`).join(',')}`);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a run opened by its link stays on screen when the default preset validates after it', async () => {
  // The page validates its default preset as it opens; when that answer came after the run of
  // #run=ID was on screen, it was taken for the user picking a preset and cleared the replay
  // (seen under load, where the order of the two is a race). Here the answer is held back
  // until the replay is shown.
  const id = await storedFig6();
  let held = false;
  const { page, context, consoleErrors } = await openPage(env.browser, `${env.server.url}#run=${id}`, undefined, async (p) => {
    await p.route('**/api/scenarios/validate', async (route) => {
      if (!held) {
        held = true;
        await until(() => p.evaluate(() => window.guk?.state.mode === 'replay'), 'the replay before the preset is validated', 60_000);
      }
      await route.continue();
    });
  });
  assert.ok(held, 'the default preset was validated');
  await page.waitForTimeout(300); // the validation's answer is handled
  const shown = await page.evaluate(() => ({ mode: window.guk.state.mode, run: window.guk.state.run?.id, frames: window.guk.state.data?.frames.length }));
  assert.deepEqual({ mode: shown.mode, run: shown.run }, { mode: 'replay', run: id });
  assert.ok(shown.frames > 4000, `frames ${shown.frames}`);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('ticking log before a run, then Run live, throws nothing', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await waitValid(page);
  await page.check('#error-log');
  await page.selectOption('#speed', '20');
  await page.click('#run-live');
  await until(async () => (await framesIn(page)) > 20, 'frames');
  await until(() => page.evaluate(() => window.guk.plots.error.plot.data[0].length > 5), 'the plot has data');
  await page.waitForTimeout(600); // a few redraws of the log plot while it fills
  assert.deepEqual(consoleErrors, [], 'no TypeError from uPlot');
  await screenshot(page, 'bug2-log-before-run');
  await page.click('#stop');
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay'), 'the end of the run');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

// x = 10 sin(2πt/200), y = 5 sin(4πt/200) over 20 000 s: 100 figure-eights.
const EIGHT = {
  version: 1, name: 'figure-eight',
  robots: { initial: [{ x: 0, y: 0 }, { x: 1, y: 1 }, { x: -1, y: 1 }] },
  topology: { leader: [{ to: 1, weight: 1 }], edges: [{ from: 1, to: 2, weight: 1 }] },
  leader: { q: ['10*sin(2*pi*t/200)', '5*sin(4*pi*t/200)', '0'] },
  formation: { h: [['2', '0', '0'], ['-2', '0', '0']] },
  gains: { alpha: 2, beta: 1 },
  sim: { t_end: 20000, dt_out: 0.1 },
};

test('the leader path comes from the server, exact over the window shown', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const missing = await fetch(new URL('/js/leader-path.js', env.server.url));
  assert.equal(missing.status, 404, 'the page has no expression language of its own any more');
  await setEditorText(page, JSON.stringify(EIGHT, null, 2));
  await waitValid(page);
  const path = await until(() => page.evaluate(() => {
    const p = window.guk.scene.leaderPath;
    return window.guk.trajectory.pathScenario?.name === 'figure-eight' && p?.length > 1000 ? p : null;
  }), 'the leader path');
  const n = path.length;
  let worst = 0;
  let longest = 0;
  path.forEach(([x, y], k) => {
    const t = (20000 * k) / (n - 1);
    worst = Math.max(worst, Math.abs(x - 10 * Math.sin((2 * Math.PI * t) / 200)), Math.abs(y - 5 * Math.sin((4 * Math.PI * t) / 200)));
    if (k) longest = Math.max(longest, Math.hypot(x - path[k - 1][0], y - path[k - 1][1]));
  });
  assert.ok(worst < 1e-9, `every point is q₀ʳ(t) at its time: worst ${worst}`);
  // 600 samples (the old page) put 33 s between points: chords of up to 10 m, a bow-tie.
  assert.ok(longest < 3, `consecutive points at most 3 m apart (5 s at ≤ 0.45 m/s), got ${longest}`);
  await screenshot(page, 'bug3-figure-eight');

  // Zooming a plot's time axis draws the path of that window, as finely sampled.
  await page.evaluate(() => window.guk.plots.error.onXRange([100, 300]));
  const zoomed = await until(() => page.evaluate(() => {
    const p = window.guk.scene.leaderPath;
    return p && Math.abs(p[0][0] - 10 * Math.sin(Math.PI)) < 1e-9 && p.length > 1000 ? p : null;
  }), 'the path of [100, 300]');
  assert.ok(Math.abs(zoomed[zoomed.length - 1][0] - 10 * Math.sin(3 * Math.PI)) < 1e-9);

  // The targets q₀ + hᵢ(t) come from the server too, at the frame times.
  const offsets = await until(() => page.evaluate(() => window.guk.trajectory.offsetsAt(12.3)), 'the offsets at t = 12.3');
  assert.deepEqual(offsets, [[2, 0], [-2, 0]]);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a gain slider edits the value in place, not the layout of the text', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await waitValid(page);
  // The user's own layout: one key per line, as JSON.stringify writes it.
  const mine = JSON.stringify(loadPreset('paper-fig6'), null, 2);
  await setEditorText(page, mine);
  await until(async () => !(await page.isDisabled('#gain-alpha')), 'the α slider');
  await page.$eval('#gain-alpha', (input) => {
    input.value = '8';
    input.dispatchEvent(new Event('input'));
    input.dispatchEvent(new Event('change'));
  });
  await until(async () => /α²\/β = 128/.test(await page.textContent('#diagnostics')), 'Theorem 1 with α = 8');
  const after = await editorText(page);
  assert.equal(after.split('\n').length, mine.split('\n').length, 'as many lines as before');
  assert.equal(after, mine.replace('"alpha": 4,', '"alpha": 8,'), 'only the value changed');
  // A gain the text does not have yet is added to its object, the rest untouched.
  const without = mine.replace(/,\n\s*"gamma2": 4/, '');
  await setEditorText(page, without);
  await until(async () => !(await page.isDisabled('#gain-gamma2')), 'the γ₂ slider');
  await page.$eval('#gain-gamma2', (input) => {
    input.value = '3';
    input.dispatchEvent(new Event('change'));
  });
  await until(async () => JSON.parse(await editorText(page)).gains.gamma2 === 3, 'γ₂ written');
  const added = await editorText(page);
  assert.equal(added, without.replace(/("gamma1": 4)/, '$1,\n    "gamma2": 3'));
  await screenshot(page, 'bug9-slider-in-place');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('the scrubber keeps its width as the time label grows', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const width = (label) => page.evaluate((text) => {
    document.getElementById('scrub-time').textContent = text;
    return document.getElementById('scrubber').getBoundingClientRect().width;
  }, label);
  const short = await width('0.0 / 1 s');
  const long = await width('108355.0 / 1000000 s');
  assert.ok(short > 100, `scrubber ${short} px`);
  assert.equal(long, short, 'the same width whatever the label says');
  assert.equal(await page.evaluate(() => {
    const el = document.getElementById('scrub-time');
    return el.scrollWidth <= el.clientWidth;
  }), true, 'the longest label fits');
  await screenshot(page, 'bug7-scrubber-width');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a breached live run says when, which robot and why, on one line', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await waitValid(page);
  // The formation asks for 30 m between two robots in a 20 m wide enforced box: the region only
  // moves the formation as a whole, so it cannot keep both inside (as tests/cli's breach case).
  const scenario = {
    version: 1, name: 'breach-live',
    robots: { initial: [{ x: 0, y: 0 }, { x: 1, y: 1, vx: 0.5 }] },
    topology: { leader: [{ to: 1, weight: 1 }] },
    leader: { q: ['0.2*t', '0', '0'] },
    formation: { h: [['30', '2*sin(t)', 't']] },
    gains: { alpha: 2, beta: 1 },
    region: { enforce: true, outer: { x: [-10, 10], y: [-10, 10] }, inner: { x: [-9, 9], y: [-9, 9] } },
    sim: { t_end: 20, dt_out: 0.1 },
  };
  await setEditorText(page, JSON.stringify(scenario, null, 1));
  await page.click('#validate-button');
  await waitValid(page);
  await page.selectOption('#speed', '100');
  await page.click('#run-live');
  await until(() => page.evaluate(() => window.guk.state.run?.status === 'breached'), 'the breach', 60_000);
  const status = await until(async () => {
    const text = await page.textContent('#run-status');
    return /breach at t = [\d.]+ s \(robot \d+\)/.test(text) ? text : null;
  }, 'the breach in the status line');
  const run = await api(env.server.url, 'GET', `/api/runs/${await page.evaluate(() => window.guk.state.run.id)}`);
  assert.match(status, new RegExp(`robot ${run.summary.breach.robot}\\)`));
  if (run.error) await until(async () => (await page.textContent('#run-status')).includes(run.error), 'the reason');
  await page.waitForTimeout(500); // HUD redraws must not take the breach away again
  assert.match(await page.textContent('#run-status'), /breach at t =/);
  const box = await page.evaluate(() => ({
    button: document.getElementById('run-live').getBoundingClientRect().height,
    stop: document.getElementById('stop').getBoundingClientRect().height,
    status: document.getElementById('run-status').getBoundingClientRect().height,
    title: document.getElementById('run-status').title,
  }));
  assert.ok(box.button < 30 && box.stop < 30, `buttons on one line: ${box.button}, ${box.stop} px`);
  assert.ok(box.status < 24, `status on one line: ${box.status} px`);
  assert.match(box.title, /breach at t =/, 'the whole text in the tooltip');
  await screenshot(page, 'bug6-breached-live');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('History and Compare label a steered run with its gains at the end and the change', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await waitValid(page);
  await page.selectOption('#speed', '20');
  await page.click('#run-live');
  const id = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run id');
  await until(async () => (await framesIn(page)) > 10, 'frames');
  await page.$eval('#gain-alpha', (input) => {
    input.value = '7.5';
    input.dispatchEvent(new Event('input'));
    input.dispatchEvent(new Event('change'));
  });
  await until(async () => {
    const list = await api(env.server.url, 'GET', `/api/runs/${id}/events`);
    return (Array.isArray(list) ? list : list.events).some((e) => e.params?.alpha === 7.5);
  }, 'the set event');
  await page.click('#stop');
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay'), 'the end');
  await page.click('.tab[data-tab=history]');
  const cell = `tr[data-run-id="${id}"] .gains-cell`;
  await until(async () => /α 7\.5\*/.test((await page.textContent(cell).catch(() => '')) || ''), 'α 7.5* in the row');
  assert.match(await page.getAttribute(cell, 'title'), /α 4 → 7\.5 at t = [\d.]+ s/);
  await page.check(`tr[data-run-id="${id}"] input[type=checkbox]`);
  await page.click('#history-compare');
  await page.waitForSelector('#compare-plot .u-legend');
  const labels = await page.$$eval('#compare-plot .u-legend .u-series th', (th) => th.map((x) => x.textContent));
  assert.ok(labels.some((l) => l.includes(`#${id} α=7.5* β=0.5`)), `legend: ${labels}`);
  const marks = await page.evaluate(() => window.guk.history.comparePlot.events.map((e) => e.label));
  assert.deepEqual(marks, [`#${id} α=7.5`]);
  await screenshot(page, 'bug5-steered-run-labels');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a running batch run opened from the History shows its scenario and progress; its cancel its time', async () => {
  const long = {
    version: 1, name: 'long-batch',
    robots: { initial: [{ x: 0, y: 0 }, { x: 1, y: 1, vx: 0.5 }] },
    topology: { leader: [{ to: 1, weight: 1 }] },
    leader: { q: ['0.2*sin(t/1000)', '0', '0'] },
    formation: { h: [['2*cos(t)', '2*sin(t)', '0']] },
    gains: { alpha: 2, beta: 1 },
    sim: { t_end: 1000000, dt_out: 0.1 },
  };
  const { id } = await api(env.server.url, 'POST', '/api/runs', { scenario: long, mode: 'batch' });
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await page.click('.tab[data-tab=history]');
  await page.click(`tr[data-run-id="${id}"] .open-run`);
  await until(() => page.evaluate(() => window.guk.state.run?.scenario?.name === 'long-batch'), 'the run\'s own scenario');
  assert.equal(await page.evaluate(() => window.guk.scene.robotCount), 2, 'the scene shows that run, not the preset');
  await until(async () => !(await page.isHidden('#run-progress')) && (await page.evaluate(() => document.getElementById('run-progress').value)) > 0, 'the progress bar');
  assert.match(await page.textContent('#run-status'), /computing… [\d.]+ % \(t = \d+ of 1000000 s\)/);
  await screenshot(page, 'bug8-batch-progress');
  await page.click('#stop');
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.run?.status === 'cancelled'), 'the cancelled run', 60_000);
  const reached = await page.evaluate(() => window.guk.state.data.latest.t);
  assert.ok(reached > 0, `the run got to ${reached}`);
  await page.$eval('#scrubber', (s) => { s.value = s.max; s.dispatchEvent(new Event('input')); });
  const label = await page.textContent('#scrub-time');
  assert.equal(label, `${reached.toFixed(1)} / ${reached.toFixed(0)} s`, 'scrubbed over the time it reached');
  assert.match(await page.textContent('#run-status'), /ended at t = [\d.]+ s of t_end = 1000000 s/);
  assert.ok(await page.isHidden('#run-progress'));
  await screenshot(page, 'bug8-cancelled-batch');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
