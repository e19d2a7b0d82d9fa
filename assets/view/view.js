// screwbatch's 3D view of a study's folder (`screwbatch view`, src/io/view.rs): voxels as
// instanced cubes coloured by a measure, with a colour bar, a threshold and a slicing plane (which
// the page's address may set: #measure=D&threshold=0.5&slice=z&at=0.3); the
// robot's link frames; placement candidates as arrows coloured by score, and the task poses.
// three.js is inlined beside this script (#three-source) and imported from a Blob, so that the
// page needs no network. What it drew is written into the page (#voxel-count and the other
// counts, #status), and every error into #errors, for people and for tests.

const errors = document.getElementById("errors");
function report(message) {
  errors.textContent += message + "\n";
  document.getElementById("status").textContent = "failed";
}
window.addEventListener("error", (e) => report(String(e.message)));
const consoleError = console.error.bind(console);
console.error = (...args) => { report(args.map(String).join(" ")); consoleError(...args); };
window.addEventListener("unhandledrejection", (e) => report(String(e.reason)));

const data = JSON.parse(document.getElementById("view-data").textContent);
const source = document.getElementById("three-source").textContent;
const THREE = await import(URL.createObjectURL(new Blob([source], { type: "text/javascript" })));

// Floats sent as base64 of little-endian f32.
function floats(text) {
  const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
  return new Float32Array(bytes.buffer);
}

// Viridis, by its control points (matplotlib's, every eighth).
const VIRIDIS = [[0.267, 0.005, 0.329], [0.283, 0.141, 0.458], [0.254, 0.265, 0.530], [0.207, 0.372, 0.553],
  [0.164, 0.471, 0.558], [0.128, 0.567, 0.551], [0.135, 0.659, 0.518], [0.267, 0.749, 0.441],
  [0.478, 0.821, 0.318], [0.741, 0.873, 0.150], [0.993, 0.906, 0.144]];
function viridis(t) {
  if (!Number.isFinite(t)) return [0.6, 0.6, 0.6];
  const x = Math.min(Math.max(t, 0), 1) * (VIRIDIS.length - 1);
  const k = Math.min(Math.floor(x), VIRIDIS.length - 2), f = x - k;
  return [0, 1, 2].map((c) => VIRIDIS[k][c] * (1 - f) + VIRIDIS[k + 1][c] * f);
}

function matrix(rowMajor) {
  return new THREE.Matrix4().set(...rowMajor);
}

const host = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setSize(host.clientWidth || window.innerWidth, host.clientHeight || window.innerHeight);
renderer.setClearColor(0xf4f4f4);
host.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.add(new THREE.AmbientLight(0xffffff, 0.9));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(1, 0.6, 2);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(45, renderer.domElement.width / renderer.domElement.height, 0.01, 1000);
camera.up.set(0, 0, 1);

// What the scene spans, for the camera and the slicing plane.
const box = new THREE.Box3();
const grow = (x, y, z) => box.expandByPoint(new THREE.Vector3(x, y, z));
grow(0, 0, 0);

// Voxels.
const counts = (id, n) => { document.getElementById(id).textContent = String(n); };
let voxels = null;
if (data.voxels) {
  const centres = floats(data.voxels.centres);
  const n = centres.length / 3;
  for (let i = 0; i < n; i++) grow(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]);
  const size = 0.92 * data.voxel;
  const mesh = new THREE.InstancedMesh(new THREE.BoxGeometry(size, size, size),
    new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(n, 1));
  mesh.count = 0;
  scene.add(mesh);
  const measures = Object.fromEntries(Object.entries(data.voxels.measures).map(([k, v]) => [k, floats(v)]));
  voxels = { centres, n, mesh, measures };
  const select = document.getElementById("measure");
  for (const name of Object.keys(measures)) {
    const option = document.createElement("option");
    option.value = option.textContent = name;
    select.appendChild(option);
  }
  select.value = data.voxels.default;
} else {
  for (const id of ["measure-row", "threshold-row", "slice-row", "bar"]) document.getElementById(id).style.display = "none";
}

function range(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  return lo <= hi ? [lo, hi] : [0, 1];
}

// What is drawn: the measure, the least value of it drawn (none: every voxel), and the slice, an
// axis and a coordinate beyond which voxels are hidden (their centres past it). The page's
// address may set them, in the measure's units and metres:
// view.html#measure=D&threshold=0.5&slice=z&at=0.3.
const settings = new URLSearchParams(location.hash.slice(1));
const setting = (key) => {
  const x = Number(settings.get(key));
  return settings.has(key) && Number.isFinite(x) ? x : null;
};
let threshold = setting("threshold");
let sliceAt = setting("at");
if (voxels) {
  if (Object.hasOwn(voxels.measures, settings.get("measure") ?? "")) {
    document.getElementById("measure").value = settings.get("measure");
  }
  const axis = "xyz".indexOf(settings.get("slice") || "");
  if (axis >= 0 && sliceAt !== null) document.getElementById("slice-axis").value = String(axis);
}
// The slice's span along an axis: the voxels', a voxel beyond each end.
function span(axis) {
  let lo = Infinity, hi = -Infinity;
  for (let i = 0; i < voxels.n; i++) {
    lo = Math.min(lo, voxels.centres[3 * i + axis]);
    hi = Math.max(hi, voxels.centres[3 * i + axis]);
  }
  return [lo - data.voxel, hi + data.voxel];
}
// The sliders where the settings put them, so that the first change starts from what is drawn.
function toSliders() {
  const [lo, hi] = range(voxels.measures[document.getElementById("measure").value]);
  const position = (x, a, b) => String(Math.round(1000 * Math.min(Math.max((x - a) / (b - a || 1), 0), 1)));
  if (threshold !== null) document.getElementById("threshold").value = position(threshold, lo, hi);
  const axis = Number(document.getElementById("slice-axis").value);
  if (axis >= 0 && sliceAt !== null) document.getElementById("slice").value = position(sliceAt, ...span(axis));
}
function fromSliders() {
  const [lo, hi] = range(voxels.measures[document.getElementById("measure").value]);
  const t = Number(document.getElementById("threshold").value) / 1000;
  threshold = t > 0 ? lo + t * (hi - lo) : null;
  const axis = Number(document.getElementById("slice-axis").value);
  if (axis >= 0) {
    const [a, b] = span(axis);
    sliceAt = a + (Number(document.getElementById("slice").value) / 1000) * (b - a);
  }
}

function drawVoxels() {
  if (!voxels) return;
  const name = document.getElementById("measure").value;
  const values = voxels.measures[name];
  const [lo, hi] = range(values);
  const axis = Number(document.getElementById("slice-axis").value);
  const cut = axis >= 0 && sliceAt !== null;
  document.getElementById("threshold-value").textContent = threshold === null ? "" : threshold.toPrecision(3);
  document.getElementById("slice-value").textContent = cut ? `${"xyz"[axis]} ≤ ${sliceAt.toFixed(3)} m` : "";
  const m = new THREE.Matrix4(), colour = new THREE.Color();
  let k = 0;
  for (let i = 0; i < voxels.n; i++) {
    const v = values[i];
    if (threshold !== null && !(v >= threshold)) continue;
    if (cut && voxels.centres[3 * i + axis] > sliceAt) continue;
    m.makeTranslation(voxels.centres[3 * i], voxels.centres[3 * i + 1], voxels.centres[3 * i + 2]);
    voxels.mesh.setMatrixAt(k, m);
    colour.setRGB(...viridis((v - lo) / (hi - lo || 1)));
    voxels.mesh.setColorAt(k, colour);
    k++;
  }
  voxels.mesh.count = k;
  voxels.mesh.instanceMatrix.needsUpdate = true;
  if (voxels.mesh.instanceColor) voxels.mesh.instanceColor.needsUpdate = true;
  counts("voxel-count", k);
  // The colour bar.
  const canvas = document.getElementById("bar-canvas"), g = canvas.getContext("2d");
  for (let y = 0; y < canvas.height; y++) {
    const [r, gg, b] = viridis(1 - y / (canvas.height - 1));
    g.fillStyle = `rgb(${255 * r},${255 * gg},${255 * b})`;
    g.fillRect(0, y, canvas.width, 1);
  }
  document.getElementById("bar-max").textContent = hi.toPrecision(3);
  document.getElementById("bar-min").textContent = lo.toPrecision(3);
  document.getElementById("bar-label").textContent = name;
}

// The robot's link frames at its home pose, and the chain through their origins.
const scale = Math.max(0.05, 0.1 * (data.reach || 1));
const frames = data.frames || [];
for (const f of frames) {
  const axes = new THREE.AxesHelper(scale);
  axes.matrixAutoUpdate = false;
  axes.matrix.copy(matrix(f));
  scene.add(axes);
  grow(f[3], f[7], f[11]);
}
if (frames.length > 1) {
  const points = frames.map((f) => new THREE.Vector3(f[3], f[7], f[11]));
  scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
    new THREE.LineBasicMaterial({ color: 0x333333 })));
}
counts("frame-count", frames.length);

// Placement candidates as arrows along each base's x, coloured by score.
if (data.candidates) {
  const c = data.candidates, n = c.poses.length;
  // An arrow a little shorter than the candidates' spacing, pointing along the base's x.
  const length = 0.8 * Math.min(data.voxel || scale, scale);
  const cone = new THREE.ConeGeometry(0.22 * length, length, 12).rotateZ(-Math.PI / 2).translate(0.5 * length, 0, 0);
  const mesh = new THREE.InstancedMesh(cone, new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(n, 1));
  const [lo, hi] = range(c.score);
  const colour = new THREE.Color();
  for (let i = 0; i < n; i++) {
    mesh.setMatrixAt(i, matrix(c.poses[i]));
    colour.setRGB(...viridis(((c.score[i] ?? NaN) - lo) / (hi - lo || 1)));
    mesh.setColorAt(i, colour);
    grow(c.poses[i][3], c.poses[i][7], c.poses[i][11]);
  }
  mesh.count = n;
  scene.add(mesh);
  counts("candidate-count", n);
}

// Task poses as small triads (x red, y green, z blue).
const tasks = data.tasks || [];
if (tasks.length) {
  const points = [], colours = [];
  const axisColours = [[0.85, 0.1, 0.1], [0.1, 0.65, 0.1], [0.1, 0.2, 0.9]];
  for (const t of tasks) {
    for (let a = 0; a < 3; a++) {
      points.push(t[3], t[7], t[11], t[3] + 0.6 * scale * t[a], t[7] + 0.6 * scale * t[4 + a], t[11] + 0.6 * scale * t[8 + a]);
      colours.push(...axisColours[a], ...axisColours[a]);
    }
    grow(t[3], t[7], t[11]);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(points, 3));
  g.setAttribute("color", new THREE.Float32BufferAttribute(colours, 3));
  scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true })));
}
counts("task-count", tasks.length);

document.getElementById("notes").textContent = (data.notes || []).join(" ");

// A camera that orbits the scene's centre: drag to turn, wheel to zoom.
const centre = box.getCenter(new THREE.Vector3());
let distance = 1.25 * box.getSize(new THREE.Vector3()).length() + 0.3;
let azimuth = -0.9, elevation = 0.45;
function render() {
  camera.position.set(centre.x + distance * Math.cos(elevation) * Math.cos(azimuth),
    centre.y + distance * Math.cos(elevation) * Math.sin(azimuth), centre.z + distance * Math.sin(elevation));
  camera.lookAt(centre);
  renderer.render(scene, camera);
}
let dragging = null;
renderer.domElement.addEventListener("pointerdown", (e) => { dragging = [e.clientX, e.clientY]; });
window.addEventListener("pointerup", () => { dragging = null; });
window.addEventListener("pointermove", (e) => {
  if (!dragging) return;
  azimuth -= 0.01 * (e.clientX - dragging[0]);
  elevation = Math.min(1.55, Math.max(-1.55, elevation + 0.01 * (e.clientY - dragging[1])));
  dragging = [e.clientX, e.clientY];
  render();
});
renderer.domElement.addEventListener("wheel", (e) => {
  e.preventDefault();
  distance *= Math.exp(0.001 * e.deltaY);
  render();
}, { passive: false });
window.addEventListener("resize", () => {
  renderer.setSize(window.innerWidth, window.innerHeight);
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  render();
});
for (const id of ["measure", "threshold", "slice-axis", "slice"]) {
  document.getElementById(id).addEventListener("input", () => { fromSliders(); drawVoxels(); render(); });
}

if (voxels) toSliders();
drawVoxels();
render();
document.getElementById("status").textContent = errors.textContent ? "failed" : "drawn";
document.body.dataset.drawn = "1";
