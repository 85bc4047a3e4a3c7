// Bug 4: the server goes away (hangs, restarts) or the stream drops while a live run is on
// screen. The page says "server unreachable — retrying" without a pile of banners, and when the
// server is back it follows the live run again if the run still goes on.

import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, openPage, screenshot, until } from './harness.mjs';

let browser = null;
const servers = [];
after(async () => {
  await browser?.close();
  for (const s of servers) await s.stop();
});

async function liveFig6(page) {
  await until(async () => !(await page.isDisabled('#run-live')), 'the run button');
  await page.selectOption('#speed', '2');
  await page.click('#run-live');
  const id = await until(() => page.evaluate(() => window.guk.state.run?.id), 'a run id');
  await until(() => page.evaluate(() => window.guk.framesReceived > 5), 'frames');
  return id;
}
const latestT = (page) => page.evaluate(() => window.guk.state.data?.latest?.t ?? 0);
const statusBar = (page) => page.textContent('#server-status');
const banners = (page) => page.$$eval('.error-banner', (b) => b.map((x) => x.textContent));

test('a server that hangs: unreachable — retrying, then the live run goes on', async () => {
  browser ??= await launchBrowser();
  const server = await startServer();
  servers.push(server);
  const { page, context, consoleErrors } = await openPage(browser, server.url);
  const id = await liveFig6(page);
  server.child.kill('SIGSTOP');
  await until(async () => (await statusBar(page)) === 'server unreachable — retrying', 'the unreachable notice', 20_000);
  assert.match(await page.textContent('#run-status'), /server unreachable — retrying/);
  assert.deepEqual(await banners(page), [], 'no banners over the canvas');
  await screenshot(page, 'bug4-server-hangs');
  server.child.kill('SIGCONT');
  await until(async () => /^server ok/.test(await statusBar(page)), 'server ok again', 20_000);
  const t0 = await latestT(page);
  await until(async () => (await latestT(page)) > t0 + 0.5, 'live frames again', 20_000);
  assert.equal(await page.evaluate(() => window.guk.state.run.id), id);
  assert.equal(await page.evaluate(() => window.guk.state.mode), 'live');
  assert.deepEqual(await banners(page), []);
  // Chromium logs the failed health requests itself; nothing else may be an error.
  assert.deepEqual(consoleErrors.filter((e) => !/Failed to load resource|ERR_|net::/.test(e)), []);
  await context.close();
});

test('a dropped stream: the page joins the live run again as a late viewer', async () => {
  browser ??= await launchBrowser();
  const server = await startServer();
  servers.push(server);
  const { page, context, consoleErrors } = await openPage(browser, server.url);
  const id = await liveFig6(page);
  const before = await page.evaluate(() => window.guk.state.stream);
  assert.ok(before);
  // As a proxy that cuts the connection would: the socket closes, the run goes on.
  await page.evaluate(() => window.guk.state.stream.socket.close(4000, 'cut'));
  await until(() => page.evaluate(() => window.guk.state.stream && !window.guk.state.streamLost), 'a new stream', 20_000);
  const t0 = await latestT(page);
  await until(async () => (await latestT(page)) > t0 + 0.5, 'frames on the new stream', 20_000);
  assert.equal(await page.evaluate(() => window.guk.state.run.id), id);
  assert.equal(await page.evaluate(() => window.guk.state.data.frames[0].t), 0, 'the frames so far were fetched again');
  assert.deepEqual(await banners(page), []);
  assert.deepEqual(consoleErrors, []);
  await context.close();
});

test('a server restart: unreachable, then the run is shown as the server left it', async () => {
  browser ??= await launchBrowser();
  const first = await startServer();
  const { page, context, consoleErrors } = await openPage(browser, first.url);
  const id = await liveFig6(page);
  await first.stop({ keep: true, signal: 'SIGINT' });
  await until(async () => (await statusBar(page)) === 'server unreachable — retrying', 'the unreachable notice', 20_000);
  assert.ok((await banners(page)).length <= 1, `at most one banner: ${await banners(page)}`);
  const second = await startServer({ port: first.port, dir: first.dir });
  servers.push(second);
  await until(async () => /^server ok/.test(await statusBar(page)), 'server ok again', 30_000);
  // SIGINT ends a live run as interrupted: it no longer goes on, so it is replayed from storage.
  await until(() => page.evaluate(() => window.guk.state.run?.status === 'interrupted' && window.guk.state.mode === 'replay'), 'the interrupted run', 20_000);
  assert.equal(await page.evaluate(() => window.guk.state.run.id), id);
  await until(async () => /interrupted/.test(await page.textContent('#run-status')), 'the status line says interrupted', 5_000);
  await screenshot(page, 'bug4-server-restarted');
  assert.deepEqual(consoleErrors.filter((e) => !/Failed to load resource|ERR_|net::|WebSocket/.test(e)), []);
  await context.close();
});
