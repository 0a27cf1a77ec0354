// The 3-D view (three.js): each run's robot (chassis box, two wheels) posed from the track
// (x, y, theta, gamma, phi1, phi2) at the current time, with its path traced on the floor.
// World frame: X0, Y0 on the floor, Z up (the paper's inertial frame).
import {
  AmbientLight, AxesHelper, BoxGeometry, BufferGeometry, Color, CylinderGeometry, DirectionalLight,
  Float32BufferAttribute, GridHelper, Group, Line, LineBasicMaterial, Mesh, MeshStandardMaterial,
  PerspectiveCamera, Scene, SphereGeometry, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { runColour } from './theme.js';

function param(run, name, fallback) {
  const p = run.summary && run.summary.parameters && run.summary.parameters[name];
  const v = p && typeof p === 'object' ? p.value : p;
  return Number.isFinite(v) && v > 0 ? v : fallback;
}

function buildRobot(run, colour) {
  const r = param(run, 'r_w', 0.1);
  const l = param(run, 'l', 0.15);
  const h = param(run, 'h', 0.2);
  const ext = param(run, 'chassis_extent', 2 * h);
  const wheelWidth = Math.min(0.3 * l, 0.4 * r);

  const base = new Group();           // at (x, y) on the floor, turned by theta about Z
  const axle = new Group();           // axle midpoint, r_w above the floor
  axle.position.z = r;
  base.add(axle);
  const chassis = new Group();        // pitched by gamma about the axle (Y1)
  axle.add(chassis);
  const body = new Mesh(
    new BoxGeometry(Math.max(0.35 * ext, 0.4 * r), Math.max(2 * l - 1.6 * wheelWidth, 0.2 * l),
      1.1 * ext),
    new MeshStandardMaterial({ color: new Color(colour), roughness: 0.6, metalness: 0.1 }));
  body.position.z = 0.45 * ext;
  chassis.add(body);
  const com = new Mesh(new SphereGeometry(0.12 * Math.min(r, ext), 16, 12),
    new MeshStandardMaterial({ color: 0xffffff }));
  com.position.set(0.18 * ext + 0.02 * r, 0, h);  // centre of mass marker, on the box's front face
  chassis.add(com);
  const wheels = [];
  for (const side of [1, -1]) {         // wheel 1 (left) at +l on Y1, wheel 2 at -l
    const wheel = new Group();
    wheel.position.y = side * l;
    const tyre = new Mesh(new CylinderGeometry(r, r, wheelWidth, 40),  // axis along Y: the axle
      new MeshStandardMaterial({ color: 0x333333, roughness: 0.9 }));
    wheel.add(tyre);
    for (const a of [0, Math.PI / 2]) {  // spokes, so the rotation shows
      const spoke = new Mesh(new BoxGeometry(1.9 * r, wheelWidth * 1.08, 0.12 * r),
        new MeshStandardMaterial({ color: a ? 0xdddddd : new Color(colour) }));
      spoke.rotation.y = a;
      wheel.add(spoke);
    }
    axle.add(wheel);
    wheels.push(wheel);
  }
  return { base, chassis, wheels, size: Math.max(r, l, ext) };
}

function interp(ts, vs, t) {
  if (!vs) return 0;
  const n = ts.length;
  if (t <= ts[0]) return vs[0];
  if (t >= ts[n - 1]) return vs[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid; else hi = mid;
  }
  const a = vs[lo], b = vs[hi];
  if (a == null || b == null) return a ?? b ?? 0;
  const f = (t - ts[lo]) / (ts[hi] - ts[lo] || 1);
  return a + (b - a) * f;
}

export function trackValue(run, name, t) {
  return interp(run.track.t, run.track[name], t);
}

/** Builds the view in `el`; returns {setTime(t), render(), canvas} or null without WebGL. */
export function makeView3d(el, runs) {
  let renderer;
  try {
    renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    const note = document.createElement('p');
    note.className = 'note';
    note.textContent = `3-D view unavailable: ${e.message || 'no WebGL in this browser'}`;
    el.appendChild(note);
    return null;
  }
  const width = el.clientWidth || 800;
  const height = Math.round(Math.min(520, Math.max(320, width * 0.5)));
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  renderer.setClearColor(0xf4f6f8);
  el.appendChild(renderer.domElement);

  const scene = new Scene();
  scene.add(new AmbientLight(0xffffff, 0.9));
  const sun = new DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, -4, 8);
  scene.add(sun);

  // Floor extent from all paths.
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity, size = 0.1;
  const robots = runs.map((run, i) => {
    const colour = runColour(i);
    const robot = buildRobot(run, colour);
    size = Math.max(size, robot.size);
    scene.add(robot.base);
    const xs = run.track.x || [], ys = run.track.y || [];
    const pts = [];
    for (let k = 0; k < xs.length; k++) {
      if (xs[k] == null || ys[k] == null) continue;
      pts.push(xs[k], ys[k], 0.002 + 0.001 * i);
      x0 = Math.min(x0, xs[k]); x1 = Math.max(x1, xs[k]);
      y0 = Math.min(y0, ys[k]); y1 = Math.max(y1, ys[k]);
    }
    const geom = new BufferGeometry();
    geom.setAttribute('position', new Float32BufferAttribute(pts, 3));
    scene.add(new Line(geom, new LineBasicMaterial({ color: new Color(colour) })));
    return robot;
  });
  if (!Number.isFinite(x0)) { x0 = y0 = -1; x1 = y1 = 1; }
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const extent = Math.max(x1 - x0, y1 - y0, 4 * size);
  const step = Math.pow(10, Math.floor(Math.log10(extent / 4)));
  const divisions = Math.ceil((extent * 1.3) / step);
  const grid = new GridHelper(divisions * step, divisions, 0x9aa4ae, 0xd0d6dc);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in XZ; the floor is XY
  grid.position.set(Math.round(cx / step) * step, Math.round(cy / step) * step, 0);
  scene.add(grid);
  const axes = new AxesHelper(Math.max(size * 2, step));
  axes.position.z = 0.003;
  scene.add(axes);

  const camera = new PerspectiveCamera(40, width / height, extent / 1000, extent * 50);
  camera.up.set(0, 0, 1);
  camera.position.set(cx - 0.6 * extent, cy - 0.9 * extent, 0.7 * extent);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(cx, cy, 0);
  controls.update();

  const render = () => renderer.render(scene, camera);
  controls.addEventListener('change', render);

  let follow = false;
  let lastT = 0;
  const setTime = (t) => {
    lastT = t;
    const centre = new Vector3();
    runs.forEach((run, i) => {
      const rb = robots[i];
      rb.base.position.set(trackValue(run, 'x', t), trackValue(run, 'y', t), 0);
      rb.base.rotation.z = trackValue(run, 'theta', t);
      rb.chassis.rotation.y = trackValue(run, 'gamma', t);
      rb.wheels[0].rotation.y = trackValue(run, 'phi1', t);
      rb.wheels[1].rotation.y = trackValue(run, 'phi2', t);
      centre.add(rb.base.position);
    });
    if (follow) {
      centre.divideScalar(runs.length);
      const d = centre.clone().sub(controls.target);
      controls.target.add(d);
      camera.position.add(d);
      controls.update();
    }
    render();
  };
  const resize = () => {
    const w = el.clientWidth || width;
    const h = Math.round(Math.min(520, Math.max(320, w * 0.5)));
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  };
  const setFollow = (on) => {
    follow = on;
    if (on) {
      const d = Math.max(size * 8, 1);
      camera.position.copy(controls.target).add(new Vector3(-0.6 * d, -0.9 * d, 0.6 * d));
    } else {
      controls.target.set(cx, cy, 0);
      camera.position.set(cx - 0.6 * extent, cy - 0.9 * extent, 0.7 * extent);
    }
    controls.update();
    setTime(lastT);
  };
  return { setTime, render, resize, setFollow, canvas: renderer.domElement };
}
