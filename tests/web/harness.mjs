// Shared set-up of the browser tests: the real `guk serve` on an ephemeral port with a fresh
// database and the repository's web/ as its root, and Debian's chromium driven by playwright-core.

import { spawn } from 'node:child_process';
import { before, after } from 'node:test';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

export const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(repo, 'web', 'package.json'));
const { chromium } = require('playwright-core');

export const screenshotDir = process.env.GUK_SCREENSHOT_DIR || path.join(repo, 'build', 'screenshots');
export const CSV_HEADER = 't,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,region_active';

const CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export const binary = path.resolve(repo, process.env.GUK_BINARY || 'build/server/guk');

// Starts `guk serve --port 0` and resolves with {url, stop} once it has printed where it listens.
// With {port, dir} it starts on that port with that folder's database (a restart: stop it with
// {keep: true} first); {child} is the process, for signals (SIGSTOP: a server that hangs).
// env: more of its environment (GUK_TOKEN, say).
export async function startServer({ port = 0, dir: given = null, env = {} } = {}) {
  if (!fs.existsSync(binary)) throw new Error(`no guk binary at ${binary} (set GUK_BINARY)`);
  const dir = given || fs.mkdtempSync(path.join(os.tmpdir(), 'guk-web-test-'));
  const child = spawn(binary, ['serve', '--host', '127.0.0.1', '--port', String(port), '--db', path.join(dir, 'guk.db'), '--web', path.join(repo, 'web')],
    { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...env } });
  let output = '';
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`guk serve printed no URL within 20 s:\n${output}`)), 20_000);
    const look = (chunk) => {
      output += chunk;
      const m = /(http:\/\/(?:127\.0\.0\.1|localhost|\[::1\]):\d+)/.exec(output);
      if (m) {
        clearTimeout(timer);
        resolve(`${m[1]}/`);
      }
    };
    child.stdout.on('data', look);
    child.stderr.on('data', look);
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`guk serve exited with ${code}:\n${output}`));
    });
  });
  child.removeAllListeners('exit');
  const stop = async ({ keep = false, signal = 'SIGTERM' } = {}) => {
    if (child.exitCode === null && child.signalCode === null) {
      child.kill('SIGCONT'); // a stopped process cannot handle SIGTERM
      child.kill(signal);
      await new Promise((resolve) => {
        const timer = setTimeout(() => { child.kill('SIGKILL'); resolve(); }, 5000);
        child.on('exit', () => { clearTimeout(timer); resolve(); });
      });
    }
    if (!keep) fs.rmSync(dir, { recursive: true, force: true });
  };
  return { url, stop, output: () => output, child, dir, port: Number(new URL(url).port) };
}

export async function launchBrowser() {
  return chromium.launch({ executablePath: process.env.GUK_CHROMIUM || '/usr/bin/chromium', args: CHROMIUM_FLAGS });
}

// A page that records every console error and uncaught exception.
// `prepare(page)` runs before the page is loaded (to route its requests, say).
export async function openPage(browser, url, viewport = { width: 1440, height: 900 }, prepare = async () => {}) {
  const context = await browser.newContext({ viewport, acceptDownloads: true });
  const page = await context.newPage();
  await prepare(page);
  const consoleErrors = [];
  // Everything the page loads must come from guk serve: no CDN, works offline.
  const external = [];
  const origin = new URL(url).origin;
  page.on('request', (r) => {
    const u = r.url();
    if (!u.startsWith(origin) && !u.startsWith('data:')) external.push(u);
  });
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(`uncaught: ${e.message}`));
  await page.goto(url);
  // Ready: presets listed, the default scenario validated and its diagnostics shown.
  await page.waitForSelector('#diagnostics dl', { timeout: 20_000 });
  return { page, context, consoleErrors, external };
}

export async function screenshot(page, name) {
  fs.mkdirSync(screenshotDir, { recursive: true });
  const file = path.join(screenshotDir, `${name}.png`);
  await page.screenshot({ path: file });
  return file;
}

// token: sent as `Authorization: Bearer …` (a server started with GUK_TOKEN).
export async function api(url, method, route, body, { token = null } = {}) {
  const headers = body ? { 'Content-Type': 'application/json' } : {};
  if (token) headers.Authorization = `Bearer ${token}`;
  const response = await fetch(new URL(route, url), { method, headers, body: body ? JSON.stringify(body) : undefined });
  const text = await response.text();
  let data = text;
  try { data = JSON.parse(text); } catch { /* CSV or empty */ }
  if (!response.ok) throw new Error(`${method} ${route}: ${response.status} ${text}`);
  return data;
}

// Polls fn until it returns a truthy value.
export async function until(fn, what, timeout = 20_000, every = 100) {
  const end = Date.now() + timeout;
  for (;;) {
    const value = await fn();
    if (value) return value;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, every));
  }
}

// The scenario editor's text (CodeMirror: a contenteditable, not a form field).
export function editorText(page) {
  return page.evaluate(() => window.guk.panel.editor.text);
}

// Replaces the editor's text as typing would (one user edit: validation follows).
export async function setEditorText(page, text) {
  await page.evaluate((t) => {
    const view = window.guk.panel.editor.view;
    view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: t } });
  }, text);
}

// The 1-based lines of the editor that carry an error underline.
export function errorLines(page) {
  return page.evaluate(() => {
    const editor = window.guk.panel.editor;
    return [...editor.badLines].sort((a, b) => a - b);
  });
}

export function loadPreset(name) {
  return JSON.parse(fs.readFileSync(path.join(repo, 'engine', 'presets', `${name}.json`), 'utf8'));
}

// Starts the real server and a browser before a test file's tests and stops both after them;
// the returned object holds them as `server` and `browser` once the tests run.
export function withServerAndBrowser() {
  const env = {};
  before(async () => {
    env.server = await startServer();
    env.browser = await launchBrowser();
  });
  after(async () => {
    await env.browser?.close();
    await env.server?.stop();
  });
  return env;
}
