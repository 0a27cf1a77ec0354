// The page of experiments (`twip reproduce NAME`, `twip roa`): per experiment, a 3-D view of its
// runs (with its own play/slider), then blocks of figures beside tables of claim, paper value,
// measured value, verdict and explanation; the run tables at the end. Figures come as data
// (data.reproduction.experiments[].blocks[].figures, twip/report/figures.hpp and page.hpp) and
// are drawn with the same uPlot charts as the run report; the verdict words come as
// data.verdict_words, best first.
import { api } from './api.js';
import { chartBox, lineChart, xyChart } from './charts.js';
import { h } from './dom.js';
import { runSection } from './tables.js';
import { runColour } from './theme.js';
import { makeTimeline, timeSpan } from './timeline.js';
import { makeView3d, trackValue } from './view3d.js';

// The styles of the verdicts, best first (as data.verdict_words); anything else is the worst.
const VERDICT_STYLES = ['v-ok', 'v-differs', 'v-bad'];

function verdictStyle(words, word) {
  const i = words.indexOf(word);
  return VERDICT_STYLES[i < 0 ? VERDICT_STYLES.length - 1 : Math.min(i, VERDICT_STYLES.length - 1)];
}

function claimTable(t, words) {
  const table = h('table', { class: t.verdict_column >= 0 ? 'claims' : 'values' });
  table.append(h('caption', { text: t.title }));
  const tr = h('tr');
  t.headers.forEach((x) => tr.append(h('th', { text: x })));
  table.append(h('thead', {}, tr));
  const body = h('tbody');
  for (const row of t.rows) {
    const r = h('tr');
    row.forEach((x, i) => {
      const td = h('td', { text: x });
      if (i === t.verdict_column) {
        td.className = `verdict ${verdictStyle(words, x)}`;
        r.dataset.verdict = x;
      }
      r.append(td);
    });
    body.append(r);
  }
  table.append(body);
  return table;
}

function verdictCounts(rep, words) {
  const n = Object.fromEntries(words.map((w) => [w, 0]));
  for (const e of rep.experiments) for (const b of e.blocks) for (const t of b.tables) {
    if (t.verdict_column < 0) continue;
    for (const row of t.rows) n[row[t.verdict_column]] = (n[row[t.verdict_column]] || 0) + 1;
  }
  return n;
}

function header(app, rep, counts, words) {
  const summary = h('p', { class: 'verdicts' });
  for (const [k, v] of Object.entries(counts)) {
    summary.append(h('span', { class: `verdict ${verdictStyle(words, k)}`, text: `${v} ${k}` }),
      ' ');
  }
  // A page without claims (the region-of-attraction map) has no verdict line, nor a 3-D view to
  // explain.
  const claims = Object.values(counts).some((v) => v > 0);
  const has3d = rep.experiments.some((e) => e.view3d && e.runs.length);
  app.append(h('header', {}, h('h1', { text: rep.title }),
    h('p', { class: 'description', text: rep.source }),
    h('p', {}, h('code', { text: rep.command })),
    h('p', { class: 'description', text: rep.text }), claims ? summary : null,
    h('p', { class: 'help', text: 'Plots: drag to zoom, Ctrl+wheel to zoom, Shift+drag to pan, ' +
      'double-click to reset.' +
      (has3d ? ' 3-D: drag to orbit, wheel to zoom, right-drag to pan.' : '') })));
}

// The legend of the experiment's runs and, when it has one, its 3-D view with play and slider.
function runsView(sec, exp, expRuns, tl) {
  if (!expRuns.length) return;
  const legend = h('div', { class: 'legend' });
  expRuns.forEach((r, i) => {
    const sw = h('span', { class: 'swatch' });
    sw.style.background = runColour(i);
    legend.append(h('span', { class: 'legend-item' }, sw, h('span', { text: r.label })));
  });
  sec.append(legend);
  if (!exp.view3d) return;
  const { play, slider, label } = tl.controls();
  sec.append(h('div', { class: 'controls' }, play, slider, label));
  const el = h('div', { class: 'canvas3d' });
  sec.append(el);
  tl.view = makeView3d(el, expRuns);
}

// One figure (data: FigureJson) in `parent`: x-y figures with a marker at the time of the run a
// series comes from, time figures on the experiment's timeline.
function figure(parent, f, exp, ei, runs, tl, hasRuns) {
  const traces = f.series.map((s) => ({ name: s.label, run: s.run, n_full: s.n_full,
    n_shown: s.n_shown }));
  const { box, plot } = chartBox(parent, `fig-${f.id}`, f.kind, traces);
  let u;
  if (f.kind === 'xy') {
    const curves = f.series.map((s, i) => ({ run: { label: s.label }, runIndex: i,
      colour: s.colour, dash: s.dash, xs: s.x, ys: s.y, src: s.run }));
    const marker = (ri, c) => {
      const r = runs[c.src];
      if (!f.x_track || c.src < 0 || !r || !r.track[f.x_track]) return null;
      return [trackValue(r, f.x_track, tl.t), trackValue(r, f.y_track, tl.t)];
    };
    u = xyChart(plot, f.title, f.x_label, f.y_label, curves, marker, f.equal_axes);
    tl.xyCharts.push(u);
  } else if (f.kind === 'time' && hasRuns) {
    u = lineChart(plot, f.title, f.x_label, f.y_label, f.series,
      { syncKey: `twip-exp-${ei}`, onHover: tl.onHover, onScale: tl.onScale });
    tl.timeCharts.push(u);
  } else {
    u = lineChart(plot, f.title, f.x_label, f.y_label, f.series, { logX: f.log_x });
  }
  api.charts.push({ id: box.id, title: f.title, kind: f.kind, experiment: exp.id, traces, u });
}

function block(sec, b, exp, ei, runs, tl, words) {
  const el = h('div', { class: 'block' }, h('h3', { text: b.title }));
  if (b.text) el.append(h('p', { class: 'block-text', text: b.text }));
  const body = h('div', { class: `block-body${b.figures.length ? '' : ' tables-only'}` });
  const figs = h('div', { class: `figs n${Math.min(b.figures.length, 4)}` });
  const tabs = h('div', { class: 'claims-col' });
  if (b.figures.length) body.append(figs);
  body.append(tabs);
  el.append(body);
  sec.append(el);
  for (const f of b.figures) figure(figs, f, exp, ei, runs, tl, exp.runs.length > 0);
  for (const t of b.tables) tabs.append(claimTable(t, words));
}

// An experiment's section; returns what the browser test reads of its time controls.
function experiment(app, exp, ei, runs, words) {
  const sec = h('section', { class: 'experiment', id: `exp-${exp.id}` },
    h('h2', { text: exp.title }));
  if (exp.text) sec.append(h('p', { class: 'description', text: exp.text }));
  app.append(sec);
  const expRuns = exp.runs.map((i) => runs[i]);
  const [tMin, tMax] = timeSpan(expRuns);
  // Plays the whole run in about 20 s.
  const tl = makeTimeline(tMin, tMax, { speed: () => Math.max(1, (tMax - tMin) / 20) });
  runsView(sec, exp, expRuns, tl);
  for (const b of exp.blocks) block(sec, b, exp, ei, runs, tl, words);
  if (expRuns.length) tl.setTime(tMin, 'init');
  return { exp: exp.id, setTime: (t) => tl.setTime(t, 'api'), time: () => tl.t, has3d: !!tl.view,
    timeCharts: tl.timeCharts };
}

export function buildReproduction(app, data) {
  const rep = data.reproduction;
  const runs = data.runs;
  const words = data.verdict_words;
  const counts = verdictCounts(rep, words);
  header(app, rep, counts, words);
  const views = rep.experiments.map((exp, ei) => experiment(app, exp, ei, runs, words));
  if (runs.length) {
    const secR = h('section', {}, h('h2', { text: 'Runs' }));
    app.append(secR);
    rep.experiments.forEach((exp) => exp.runs.forEach((ri, k) =>
      secR.append(runSection(runs[ri], runColour(k)))));
  }
  app.append(h('footer', { text: `Written by ${data.generator} (${rep.command}). Figures: at ` +
    `most ${data.max_points} points per trace (time and line plots: min/max per bucket).` }));
  const count = (f) => rep.experiments.reduce((n, e) => n + e.blocks.reduce((m, b) => m + f(b), 0),
    0);
  api.views = views;
  api.has3d = views.some((v) => v.has3d);
  api.reproduction = { id: rep.id, verdicts: counts, experiments: rep.experiments.length,
    tables: count((b) => b.tables.length), figures: count((b) => b.figures.length) };
}
