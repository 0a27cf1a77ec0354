// Opens the reports written by tests/report_test.sh in Debian's headless Chromium (playwright-core,
// no downloaded browser) from file:// with every other request aborted, and checks what a person
// would: no errors, the plots and traces, the full point counts, the 3-D animation, the slider
// driving the plot cursor, markup shown as text, and the load time of a 100,001-row run.
// Usage: node browser_test.mjs OUT_DIR SOURCE_DIR   (screenshots go to OUT_DIR/screenshots;
// with TWIP_UPDATE_FIGURES=1 one per report type is also copied to docs/figures/report-*.png)
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { check, collectErrors, finish, launchBrowser } from '../browser_common.mjs';

const [out, src] = process.argv.slice(2);

// The floor path and phase portraits a report has when a run recorded both columns.
const PHASE_PAIRS = [['x', 'y'], ['x', 'x_dot'], ['y', 'y_dot'], ['theta', 'theta_dot'],
  ['gamma', 'gamma_dot']];
// Groups of columns, as docs/report.md states the rule (twip computes them; the page reads them).
const KNOWN_GROUPS = {
  x: 'position', y: 'position', theta: 'heading', theta_dot: 'heading', gamma: 'pitch',
  gamma_wrapped: 'pitch', u: 'speed', x_dot: 'speed', phi1_dot: 'wheels', tau1: 'inputs',
  V1: 'inputs', i1: 'motors', P_el: 'motors', E_total: 'energy', E_kin: 'energy', N1: 'forces',
  mu2: 'forces', x_c1: 'contacts',
  // the columns added to the "future" run
  gamma_est: 'pitch', gamma_ref: 'pitch', cmd1: 'inputs', x_dot_meas: 'speed',
  theta_meas: 'heading', foo: 'other',
};

function readCsvHeader(dir) {
  const text = fs.readFileSync(path.join(dir, 'timeseries.csv'), 'utf8');
  const lines = text.split('\n').filter((l) => l.length);
  const names = lines[0].split(',').map((c) => c.replace(/\[.*\]$/, ''));
  return { names: names.slice(1), rows: lines.length - 1 };
}

// What the page must draw for these run folders: the phase portraits whose columns a run
// recorded, the total energy, and one time plot per group present with a trace per recorded
// column of it. The groups are those the page data gives each column (`groupOf`).
function expected(runDirs, groupOf) {
  const runs = runDirs.map(readCsvHeader);
  const has = (n) => runs.some((r) => r.names.includes(n));
  const xy = PHASE_PAIRS.filter(([a, b]) => has(a) && has(b)).length;
  const groups = new Set(runs.flatMap((r) => r.names.map((n) => groupOf[n])));
  const traces = {};
  for (const g of groups) {
    traces[`chart-group-${g}`] =
      runs.reduce((s, r) => s + r.names.filter((n) => groupOf[n] === g).length, 0);
  }
  return { runs, charts: groups.size + xy + (has('E_total') ? 1 : 0), traces };
}

// The display rules and each column's group, from the data embedded in the page.
function pageRules() {
  const d = JSON.parse(document.getElementById('twip-data').textContent);
  return {
    schema: d.schema_version,
    groups: d.groups.map((g) => g.key),
    pairs: d.phase_pairs.map((p) => [p.x, p.y]),
    palette: d.palette,
    columns: d.runs.map((r) => r.columns.map((c) => ({ name: c.name, group: c.group }))),
  };
}

const reports = [
  { key: 'single', file: 'table6/report.html', runs: ['table6'], figure: 'report-single' },
  { key: 'compare', file: 'compare/report.html', runs: ['compare/modified', 'compare/conventional'],
    figure: 'report-compare' },
  { key: 'long', file: 'long/report.html', runs: ['long'], timed: true },
  { key: 'voltage', file: 'voltage/report.html', runs: ['voltage'], figure: 'report-voltage' },
  { key: 'xss', file: 'xss/report.html', runs: ['xss'], xss: true },
  { key: 'future', file: 'future/report.html', runs: ['future'] },
  { key: 'overlay', file: 'overlay.html', runs: ['compare/modified', 'compare/conventional'] },
];

const shots = path.join(out, 'screenshots');
fs.mkdirSync(shots, { recursive: true });
const { context, blocked, close } = await launchBrowser(src);
// Let the browser finish its own start-up work before timing anything.
const warm = await context.newPage();
await warm.goto('about:blank');
await warm.waitForTimeout(1500);
await warm.close();

const loadTimes = {};
try {
  for (const rep of reports) {
    const file = path.join(out, rep.file);
    const page = await context.newPage();
    const errors = collectErrors(page);
    const before = blocked.length;
    const t0 = Date.now();
    await page.goto(pathToFileURL(file).href);
    await page.waitForFunction(() => window.twipReport &&
      (window.twipReport.paintedMs || window.twipReport.error));
    const wall = Date.now() - t0;
    const info = await page.evaluate(() => ({
      ready: window.twipReport.ready,
      error: window.twipReport.error,
      loadMs: window.twipReport.loadMs,
      paintedMs: window.twipReport.paintedMs,
      timings: window.twipReport.timings,
      has3d: window.twipReport.has3d,
      charts: window.twipReport.charts.map((c) => ({ id: c.id, kind: c.kind, traces: c.traces })),
      rendered: document.querySelectorAll('.uplot').length,
    }));
    const name = `${rep.key}:`;
    const rules = await page.evaluate(pageRules);
    const groupOf = Object.fromEntries(rules.columns.flat().map((c) => [c.name, c.group]));
    const exp = expected(rep.runs.map((r) => path.join(out, r)), groupOf);
    check(`${name} page built`, info.ready, info.error);
    check(`${name} schema version 1`, rules.schema === 1, String(rules.schema));
    check(`${name} the phase pairs of the page`,
      JSON.stringify(rules.pairs) === JSON.stringify(PHASE_PAIRS), JSON.stringify(rules.pairs));
    check(`${name} a run colour per palette entry`, rules.palette.runs.length === 8 &&
      rules.palette.runs[0] === '#1f77b4', JSON.stringify(rules.palette.runs));
    for (const r of exp.runs) {
      for (const n of r.names) {
        check(`${name} ${n} has a group of the page`, rules.groups.includes(groupOf[n]),
          String(groupOf[n]));
        if (n in KNOWN_GROUPS) {
          check(`${name} ${n} is in group ${KNOWN_GROUPS[n]}`, groupOf[n] === KNOWN_GROUPS[n],
            String(groupOf[n]));
        }
        if (n !== 'foo') {
          check(`${name} ${n} (a column twip writes) is not "other"`, groupOf[n] !== 'other');
        }
      }
    }
    check(`${name} no console or page errors`, errors.length === 0, errors.join(' | '));
    check(`${name} nothing fetched from the network`, blocked.length === before,
      blocked.slice(before).join(' '));
    check(`${name} number of plots`,
      info.charts.length === exp.charts && info.rendered === exp.charts,
      `${info.charts.length} (${info.rendered} drawn), expected ${exp.charts}`);
    for (const c of info.charts) {
      const want = c.kind === 'xy' || c.id === 'chart-energy-total'
        ? rep.runs.length : exp.traces[c.id];
      check(`${name} ${c.id} traces`, c.traces.length === want,
        `${c.traces.length}, expected ${want}`);
      for (const tr of c.traces) {
        const rows = exp.runs[tr.run].rows;
        check(`${name} ${c.id} ${tr.name} full point count = CSV rows`, tr.n_full === rows,
          `${tr.n_full} vs ${rows}`);
        check(`${name} ${c.id} ${tr.name} at most ~4000 shown`,
          tr.n_shown <= 4002 && tr.n_shown >= Math.min(rows, 1000),
          String(tr.n_shown));
      }
    }
    if (rep.key === 'future') {
      const pitch = info.charts.find((c) => c.id === 'chart-group-pitch');
      check('future: gamma_est and gamma_ref in the pitch plot',
        pitch && ['gamma_est', 'gamma_ref'].every((n) => pitch.traces.some((t) => t.name === n)));
      check('future: an "other" plot for foo',
        info.charts.some((c) => c.id === 'chart-group-other'));
      const inputs = info.charts.find((c) => c.id === 'chart-group-inputs');
      check('future: cmd1 in the inputs plot',
        inputs && inputs.traces.some((t) => t.name === 'cmd1'));
    }
    if (rep.timed) {
      // Open to painted (all plots drawn, 3-D rendered), in the page's own clock from navigation
      // start; the first load, then two reloads; the median is the figure reported.
      const all = [Math.round(info.paintedMs)];
      for (let k = 0; k < 2; k++) {
        await page.reload();
        await page.waitForFunction(() => window.twipReport && window.twipReport.paintedMs);
        all.push(Math.round(await page.evaluate(() => window.twipReport.paintedMs)));
      }
      const sorted = [...all].sort((a, b) => a - b);
      loadTimes[rep.key] = { wall_first_ms: wall, painted_ms: all, median_ms: sorted[1],
        timings: info.timings, load_average: os.loadavg() };
      const load = os.loadavg().map((x) => x.toFixed(1)).join(' ');
      console.log('load time of the 100,001-row report, navigation to painted (ms): ' +
        `${all.join(', ')}; median ${sorted[1]}; first load by the test's clock ${wall}; ` +
        `in-page stages ${JSON.stringify(info.timings)}; load average ${load}`);
      check(`${name} opens in under 2 s (median; the assertion is a generous 10 s for loaded ` +
        'CI machines)', sorted[1] < 10000, String(sorted[1]));
    }

    // 3-D: play advances the time and changes the picture.
    check(`${name} 3-D view present`, info.has3d);
    if (info.has3d) {
      const canvas = page.locator('.canvas3d canvas');
      const img0 = await canvas.screenshot();
      const time0 = await page.textContent('#time');
      await page.click('#play');
      await page.waitForTimeout(900);
      const time1 = await page.textContent('#time');
      const img1 = await canvas.screenshot();
      await page.click('#play');
      check(`${name} play advances the time`, time0 !== time1, `${time0} -> ${time1}`);
      check(`${name} the 3-D picture changes`, !img0.equals(img1));
      if (rep.figure) fs.writeFileSync(path.join(shots, `${rep.key}-3d.png`), img1);
    }

    // The slider moves the plot cursor (to the slider's time).
    const slid = await page.evaluate(() => {
      const s = document.getElementById('slider');
      const u = window.twipReport.charts.find((c) => c.kind === 'time').u;
      const before = u.cursor.left;
      const t = Number(s.min) + 0.37 * (Number(s.max) - Number(s.min));
      s.value = String(t);
      s.dispatchEvent(new Event('input'));
      return { before, after: u.cursor.left, want: u.valToPos(Number(s.value), 'x'),
        time: window.twipReport.time(), label: document.getElementById('time').textContent,
        t: Number(s.value) };
    });
    check(`${name} slider moves the plot cursor`,
      slid.after !== slid.before && Math.abs(slid.after - slid.want) < 1.5, JSON.stringify(slid));
    check(`${name} slider sets the time`,
      Math.abs(slid.time - slid.t) < 1e-9 && slid.label.includes(slid.t.toFixed(3)));

    if (rep.xss) {
      const x = await page.evaluate(() => ({
        bold: document.querySelectorAll('b').length,
        title: document.title,
        description: [...document.querySelectorAll('.description')].map((e) => e.textContent),
        pre: document.querySelector('pre.scenario').textContent,
      }));
      check('xss: no <b> element in the page', x.bold === 0, String(x.bold));
      check('xss: the description is shown as text', x.description.includes('</script><b>x</b>'),
        JSON.stringify(x.description));
      check('xss: the scenario text is shown as text', x.pre.includes('</script><b>x</b>'));
      check('xss: the title is text', x.title === '</title><b>t</b>', x.title);
    }

    await page.screenshot({ path: path.join(shots, `${rep.key}.png`), fullPage: true });
    if (rep.figure) {
      const shot = path.join(shots, `${rep.figure}.png`);
      await page.screenshot({ path: shot, clip: { x: 0, y: 0, width: 1400, height: 1400 },
        fullPage: true });
      if (process.env.TWIP_UPDATE_FIGURES === '1') {
        fs.copyFileSync(shot, path.join(src, 'docs/figures', `${rep.figure}.png`));
      }
    }
    await page.close();
  }
} finally {
  await close();
}
fs.writeFileSync(path.join(out, 'load_times.json'), JSON.stringify(loadTimes, null, 2) + '\n');
finish(shots);
