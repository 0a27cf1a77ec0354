// The reproduction page (`twip reproduce NAME`): per experiment, a 3-D view of its runs (with its
// own play/slider), then blocks of figures beside tables of claim, paper value, measured value,
// verdict and explanation; the run tables at the end. Figures come as data
// (data.reproduction.experiments[].blocks[].figures, src/twip/report/figures.hpp) and are drawn
// with the same uPlot charts as the run report.
import { lineChart, RUN_COLOURS, xyChart } from './charts.js';
import { makeView3d, trackValue } from './view3d.js';
import { h, runSection } from './tables.js';

const VERDICT_CLASS = { reproduced: 'v-ok', differs: 'v-differs', 'not reproduced': 'v-bad' };

function claimTable(t) {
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
        td.className = `verdict ${VERDICT_CLASS[x] || 'v-bad'}`;
        r.dataset.verdict = x;
      }
      r.append(td);
    });
    body.append(r);
  }
  table.append(body);
  return table;
}

function verdictCounts(rep) {
  const n = { reproduced: 0, differs: 0, 'not reproduced': 0 };
  for (const e of rep.experiments) for (const b of e.blocks) for (const t of b.tables) {
    if (t.verdict_column < 0) continue;
    for (const row of t.rows) n[row[t.verdict_column]] = (n[row[t.verdict_column]] || 0) + 1;
  }
  return n;
}

export function buildReproduction(app, data, api) {
  const rep = data.reproduction;
  const runs = data.runs;
  const counts = verdictCounts(rep);
  const summary = h('p', { class: 'verdicts' });
  for (const [k, v] of Object.entries(counts)) {
    summary.append(h('span', { class: `verdict ${VERDICT_CLASS[k]}`, text: `${v} ${k}` }), ' ');
  }
  // A page without claims (the region-of-attraction map) has no verdict line.
  const claims = Object.values(counts).some((v) => v > 0);
  // Nor, like the region-of-attraction map, a 3-D view to explain.
  const has3d = rep.experiments.some((e) => e.view3d && e.runs.length);
  app.append(h('header', {}, h('h1', { text: rep.title }),
    h('p', { class: 'description', text: rep.source }),
    h('p', {}, h('code', { text: rep.command })),
    h('p', { class: 'description', text: rep.text }), claims ? summary : null,
    h('p', { class: 'help', text: 'Plots: drag to zoom, Ctrl+wheel to zoom, Shift+drag to pan, double-click to reset.' +
      (has3d ? ' 3-D: drag to orbit, wheel to zoom, right-drag to pan.' : '') })));

  const views = [];
  rep.experiments.forEach((exp, ei) => {
    const sec = h('section', { class: 'experiment', id: `exp-${exp.id}` }, h('h2', { text: exp.title }));
    if (exp.text) sec.append(h('p', { class: 'description', text: exp.text }));
    app.append(sec);
    const expRuns = exp.runs.map((i) => runs[i]);
    const state = { t: 0, playing: false };
    let tMin = 0, tMax = 0;
    if (expRuns.length) {
      tMin = Math.min(...expRuns.map((r) => r.track.t[0]));
      tMax = Math.max(...expRuns.map((r) => r.track.t[r.track.t.length - 1]));
      state.t = tMin;
      const legend = h('div', { class: 'legend' });
      expRuns.forEach((r, i) => {
        const sw = h('span', { class: 'swatch' });
        sw.style.background = RUN_COLOURS[i % RUN_COLOURS.length];
        legend.append(h('span', { class: 'legend-item' }, sw, h('span', { text: r.label })));
      });
      sec.append(legend);
    }
    const xyCharts = [], timeCharts = [];
    let view = null, slider = null, timeLabel = null, play = null;
    let programmatic = false, scaling = false;
    const setTime = (t, source) => {
      state.t = t;
      if (timeLabel) timeLabel.textContent = `t = ${t.toFixed(3)} s`;
      if (slider && source !== 'slider') slider.value = String(t);
      if (view) view.setTime(t);
      for (const u of xyCharts) u.redraw(false);
      if (source !== 'plot') {
        programmatic = true;
        for (const u of timeCharts) u.setCursor({ left: u.valToPos(t, 'x'), top: u.over.clientHeight / 2 }, true, false);
        programmatic = false;
      }
    };
    if (exp.view3d && expRuns.length) {
      const controls = h('div', { class: 'controls' });
      play = h('button', { type: 'button', class: 'play', text: '▶ play' });
      slider = h('input', { type: 'range', class: 'slider', min: String(tMin), max: String(tMax),
        step: String((tMax - tMin) / 10000 || 1), value: String(tMin) });
      timeLabel = h('span', { class: 'time' });
      controls.append(play, slider, timeLabel);
      sec.append(controls);
      const el = h('div', { class: 'canvas3d' });
      sec.append(el);
      view = makeView3d(el, expRuns);
      slider.addEventListener('input', () => setTime(Number(slider.value), 'slider'));
      let last = 0;
      const frame = (now) => {
        if (!state.playing) return;
        const dt = Math.min((now - last) / 1000, 0.1);
        last = now;
        let t = state.t + dt * Math.max(1, (tMax - tMin) / 20);  // the whole run in about 20 s
        if (t >= tMax) { t = tMax; state.playing = false; play.textContent = '▶ play'; }
        setTime(t, 'play');
        if (state.playing) requestAnimationFrame(frame);
      };
      play.addEventListener('click', () => {
        state.playing = !state.playing;
        play.textContent = state.playing ? '⏸ pause' : '▶ play';
        if (state.playing) {
          if (state.t >= tMax) state.t = tMin;
          last = performance.now();
          requestAnimationFrame(frame);
        }
      });
    }
    const syncKey = `twip-exp-${ei}`;
    const ctx = {
      syncKey,
      onHover: (u) => {
        if (programmatic || state.playing || !expRuns.length) return;
        const left = u.cursor.left;
        if (left == null || left < 0) return;
        const t = u.posToVal(left, 'x');
        if (Number.isFinite(t)) setTime(Math.min(Math.max(t, tMin), tMax), 'plot');
      },
      onScale: (u, key) => {
        if (key !== 'x' || scaling) return;
        scaling = true;
        for (const o of timeCharts) if (o !== u) o.setScale('x', { min: u.scales.x.min, max: u.scales.x.max });
        scaling = false;
      },
    };

    for (const block of exp.blocks) {
      const b = h('div', { class: 'block' }, h('h3', { text: block.title }));
      if (block.text) b.append(h('p', { class: 'block-text', text: block.text }));
      const body = h('div', { class: `block-body${block.figures.length ? '' : ' tables-only'}` });
      const figs = h('div', { class: `figs n${Math.min(block.figures.length, 4)}` });
      const tabs = h('div', { class: 'claims-col' });
      if (block.figures.length) body.append(figs);
      body.append(tabs);
      b.append(body);
      sec.append(b);
      for (const f of block.figures) {
        const box = h('div', { class: `chart ${f.kind === 'xy' ? 'xy' : 'time'}`, id: `fig-${f.id}`, 'data-kind': f.kind });
        const plot = h('div', { class: 'plot' });
        box.append(plot);
        figs.append(box);
        const traces = f.series.map((s) => ({ name: s.label, run: s.run, n_full: s.n_full, n_shown: s.n_shown }));
        let u;
        if (f.kind === 'xy') {
          const curves = f.series.map((s, i) => ({ run: { label: s.label }, runIndex: i, colour: s.colour, dash: s.dash,
            xs: s.x, ys: s.y, src: s.run }));
          const marker = (ri, c) => {
            if (!f.x_track || c.src < 0 || !runs[c.src] || !runs[c.src].track[f.x_track]) return null;
            const r = runs[c.src];
            return [trackValue(r, f.x_track, state.t), trackValue(r, f.y_track, state.t)];
          };
          u = xyChart(plot, f.title, f.x_label, f.y_label, curves, marker, f.equal_axes);
          xyCharts.push(u);
        } else {
          u = lineChart(plot, f.title, f.x_label, f.y_label, f.series,
            f.kind === 'time' && expRuns.length ? { syncKey, onHover: ctx.onHover, onScale: ctx.onScale } : { logX: f.log_x });
          if (f.kind === 'time' && expRuns.length) timeCharts.push(u);
        }
        const full = traces.map((t) => t.n_full), shown = traces.map((t) => t.n_shown);
        box.append(h('p', { class: 'points', text: full.every((x) => x === full[0]) && shown.every((x) => x === shown[0])
          ? `${shown[0]} of ${full[0]} points shown per trace`
          : traces.map((t) => `${t.name}: ${t.n_shown} of ${t.n_full}`).join(', ') + ' points shown' }));
        api.charts.push({ id: box.id, title: f.title, kind: f.kind, experiment: exp.id, traces, u });
      }
      for (const t of block.tables) tabs.append(claimTable(t));
    }
    if (expRuns.length) setTime(tMin, 'init');
    views.push({ exp: exp.id, setTime: (t) => setTime(t, 'api'), time: () => state.t, has3d: !!view, slider, play, timeCharts });
  });

  if (runs.length) {
    const secR = h('section', {}, h('h2', { text: 'Runs' }));
    app.append(secR);
    rep.experiments.forEach((exp) => exp.runs.forEach((ri, k) =>
      secR.append(runSection(runs[ri], RUN_COLOURS[k % RUN_COLOURS.length]))));
  }
  app.append(h('footer', { text: `Written by ${data.generator} (${rep.command}). Figures: at most ` +
    `${data.max_points} points per trace (time and line plots: min/max per bucket).` }));
  api.views = views;
  api.has3d = views.some((v) => v.has3d);
  api.reproduction = { id: rep.id, verdicts: counts, experiments: rep.experiments.length,
    tables: rep.experiments.reduce((n, e) => n + e.blocks.reduce((m, b) => m + b.tables.length, 0), 0),
    figures: rep.experiments.reduce((n, e) => n + e.blocks.reduce((m, b) => m + b.figures.length, 0), 0) };
}
