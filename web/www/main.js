// The page: loads springmesh_web.wasm, ticks its simulation in real time under
// requestAnimationFrame, draws the lobe and the force, and exposes `window.springmesh`, the
// API the headless test drives (web/test.mjs).

const LOBE_TOP = 0.016; // m: the lobe's top on its axis, before it settles
const $ = (id) => document.getElementById(id);

const { instance } = await WebAssembly.instantiateStreaming(fetch("springmesh_web.wasm"), {});
const w = instance.exports;
const f32 = (ptr, n) => new Float32Array(w.memory.buffer, ptr, n);
const text = () => new TextDecoder().decode(new Uint8Array(w.memory.buffer, w.sm_text(), w.sm_text_len()));
const nodes = w.sm_nodes();
const triangles = new Uint16Array(w.memory.buffer, w.sm_triangles(), 3 * w.sm_triangle_count()).slice();

// Where the mouse and the slider put the tool, and where it is: it follows at most 50 mm/s,
// as a device's tool would (one that jumps into the lobe starts inside it, and is not pushed).
// All in m: x and y across the lobe, depth below its top (negative above), the tip's radius.
const target = { x: 0, y: 0, depth: -1e-3 };
const tool = { x: 0, y: 0, depth: -1e-3, radius: 4e-3 };
const SPEED = 0.05; // m/s
function follow() {
  const d = [target.x - tool.x, target.y - tool.y, target.depth - tool.depth];
  const len = Math.hypot(...d);
  const most = SPEED * dt;
  const k = len > most ? most / len : 1;
  tool.x += k * d[0];
  tool.y += k * d[1];
  tool.depth += k * d[2];
}
let dt = 1e-3; // s: the mesh step and the haptic tick
const clock = { start: 0, ticks: 0, frames: 0, last: 0, behind: 0, elapsed: 0 };
const history = []; // [time (s), depth (m), force up (N)]

// FNV-1a over the little-endian bytes of 32-bit words: the golden hashes' hash.
function fnv1a(words) {
  let h = 0xcbf29ce484222325n;
  for (const word of words) {
    for (let k = 0; k < 4; k++) {
      h ^= BigInt((word >>> (8 * k)) & 0xff);
      h = (h * 0x100000001b3n) & 0xffffffffffffffffn;
    }
  }
  return h.toString(16).padStart(16, "0");
}

function settings() {
  return {
    youngs: Number($("youngs").value) * 1e3,
    poisson: Number($("poisson").value),
    coupling: Number($("coupling").value),
    friction: Number($("friction").value),
    integrator: Number($("integrator").value),
    step: Number($("step").value) * 1e-3,
  };
}

// Sets the kernel up; its refusal, in its own words, where it refuses (the last good
// settings run on).
function configure(s) {
  const refused = w.sm_configure(s.youngs, s.poisson, s.coupling, s.friction, s.integrator, s.step);
  $("refusal").textContent = refused ? `refused: ${text()}` : "";
  if (!refused) {
    dt = s.step;
    restartClock();
  }
  return refused ? text() : "";
}

function restartClock() {
  clock.start = performance.now();
  clock.ticks = 0;
  clock.behind = 0;
  history.length = 0;
}

// View: orthographic, turned 35 degrees about z and tilted 30 degrees down.
const view = $("view");
const ctx = view.getContext("2d");
const yaw = (-35 * Math.PI) / 180, pitch = (30 * Math.PI) / 180, scale = 5200;
function project(x, y, z) {
  const cx = Math.cos(yaw) * x - Math.sin(yaw) * y;
  const cy = Math.sin(yaw) * x + Math.cos(yaw) * y;
  // Looking down from the front: what is farther (cy) or higher (z) is higher on the screen.
  const sy = z * Math.cos(pitch) + cy * Math.sin(pitch);
  const depth = cy * Math.cos(pitch) - z * Math.sin(pitch);
  return [view.width / 2 + scale * cx, view.height * 0.6 - scale * sy, depth];
}

function toolCentre() {
  return [tool.x, tool.y, LOBE_TOP + tool.radius - tool.depth];
}

function draw() {
  const p = f32(w.sm_positions(), 3 * nodes);
  const patch = new Set(new Uint32Array(w.memory.buffer, w.sm_coupled(), w.sm_coupled_len()));
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, view.width, view.height);
  const screen = [];
  for (let i = 0; i < nodes; i++) screen.push(project(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
  const faces = [];
  for (let t = 0; t < triangles.length; t += 3) {
    const [a, b, c] = [triangles[t], triangles[t + 1], triangles[t + 2]];
    const u = [p[3 * b] - p[3 * a], p[3 * b + 1] - p[3 * a + 1], p[3 * b + 2] - p[3 * a + 2]];
    const v = [p[3 * c] - p[3 * a], p[3 * c + 1] - p[3 * a + 1], p[3 * c + 2] - p[3 * a + 2]];
    const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    const len = Math.hypot(...n) || 1;
    // Faces turned away from the viewer are hidden (outward winding shows clockwise here).
    const [sa, sb, sc] = [screen[a], screen[b], screen[c]];
    if ((sb[0] - sa[0]) * (sc[1] - sa[1]) - (sb[1] - sa[1]) * (sc[0] - sa[0]) > 0) continue;
    const light = Math.max(0.2, (-0.3 * n[0] - 0.45 * n[1] + 0.84 * n[2]) / len);
    const touched = patch.has(a) || patch.has(b) || patch.has(c);
    faces.push({ a, b, c, light, touched, depth: (screen[a][2] + screen[b][2] + screen[c][2]) / 3 });
  }
  faces.sort((f, g) => g.depth - f.depth);
  for (const f of faces) {
    const k = f.light;
    ctx.fillStyle = f.touched
      ? `rgb(${Math.round(120 + 135 * k)}, ${Math.round(30 * k)}, ${Math.round(30 * k)})`
      : `rgb(${Math.round(150 * k + 60)}, ${Math.round(110 * k + 50)}, ${Math.round(100 * k + 50)})`;
    ctx.beginPath();
    ctx.moveTo(screen[f.a][0], screen[f.a][1]);
    ctx.lineTo(screen[f.b][0], screen[f.b][1]);
    ctx.lineTo(screen[f.c][0], screen[f.c][1]);
    ctx.closePath();
    ctx.fill();
  }
  const [tx, ty, tz] = toolCentre();
  const [sx, sy] = project(tx, ty, tz);
  ctx.strokeStyle = "#1f4fd0";
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.arc(sx, sy, scale * tool.radius, 0, 2 * Math.PI);
  ctx.stroke();
  const c = f32(w.sm_contact(), 4);
  if (c[3] > 0) {
    const [px, py] = project(c[0], c[1], c[2]);
    ctx.fillStyle = "#ffd400";
    ctx.strokeStyle = "#000";
    ctx.beginPath();
    ctx.arc(px, py, 5, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
  }
  plots();
}

function plot(canvas, xs, ys, xlabel, xmin, xmax) {
  const g = canvas.getContext("2d");
  g.fillStyle = "#fff";
  g.fillRect(0, 0, canvas.width, canvas.height);
  const top = Math.max(0.05, ...ys);
  g.strokeStyle = "#1f4fd0";
  g.beginPath();
  xs.forEach((x, k) => {
    const px = 30 + ((x - xmin) / (xmax - xmin)) * (canvas.width - 40);
    const py = canvas.height - 20 - (ys[k] / top) * (canvas.height - 30);
    k ? g.lineTo(px, py) : g.moveTo(px, py);
  });
  g.stroke();
  g.fillStyle = "#222";
  g.fillText(`force up (N), top ${top.toFixed(3)}`, 32, 12);
  g.fillText(xlabel, canvas.width - 110, canvas.height - 5);
}

function plots() {
  const now = history.length ? history[history.length - 1][0] : 0;
  const recent = history.filter((h) => h[0] > now - 4);
  plot($("time"), recent.map((h) => h[0]), recent.map((h) => h[2]), "time (s), last 4", now - 4, now);
  plot($("depth"), history.map((h) => h[1] * 1e3), history.map((h) => h[2]), "depth (mm)", -2, 12);
  const k = f32(w.sm_coupling(), 2);
  $("status").textContent =
    `sub-steps this frame ${clock.last} (${(dt * 1e3).toFixed(2)} ms each)\n` +
    `ticks ${clock.ticks} in ${(clock.elapsed / 1e3).toFixed(2)} s; behind ${clock.behind}\n` +
    `coupling ${k[0].toFixed(1)} N/m, ceiling ${k[1].toFixed(1)} N/m`;
  $("depth-value").textContent = (tool.depth * 1e3).toFixed(1);
}

// Real time: each frame runs the ticks its elapsed time calls for, at most 100 ms of them.
function frame(now) {
  clock.elapsed = now - clock.start;
  const due = Math.floor(clock.elapsed / (dt * 1e3));
  let n = due - clock.ticks - clock.behind;
  const most = Math.ceil(0.1 / dt);
  if (n > most) {
    clock.behind += n - most; // dropped, never run: the page fell behind real time
    n = most;
  }
  for (let k = 0; k < n; k++) {
    follow();
    const [x, y, z] = toolCentre();
    if (w.sm_tick(x, y, z, tool.radius)) $("refusal").textContent = text();
    clock.ticks += 1;
  }
  clock.last = n;
  clock.frames += 1;
  const force = f32(w.sm_force(), 3);
  history.push([clock.ticks * dt, tool.depth, force[2]]);
  if (history.length > 2000) history.shift();
  draw();
  requestAnimationFrame(frame);
}

// The mouse: a drag moves the tool over the lobe, the wheel moves it in and out.
let dragging = null;
view.addEventListener("pointerdown", (e) => { dragging = [e.offsetX, e.offsetY]; view.setPointerCapture(e.pointerId); });
view.addEventListener("pointerup", () => { dragging = null; });
view.addEventListener("pointermove", (e) => {
  if (!dragging) return;
  const [dx, dy] = [(e.offsetX - dragging[0]) / scale, (e.offsetY - dragging[1]) / scale];
  dragging = [e.offsetX, e.offsetY];
  const back = -dy / Math.sin(pitch);
  target.x += Math.cos(yaw) * dx + Math.sin(yaw) * back;
  target.y += -Math.sin(yaw) * dx + Math.cos(yaw) * back;
});
view.addEventListener("wheel", (e) => {
  e.preventDefault();
  setDepth(target.depth + (e.deltaY > 0 ? 2e-4 : -2e-4));
}, { passive: false });
function setDepth(d) {
  target.depth = Math.min(12e-3, Math.max(-2e-3, d));
  $("depth-slider").value = (target.depth * 1e3).toFixed(1);
}
$("depth-slider").addEventListener("input", (e) => { target.depth = Number(e.target.value) * 1e-3; });
$("radius").addEventListener("change", (e) => { tool.radius = Math.max(5e-4, Number(e.target.value) * 1e-3); });
$("controls").addEventListener("submit", (e) => { e.preventDefault(); configure(settings()); });

window.springmesh = {
  ready: false,
  // The scripted press of the host's and the firmware's haptic scenario: its device forces
  // (N, x y z a tick) and their hash, to compare with `hash proxy_forces position_verlet`.
  press() {
    if (!w.sm_press()) return { error: "the press failed" };
    const forces = f32(w.sm_press_forces(), 3 * w.sm_press_ticks()).slice();
    return { ticks: w.sm_press_ticks(), hash: fnv1a(new Uint32Array(forces.buffer)), peak: Math.max(...forces.map(Math.abs)) };
  },
  configure(s) { return configure({ ...settings(), ...s }); },
  // Where the tool goes (m; depth below the lobe's top): it follows at SPEED.
  setTool(x, y, depth) { target.x = x; target.y = y; setDepth(depth); },
  stats() { return { ticks: clock.ticks, elapsedMs: clock.elapsed, frames: clock.frames, behind: clock.behind, dt, lastSubsteps: clock.last }; },
  // Where the mouse and the slider have put the tool's target (m; depth below the top).
  target() { return { ...target }; },
  refusal() { return $("refusal").textContent; },
  force() { return Array.from(f32(w.sm_force(), 3)); },
};

configure(settings());
window.springmesh.ready = true;
requestAnimationFrame(frame);
