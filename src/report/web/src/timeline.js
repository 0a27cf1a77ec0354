// The time of one part of a page: its 3-D view, the markers of its x-y charts and the cursor of
// its time charts follow one current time, set by playing, by a slider or by hovering a time
// chart (while paused). Zooming one time chart zooms the others alike.
import { h } from './dom.js';

/**
 * A timeline over [tMin, tMax]. speed(): simulated seconds per second of playing; throttleMs:
 * while playing, the charts are redrawn at most this often (the 3-D view every frame).
 */
export function makeTimeline(tMin, tMax, { speed = () => 1, throttleMs = 0 } = {}) {
  const tl = { t: tMin, playing: false, tMin, tMax, view: null, xyCharts: [], timeCharts: [] };
  const onTime = [], onPlay = [];
  let programmatic = false, scaling = false, lastDraw = 0, lastFrame = 0;

  tl.setTime = (t, source) => {
    tl.t = t;
    for (const f of onTime) f(t, source);
    if (tl.view) tl.view.setTime(t);
    const now = performance.now();
    if (tl.playing && source === 'play' && now - lastDraw < throttleMs) return;
    lastDraw = now;
    for (const u of tl.xyCharts) u.redraw(false);
    if (source === 'plot') return;
    programmatic = true;
    for (const u of tl.timeCharts) {
      u.setCursor({ left: u.valToPos(t, 'x'), top: u.over.clientHeight / 2 }, true, false);
    }
    programmatic = false;
  };

  const frame = (now) => {
    if (!tl.playing) return;
    const dt = Math.min((now - lastFrame) / 1000, 0.1);
    lastFrame = now;
    let t = tl.t + dt * speed();
    if (t >= tMax) {
      t = tMax;
      tl.setPlaying(false);
    }
    tl.setTime(t, 'play');
    if (tl.playing) requestAnimationFrame(frame);
  };
  tl.setPlaying = (on) => {
    tl.playing = on;
    for (const f of onPlay) f(on);
    if (on) {
      if (tl.t >= tMax) tl.t = tMin;
      lastFrame = performance.now();
      requestAnimationFrame(frame);
    } else {
      tl.setTime(tl.t, 'pause');
    }
  };

  // uPlot hooks of the time charts.
  tl.onHover = (u) => {
    if (programmatic || tl.playing) return;
    const left = u.cursor.left;
    if (left == null || left < 0) return;
    const t = u.posToVal(left, 'x');
    if (Number.isFinite(t)) tl.setTime(Math.min(Math.max(t, tMin), tMax), 'plot');
  };
  tl.onScale = (u, key) => {
    if (key !== 'x' || scaling) return;
    scaling = true;
    const { min, max } = u.scales.x;
    for (const o of tl.timeCharts) if (o !== u) o.setScale('x', { min, max });
    scaling = false;
  };

  /**
   * The play button, slider and time label of the timeline, connected. With `ids` they also get
   * the ids play, slider and time (the run report has one timeline).
   */
  tl.controls = (ids = false) => {
    const id = (name) => (ids ? { id: name } : {});
    const play = h('button', { ...id('play'), type: 'button', class: 'play', text: '▶ play' });
    const slider = h('input', { ...id('slider'), type: 'range', class: 'slider',
      min: String(tMin), max: String(tMax), step: String((tMax - tMin) / 10000 || 1),
      value: String(tMin) });
    const label = h('span', { ...id('time'), class: 'time' });
    play.addEventListener('click', () => tl.setPlaying(!tl.playing));
    slider.addEventListener('input', () => tl.setTime(Number(slider.value), 'slider'));
    onPlay.push((on) => { play.textContent = on ? '⏸ pause' : '▶ play'; });
    onTime.push((t, source) => {
      label.textContent = `t = ${t.toFixed(3)} s`;
      if (source !== 'slider') slider.value = String(t);
    });
    return { play, slider, label };
  };
  return tl;
}

/** The time span of runs: from the earliest start to the latest end of their tracks. */
export function timeSpan(runs) {
  let tMin = Infinity, tMax = -Infinity;
  for (const r of runs) {
    tMin = Math.min(tMin, r.track.t[0]);
    tMax = Math.max(tMax, r.track.t[r.track.t.length - 1]);
  }
  return runs.length ? [tMin, tMax] : [0, 0];
}
