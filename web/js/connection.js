// Is the server there? GET /api/health every few seconds (with a timeout: a server that hangs
// answers nothing at all) and at once when a stream closes unexpectedly. While it is away the
// top bar says "server unreachable — retrying", network errors do not pile up as banners, and
// when it answers again the page is told (app.js then follows the live run again if it is
// still going).

import { api } from './api.js';
import { setOffline } from './errors.js';

const EVERY_MS = 2000;
const TIMEOUT_MS = 4000;
// A refused connection is certain at once; a slow answer may be a busy server on a loaded
// machine, so only this many in a row count as unreachable.
const SLOW_ANSWERS = 2;

export class Connection {
  constructor({ onBack, onLost }) {
    this.el = document.getElementById('server-status');
    this.onBack = onBack;
    this.onLost = onLost;
    this.ok = null;       // null until the first answer
    this.checking = false;
    this.timer = null;
  }

  start() {
    this.check();
  }

  // A stream closed or a request failed: look now instead of at the next tick.
  suspect() {
    clearTimeout(this.timer);
    this.check();
  }

  async check() {
    if (this.checking) return;
    this.checking = true;
    let health = null;
    let slow = false;
    try {
      health = await withTimeout(api.health(), TIMEOUT_MS);
    } catch (error) {
      slow = error.timeout === true;
    }
    this.checking = false;
    this.slow = slow ? (this.slow || 0) + 1 : 0;
    if (health && health.status) this.up(health);
    else if (!slow || this.slow >= SLOW_ANSWERS) this.down();
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.check(), EVERY_MS);
  }

  up(health) {
    const wasDown = this.ok === false;
    this.ok = true;
    setOffline(false);
    this.el.textContent = `server ${health.status}${health.version ? ` · v${health.version}` : ''}`;
    this.el.className = 'server-status ok';
    if (wasDown) this.onBack?.();
  }

  down() {
    const wasUp = this.ok !== false;
    this.ok = false;
    setOffline(true);
    this.el.textContent = 'server unreachable — retrying';
    this.el.className = 'server-status bad';
    if (wasUp) this.onLost?.();
  }
}

function withTimeout(promise, ms) {
  let timer;
  return Promise.race([
    promise,
    new Promise((_, reject) => { timer = setTimeout(() => reject(Object.assign(new Error(`no answer within ${ms} ms`), { timeout: true })), ms); }),
  ]).finally(() => clearTimeout(timer));
}
