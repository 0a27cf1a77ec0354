// The run report (`twip report`, `twip simulate --report`): the 3-D view with its time controls,
// the floor path and phase portraits, the total energy, one time plot per signal group, and the
// run tables. The groups, the phase pairs and the colours come with the data.
import { chartBox, timeChart, xyChart } from './charts.js';
import { h } from './dom.js';
import { api, mark } from './api.js';
import { runSection } from './tables.js';
import { runColour } from './theme.js';
import { makeTimeline, timeSpan } from './timeline.js';
import { makeView3d, trackValue } from './view3d.js';

function section(app, title, cls = '') {
  const s = h('section', { class: cls }, h('h2', { text: title }));
  app.append(s);
  return s;
}

function header(app, data) {
  const legend = h('div', { class: 'legend' });
  data.runs.forEach((r, i) => {
    const sw = h('span', { class: 'swatch' });
    sw.style.background = runColour(i);
    legend.append(h('span', { class: 'legend-item', 'data-run': String(i) }, sw,
      h('span', { text: r.label })));
  });
  const desc = [...new Set(data.runs.map((r) => r.summary?.scenario?.description)
    .filter((d) => d))];
  app.append(h('header', {}, h('h1', { text: data.title }), legend,
    ...desc.map((d) => h('p', { class: 'description', text: d })),
    h('p', { class: 'help', text: 'Plots: drag to zoom, Ctrl+wheel to zoom, Shift+drag to pan, ' +
      'double-click to reset; hovering a time plot (while paused) moves the robot. 3-D: drag to ' +
      'orbit, wheel to zoom, right-drag to pan.' })));
}

// The 3-D view under play, speed, slider, time and follow controls.
function view3d(app, runs, tl, speed) {
  const sec = section(app, '3-D view', 'view3d');
  const { play, slider, label } = tl.controls(true);
  const select = h('select', { id: 'speed', title: 'playback speed' });
  for (const s of [0.1, 0.25, 0.5, 1, 2, 5, 10, 20]) {
    const o = h('option', { value: String(s), text: `${s}×` });
    if (s === 1) o.selected = true;
    select.append(o);
  }
  select.addEventListener('change', () => { speed.value = Number(select.value); });
  const follow = h('input', { id: 'follow', type: 'checkbox' });
  sec.append(h('div', { class: 'controls' }, play, select, slider, label,
    h('label', {}, follow, ' follow')));
  const el = h('div', { class: 'canvas3d' });
  sec.append(el);
  tl.view = makeView3d(el, runs);
  follow.addEventListener('change', () => tl.view && tl.view.setFollow(follow.checked));
}

// The floor path and the phase portraits (data.phase_pairs), from the runs' tracks, each with a
// marker at the current time.
function phasePortraits(app, data, runs, tl) {
  const grid = h('div', { class: 'grid xy' });
  section(app, 'Floor path and phase portraits').append(grid);
  for (const p of data.phase_pairs) {
    const curves = [];
    runs.forEach((run, i) => {
      if (run.track[p.x] && run.track[p.y]) {
        curves.push({ run, runIndex: i, xs: run.track[p.x], ys: run.track[p.y] });
      }
    });
    if (!curves.length) continue;
    const traces = curves.map((c) => ({ run: c.runIndex, name: `${p.x}/${p.y}`,
      n_full: c.run.track.n_full, n_shown: c.run.track.n_shown }));
    const { box, plot } = chartBox(grid, `chart-${p.id}`, 'xy', traces);
    const marker = (ri) => [trackValue(runs[ri], p.x, tl.t), trackValue(runs[ri], p.y, tl.t)];
    const u = xyChart(plot, p.title, p.x_label, p.y_label, curves, marker, p.equal_axes);
    tl.xyCharts.push(u);
    api.charts.push({ id: box.id, title: p.title, kind: 'xy', traces, u });
  }
}

// A time chart of traces [{run, runIndex, col, signalIndex}] on the timeline.
function addTimeChart(parent, id, title, traces, tl, multiRun) {
  const recorded = traces.map((tr) => ({ run: tr.runIndex, name: tr.col.name,
    n_full: tr.col.n_full, n_shown: tr.col.n_shown }));
  const { plot } = chartBox(parent, id, 'time', recorded);
  const u = timeChart(plot, title, traces, { multiRun, onHover: tl.onHover, onScale: tl.onScale });
  tl.timeCharts.push(u);
  api.charts.push({ id, title, kind: 'time', traces: recorded, u });
}

// The total energy, then one plot per signal group present (data.groups, in their order; each
// column names its group), signals in the order first recorded.
function timeSeries(app, data, runs, tl) {
  const multiRun = runs.length > 1;
  const secE = section(app, 'Total energy');
  const energy = [];
  runs.forEach((run, i) => {
    const col = run.columns.find((c) => c.name === 'E_total');
    if (col) energy.push({ run, runIndex: i, col, signalIndex: 0 });
  });
  if (energy.length) {
    addTimeChart(secE, 'chart-energy-total', 'Total mechanical energy E_total = E_kin + E_pot',
      energy, tl, multiRun);
  }
  const grid = h('div', { class: 'grid time' });
  section(app, 'Time series').append(grid);
  const groupOf = new Map();
  for (const r of runs) {
    for (const c of r.columns) if (!groupOf.has(c.name)) groupOf.set(c.name, c.group);
  }
  for (const g of data.groups) {
    const names = [...groupOf.keys()].filter((n) => groupOf.get(n) === g.key);
    const traces = [];
    names.forEach((name, si) => runs.forEach((run, ri) => {
      const col = run.columns.find((c) => c.name === name);
      if (col) traces.push({ run, runIndex: ri, col, signalIndex: si });
    }));
    if (traces.length) addTimeChart(grid, `chart-group-${g.key}`, g.title, traces, tl, multiRun);
  }
}

function runTables(app, data) {
  const sec = section(app, data.runs.length > 1 ? 'Runs' : 'Run');
  data.runs.forEach((run, i) => sec.append(runSection(run, runColour(i))));
  app.append(h('footer', { text: `Written by ${data.generator}. Time plots: min/max per ` +
    `bucket, at most ${data.max_points} points per trace; 3-D view and phase portraits: every ` +
    'stride-th sample.' }));
}

function onResize(tl) {
  let timer = 0;
  window.addEventListener('resize', () => {
    clearTimeout(timer);
    timer = setTimeout(() => {
      for (const c of api.charts) {
        c.u.setSize({ width: c.u.root.parentElement.clientWidth, height: c.u.height });
      }
      if (tl.view) tl.view.resize();
      tl.setTime(tl.t, 'resize');
    }, 150);
  });
}

export function buildRunReport(app, data) {
  const runs = data.runs;
  const [tMin, tMax] = timeSpan(runs);
  const speed = { value: 1 };
  // While playing, the plots follow at about 20 Hz; the 3-D view every frame.
  const tl = makeTimeline(tMin, tMax, { speed: () => speed.value, throttleMs: 50 });
  header(app, data);
  view3d(app, runs, tl, speed);
  api.has3d = !!tl.view;
  mark('view3d');
  phasePortraits(app, data, runs, tl);
  mark('xy');
  timeSeries(app, data, runs, tl);
  mark('time');
  runTables(app, data);
  onResize(tl);
  mark('tables');
  tl.setTime(tMin, 'init');
  api.time = () => tl.t;
  api.playing = () => tl.playing;
  api.setTime = (t) => tl.setTime(t, 'api');
}
