// window.twipReport: what the page exposes to the browser tests (its charts, time controls,
// timings and whether it is built).
export const api = (window.twipReport = { ready: false, charts: [] });
const timings = (api.timings = {});

/** Records the time since navigation start [ms] of a stage of building the page. */
export function mark(name) {
  timings[name] = Math.round(performance.now());
}

/** Declares the page built (loadMs), and painted one frame later (paintedMs). */
export function markReady(runs) {
  mark('done');
  api.runs = runs.map((r) => ({ label: r.label, rows: r.rows,
    columns: r.columns.map((c) => c.name) }));
  api.loadMs = performance.now();  // built; the plots draw right after, in uPlot's microtasks
  api.ready = true;
  document.body.dataset.ready = 'true';
  requestAnimationFrame(() => {
    mark('painted');
    api.paintedMs = performance.now();
  });
}
