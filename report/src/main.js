// twip report: the page. Reads the embedded JSON (<script id="twip-data">), builds the 3-D view,
// the floor path and phase portraits, the energy and the time-series plots, and the run tables.
// window.twipReport exposes what the browser test checks.
import 'uplot/dist/uPlot.min.css';
import './style.css';
import { groupOf, groupsPresent } from './groups.js';
import { RUN_COLOURS, timeChart, xyChart } from './charts.js';
import { makeView3d, trackValue } from './view3d.js';
import { h, runSection } from './tables.js';
import { buildReproduction } from './reproduce.js';

const api = (window.twipReport = { ready: false, charts: [], groupOf });

function section(app, title, cls = '') {
  const s = h('section', { class: cls }, h('h2', { text: title }));
  app.append(s);
  return s;
}

function chartBox(parent, id, kind, traces) {
  const box = h('div', { class: `chart ${kind}`, id, 'data-kind': kind });
  parent.append(box);
  const plot = h('div', { class: 'plot' });
  box.append(plot);
  return { box, plot, traces };
}

function pointsNote(box, traces) {
  const full = traces.map((t) => t.n_full), shown = traces.map((t) => t.n_shown);
  const same = (a) => a.every((x) => x === a[0]);
  const text = same(full) && same(shown)
    ? `${shown[0]} of ${full[0]} points shown per trace`
    : traces.map((t) => `${t.name}: ${t.n_shown} of ${t.n_full}`).join(', ') + ' points shown';
  box.append(h('p', { class: 'points', text }));
  box.dataset.traces = JSON.stringify(traces);
}

const timings = (api.timings = {});
const mark = (name) => { timings[name] = Math.round(performance.now()); };

function main() {
  mark('start');
  const data = JSON.parse(document.getElementById('twip-data').textContent);
  const runs = data.runs;
  for (const run of runs) {  // each column's times: delta-encoded positions in the run's "t"
    for (const col of run.columns) {
      if (!col.i) continue;  // a reproduction page: figures carry their own data
      const t = new Array(col.i.length);
      let p = 0;
      for (let k = 0; k < t.length; k++) { p += col.i[k]; t[k] = run.t[p]; }
      col.t = t;
    }
  }
  mark('parsed');
  if (data.reproduction) {  // `twip reproduce`: experiments, figures beside claim tables
    const root = document.getElementById('app');
    root.textContent = '';
    buildReproduction(root, data, api);
    mark('done');
    api.runs = runs.map((r) => ({ label: r.label, rows: r.rows, columns: r.columns.map((c) => c.name) }));
    api.loadMs = performance.now();
    api.ready = true;
    document.body.dataset.ready = 'true';
    requestAnimationFrame(() => { mark('painted'); api.paintedMs = performance.now(); });
    return;
  }
  const multiRun = runs.length > 1;
  const app = document.getElementById('app');
  app.textContent = '';

  // Header: title and the runs' legend.
  const legend = h('div', { class: 'legend' });
  runs.forEach((r, i) => {
    const sw = h('span', { class: 'swatch' });
    sw.style.background = RUN_COLOURS[i % RUN_COLOURS.length];
    legend.append(h('span', { class: 'legend-item', 'data-run': String(i) }, sw, h('span', { text: r.label })));
  });
  const desc = runs.map((r) => r.summary?.scenario?.description).filter((d) => d);
  app.append(h('header', {}, h('h1', { text: data.title }), legend,
    ...[...new Set(desc)].map((d) => h('p', { class: 'description', text: d })),
    h('p', { class: 'help', text: 'Plots: drag to zoom, Ctrl+wheel to zoom, Shift+drag to pan, double-click to reset; ' +
      'hovering a time plot (while paused) moves the robot. 3-D: drag to orbit, wheel to zoom, right-drag to pan.' })));

  // Time range.
  let tMin = Infinity, tMax = -Infinity;
  for (const r of runs) {
    tMin = Math.min(tMin, r.track.t[0]);
    tMax = Math.max(tMax, r.track.t[r.track.t.length - 1]);
  }
  const state = { t: tMin, playing: false, speed: 1 };
  const timeCharts = [], xyCharts = [];
  let programmatic = false, scaling = false;

  // ---- 3-D view and controls.
  const sec3d = section(app, '3-D view', 'view3d');
  const controls = h('div', { class: 'controls' });
  const play = h('button', { id: 'play', type: 'button', text: '▶ play' });
  const speed = h('select', { id: 'speed', title: 'playback speed' });
  for (const s of [0.1, 0.25, 0.5, 1, 2, 5, 10, 20]) {
    const o = h('option', { value: String(s), text: `${s}×` });
    if (s === 1) o.selected = true;
    speed.append(o);
  }
  const slider = h('input', { id: 'slider', type: 'range', min: String(tMin), max: String(tMax),
    step: String((tMax - tMin) / 10000 || 1), value: String(tMin) });
  const timeLabel = h('span', { id: 'time', class: 'time' });
  const followBox = h('input', { id: 'follow', type: 'checkbox' });
  controls.append(play, speed, slider, timeLabel, h('label', {}, followBox, ' follow'));
  sec3d.append(controls);
  const viewEl = h('div', { class: 'canvas3d' });
  sec3d.append(viewEl);
  const view = makeView3d(viewEl, runs);
  api.has3d = !!view;
  mark('view3d');

  // ---- Floor path and phase portraits (from the track).
  const secXY = section(app, 'Floor path and phase portraits');
  const grid = h('div', { class: 'grid xy' });
  secXY.append(grid);
  const pairs = [
    ['path', 'Path on the floor (y vs x)', 'x', 'y', 'x [m]', 'y [m]', true],
    ['phase-x', 'Phase portrait x – ẋ', 'x', 'x_dot', 'x [m]', 'ẋ [m/s]'],
    ['phase-y', 'Phase portrait y – ẏ', 'y', 'y_dot', 'y [m]', 'ẏ [m/s]'],
    ['phase-theta', 'Phase portrait θ – θ̇', 'theta', 'theta_dot', 'θ [rad]', 'θ̇ [rad/s]'],
    ['phase-gamma', 'Phase portrait γ – γ̇', 'gamma', 'gamma_dot', 'γ [rad]', 'γ̇ [rad/s]'],
  ];
  for (const [id, title, a, b, la, lb, equal] of pairs) {
    const curves = [];
    runs.forEach((run, i) => {
      if (run.track[a] && run.track[b]) curves.push({ run, runIndex: i, xs: run.track[a], ys: run.track[b] });
    });
    if (!curves.length) continue;
    const traces = curves.map((c) => ({ run: c.runIndex, name: `${a}/${b}`, n_full: c.run.track.n_full, n_shown: c.run.track.n_shown }));
    const { box, plot } = chartBox(grid, `chart-${id}`, 'xy', traces);
    const marker = (ri) => [trackValue(runs[ri], a, state.t), trackValue(runs[ri], b, state.t)];
    const u = xyChart(plot, title, la, lb, curves, marker, equal);
    pointsNote(box, traces);
    xyCharts.push(u);
    api.charts.push({ id: box.id, title, kind: 'xy', traces, u });
  }

  mark('xy');
  // ---- Time series.
  const ctx = {
    multiRun,
    onHover: (u) => {
      if (programmatic || state.playing) return;
      const left = u.cursor.left;
      if (left == null || left < 0) return;
      const t = u.posToVal(left, 'x');
      if (Number.isFinite(t)) setTime(Math.min(Math.max(t, tMin), tMax), 'plot');
    },
    onScale: (u, key) => {
      if (key !== 'x' || scaling) return;
      scaling = true;
      const { min, max } = u.scales.x;
      for (const o of timeCharts) if (o !== u) o.setScale('x', { min, max });
      scaling = false;
    },
  };
  const addTimeChart = (parent, id, title, traces) => {
    const recorded = traces.map((tr) => ({ run: tr.runIndex, name: tr.col.name, n_full: tr.col.n_full, n_shown: tr.col.n_shown }));
    const { box, plot } = chartBox(parent, id, 'time', recorded);
    const u = timeChart(plot, title, traces, ctx);
    pointsNote(box, recorded);
    timeCharts.push(u);
    api.charts.push({ id, title, kind: 'time', traces: recorded, u });
  };

  const secE = section(app, 'Total energy');
  const eTraces = [];
  runs.forEach((run, i) => {
    const col = run.columns.find((c) => c.name === 'E_total');
    if (col) eTraces.push({ run, runIndex: i, col, signalIndex: 0 });
  });
  if (eTraces.length) {
    addTimeChart(secE, 'chart-energy-total', 'Total mechanical energy E_total = E_kin + E_pot', eTraces);
  }

  const secT = section(app, 'Time series');
  const tgrid = h('div', { class: 'grid time' });
  secT.append(tgrid);
  const allNames = [];
  runs.forEach((r) => r.columns.forEach((c) => { if (!allNames.includes(c.name)) allNames.push(c.name); }));
  for (const g of groupsPresent(allNames)) {
    const names = allNames.filter((n) => groupOf(n) === g.key);
    const traces = [];
    names.forEach((name, si) => runs.forEach((run, ri) => {
      const col = run.columns.find((c) => c.name === name);
      if (col) traces.push({ run, runIndex: ri, col, signalIndex: si });
    }));
    addTimeChart(tgrid, `chart-group-${g.key}`, g.title, traces);
  }

  mark('time');
  // ---- Tables.
  const secR = section(app, multiRun ? 'Runs' : 'Run');
  runs.forEach((run, i) => secR.append(runSection(run, RUN_COLOURS[i % RUN_COLOURS.length])));
  app.append(h('footer', { text: `Written by ${data.generator}. Time plots: min/max per bucket, at most ` +
    `${data.max_points} points per trace; 3-D view and phase portraits: every stride-th sample.` }));

  // ---- Time: slider, play, plot cursor, 3-D.
  let lastPlotUpdate = 0;
  function setTime(t, source) {
    state.t = t;
    timeLabel.textContent = `t = ${t.toFixed(3)} s`;
    if (source !== 'slider') slider.value = String(t);
    if (view) view.setTime(t);
    const now = performance.now();
    if (state.playing && source === 'play' && now - lastPlotUpdate < 50) return;  // ~20 Hz plot updates
    lastPlotUpdate = now;
    for (const u of xyCharts) u.redraw(false);
    if (source !== 'plot') {
      programmatic = true;
      for (const u of timeCharts) {
        const left = u.valToPos(t, 'x');
        u.setCursor({ left, top: u.over.clientHeight / 2 }, true, false);
      }
      programmatic = false;
    }
  }
  let lastFrame = 0;
  function frame(now) {
    if (!state.playing) return;
    const dt = Math.min((now - lastFrame) / 1000, 0.1);
    lastFrame = now;
    let t = state.t + dt * state.speed;
    if (t >= tMax) {
      t = tMax;
      setPlaying(false);
    }
    setTime(t, 'play');
    if (state.playing) requestAnimationFrame(frame);
  }
  function setPlaying(on) {
    state.playing = on;
    play.textContent = on ? '⏸ pause' : '▶ play';
    if (on) {
      if (state.t >= tMax) state.t = tMin;
      lastFrame = performance.now();
      requestAnimationFrame(frame);
    } else {
      setTime(state.t, 'pause');
    }
  }
  play.addEventListener('click', () => setPlaying(!state.playing));
  speed.addEventListener('change', () => { state.speed = Number(speed.value); });
  slider.addEventListener('input', () => setTime(Number(slider.value), 'slider'));
  followBox.addEventListener('change', () => view && view.setFollow(followBox.checked));

  let resizeTimer = 0;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      for (const c of api.charts) {
        const el = c.u.root.parentElement;
        c.u.setSize({ width: el.clientWidth, height: c.u.height });
      }
      if (view) view.resize();
      setTime(state.t, 'resize');
    }, 150);
  });

  mark('tables');
  setTime(tMin, 'init');
  mark('done');
  api.time = () => state.t;
  api.playing = () => state.playing;
  api.setTime = (t) => setTime(t, 'api');
  api.runs = runs.map((r) => ({ label: r.label, rows: r.rows, columns: r.columns.map((c) => c.name) }));
  api.loadMs = performance.now();  // built (the plots draw right after, in uPlot's microtasks)
  api.ready = true;
  document.body.dataset.ready = 'true';
  requestAnimationFrame(() => { mark('painted'); api.paintedMs = performance.now(); });
}

try {
  main();
} catch (e) {
  api.error = String(e && e.stack || e);
  const app = document.getElementById('app');
  app.prepend(h('pre', { class: 'error', text: `The report could not be built: ${api.error}` }));
  console.error(e);
}
