// Opens the reports of `twip reproduce ghaffari2015` and `twip reproduce appendix-a` (written by
// tests/reproduce_test.sh) in Debian's headless Chromium (playwright-core, no downloaded browser)
// from file:// with every other request aborted, and checks: no errors, the claim tables with a
// verdict in every row (and the same counts as reproduction.json), the number of plots, the point
// counts, the 3-D view and its play button; then opens every SVG of --figures and checks it is
// well-formed with one polyline per series that has points (and has its PNG beside it).
// Usage: node browser_test.mjs OUT_DIR SOURCE_DIR   (screenshots go to OUT_DIR/screenshots; with
// TWIP_UPDATE_FIGURES=1 also to docs/figures/reproduce-*.png)
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { check, collectErrors, finish, launchBrowser } from '../browser_common.mjs';

const [out, src] = process.argv.slice(2);

const VERDICTS = ['reproduced', 'differs', 'not reproduced'];
const reports = [
  // figures: plots in the page; tables: claim/coefficient tables; views: experiments with a 3-D
  // view.
  { key: 'ghaffari2015', dir: 'ghaffari2015', figures: 14, tables: 8, views: 2, runs: 4 },
  { key: 'appendix-a', dir: 'appendix-a', figures: 8, tables: 11, views: 0, runs: 0 },
];

function csvRows(dir) {
  const text = fs.readFileSync(path.join(dir, 'timeseries.csv'), 'utf8');
  return text.split('\n').filter((l) => l.length).length - 1;
}

const shots = path.join(out, 'screenshots');
fs.mkdirSync(shots, { recursive: true });
const { context, blocked, close } = await launchBrowser(src);

try {
  for (const rep of reports) {
    const dir = path.join(out, rep.dir);
    const json = JSON.parse(fs.readFileSync(path.join(dir, 'reproduction.json'), 'utf8'));
    const page = await context.newPage();
    const errors = collectErrors(page);
    const before = blocked.length;
    await page.goto(pathToFileURL(path.join(dir, 'report.html')).href);
    await page.waitForFunction(() => window.twipReport &&
      (window.twipReport.paintedMs || window.twipReport.error));
    const info = await page.evaluate(() => {
      const api = window.twipReport;
      const rows = [...document.querySelectorAll('table.claims tbody tr')].map((tr) => ({
        verdict: tr.querySelector('td.verdict')?.textContent ?? null,
        cells: [...tr.children].map((td) => td.textContent),
      }));
      return {
        ready: api.ready, error: api.error, has3d: api.has3d, rep: api.reproduction,
        charts: api.charts.map((c) => ({ id: c.id, kind: c.kind, traces: c.traces })),
        rendered: document.querySelectorAll('.uplot').length,
        claimTables: document.querySelectorAll('table.claims').length,
        rows,
        canvases: document.querySelectorAll('.canvas3d canvas').length,
        runSections: document.querySelectorAll('details.run').length,
        title: document.title,
        help: document.querySelector('header p.help')?.textContent ?? '',
        data: (({ schema_version: schema, verdict_words: words }) => ({ schema, words }))(
          JSON.parse(document.getElementById('twip-data').textContent)),
      };
    });
    const name = `${rep.key}:`;
    check(`${name} page built`, info.ready, info.error);
    check(`${name} no console or page errors`, errors.length === 0, errors.join(' | '));
    check(`${name} nothing fetched from the network`, blocked.length === before,
      blocked.slice(before).join(' '));
    check(`${name} title`, info.title === json.title, info.title);
    check(`${name} schema version 1`, info.data.schema === 1, String(info.data.schema));
    check(`${name} the verdict words of the page`,
      JSON.stringify(info.data.words) === JSON.stringify(VERDICTS),
      JSON.stringify(info.data.words));
    check(`${name} number of plots`,
      info.charts.length === rep.figures && info.rendered === rep.figures &&
      info.rep.figures === rep.figures,
      `${info.charts.length} (${info.rendered} drawn), expected ${rep.figures}`);
    check(`${name} number of claim tables`, info.claimTables === rep.tables,
      `${info.claimTables}, expected ${rep.tables}`);
    check(`${name} claim rows present`, info.rows.length > 5, String(info.rows.length));
    const bad = info.rows.filter((r) => !VERDICTS.includes(r.verdict));
    check(`${name} a verdict in every row`, bad.length === 0, JSON.stringify(bad.slice(0, 3)));
    const empty = info.rows.filter((r) => r.cells.slice(0, 3).some((c) => !c.trim()));
    check(`${name} claim, paper and measured filled in every row`, empty.length === 0,
      JSON.stringify(empty.slice(0, 3)));
    const counts = Object.fromEntries(VERDICTS.map((v) =>
      [v, info.rows.filter((r) => r.verdict === v).length]));
    check(`${name} verdict counts equal reproduction.json`,
      VERDICTS.every((v) => counts[v] === json.verdicts[v]),
      `${JSON.stringify(counts)} vs ${JSON.stringify(json.verdicts)}`);
    check(`${name} 3-D views`, info.canvases === rep.views,
      `${info.canvases}, expected ${rep.views}`);
    check(`${name} the help line names the 3-D controls only with a 3-D view`,
      info.help.includes('3-D:') === (rep.views > 0) && info.help.startsWith('Plots:'), info.help);
    check(`${name} run tables`, info.runSections === rep.runs, String(info.runSections));
    // Point counts: run-based series have the full CSV length, and at most ~4000 are shown.
    const runRows = (json.run_folders || []).map((r) => csvRows(r.dir));
    for (const c of info.charts) {
      for (const tr of c.traces) {
        check(`${name} ${c.id} ${tr.name} at most ~4000 shown`,
          tr.n_shown <= 4002 && tr.n_shown > 0, String(tr.n_shown));
        if (tr.run >= 0) {
          check(`${name} ${c.id} ${tr.name} full point count = CSV rows`,
            tr.n_full === runRows[tr.run], `${tr.n_full} vs ${runRows[tr.run]}`);
        }
      }
    }
    if (rep.views) {
      const canvas = page.locator('.canvas3d canvas').first();
      const img0 = await canvas.screenshot();
      const t0 = await page.evaluate(() => window.twipReport.views[0].time());
      await page.locator('button.play').first().click();
      await page.waitForTimeout(900);
      await page.locator('button.play').first().click();
      const t1 = await page.evaluate(() => window.twipReport.views[0].time());
      const img1 = await canvas.screenshot();
      check(`${name} play advances the time`, t1 > t0, `${t0} -> ${t1}`);
      check(`${name} the 3-D picture changes`, !img0.equals(img1));
      await page.evaluate(() => window.twipReport.views.forEach((v) => v.setTime(0)));
    }
    const figure = `reproduce-${rep.key}`;
    await page.screenshot({ path: path.join(shots, `${rep.key}-full.png`), fullPage: true });
    const shot = path.join(shots, `${figure}.png`);
    await page.screenshot({ path: shot, clip: { x: 0, y: 0, width: 1400, height: 1500 },
      fullPage: true });
    if (process.env.TWIP_UPDATE_FIGURES === '1') {
      fs.copyFileSync(shot, path.join(src, 'docs/figures', `${figure}.png`));
    }
    await page.close();

    // The static figures: every SVG parses and has one polyline (at least) per series with
    // points; a PNG beside each.
    const figDir = path.join(dir, 'figures');
    const files = fs.existsSync(figDir) ? fs.readdirSync(figDir) : [];
    const svgs = files.filter((f) => f.endsWith('.svg'));
    check(`${name} one SVG per plot`, svgs.length === rep.figures,
      `${svgs.length}, expected ${rep.figures}`);
    check(`${name} a PNG beside each SVG`,
      svgs.every((f) => files.includes(f.replace(/\.svg$/, '.png'))) &&
      files.length === 2 * svgs.length, String(files.length));
    const svgPage = await context.newPage();
    for (const f of svgs) {
      await svgPage.goto(pathToFileURL(path.join(figDir, f)).href);
      const s = await svgPage.evaluate(() => ({
        root: document.documentElement.nodeName,
        parseError: !!document.querySelector('parsererror'),
        polylines: document.querySelectorAll('g.series polyline').length,
        legend: document.querySelectorAll('g.legend text').length,
        ticks: document.querySelectorAll('g.labels text').length,
      }));
      check(`${name} ${f} is well-formed SVG`, s.root === 'svg' && !s.parseError,
        JSON.stringify(s));
      check(`${name} ${f} has lines, a legend and tick labels`,
        s.polylines >= s.legend && s.legend > 0 && s.ticks >= 4,
        JSON.stringify(s));
    }
    await svgPage.close();
  }
} finally {
  await close();
}
finish(shots);
