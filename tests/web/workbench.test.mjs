// The researcher's workbench (issue 12, items 10–13): a CodeMirror editor with errors at their
// field, completion and hover from the JSON Schema, a resizable sidebar, Save and the Saved list,
// the quick-edit form; larger resizable plots with a readout, several robots' torques, the
// smallest robot distance, PNG/SVG/CSV export; the scene's palette, colour by ‖eᵢ‖, inspector,
// graph arrows, filled-in trails; and a WebM clip of the scene.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { withServerAndBrowser, openPage, screenshot, until, api, repo, loadPreset, editorText, setEditorText } from './harness.mjs';

const env = withServerAndBrowser();
const SCHEMA_URL = '/api/openapi.json';

// The real schema when the server serves it; until then the repository's scenario schema file
// (engineer C's), or the small stand-in in fixtures/.
async function serveSchema(page) {
  const real = await fetch(new URL(SCHEMA_URL, env.server.url));
  if (real.ok) return 'server';
  const file = [path.join(repo, 'server', 'api', 'openapi', 'scenario.schema.json'), path.join(repo, 'tests', 'web', 'fixtures', 'scenario.schema.json')]
    .find((f) => fs.existsSync(f));
  await page.route(`**${SCHEMA_URL}`, (route) => route.fulfill({ contentType: 'application/json', body: fs.readFileSync(file, 'utf8') }));
  return file;
}

async function storedRun(scenario) {
  const run = await api(env.server.url, 'POST', '/api/runs', { scenario, mode: 'batch' });
  await until(async () => (await api(env.server.url, 'GET', `/api/runs/${run.id}`)).status === 'completed', 'the run', 60_000);
  return run.id;
}

const replayOf = async (id, viewport) => {
  const opened = await openPage(env.browser, `${env.server.url}#run=${id}`, viewport);
  await until(() => opened.page.evaluate(() => window.guk.state.mode === 'replay' && window.guk.state.data?.frames.length > 10), 'the replay');
  return opened;
};

async function downloaded(page, click) {
  const [file] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), click()]);
  return { name: file.suggestedFilename(), bytes: fs.readFileSync(await file.path()) };
}

test('editor: CodeMirror with JSON mode, line wrap, errors underlined, completion and hover from the schema', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const source = await serveSchema(page);
  assert.ok(await page.isVisible('.editor .cm-editor .cm-content.cm-lineWrapping'), 'CodeMirror with line wrapping');
  const scenario = loadPreset('paper-fig6');
  delete scenario.gains.gamma2;
  await setEditorText(page, JSON.stringify(scenario, null, 2));
  await until(async () => /valid/.test(await page.textContent('#validation')), 'validated');

  // Completion inside "gains": the missing γ₂, with its description.
  const text = await editorText(page);
  const at = text.indexOf('"gamma1": 4') + '"gamma1": 4'.length;
  await page.evaluate((pos) => {
    const view = window.guk.panel.editor.view;
    view.dispatch({ changes: { from: pos, insert: ',\n    ' }, selection: { anchor: pos + 6 } });
    view.focus();
  }, at);
  await page.keyboard.type('"gam');
  await page.waitForSelector('.cm-tooltip-autocomplete li', { timeout: 10_000 });
  const options = await page.$$eval('.cm-tooltip-autocomplete li', (li) => li.map((x) => x.textContent));
  assert.ok(options.some((o) => o.includes('gamma2')), `completion offers gamma2: ${options}`);
  assert.ok(!options.some((o) => o.includes('gamma1')), `not gamma1, which is there: ${options}`);
  await screenshot(page, 'editor-completion');
  await page.keyboard.press('Enter');
  await page.keyboard.type('2');
  await until(async () => JSON.parse(await editorText(page)).gains.gamma2 === 2, 'the completed key with its value', 10_000);

  // Hover over a key: what the schema says about it.
  const beta = await page.evaluate(() => {
    const view = window.guk.panel.editor.view;
    const pos = view.state.doc.toString().indexOf('"beta"') + 2;
    view.dispatch({ effects: [], scrollIntoView: true, selection: { anchor: pos } });
    const r = view.coordsAtPos(pos);
    return { x: r.left + 2, y: (r.top + r.bottom) / 2 };
  });
  await page.mouse.move(beta.x, beta.y);
  await page.waitForSelector('.schema-hover', { timeout: 10_000 });
  // The real schema explains β by its object (gains: "α, β of the Baumgarte vector ζ …"), the
  // stand-in on its own; both name β, and the real one says it must be > 0.
  const hover = await page.textContent('.schema-hover');
  assert.match(hover, /^gains\/beta/);
  assert.match(hover, /β/);
  if (source === 'server') assert.match(hover, /Must be > 0/);
  await screenshot(page, 'editor-hover');

  // An error from /api/scenarios/validate is underlined at its pointer.
  const bad = JSON.parse(await editorText(page));
  bad.sim.t_end = -5;
  await setEditorText(page, JSON.stringify(bad, null, 2));
  // The error's line is far down: a click on the listed error brings it into view.
  await page.waitForSelector('.validation-error', { timeout: 10_000 });
  await page.click('.validation-error');
  await page.waitForSelector('.cm-lintRange-error', { timeout: 10_000 });
  assert.match(await page.$$eval('.cm-lintRange-error', (d) => d.map((x) => x.textContent).join('')), /"t_end": -5/);
  await screenshot(page, 'editor-error-underlined');
  assert.deepEqual(consoleErrors, [], `schema from ${source}`);
  await context.close();
});

test('sidebar resizes by its handle; Save lists the scenario under Saved and loads it back', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  const before = await page.evaluate(() => document.querySelector('.sidebar').getBoundingClientRect().width);
  const handle = await page.$eval('#sidebar-handle', (h) => { const r = h.getBoundingClientRect(); return { x: r.x + r.width / 2, y: r.y + 200 }; });
  await page.mouse.move(handle.x, handle.y);
  await page.mouse.down();
  await page.mouse.move(handle.x + 120, handle.y, { steps: 5 });
  await page.mouse.up();
  const after = await page.evaluate(() => document.querySelector('.sidebar').getBoundingClientRect().width);
  assert.ok(Math.abs(after - before - 120) < 4, `sidebar ${before} → ${after}`);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= innerWidth), 'no horizontal scroll');

  const scenario = JSON.parse(await editorText(page));
  scenario.name = 'my-saved-one';
  await setEditorText(page, JSON.stringify(scenario, null, 2));
  await until(async () => !(await page.isDisabled('#run-live')), 'valid');
  await page.click('#save-button');
  const option = await until(() => page.evaluate(() => [...document.querySelectorAll('#saved-scenarios option')].find((o) => o.textContent.startsWith('my-saved-one'))?.value), 'the saved entry');
  const stored = await api(env.server.url, 'GET', `/api/scenarios/${option.split(':')[1]}`);
  assert.equal(stored.scenario.name, 'my-saved-one');
  await page.selectOption('#preset-select', 'paper-fig3');
  await until(async () => JSON.parse(await editorText(page)).name === 'paper-fig3', 'fig3 loaded');
  await page.selectOption('#preset-select', option);
  await until(async () => JSON.parse(await editorText(page)).name === 'my-saved-one', 'the saved scenario back');
  await screenshot(page, 'saved-scenarios');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('quick edit writes gains, t_end, the region and a follower generator into the JSON in place', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await until(async () => !(await page.isDisabled('#run-live')), 'valid');
  const before = await editorText(page);
  await page.click('#quick-form summary');
  await page.fill('#qf-alpha', '6');
  await page.fill('#qf-t_end', '100');
  await page.click('#qf-apply');
  await until(async () => JSON.parse(await editorText(page)).gains.alpha === 6, 'α written');
  let now = await editorText(page);
  assert.equal(JSON.parse(now).sim.t_end, 100);
  assert.equal(now.split('\n').length, before.split('\n').length, 'the layout is kept');
  assert.equal(now, before.replace('"alpha": 4,', '"alpha": 6,').replace('"t_end": 470,', '"t_end": 100,'));

  await page.fill('#qf-x1', '40');
  await page.fill('#qf-margin', '1');
  await page.click('#qf-apply');
  await until(async () => JSON.parse(await editorText(page)).region.outer.x[1] === 40, 'the region written');
  now = JSON.parse(await editorText(page));
  assert.deepEqual(now.region.inner, { x: [-9, 39], y: [-14, 14] });

  await page.fill('#qf-followers', '12');
  await page.fill('#qf-radius', '3');
  await page.click('#qf-apply');
  await until(async () => JSON.parse(await editorText(page)).robots.initial.generator?.followers === 12, 'the generator');
  now = JSON.parse(await editorText(page));
  assert.deepEqual(now.formation.h, { generator: { kind: 'circle', radius: 3, angular_velocity: 0 } });
  assert.equal(now.topology.generator.kind, 'ring');
  await until(async () => /✓ scenario is valid/.test(await page.textContent('#validation')), 'a valid 12-follower scenario');
  // The generated ring has no edge list in the text: the arrows come from the engine's expansion.
  await page.check('#show-graph');
  const edges = await until(() => page.evaluate(() => (window.guk.scene.edges.length === 13 ? window.guk.scene.edges : null)), 'the ring\'s 12 edges and the leader link');
  const has = (e) => edges.some(([a, b]) => a === e[0] && b === e[1]);
  assert.ok(has([0, 1]) && has([1, 2]) && has([12, 1]), `the leader link, 2 hears 1, 1 hears 12: ${JSON.stringify(edges)}`);
  await screenshot(page, 'quick-form');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('plots: four resizable panels, a cursor readout, several robots\' torques, the min distance, exports', async () => {
  const id = await storedRun(loadPreset('paper-fig6'));
  const { page, context, consoleErrors } = await replayOf(id);
  const heights = () => page.$$eval('.plot-box', (b) => b.map((x) => x.getBoundingClientRect().height));
  const h0 = await heights();
  assert.equal(h0.length, 4);
  assert.ok(h0.every((h) => h > 150), `panels ${h0}`);
  const panelBefore = await page.$eval('.plots', (p) => p.getBoundingClientRect().height);
  const handle = await page.$eval('#plots-handle', (h) => { const r = h.getBoundingClientRect(); return { x: r.x + 300, y: r.y + r.height / 2 }; });
  await page.mouse.move(handle.x, handle.y);
  await page.mouse.down();
  await page.mouse.move(handle.x, handle.y - 100, { steps: 5 });
  await page.mouse.up();
  const h1 = await heights();
  // The panel grows by the drag; its plots grow with it once past their minimum height.
  const panel = () => page.$eval('.plots', (p) => p.getBoundingClientRect().height);
  const p1 = await panel();
  assert.ok(p1 > panelBefore + 80, `the plots panel taller after the drag: ${panelBefore} → ${p1}`);
  assert.ok(h1[0] > h0[0] && h1.every((h, k) => h >= h0[k]), `plots taller after the drag: ${h0} → ${h1}`);

  // The readout shows the values under the cursor.
  const box = await page.$eval('#plot-error .u-over', (o) => { const r = o.getBoundingClientRect(); return { x: r.x + r.width * 0.3, y: r.y + r.height / 2 }; });
  await page.mouse.move(box.x, box.y);
  await until(async () => /^t = [\d.]+ s · ‖e‖ = Σ‖eᵢ‖ [-\d.e]+ · ‖e₁‖/.test(await page.textContent('#plot-error ~ .readout, .plot-box:first-child .readout')), 'the readout');

  // Several robots' torques.
  await page.fill('#torque-more', '2, 4');
  await page.press('#torque-more', 'Enter');
  const labels = await until(async () => {
    const l = await page.evaluate(() => window.guk.plots.uce.plot.series.slice(1).map((s) => s.label));
    return l.length === 6 ? l : null;
  }, 'six torque series');
  assert.deepEqual(labels, ['r1 right', 'r1 left', 'r2 right', 'r2 left', 'r4 right', 'r4 left']);
  const r4 = await page.evaluate(() => window.guk.plots.uce.plot.data[5][100]);
  const samples = await api(env.server.url, 'GET', `/api/runs/${id}/samples?format=json&from=10&to=10`);
  const row = samples.rows.find((r) => r[1] === 4);
  assert.equal(r4, row[samples.columns.indexOf('uce_r')], 'robot 4 right wheel at t = 10 from the stored samples');

  // The smallest distance between robots at t = 10, against the stored positions.
  const expected = (() => {
    let best = Infinity;
    const p = samples.rows.map((r) => [r[2], r[3]]);
    for (let i = 0; i < p.length; i++) for (let j = i + 1; j < p.length; j++) best = Math.min(best, Math.hypot(p[i][0] - p[j][0], p[i][1] - p[j][1]));
    return best;
  })();
  const shown = await page.evaluate(() => window.guk.plots.distance.plot.data[1][100]);
  assert.ok(Math.abs(shown - expected) < 1e-5, `min distance ${shown} vs ${expected}`);

  // Exports: PNG, SVG and CSV of a plot, PNG and SVG of the scene.
  const png = await downloaded(page, () => page.click('.plot-export[data-plot=error] button[data-format=png]'));
  assert.equal(png.bytes.subarray(0, 4).toString('hex'), '89504e47', png.name);
  const svg = await downloaded(page, () => page.click('.plot-export[data-plot=uce] button[data-format=svg]'));
  const svgText = svg.bytes.toString('utf8');
  assert.match(svgText, /^<svg xmlns="http:\/\/www.w3.org\/2000\/svg"/);
  assert.equal((svgText.match(/<path class="series"[^>]* d="M/g) || []).length, 6, 'one path per torque series');
  const csv = await downloaded(page, () => page.click('.plot-export[data-plot=distance] button[data-format=csv]'));
  const lines = csv.bytes.toString('utf8').trim().split('\n');
  assert.equal(lines[0], `t,run${id}_min_distance`);
  assert.equal(lines.length, 4702, 'a header and one row per frame');
  // From the stored positions in double precision; the page's poses are single precision.
  assert.ok(Math.abs(Number(lines[101].split(',')[1]) - expected) < 1e-9, `CSV min distance ${lines[101]} vs ${expected}`);
  const scenePng = await downloaded(page, () => page.click('#scene-png'));
  assert.equal(scenePng.bytes.subarray(0, 4).toString('hex'), '89504e47');
  const sceneSvg = (await downloaded(page, () => page.click('#scene-svg'))).bytes.toString('utf8');
  assert.match(sceneSvg, /stroke-dasharray="8 5"/, 'the dashed outer boundary');
  assert.ok((sceneSvg.match(/<path /g) || []).length > 10, 'robots, trails and region as paths');
  await screenshot(page, 'plots-four-panels');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('scene: palette by id, colour by ‖eᵢ‖ with a legend, click to inspect, graph arrows', async () => {
  const id = await storedRun(loadPreset('paper-fig6'));
  const { page, context, consoleErrors } = await replayOf(id);
  await page.$eval('#scrubber', (s) => { s.value = '30'; s.dispatchEvent(new Event('input')); });
  const colours = await page.evaluate(async () => {
    const { PALETTE } = await import('/js/palette.js');
    return PALETTE;
  });
  assert.equal(new Set(colours).size, 24, 'distinct colours for 24 robots');
  const pixel = (i) => page.evaluate((k) => {
    const s = window.guk.scene;
    s.draw();
    const f = s.currentFrame();
    const [x, y] = s.toScreen(f.pose[3 * k], f.pose[3 * k + 1]);
    const d = s.context.getImageData(Math.round(x * s.ratio), Math.round(y * s.ratio), 1, 1).data;
    return `#${[d[0], d[1], d[2]].map((v) => v.toString(16).padStart(2, '0')).join('')}`;
  }, i);
  assert.equal(await pixel(1), colours[0]);
  assert.equal(await pixel(2), colours[1]);

  await page.selectOption('#color-mode', 'error');
  const byError = await page.evaluate(async () => {
    const { ERROR_COLORS } = await import('/js/palette.js');
    const s = window.guk.scene;
    const f = s.currentFrame();
    const e = [...f.e].slice(1);
    const worst = 1 + e.indexOf(Math.max(...e));
    const best = 1 + e.indexOf(Math.min(...e));
    const range = [Math.min(...e), Math.max(...e)];
    return { worst: s.colorOf(worst, f, range), best: s.colorOf(best, f, range), hot: ERROR_COLORS[15], cold: ERROR_COLORS[0], worstId: worst };
  });
  assert.equal(byError.worst, byError.hot);
  assert.equal(byError.best, byError.cold);
  assert.equal(await pixel(byError.worstId), byError.hot);
  await screenshot(page, 'scene-colour-by-error');

  // Click robot 3: the inspector shows its stored state at the frame shown.
  const where = await page.evaluate(() => {
    const s = window.guk.scene;
    const f = s.currentFrame();
    const [x, y] = s.toScreen(f.pose[9], f.pose[10]);
    const r = s.canvas.getBoundingClientRect();
    return { x: r.x + x, y: r.y + y, t: f.t };
  });
  await page.mouse.click(where.x, where.y);
  await until(async () => (await page.textContent('#inspector .title')) === 'robot 3' && /m\/s/.test(await page.textContent('#inspector')), 'the inspector');
  const samples = await api(env.server.url, 'GET', `/api/runs/${id}/samples?format=json&from=${where.t}&to=${where.t}`);
  const row = samples.rows.find((r) => r[1] === 3);
  const text = await page.textContent('#inspector');
  assert.ok(text.includes(String(+row[samples.columns.indexOf('vx')].toPrecision(5))), `vx of robot 3 in ${text}`);
  assert.ok(text.includes(String(+row[samples.columns.indexOf('e_norm')].toPrecision(5))), `‖e₃‖ in ${text}`);
  await page.click('#inspector .plot-robot');
  await until(() => page.evaluate(() => window.guk.plots.robotSelect.value === '3'), 'its torques plotted');
  await screenshot(page, 'scene-inspector');

  // The communication graph as arrows: the drawing changes, and each edge is one arrow.
  const digest = () => page.evaluate(() => { window.guk.scene.draw(); return window.guk.scene.canvas.toDataURL().length; });
  const without = await digest();
  await page.check('#show-graph');
  assert.notEqual(await digest(), without);
  const arrows = await page.evaluate(async () => {
    const { sceneSvg } = await import('/js/scene-export.js');
    const text = await sceneSvg(window.guk.scene).text();
    const heads = text.match(/<path d="[^"]*" fill="rgba\(71, 84, 103, 0.75\)"/);
    return heads ? (heads[0].match(/Z/g) || []).length : 0;
  });
  const scenario = loadPreset('paper-fig6');
  assert.ok(arrows > 0 && arrows <= scenario.topology.edges.length + scenario.topology.leader.length, `arrow heads ${arrows}`);
  await screenshot(page, 'scene-graph-arrows');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('smooth trails: frames the stream skipped at high speed are filled from the stored samples', async () => {
  const { page, context, consoleErrors } = await openPage(env.browser, env.server.url);
  await until(async () => !(await page.isDisabled('#run-live')), 'valid');
  await page.selectOption('#speed', '100');
  await page.click('#run-live');
  const id = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run');
  await until(() => page.evaluate(() => window.guk.state.data?.latest?.t > 60), 'a minute of simulated time', 30_000);
  // At 100× the stream brings a frame every ~1.7 simulated seconds; the first 50 s hold 501
  // stored frames (dt_out 0.1), all of which the trail gets once the fill has read them.
  const got = await until(() => page.evaluate(() => {
    const d = window.guk.state.data;
    const drawn = d.frames.filter((f) => f.t <= 50 + 1e-9).length;
    return drawn === 501 ? { drawn, received: d.received, latest: d.latest.t } : null;
  }), 'the filled trail', 30_000);
  const streamed = await page.evaluate(() => window.guk.framesReceived);
  assert.ok(streamed < got.latest / 0.1 / 3, `the stream skipped frames: ${streamed} for ${got.latest} s`);
  await screenshot(page, 'trails-filled');
  await until(() => page.evaluate(() => window.guk.state.mode === 'replay'), 'the end (470 s at 100×)', 30_000);
  assert.ok(id > 0);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('record: the scene\'s animation downloads as a WebM clip', async () => {
  const id = await storedRun(loadPreset('paper-fig6'));
  const { page, context, consoleErrors } = await replayOf(id);
  await page.click('#record');
  assert.match(await page.textContent('#record'), /Stop/);
  await page.waitForTimeout(1500);
  const clip = await downloaded(page, () => page.click('#record'));
  assert.match(clip.name, /\.webm$/);
  assert.equal(clip.bytes.subarray(0, 4).toString('hex'), '1a45dfa3', 'an EBML (WebM) file');
  assert.ok(clip.bytes.length > 2000, `${clip.bytes.length} bytes`);
  await screenshot(page, 'record-webm');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a replay at 1280×720: scene, four plots and the controls fit without page scroll', async () => {
  const id = await storedRun(loadPreset('paper-fig6'));
  const { page, context, consoleErrors } = await replayOf(id, { width: 1280, height: 720 });
  await page.$eval('#scrubber', (s) => { s.value = '600'; s.dispatchEvent(new Event('input')); });
  const box = await page.evaluate(() => {
    const r = (el) => el.getBoundingClientRect();
    return {
      scroll: [document.documentElement.scrollWidth, document.documentElement.scrollHeight],
      scene: r(document.getElementById('scene')),
      plots: [...document.querySelectorAll('.plot')].map((p) => r(p)),
      panel: r(document.querySelector('.plots')),
      tools: r(document.querySelector('.scene-tools')),
      hud: r(document.getElementById('hud-time')),
      controls: r(document.getElementById('controls')),
    };
  });
  assert.ok(box.scroll[0] <= 1280 && box.scroll[1] <= 720, `page scrolls: ${box.scroll}`);
  assert.ok(box.scene.height > 200 && box.scene.width > 600, `scene ${box.scene.width}×${box.scene.height}`);
  // Every plot keeps its height; the first row is on screen and the panel scrolls to the rest.
  for (const p of box.plots) assert.ok(p.height > 90 && p.right <= 1280, `plot ${p.width}×${p.height}`);
  for (const p of box.plots.slice(0, 2)) assert.ok(p.bottom <= 720, `first-row plot at ${p.bottom}`);
  assert.ok(box.panel.bottom <= 720, 'the plots panel ends on screen');
  assert.ok(box.tools.left >= box.hud.right || box.tools.top >= box.hud.bottom, 'the scene tools leave the HUD readable');
  assert.ok(box.controls.height < 80, `controls in two rows: ${box.controls.height}`);
  await screenshot(page, 'replay-1280x720');
  assert.deepEqual(consoleErrors, []);
  await context.close();
});
