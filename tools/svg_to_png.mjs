// Converts every SVG file in a folder into a PNG beside it (same name, .png), rendered by Debian's
// headless Chromium through playwright-core (report/node_modules): the only place twip uses a
// browser for figures; `twip ... --figures DIR` itself writes SVG only.
// Usage: node tools/svg_to_png.mjs DIR [SCALE]   (SCALE: device pixels per SVG pixel, default 2)
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const [dir, scaleArg] = process.argv.slice(2);
if (!dir) {
  console.error('usage: node tools/svg_to_png.mjs DIR [SCALE]');
  process.exit(2);
}
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const { chromium } = await import(pathToFileURL(path.join(root, 'report/node_modules/playwright-core/index.mjs')).href);
const scale = Number(scaleArg || 2);
const files = fs.readdirSync(dir).filter((f) => f.endsWith('.svg')).sort();
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'twip-svg-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking'],
  deviceScaleFactor: scale,
});
let failed = 0;
try {
  await context.route('**/*', (route) => (route.request().url().startsWith('file:') ? route.continue() : route.abort()));
  const page = await context.newPage();
  for (const f of files) {
    const errors = [];
    const onError = (m) => { if (m.type() === 'error') errors.push(m.text()); };
    page.on('console', onError);
    const file = path.resolve(dir, f);
    await page.goto(pathToFileURL(file).href);
    // An SVG that is not well-formed XML shows Chromium's parse-error page instead of an <svg> root.
    const size = await page.evaluate(() => {
      const svg = document.documentElement;
      if (svg.nodeName !== 'svg' || document.querySelector('parsererror')) return null;
      return { width: Number(svg.getAttribute('width')), height: Number(svg.getAttribute('height')) };
    });
    page.off('console', onError);
    if (!size || errors.length) {
      console.error(`${f}: not a valid SVG ${errors.join(' ')}`);
      failed++;
      continue;
    }
    await page.setViewportSize({ width: Math.ceil(size.width), height: Math.ceil(size.height) });
    await page.screenshot({ path: file.replace(/\.svg$/, '.png'), clip: { x: 0, y: 0, width: size.width, height: size.height } });
  }
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
console.log(`${files.length - failed} of ${files.length} SVG files converted to PNG in ${dir}`);
process.exit(failed ? 1 : 0);
