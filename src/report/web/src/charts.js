// uPlot charts: time series (shared time cursor and zoom) and parametric x-y plots (floor path,
// phase portraits) with a marker at the current time, and the box each sits in.
import uPlot from 'uplot';
import { h } from './dom.js';
import { dashOf, runColour, signalColour } from './theme.js';

const SYNC_KEY = 'twip-time';

export function fmt(v) {
  if (v == null || !Number.isFinite(v)) return v == null ? '—' : String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e6) return String(Number(v.toPrecision(6)));
  return v.toExponential(4);
}

// Ctrl+wheel zooms (x, and y on parametric plots) about the mouse; Shift+drag or middle-drag pans;
// plain drag box-zooms (uPlot); double-click resets.
function zoomPan(both) {
  return {
    hooks: {
      ready: (u) => {
        const over = u.over;
        over.addEventListener('wheel', (e) => {
          if (!e.ctrlKey) return;
          e.preventDefault();
          const f = e.deltaY < 0 ? 0.8 : 1.25;
          const r = over.getBoundingClientRect();
          const zoom = (key, pos) => {
            const s = u.scales[key];
            const c = u.posToVal(pos, key);
            u.setScale(key, { min: c - (c - s.min) * f, max: c + (s.max - c) * f });
          };
          u.batch(() => {
            zoom('x', e.clientX - r.left);
            if (both) zoom('y', e.clientY - r.top);
          });
        }, { passive: false });
        u.root.addEventListener('mousedown', (e) => {
          if (!(e.shiftKey || e.button === 1) || !over.contains(e.target)) return;
          e.preventDefault();
          e.stopPropagation();
          const x0 = e.clientX, y0 = e.clientY;
          const sx = { ...u.scales.x }, sy = { ...u.scales.y };
          const w = over.clientWidth, h = over.clientHeight;
          const move = (m) => {
            const dx = ((m.clientX - x0) / w) * (sx.max - sx.min);
            u.batch(() => {
              u.setScale('x', { min: sx.min - dx, max: sx.max - dx });
              if (both) {
                const dy = ((m.clientY - y0) / h) * (sy.max - sy.min);
                u.setScale('y', { min: sy.min + dy, max: sy.max + dy });
              }
            });
          };
          const up = () => {
            window.removeEventListener('mousemove', move);
            window.removeEventListener('mouseup', up);
          };
          window.addEventListener('mousemove', move);
          window.addEventListener('mouseup', up);
        }, true);
      },
    },
  };
}

// The value shown in the legend: joined tables hold nulls where another trace has a point; show
// the nearest recorded value of this trace instead.
function nearestValue(u, v, sidx, didx) {
  if (v != null || didx == null) return fmt(v);
  const d = u.data[sidx];
  for (let k = 1; k < d.length; k++) {
    if (didx - k >= 0 && d[didx - k] != null) return fmt(d[didx - k]);
    if (didx + k < d.length && d[didx + k] != null) return fmt(d[didx + k]);
  }
  return '—';
}

/**
 * A time-series chart. traces: [{run, runIndex, col, signalIndex}], each col {name, unit, t, v,
 * n_full, n_shown}. ctx: {multiRun, timeCharts, onHover}.
 */
export function timeChart(el, title, traces, ctx) {
  const units = [...new Set(traces.map((tr) => tr.col.unit))];
  const tables = traces.map((tr) => [tr.col.t, tr.col.v]);
  const data = tables.length === 1 ? tables[0] : uPlot.join(tables);
  const series = [{ label: 't [s]', value: (u, v) => fmt(v) }];
  traces.forEach((tr) => {
    const colour = ctx.multiRun ? runColour(tr.runIndex) : signalColour(tr.signalIndex);
    series.push({
      label: `${tr.col.name} [${tr.col.unit}]${ctx.multiRun ? ' · ' + tr.run.label : ''}`,
      scale: tr.col.unit || '1',
      stroke: colour,
      width: 1.4,
      dash: ctx.multiRun ? dashOf(tr.signalIndex) : undefined,
      spanGaps: true,
      points: { show: false },
      value: nearestValue,
    });
  });
  const scales = { x: { time: false } };
  const axes = [{ label: 't [s]', size: 40 }];
  units.forEach((unit, i) => {
    scales[unit || '1'] = { auto: true };
    axes.push({ scale: unit || '1', label: unit || '1', side: i % 2 ? 1 : 3, size: 60,
      grid: { show: i === 0 } });
  });
  const opts = {
    title,
    width: el.clientWidth || 600,
    height: 240,
    scales,
    axes,
    series,
    cursor: { sync: { key: SYNC_KEY, setSeries: false }, drag: { x: true, y: false } },
    legend: { live: true },
    plugins: [zoomPan(false)],
    hooks: {
      setCursor: [(u) => ctx.onHover(u)],
      setScale: [(u, key) => ctx.onScale(u, key)],
    },
  };
  const u = new uPlot(opts, data, el);
  return u;
}

// Draws every point as one polyline (uPlot's own builders assume x ascending, which a phase
// portrait is not). Nulls break the line.
function polyline(u, sidx) {
  const [xs, ys] = u.data[sidx];
  const p = new Path2D();
  let pen = false, lastX = 0, lastY = 0;
  for (let i = 0; i < xs.length; i++) {
    const a = xs[i], b = ys[i];
    if (a == null || b == null) { pen = false; continue; }
    const X = u.valToPos(a, 'x', true), Y = u.valToPos(b, 'y', true);
    const samePixel = Math.abs(X - lastX) < 0.7 && Math.abs(Y - lastY) < 0.7;
    if (pen && samePixel && i < xs.length - 1) continue;
    if (pen) p.lineTo(X, Y); else p.moveTo(X, Y);
    pen = true;
    lastX = X;
    lastY = Y;
  }
  return { stroke: p, fill: null, clip: null, band: null, gaps: null, flags: 0 };
}

/**
 * A parametric chart (uPlot mode 2). curves: [{run, runIndex, xs, ys}]; marker(runIndex) gives the
 * current [x, y] of a run or null. equal: same scale on both axes (the floor path).
 */
export function xyChart(el, title, xLabel, yLabel, curves, marker, equal) {
  const width = el.clientWidth || 360;
  const height = equal ? Math.min(width, 380) : 280;
  // Auto ranges with a margin; a constant coordinate (y = 0 of a straight run) gets +-1 around it.
  const pad = (u, a, b) => {
    if (a == null || b == null) return [-1, 1];
    if (a === b) return [a - Math.max(1, Math.abs(a) * 0.1), b + Math.max(1, Math.abs(b) * 0.1)];
    const m = (b - a) * 0.05;
    return [a - m, b + m];
  };
  const scales = { x: { time: false, auto: true, range: pad }, y: { auto: true, range: pad } };
  if (equal) {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const c of curves) {
      for (const v of c.xs) {
        if (v != null) { x0 = Math.min(x0, v); x1 = Math.max(x1, v); }
      }
      for (const v of c.ys) {
        if (v != null) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
      }
    }
    // Same metres per pixel on both axes (approximately: the plotting area is a bit smaller).
    const plotW = width - 70, plotH = height - 90;
    const span =
      Math.max((x1 - x0) / plotW, (y1 - y0) / plotH, 0.2 / Math.min(plotW, plotH)) * 1.05;
    const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    scales.x = { time: false, auto: false, range: [cx - span * plotW / 2, cx + span * plotW / 2] };
    scales.y = { auto: false, range: [cy - span * plotH / 2, cy + span * plotH / 2] };
  }
  const series = [{}];
  curves.forEach((c) => series.push({
    label: c.run.label,
    stroke: runColour(c.colour ?? c.runIndex),
    dash: c.dash ? dashOf(c.dash) : undefined,
    width: 1.2,
    paths: polyline,
    points: { show: false },
    facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }],
  }));
  const opts = {
    mode: 2,
    title,
    width,
    height,
    scales,
    axes: [{ label: xLabel, size: 40 }, { label: yLabel, size: 60 }],
    series,
    legend: { live: false },
    cursor: { drag: { x: true, y: true, uni: 20 }, points: { show: false } },
    plugins: [zoomPan(true)],
    hooks: {
      draw: [(u) => {
        const ctx = u.ctx;
        ctx.save();
        curves.forEach((c) => {
          const m = marker(c.runIndex, c);
          if (!m) return;
          const X = u.valToPos(m[0], 'x', true), Y = u.valToPos(m[1], 'y', true);
          ctx.beginPath();
          ctx.arc(X, Y, 5 * devicePixelRatio, 0, 2 * Math.PI);
          ctx.fillStyle = runColour(c.colour ?? c.runIndex);
          ctx.strokeStyle = '#000';
          ctx.lineWidth = devicePixelRatio;
          ctx.fill();
          ctx.stroke();
        });
        ctx.restore();
      }],
    },
  };
  const data = [null, ...curves.map((c) => [c.xs, c.ys])];
  return new uPlot(opts, data, el);
}

/**
 * A line chart of series with ascending x (time plots of a reproduction, frequency responses).
 * series: [{label, x, y, colour, dash}]. opts: {logX, syncKey, onHover, onScale, height}.
 */
export function lineChart(el, title, xLabel, yLabel, series, opts = {}) {
  const tables = series.map((s) => [s.x, s.y]);
  const data = tables.length === 1 ? tables[0] : uPlot.join(tables);
  const ser = [{ label: xLabel, value: (u, v) => fmt(v) }];
  series.forEach((s) => ser.push({
    label: s.label,
    stroke: runColour(s.colour ?? 0),
    width: 1.4,
    dash: s.dash ? dashOf(s.dash) : undefined,
    spanGaps: true,
    points: { show: false },
    value: nearestValue,
  }));
  const x = opts.logX ? { time: false, distr: 3, log: 10 } : { time: false };
  const cursor = { drag: { x: true, y: false } };
  if (opts.syncKey) cursor.sync = { key: opts.syncKey, setSeries: false };
  const hooks = {};
  if (opts.onHover) hooks.setCursor = [(u) => opts.onHover(u)];
  if (opts.onScale) hooks.setScale = [(u, key) => opts.onScale(u, key)];
  return new uPlot({
    title,
    width: el.clientWidth || 600,
    height: opts.height || 260,
    scales: { x, y: { auto: true } },
    axes: [{ label: xLabel, size: 40 }, { label: yLabel, size: 60 }],
    series: ser,
    cursor,
    legend: { live: true },
    plugins: opts.logX ? [] : [zoomPan(false)],
    hooks,
  }, data, el);
}

/**
 * A chart's box in `parent`: the plot element and, under it, how many points each trace shows of
 * how many recorded. traces: [{run, name, n_full, n_shown}] (what the browser test reads from
 * data-traces and window.twipReport.charts).
 */
export function chartBox(parent, id, kind, traces) {
  const box = h('div', { class: `chart ${kind === 'xy' ? 'xy' : 'time'}`, id, 'data-kind': kind });
  const plot = h('div', { class: 'plot' });
  box.append(plot);
  parent.append(box);
  const full = traces.map((t) => t.n_full), shown = traces.map((t) => t.n_shown);
  const same = (a) => a.every((x) => x === a[0]);
  const text = same(full) && same(shown)
    ? `${shown[0]} of ${full[0]} points shown per trace`
    : traces.map((t) => `${t.name}: ${t.n_shown} of ${t.n_full}`).join(', ') + ' points shown';
  box.append(h('p', { class: 'points', text }));
  box.dataset.traces = JSON.stringify(traces);
  return { box, plot };
}
