// What the browser tests (tests/report/browser_test.mjs, tests/reproduce/browser_test.mjs) share:
// the pass/fail count, Debian's headless Chromium through playwright-core from
// SOURCE_DIR/src/report/web/node_modules (no downloaded browser) with every request other than
// file:// aborted and recorded, and the console and page errors of a page.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

let pass = 0, fail = 0;

// Counts a check; prints the failed ones.
export function check(name, ok, detail = '') {
  if (ok) pass++;
  else { fail++; console.log(`FAILED: ${name}${detail ? ': ' + detail : ''}`); }
}

// Prints where the screenshots are and the counts, and exits (status 1 if a check failed).
export function finish(shots) {
  console.log(`screenshots in ${shots}`);
  console.log(`${pass} passed, ${fail} failed`);
  process.exit(fail ? 1 : 0);
}

// Starts Chromium in a fresh profile. `blocked` collects the URLs of the aborted requests;
// close() closes the browser and removes the profile.
export async function launchBrowser(src) {
  const playwright = path.join(src, 'src/report/web/node_modules/playwright-core/index.mjs');
  const { chromium } = await import(pathToFileURL(playwright).href);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'twip-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1400, height: 900 },
  });
  const blocked = [];
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:')) return route.continue();
    blocked.push(url);
    return route.abort();
  });
  const close = async () => {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { context, blocked, close };
}

// The console errors and uncaught exceptions of `page` from now on (the array fills as they come).
export function collectErrors(page) {
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(e.message));
  return errors;
}
