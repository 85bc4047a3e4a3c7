// Takes docs/dashboard.png, the README's picture: the real `guk serve` (GUK_BINARY), Debian's
// chromium driven by playwright-core (web/node_modules), the Fig. 6 preset run live for a while.
//   GUK_BINARY=build/server/guk node docs/take-screenshot.mjs

import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer, launchBrowser, openPage, until } from '../tests/web/harness.mjs';

const out = path.join(path.dirname(fileURLToPath(import.meta.url)), 'dashboard.png');
const server = await startServer();
const browser = await launchBrowser();
try {
  const { page } = await openPage(browser, server.url);
  await page.selectOption('#preset-select', 'paper-fig6');
  await until(async () => !(await page.isDisabled('#run-live')), 'the run button');
  await page.selectOption('#speed', '20');
  await page.click('#run-live');
  await until(() => page.evaluate(() => (window.guk.state.data?.latest?.t ?? 0) > 60), 't > 60 s', 60_000);
  await page.screenshot({ path: out });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  await server.stop();
}
