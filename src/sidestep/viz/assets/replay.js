// The replay page of one sidestep result folder, or of several of one scenario overlaid (sidestep.viz.replay inlines this file).
// Reads the JSON of sidestep.viz.payload from <script id="scene-data">, draws the scene with
// three.js, and exposes window.sidestepReplay for tests (state, object counts, frame rate).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('scene-data').textContent);

function unpack(text) {
  const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
  return new Float32Array(bytes.buffer);
}

const COLORS = {
  obstacle: 0xd62728, safety: 0xff9f1c, full: 0xb5179e,
  nominal: 0x333333, travelled: 0x2ca02c, closest: 0xe600e6, rail: 0x8a8a8a, tip: 0x111111,
};
const LINK_COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
  '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];

// Run colours: one plan in the arm's blue; several (methods compared) one colour each.
const RUN_COLORS = [0x2f6fb0, 0xe07b00, 0x2a9d3a, 0x8e44ad, 0x8c564b, 0x17becf];
const frames = data.frames; // the obstacles' times (the longest run's shown rows)
const times = unpack(data.t);
const planar = data.meta.planar;
const compare = data.runs.length > 1;
const runs = data.runs.map((r, i) => ({
  data: r,
  times: unpack(r.t),
  ends: unpack(r.capsules.ends), // (F, k, 2, 3)
  tips: unpack(r.tip), // (F, 3)
  color: compare ? RUN_COLORS[i % RUN_COLORS.length] : RUN_COLORS[0],
  frame: 0,
}));

// ---- extent of everything drawn, for the camera and the minimum visible sizes
const box = new THREE.Box3();
for (const run of runs) {
  for (let i = 0; i < run.ends.length; i += 3) {
    box.expandByPoint(new THREE.Vector3(run.ends[i], run.ends[i + 1], run.ends[i + 2]));
  }
}
for (const p of [...data.path, ...data.rail]) box.expandByPoint(new THREE.Vector3(...p));
const tracks = data.spheres.map((s) => (s.moving ? unpack(s.track) : null));
data.spheres.forEach((s, k) => {
  const pad = new THREE.Vector3(s.radius, s.radius, s.radius);
  const points = tracks[k] ? [0, frames - 1].map((f) => centerAt(k, f)) : [new THREE.Vector3(...s.center)];
  for (const c of points) { box.expandByPoint(c.clone().add(pad)); box.expandByPoint(c.clone().sub(pad)); }
});
const size = box.getSize(new THREE.Vector3());
const extent = Math.max(size.x, size.y, size.z, 1e-9);
const thin = 0.006 * extent; // visible radius of a capsule of radius 0 (the paper's line links)

function centerAt(k, f) {
  const s = data.spheres[k];
  if (!tracks[k]) return new THREE.Vector3(...s.center);
  return new THREE.Vector3(tracks[k][3 * f], tracks[k][3 * f + 1], tracks[k][3 * f + 2]);
}
function rowAt(list, t) { // the last of the increasing times in list at or before t (0 if none)
  let a = 0; let b = list.length - 1;
  while (a < b) { const m = (a + b + 1) >> 1; if (list[m] <= t) a = m; else b = m - 1; }
  return a;
}

// ---- renderer, camera, controls
const view = document.getElementById('view');
function softwareRenderer() { // WebGL drawn by the CPU (SwiftShader, llvmpipe): no GPU
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  if (gl) gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}
const software = softwareRenderer();
let renderer;
try { // antialiasing costs a CPU renderer about half its frame rate
  renderer = new THREE.WebGLRenderer({ antialias: !software });
} catch (error) {
  view.textContent = 'This browser cannot draw WebGL: ' + error.message;
  throw error;
}
// While playing, the resolution drops (to half at least) if frames take longer than 40 ms;
// a paused view is drawn at full resolution.
const fullRatio = window.devicePixelRatio;
let ratio = fullRatio;
let frameInterval = 0;
function setRatio(value) {
  if (value === ratio) return;
  ratio = value;
  renderer.setPixelRatio(ratio);
  renderer.setSize(view.clientWidth, view.clientHeight);
}
renderer.setPixelRatio(ratio);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf7f7f7);
const center = box.getCenter(new THREE.Vector3());
let camera;
if (planar) {
  camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -10 * extent, 10 * extent);
  camera.position.set(center.x, center.y, center.z + 2 * extent);
  camera.up.set(0, 1, 0);
} else {
  camera = new THREE.PerspectiveCamera(40, 1, extent / 1000, extent * 100);
  camera.up.set(0, 0, 1);
  camera.position.copy(center).add(new THREE.Vector3(1.1, -1.5, 0.8).multiplyScalar(extent));
}
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(center);
controls.enableRotate = !planar;
controls.screenSpacePanning = true;
controls.addEventListener('change', () => requestRender());
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, -1, 2).multiplyScalar(extent);
scene.add(sun);
if (!planar) {
  const grid = new THREE.GridHelper(2 * extent, 20, 0xcccccc, 0xe4e4e4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(center.x, center.y, Math.min(0, box.min.z));
  scene.add(grid);
}

function material(color, opacity = 1) {
  return new THREE.MeshStandardMaterial({
    color, roughness: 0.6, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
  });
}
function line(points, color, dashed = false) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p)));
  const mat = dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: extent / 60, gapSize: extent / 90 })
    : new THREE.LineBasicMaterial({ color });
  const object = new THREE.Line(geometry, mat);
  if (dashed) object.computeLineDistances();
  return object;
}
function ball(radius, color, opacity = 1) {
  return new THREE.Mesh(new THREE.SphereGeometry(radius, 32, 16), material(color, opacity));
}

// ---- each run's arm: its collision capsules as two instanced meshes (two draw calls however
// many capsules: a CPU renderer pays per draw call), unit cylinders scaled to each capsule's
// radius and length and unit balls at both ends of each, and its tip
const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 24, 1, true);
const unitBall = new THREE.SphereGeometry(1, 20, 12);
for (const [i, run] of runs.entries()) {
  const mat = material(run.color);
  const k = run.data.capsules.radius.length;
  run.radii = run.data.capsules.radius.map((r) => Math.max(r, thin));
  run.cylinders = new THREE.InstancedMesh(unitCylinder, mat, k);
  run.balls = new THREE.InstancedMesh(unitBall, mat, 2 * k);
  for (const mesh of [run.cylinders, run.balls]) {
    mesh.frustumCulled = false; // the instances move: no fixed bounds to cull by
    mesh.userData = { kind: 'capsule', run: i, count: mesh === run.cylinders ? k : 0 };
    scene.add(mesh);
  }
  run.tipMarker = ball(2 * thin, compare ? run.color : COLORS.tip);
  run.tipMarker.userData = { kind: 'tip', run: i };
  scene.add(run.tipMarker);
}

const yAxis = new THREE.Vector3(0, 1, 0);
const pose = new THREE.Matrix4();
const turn = new THREE.Quaternion();
const identity = new THREE.Quaternion();
const stretch = new THREE.Vector3();
function placeArm(run, f) {
  const n = run.radii.length;
  for (let b = 0; b < n; b++) {
    const o = 6 * (f * n + b);
    const a = new THREE.Vector3(run.ends[o], run.ends[o + 1], run.ends[o + 2]);
    const e = new THREE.Vector3(run.ends[o + 3], run.ends[o + 4], run.ends[o + 5]);
    const r = run.radii[b];
    const axis = e.clone().sub(a);
    const length = axis.length();
    turn.setFromUnitVectors(yAxis, length > 0 ? axis.divideScalar(length) : yAxis);
    stretch.set(r, Math.max(length, 1e-12), r);
    run.cylinders.setMatrixAt(b, pose.compose(a.clone().add(e).multiplyScalar(0.5), turn, stretch));
    stretch.set(r, r, r);
    run.balls.setMatrixAt(b, pose.compose(a, identity, stretch));
    run.balls.setMatrixAt(n + b, pose.compose(e, identity, stretch));
  }
  run.cylinders.instanceMatrix.needsUpdate = true;
  run.balls.instanceMatrix.needsUpdate = true;
  run.tipMarker.position.set(run.tips[3 * f], run.tips[3 * f + 1], run.tips[3 * f + 2]);
}

// ---- obstacles with their zones (the zones are toggled from the page)
const zoneLayers = { safety: [], full: [] };
function outline(radius, color) { // a zone's edge in the plane of a planar arm
  const curve = new THREE.EllipseCurve(0, 0, radius, radius).getPoints(96);
  return new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(curve),
    new THREE.LineBasicMaterial({ color }));
}
const obstacles = data.spheres.map((s) => {
  const group = new THREE.Group();
  group.userData = { kind: 'obstacle', moving: s.moving };
  group.add(ball(s.radius, COLORS.obstacle, 0.9));
  for (const [key, radius] of [['safety', s.safety], ['full', s.full]]) {
    if (!(radius > 0)) continue;
    const zone = new THREE.Group();
    if (planar) { // a faint disc with its edge
      zone.add(ball(radius, COLORS[key], 0.08), outline(radius, COLORS[key]));
    } else { // three great circles: cheap to draw, and they hide nothing
      for (const turn of [[0, 0], [Math.PI / 2, 0], [0, Math.PI / 2]]) {
        const ring = outline(radius, COLORS[key]);
        ring.rotation.set(turn[0], turn[1], 0);
        zone.add(ring);
      }
    }
    zoneLayers[key].push(zone);
    group.add(zone);
  }
  scene.add(group);
  return group;
});
function placeObstacles(f) {
  obstacles.forEach((group, k) => group.position.copy(centerAt(k, f)));
}
for (const cloud of data.clouds || []) { // a point cloud's drawn points, where it starts
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(unpack(cloud), 3));
  const material = new THREE.PointsMaterial({ color: COLORS.obstacle, size: 3, sizeAttenuation: false });
  scene.add(new THREE.Points(geometry, material));
}
data.spheres.forEach((s, k) => { // a moving sphere's track
  if (!s.moving) return;
  const points = [];
  for (let f = 0; f < frames; f++) points.push(centerAt(k, f).toArray());
  const track = line(points, COLORS.obstacle);
  track.material.transparent = true;
  track.material.opacity = 0.5;
  scene.add(track);
});

// ---- paths, rail, closest approach
const nominal = line(data.path, COLORS.nominal, true);
scene.add(nominal);
for (const p of data.path.slice(1)) {
  const w = ball(1.5 * thin, 0x000000);
  w.position.set(...p);
  scene.add(w);
}
for (const run of runs) { // the path each tip travelled, drawn up to the current time
  const points = [];
  for (let f = 0; f < run.times.length; f++) points.push([run.tips[3 * f], run.tips[3 * f + 1], run.tips[3 * f + 2]]);
  run.travelled = line(points, compare ? run.color : COLORS.travelled);
  scene.add(run.travelled);
}
if (data.rail.length === 2) {
  const [a, e] = data.rail.map((p) => new THREE.Vector3(...p));
  const rail = new THREE.Mesh(unitCylinder, material(COLORS.rail, 0.7));
  rail.position.copy(a).add(e).multiplyScalar(0.5);
  rail.quaternion.setFromUnitVectors(yAxis, e.clone().sub(a).normalize());
  rail.scale.set(1.2 * thin, a.distanceTo(e), 1.2 * thin);
  rail.userData = { kind: 'rail' };
  scene.add(rail);
}
const closestMarkers = [];
for (const run of runs) { // each plan's closest approach to an obstacle
  if (!run.data.closest) continue;
  const marker = new THREE.Group();
  const { on_arm: onArm, on_sphere: onSphere } = run.data.closest;
  const color = compare ? run.color : COLORS.closest;
  marker.add(line([onArm, onSphere], color));
  for (const p of [onArm, onSphere]) {
    const dot = ball(1.6 * thin, color);
    dot.position.set(...p);
    marker.add(dot);
  }
  scene.add(marker);
  closestMarkers.push(marker);
}

// ---- the clearance plot, its cursor synced with the 3-D view
const plot = document.getElementById('clearance');
const ctx = plot.getContext('2d');
// One plan: every link's clearance. Several: each plan's smallest clearance, in its colour.
const hex = (c) => '#' + c.toString(16).padStart(6, '0');
const series = []; // {t, values, color, name}
for (const run of runs) {
  const cl = run.data.clearance;
  const t = unpack(cl.t);
  const values = unpack(cl.values);
  const n = cl.links.length;
  if (!compare) {
    cl.links.forEach((name, j) => series.push({
      t, values: Float32Array.from(t, (_, i) => values[i * n + j]), color: LINK_COLORS[j % LINK_COLORS.length], name,
    }));
  } else if (n) {
    series.push({
      t, color: hex(run.color), name: `${run.data.method} (${run.data.status})`,
      values: Float32Array.from(t, (_, i) => Math.min(...values.subarray(i * n, (i + 1) * n))),
    });
  }
}
const safetyEdges = [...new Set(runs.flatMap((r) => r.data.clearance.safety_edges))];
const fullEdges = [...new Set(runs.flatMap((r) => r.data.clearance.full_edges))];
const t0 = Math.min(times[0], ...runs.map((r) => r.times[0]));
const t1 = Math.max(times[frames - 1], ...runs.map((r) => r.times[r.times.length - 1]), t0 + 1e-9);
let lo = 0;
let hi = Math.max(0, ...safetyEdges);
for (const curve of series) for (const v of curve.values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
if (safetyEdges.length) hi = Math.min(hi, 3 * Math.max(...safetyEdges));
const pad = 0.06 * (hi - lo || 1);
lo -= pad; hi += pad;
const margin = { left: 52, right: 10, top: 10, bottom: 30 };
const X = (t) => margin.left + ((t - t0) / (t1 - t0)) * (plot.width - margin.left - margin.right);
const Y = (v) => plot.height - margin.bottom - ((v - lo) / (hi - lo)) * (plot.height - margin.top - margin.bottom);
let plotBackground = null;
function drawPlotBackground() {
  ctx.clearRect(0, 0, plot.width, plot.height);
  ctx.fillStyle = 'rgba(214,39,40,0.08)';
  ctx.fillRect(margin.left, Y(0), plot.width - margin.left - margin.right, Y(lo) - Y(0));
  ctx.strokeStyle = '#000'; ctx.lineWidth = 1.2;
  hline(0, []);
  ctx.strokeStyle = '#777';
  for (const v of safetyEdges) hline(v, [6, 4]);
  ctx.strokeStyle = '#8c8c1e';
  for (const v of fullEdges) hline(v, [2, 3]);
  ctx.setLineDash([]);
  for (const { t, values, color } of series) {
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.4;
    ctx.beginPath();
    let pen = false;
    for (let i = 0; i < t.length; i++) {
      const v = values[i];
      if (!Number.isFinite(v)) { pen = false; continue; }
      const y = Y(Math.min(Math.max(v, lo), hi));
      if (pen) ctx.lineTo(X(t[i]), y); else ctx.moveTo(X(t[i]), y);
      pen = true;
    }
    ctx.stroke();
  }
  ctx.fillStyle = '#222'; ctx.font = '11px sans-serif';
  ctx.fillText(`${compare ? 'smallest ' : ''}clearance [${data.meta.unit}]`, 4, 12);
  ctx.fillText(lo.toPrecision(3), 4, Y(lo));
  ctx.fillText(hi.toPrecision(3), 4, Y(hi) + 10);
  ctx.fillText(`t = ${t0.toFixed(2)} s`, margin.left, plot.height - 8);
  ctx.fillText(`${t1.toFixed(2)} s`, plot.width - margin.right - 40, plot.height - 8);
  plotBackground = ctx.getImageData(0, 0, plot.width, plot.height);
}
function hline(v, dash) {
  ctx.setLineDash(dash);
  ctx.beginPath(); ctx.moveTo(margin.left, Y(v)); ctx.lineTo(plot.width - margin.right, Y(v)); ctx.stroke();
}
function drawCursor(t) {
  ctx.putImageData(plotBackground, 0, 0);
  ctx.strokeStyle = '#000'; ctx.lineWidth = 1; ctx.setLineDash([]);
  ctx.beginPath(); ctx.moveTo(X(t), margin.top); ctx.lineTo(X(t), plot.height - margin.bottom); ctx.stroke();
}
document.getElementById('links').innerHTML = series.map(({ color, name }) =>
  `<span><i style="background:${color}"></i>${name}</span>`).join('');

// ---- time: the slider, play/pause and speed
const slider = document.getElementById('slider');
const playButton = document.getElementById('play');
const speedSelect = document.getElementById('speed');
const clock = document.getElementById('clock');
slider.max = String(frames - 1);
let frame = 0;
let playing = false;
let simTime = times[0];
let lastWall = null;
let renderedFrames = 0;

function frameAt(t) { return rowAt(times, t); }
function setFrame(f) { // the obstacles' row f, and each run's row at or before its time
  frame = Math.min(Math.max(Math.round(f), 0), frames - 1);
  showTime(times[frame]);
}
function showTime(t) {
  simTime = t;
  frame = frameAt(t);
  slider.value = String(frame);
  placeObstacles(frame);
  for (const run of runs) {
    run.frame = rowAt(run.times, t);
    placeArm(run, run.frame);
    run.travelled.geometry.setDrawRange(0, run.frame + 1);
  }
  clock.textContent = `t = ${t.toFixed(3)} s  (row ${frame + 1} of ${frames})`;
  drawCursor(t);
  requestRender();
}
function setPlaying(on) {
  playing = on;
  if (on && simTime >= t1) setFrame(0);
  playButton.textContent = on ? 'Pause' : 'Play';
  lastWall = null;
  frameInterval = 0;
  if (!on) setRatio(fullRatio);
  requestRender();
}
slider.addEventListener('input', () => { setPlaying(false); setFrame(Number(slider.value)); });
playButton.addEventListener('click', () => setPlaying(!playing));
document.addEventListener('keydown', (event) => {
  if (event.code === 'Space' && event.target.tagName !== 'SELECT') { event.preventDefault(); setPlaying(!playing); }
});
function seekFromPlot(event) {
  const rect = plot.getBoundingClientRect();
  const x = (event.clientX - rect.left) * (plot.width / rect.width);
  const t = t0 + ((x - margin.left) / (plot.width - margin.left - margin.right)) * (t1 - t0);
  setPlaying(false);
  showTime(Math.min(Math.max(t, t0), t1));
}
plot.addEventListener('pointerdown', (event) => { seekFromPlot(event); plot.setPointerCapture(event.pointerId); });
plot.addEventListener('pointermove', (event) => { if (event.buttons) seekFromPlot(event); });
// With many spheres (the rings of a hole) the zones hide the arm: they start hidden.
const ZONES_SHOWN_UP_TO = 8;
for (const key of ['safety', 'full']) {
  const box = document.getElementById(`show-${key}`);
  const show = (on) => { for (const zone of zoneLayers[key]) zone.visible = on; };
  box.checked = data.spheres.length <= ZONES_SHOWN_UP_TO;
  show(box.checked);
  box.addEventListener('change', () => { show(box.checked); requestRender(); });
}
for (const [id, objects] of [['show-nominal', [nominal]], ['show-travelled', runs.map((r) => r.travelled)],
  ['show-closest', closestMarkers]]) {
  const box = document.getElementById(id);
  if (!objects.length) { box.parentElement.style.display = 'none'; continue; }
  box.addEventListener('change', () => { for (const o of objects) o.visible = box.checked; requestRender(); });
}

// ---- drawing: continuously while playing, once per change otherwise
let pending = false;
function requestRender() {
  if (!pending) { pending = true; requestAnimationFrame(tick); }
}
function tick(now) {
  pending = false;
  if (playing) {
    if (lastWall !== null) {
      const t = Math.min(simTime + ((now - lastWall) / 1000) * Number(speedSelect.value), t1);
      if (frameAt(t) !== frame || runs.some((run) => rowAt(run.times, t) !== run.frame)) showTime(t);
      else simTime = t;
      if (simTime >= t1) setPlaying(false);
      frameInterval = frameInterval ? 0.9 * frameInterval + 0.1 * (now - lastWall) : now - lastWall;
      if (playing && frameInterval > 40 && ratio > 0.5 * fullRatio) {
        setRatio(Math.max(0.5 * fullRatio, 0.8 * ratio));
        frameInterval = 0;
      }
    }
    lastWall = now;
  }
  controls.update();
  renderer.render(scene, camera);
  renderedFrames += 1;
  if (playing) requestRender();
}
function resize() {
  const w = view.clientWidth; const h = view.clientHeight;
  renderer.setSize(w, h);
  if (planar) {
    const half = 0.62 * extent;
    const aspect = w / h;
    camera.left = -half * Math.max(aspect, 1); camera.right = half * Math.max(aspect, 1);
    camera.top = half / Math.min(aspect, 1); camera.bottom = -half / Math.min(aspect, 1);
  } else {
    camera.aspect = w / h;
  }
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

document.getElementById('title').textContent = compare
  ? `${data.meta.scenario} · ${runs.map((r) => r.data.method).join(' vs ')}`
  : `${data.meta.scenario} · ${runs[0].data.method} · ${runs[0].data.status}`;
document.getElementById('reason').textContent = compare
  ? runs.map((r) => `${r.data.method}: ${r.data.reason}`).join('; ') : runs[0].data.reason;
drawPlotBackground();
resize();
setFrame(0);

// ---- for tests and scripts: what the page shows, read back from the drawn objects
function endsOf(run) { // every capsule's drawn segment ends, read back from its balls' poses
  const n = run.radii.length;
  const at = (i) => { run.balls.getMatrixAt(i, pose); return new THREE.Vector3().setFromMatrixPosition(pose).toArray(); };
  return run.radii.map((_, b) => [at(b), at(n + b)]);
}
function stateOf(run) {
  return { frame: run.frame, t: run.times[run.frame], tip: run.tipMarker.position.toArray(), capsules: endsOf(run) };
}
window.sidestepReplay = {
  frames,
  times: Array.from(times),
  setFrame: (f) => { setPlaying(false); setFrame(f); },
  setTime: (t) => { setPlaying(false); showTime(t); },
  play: () => setPlaying(true),
  state: () => ({ ...stateOf(runs[0]), frame }), // the first run's pose, the obstacles' row
  states: () => runs.map(stateOf),
  methods: runs.map((r) => r.data.method),
  counts: () => {
    const counts = {};
    scene.traverse((o) => { // an instanced mesh counts its instances (userData.count)
      const kind = o.userData.kind;
      if (kind) counts[kind] = (counts[kind] || 0) + (o.userData.count ?? 1);
    });
    return counts;
  },
  renderedFrames: () => renderedFrames,
  resolution: () => ratio / fullRatio,
  armBox: (f) => { // the drawn arm's box on screen at shown row f: [x0, y0, x1, y1], CSS pixels
    setPlaying(false); setFrame(f);
    const bounds = new THREE.Box3();
    for (const run of runs) {
      for (const mesh of [run.cylinders, run.balls]) { mesh.computeBoundingBox(); bounds.union(mesh.boundingBox); }
    }
    const corners = [];
    for (const x of [bounds.min.x, bounds.max.x]) for (const y of [bounds.min.y, bounds.max.y])
      for (const z of [bounds.min.z, bounds.max.z]) corners.push([x, y, z]);
    const pixels = window.sidestepReplay.project(corners);
    const xs = pixels.map((p) => p[0]); const ys = pixels.map((p) => p[1]);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
  },
  zones: () => [...zoneLayers.safety, ...zoneLayers.full],
  software,
  project: (points) => points.map((p) => { // world points -> CSS pixels in the view's canvas
    const v = new THREE.Vector3(...p).project(camera);
    const canvas = renderer.domElement;
    return [((v.x + 1) / 2) * canvas.clientWidth, ((1 - v.y) / 2) * canvas.clientHeight];
  }),
  ready: true,
};
