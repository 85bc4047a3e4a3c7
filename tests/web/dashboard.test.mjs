// The dashboard read as a researcher reads it, on a laptop (1280×720) and a desktop (1920×1080)
// screen: plots keep a readable height and labelled ticks, the keyboard resumes after Step, the
// History tab counts runs it does not show, the HUD stays clear of the tool row, a generator's
// robots are drawn before a run, the inspector follows a replay, quick edit keeps expressions,
// and messages share one dismissable area, newest first.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { withServerAndBrowser, openPage, screenshot, until, api, loadPreset, setEditorText, editorText } from './harness.mjs';

const env = withServerAndBrowser();
const SIZES = [{ width: 1280, height: 720 }, { width: 1920, height: 1080 }];
const sizeName = (s) => `${s.width}x${s.height}`;

// One stored Fig. 6 run, made by the first test that needs it.
let fig6 = null;
function fig6Run() {
  fig6 ??= (async () => {
    const { id } = await api(env.server.url, 'POST', '/api/runs', { scenario: loadPreset('paper-fig6'), mode: 'batch' });
    await until(async () => (await api(env.server.url, 'GET', `/api/runs/${id}`)).status === 'completed', 'the Fig. 6 run', 60_000);
    return id;
  })();
  return fig6;
}

async function replayOf(id, viewport) {
  const opened = await openPage(env.browser, `${env.server.url}#run=${id}`, viewport);
  await until(() => opened.page.evaluate((run) => window.guk.state.mode === 'replay' && window.guk.state.run?.id === run
    && window.guk.state.data?.frames.length > 100 && document.getElementById('run-status').textContent.includes('completed'), id), 'the replay', 30_000);
  return opened;
}

const rectsOverlap = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

for (const size of SIZES) {
  test(`plots of a reopened run keep a drawing area of at least 100 px and three labelled ticks (${sizeName(size)})`, async () => {
    const { page, context, consoleErrors } = await replayOf(await fig6Run(), size);
    await page.waitForTimeout(500); // the plots' sizes settle on the next animation frames
    const plots = await page.evaluate(() => Object.fromEntries(Object.entries(window.guk.plots.all).map(([name, p]) => {
      const axis = p.plot.axes[1];
      return [name, { height: p.plot.bbox.height / devicePixelRatio, splits: axis._splits, values: axis._values }];
    })));
    for (const [name, p] of Object.entries(plots)) {
      assert.ok(p.height >= 100, `${name}: drawing area ${p.height} px tall`);
      const labelled = p.values.filter((v) => v !== null && v !== '');
      assert.ok(labelled.length >= 3, `${name}: ticks ${JSON.stringify(p.values)}`);
      assert.equal(new Set(labelled).size, labelled.length, `${name}: labels tell the ticks apart ${JSON.stringify(p.values)}`);
      // Each label reads back as its tick's value (to a tenth of the step between ticks).
      const step = Math.abs(p.splits[1] - p.splits[0]);
      p.splits.forEach((v, k) => assert.ok(Math.abs(Number(p.values[k]) - v) <= step / 10, `${name}: ${p.values[k]} for ${v}`));
    }
    const layout = await page.evaluate(() => {
      const panel = document.querySelector('.plots');
      return { page: [document.documentElement.scrollWidth, document.documentElement.scrollHeight], panel: [panel.scrollHeight, panel.clientHeight] };
    });
    assert.ok(layout.page[0] <= size.width && layout.page[1] <= size.height, `the page itself does not scroll: ${layout.page}`);
    if (size.height <= 720) assert.ok(layout.panel[0] > layout.panel[1], `the plots panel scrolls on a short screen: ${layout.panel}`);
    await screenshot(page, `dashboard-replay-${sizeName(size)}`);
    await page.$eval('.plots', (p) => { p.scrollTop = p.scrollHeight; });
    await screenshot(page, `dashboard-replay-plots-scrolled-${sizeName(size)}`);
    assert.deepEqual(consoleErrors, []);
    await context.close();
  });

  test(`the region badge and the time are never under the scene's tool row (${sizeName(size)})`, async () => {
    const { page, context, consoleErrors } = await openPage(env.browser, env.server.url, size);
    const clear = async (on, what) => {
      const box = await on.evaluate(() => {
        const r = (el) => el.getBoundingClientRect().toJSON();
        return { badge: r(document.getElementById('hud-region')), time: r(document.getElementById('hud-time')),
          tools: r(document.querySelector('.scene-tools')), area: r(document.querySelector('.scene-area')) };
      });
      for (const key of ['badge', 'time']) {
        assert.ok(!rectsOverlap(box[key], box.tools), `${what}: ${key} ${JSON.stringify(box[key])} under the tools ${JSON.stringify(box.tools)}`);
        assert.ok(box[key].left >= box.area.left && box[key].right <= box.area.right && box[key].top >= box.area.top, `${what}: ${key} inside the scene`);
      }
    };
    await until(async () => /region force off/.test(await page.textContent('#hud-region')), 'the region badge');
    await clear(page, 'before a run');
    const replay = await replayOf(await fig6Run(), size);
    await clear(replay.page, 'in a replay');
    await replay.context.close();
    assert.deepEqual(consoleErrors, []);
    await context.close();
  });
}

test('Space after a click on Step resumes the replay instead of stepping again', async () => {
  const { page, context, consoleErrors } = await replayOf(await fig6Run(), SIZES[0]);
  await page.click('#pause');
  await until(() => page.evaluate(() => window.guk.state.paused && !window.guk.state.replay.playing), 'paused');
  const t0 = await page.evaluate(() => window.guk.state.replay.t);
  await page.click('#step');
  await until(async () => (await page.evaluate(() => window.guk.state.replay.t)) > t0, 'one step');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'step', 'the Step button has the focus, as after a click');
  await page.keyboard.press('Space');
  await until(() => page.evaluate(() => window.guk.state.replay.playing && !window.guk.state.paused), 'playing again');
  // And Space pauses again, once, wherever the focus was left.
  await page.keyboard.press('Space');
  await until(() => page.evaluate(() => !window.guk.state.replay.playing), 'paused again');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('the History tab counts runs created while it is hidden', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url, SIZES[0]);
  const count = async () => Number(/\((\d+)\)/.exec(await page.textContent('#history-count'))?.[1]);
  const before = await until(async () => { const n = await count(); return Number.isInteger(n) ? { n } : null; }, 'a count');
  const total = (await api(env.server.url, 'GET', '/api/runs?limit=1')).total;
  assert.equal(before.n, total);
  assert.ok(!(await page.isVisible('#history-list')), 'the History tab is not shown');
  const scenario = { ...loadPreset('paper-fig6'), sim: { ...loadPreset('paper-fig6').sim, t_end: 1 } };
  for (let k = 0; k < 3; k++) await api(env.server.url, 'POST', '/api/runs', { scenario, mode: 'batch' });
  await until(async () => (await count()) === total + 3, `History (${total + 3})`, 15_000);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('robots a generator places are drawn where the engine puts them before a run', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url, SIZES[1]);
  const scenario = {
    version: 1, name: 'generated-circle',
    robots: { initial: { leader: { x: 2, y: 1, theta: 0 }, generator: { kind: 'circle', followers: 7, radius: 5, phase: 0.3 } } },
    topology: { generator: { kind: 'ring', leader: [1] } },
    formation: { h: { generator: { kind: 'circle', radius: 5 } } },
    gains: { alpha: 2, beta: 1 },
    sim: { t_end: 1 },
  };
  await setEditorText(page, JSON.stringify(scenario, null, 2));
  const starts = await until(() => page.evaluate(() => (window.guk.scene.starts.length === 8 ? window.guk.scene.starts : null)), 'eight start positions');
  // The same robots as a stored run's explicit form (GET /api/runs/ID?expanded=true).
  const run = await api(env.server.url, 'POST', '/api/runs', { scenario, mode: 'batch' });
  const expanded = (await api(env.server.url, 'GET', `/api/runs/${run.id}?expanded=true`)).scenario.robots.initial;
  assert.equal(expanded.length, 8);
  expanded.forEach((q, i) => {
    assert.ok(Math.abs(starts[i][0] - q.x) < 1e-12 && Math.abs(starts[i][1] - q.y) < 1e-12, `robot ${i}: ${starts[i]} vs ${q.x}, ${q.y}`);
  });
  // Drawn: the scene's SVG has a circle mark at each start.
  const svg = await page.evaluate(async () => {
    const { sceneSvg } = await import('/js/scene-export.js');
    return sceneSvg(window.guk.scene).text();
  });
  const marks = (svg.match(/<path d="[^"]*A4 4 0 1 0/g) || []).length;
  assert.ok(marks >= 8, `${marks} start marks in the scene, for 8 robots`);
  await screenshot(page, 'dashboard-generator-before-run');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('the robot inspector follows a replay as it plays and is scrubbed', async () => {
  const { page, context, consoleErrors } = await replayOf(await fig6Run(), SIZES[1]);
  await page.evaluate(() => window.guk.scene.onPick(2));
  await page.waitForSelector('#inspector:not([hidden])');
  const shownT = async () => Number(/^([\d.]+) s$/.exec(await page.textContent('#inspector .body dd'))?.[1]);
  const first = await until(async () => { const t = await shownT(); return Number.isFinite(t) ? { t } : null; }, 'the inspector time');
  await until(async () => (await shownT()) > first.t + 1, 'the inspector time moving on with the replay', 15_000);
  await page.$eval('#scrubber', (s) => { s.value = '1000'; s.dispatchEvent(new Event('input')); });
  await until(async () => Math.abs((await shownT()) - 100) < 1e-9, 'the inspector at the scrubbed t = 100 s');
  const rows = await page.$$eval('#inspector .body dt', (dts) => Object.fromEntries(dts.map((dt) => [dt.textContent, dt.nextElementSibling.textContent])));
  const stored = await api(env.server.url, 'GET', `/api/runs/${await fig6Run()}/samples?format=json&from=100&to=100`);
  const col = Object.fromEntries(stored.columns.map((c, k) => [c, k]));
  const row = stored.rows.find((r) => r[col.robot] === 2);
  const [x, y] = rows['x, y'].replace(' m', '').split(', ').map(Number);
  assert.ok(Math.abs(x - row[col.x]) <= 1e-4 * Math.max(1, Math.abs(row[col.x])) && Math.abs(y - row[col.y]) <= 1e-4 * Math.max(1, Math.abs(row[col.y])), `robot 2 at t = 100: ${rows['x, y']} vs the stored ${row[col.x]}, ${row[col.y]}`);
  await screenshot(page, 'dashboard-inspector-follows');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('the status line counts one event as "1 event"', async () => {
  const { page, context } = await openPage(env.browser, env.server.url, SIZES[0]);
  const texts = await page.evaluate(async () => {
    const { describeEvents } = await import('/js/replay.js');
    return [describeEvents([{ t: 3, cmd: 'pause' }]), describeEvents([{ t: 3, cmd: 'pause' }, { t: 4, cmd: 'resume' }]), describeEvents([])];
  });
  assert.deepEqual(texts, [' · 1 event', ' · 2 events', '']);
  await context.close();
});

test('quick edit writes what it can and leaves an expression radius as written, saying so', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url, SIZES[0]);
  const scenario = {
    version: 1, name: 'expression-radius',
    robots: { initial: { generator: { kind: 'circle', followers: 6, radius: 3 } } },
    topology: { generator: { kind: 'ring', leader: [1] } },
    formation: { let: { R: '3 + 0.01*t' }, h: { generator: { kind: 'circle', radius: 'R' } } },
    gains: { alpha: 2, beta: 1 },
    sim: { t_end: 5 },
  };
  await setEditorText(page, JSON.stringify(scenario, null, 2));
  await until(async () => /✓ scenario is valid/.test(await page.textContent('#validation')), 'the scenario valid');
  await page.click('#quick-form summary');
  assert.ok(await page.isDisabled('#qf-radius'), 'the expression field is not editable');
  assert.equal(await page.getAttribute('#qf-radius', 'placeholder'), 'R');
  await page.fill('#qf-followers', '9');
  await page.fill('#qf-alpha', '3');
  await page.click('#qf-apply');
  await until(async () => JSON.parse(await editorText(page)).robots.initial.generator.followers === 9, 'the followers written');
  const now = JSON.parse(await editorText(page));
  assert.equal(now.gains.alpha, 3);
  assert.equal(now.formation.h.generator.radius, 'R', 'the expression stays');
  assert.equal(now.formation.let.R, '3 + 0.01*t');
  assert.match(await page.textContent('#qf-note'), /Written: .*\/robots\/initial\/generator\/followers.*left as written.*radius \(R\)/);
  await screenshot(page, 'dashboard-quick-edit-expression');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

for (const size of SIZES) {
  test(`messages: one area, newest first, each dismissable, a success hides itself, clear of the region form (${sizeName(size)})`, async () => {
    const { page, context } = await openPage(env.browser, env.server.url, size);
    await page.evaluate(async () => {
      const { showError, showSuccess } = await import('/js/errors.js');
      showError(new Error('first'), 'One');
      showError(new Error('second'), 'Two');
      showError(new Error('third'), 'Three');
      showSuccess('saved as #1', 'Scenario');
    });
    const texts = () => page.$$eval('#errors > *', (b) => b.map((x) => x.querySelector('b').textContent));
    assert.deepEqual(await texts(), ['Scenario', 'Three: Error', 'Two: Error', 'One: Error'], 'newest first, in one area');
    assert.equal(await page.$$eval('.errors', (e) => e.length), 1);
    await page.click('.message-banner.success .close').catch(() => {}); // may already be gone
    await page.click('#region-control summary');
    const box = await page.evaluate(() => {
      const r = (el) => el.getBoundingClientRect().toJSON();
      return { messages: [...document.querySelectorAll('#errors > *')].map(r), form: r(document.querySelector('.region-form')), tools: r(document.querySelector('.scene-tools')) };
    });
    for (const m of box.messages) {
      assert.ok(!rectsOverlap(m, box.form), `a message ${JSON.stringify(m)} over the region form ${JSON.stringify(box.form)}`);
      assert.ok(!rectsOverlap(m, box.tools), 'a message over the tool row');
    }
    await screenshot(page, `dashboard-messages-${sizeName(size)}`);
    // Dismissed one by one; a success goes by itself.
    await page.click('#errors .error-banner:nth-child(1) .close');
    assert.deepEqual(await texts(), ['Two: Error', 'One: Error']);
    await page.evaluate(async () => (await import('/js/errors.js')).showSuccess('exported', 'Figure'));
    assert.equal((await texts())[0], 'Figure');
    await until(async () => !(await texts()).includes('Figure'), 'the success hidden', 10_000);
    assert.deepEqual(await texts(), ['Two: Error', 'One: Error'], 'the errors stay until dismissed');
    await context.close();
  });
}

test('trails show the last 20 s by default, the whole run as a choice', async () => {
  const { page, context, consoleErrors } = await replayOf(await fig6Run(), SIZES[1]);
  await page.click('#pause');
  assert.equal(await page.inputValue('#trail-length'), '20');
  const options = await page.$$eval('#trail-length option', (o) => o.map((x) => [x.value, x.textContent]));
  assert.ok(options.some(([v, text]) => v === 'all' && /whole run/.test(text)), JSON.stringify(options));
  await page.$eval('#scrubber', (s) => { s.value = '1000'; s.dispatchEvent(new Event('input')); });
  // The longest trail path drawn (points of one robot's trail) at t = 100 s, frames 0.1 s apart.
  const longestTrail = () => page.evaluate(async () => {
    const { sceneSvg } = await import('/js/scene-export.js');
    const svg = await sceneSvg(window.guk.scene).text();
    // Trails are the 1.2-wide strokes (the leader's reference is 3 wide, the region 1.5).
    return Math.max(...[...svg.matchAll(/<path d="(M[^"]*)" fill="none" stroke="[^"]*" stroke-width="1.2"/g)].map((m) => (m[1].match(/L/g) || []).length));
  });
  assert.equal(await longestTrail(), 200, '20 s of frames after the first');
  await page.selectOption('#trail-length', 'all');
  assert.equal(await longestTrail(), 1000, 'every frame from t = 0');
  assert.equal(await page.evaluate(() => window.guk.scene.trailSeconds), Infinity);
  await screenshot(page, 'dashboard-trails-whole-run');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
