// The HMI page: joint and Cartesian jog, live model readouts and simulated runs, all computed
// by the server from the generated functions (see the README's JSON API).
import { ArmScene } from "/scene.js";
import { JointPlots } from "/plots.js";

const DEG = 180 / Math.PI;
const CHUNK = 0.5;  // s of simulation per request
const $ = (id) => document.getElementById(id);

const hmi = { config: null, q: [], state: null, busy: false, sim: null };
window.hmi = hmi;  // for the browser test and the curious
let scene, plots;

async function call(path, body) {
  const opts = body === undefined ? {} : {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) };
  if (body && body.signal) { opts.signal = body.signal; delete body.signal; opts.body = JSON.stringify(body); }
  const response = await fetch(path, opts);
  const data = await response.json();
  if (!response.ok) throw new Error(data.error || `HTTP ${response.status}`);
  return data;
}

function message(id, text, kind) {
  const el = $(id);
  el.textContent = text;
  el.className = "msg" + (kind ? " " + kind : "");
}

const isPrismatic = (j) => hmi.config.joints[j].type === "prismatic";
const toDisplay = (j, v) => (isPrismatic(j) ? v : v * DEG);
const fromDisplay = (j, v) => (isPrismatic(j) ? v : v / DEG);

// ---- joint jog -------------------------------------------------------------------------
function buildJoints() {
  const box = $("joints");
  box.innerHTML = "";
  hmi.config.joints.forEach((joint, j) => {
    const lo = toDisplay(j, joint.lower), hi = toDisplay(j, joint.upper);
    const step = isPrismatic(j) ? 0.001 : 0.1;
    const row = document.createElement("div");
    row.className = "joint";
    row.innerHTML = `<label for="joint-${j}">${joint.name}</label>
      <input type="range" id="joint-${j}" min="${lo}" max="${hi}" step="${step}">
      <input type="number" id="joint-${j}-value" min="${lo}" max="${hi}" step="${step}">
      <span>${isPrismatic(j) ? "m" : "°"}</span>
      <span class="limits">${joint.type}, limits [${lo.toFixed(isPrismatic(j) ? 3 : 1)}, ${hi.toFixed(isPrismatic(j) ? 3 : 1)}]</span>`;
    box.appendChild(row);
    const slider = row.querySelector(`#joint-${j}`), field = row.querySelector(`#joint-${j}-value`);
    slider.addEventListener("input", () => { setJoint(j, Number(slider.value)); });
    field.addEventListener("change", () => {
      const v = Math.min(hi, Math.max(lo, Number(field.value)));
      if (Number.isFinite(v)) setJoint(j, v);
    });
  });
}

function setJoint(j, displayValue) {
  if (hmi.sim) return;
  hmi.q[j] = fromDisplay(j, displayValue);
  showJoints(j);
  refresh();
}

function showJoints(except) {
  hmi.q.forEach((v, j) => {
    const d = toDisplay(j, v), digits = isPrismatic(j) ? 4 : 2;
    if (j !== except) $(`joint-${j}`).value = d;
    $(`joint-${j}-value`).value = d.toFixed(digits);
  });
}

function setQ(q) {
  hmi.q = q.slice();
  showJoints(-1);
  return refresh();
}

// One state request in flight at a time; the latest q wins.
let pending = null, inflight = null;
function refresh() {
  pending = hmi.q.slice();
  if (!inflight) inflight = pump();
  return inflight;
}
async function pump() {
  try {
    while (pending) {
      const q = pending;
      pending = null;
      const state = await call("/api/state", { robot: hmi.config.robot, q });
      hmi.state = state;
      showState(state);
      scene.update(state.frames);
    }
    message("connection", "", "");
  } catch (err) {
    message("connection", `server: ${err.message}`, "error");
  } finally {
    inflight = null;
  }
}

// ---- readouts --------------------------------------------------------------------------
function buildReadouts() {
  const T = $("T");
  T.innerHTML = "";
  for (let r = 0; r < 4; r++) {
    const tr = T.insertRow();
    for (let c = 0; c < 4; c++) tr.insertCell().id = `T-${r}-${c}`;
  }
  const g = $("gravity");
  g.innerHTML = "<tr><th colspan='7'>gravity torques G(q) (N m; N for prismatic)</th></tr>";
  const names = g.insertRow(), values = g.insertRow();
  hmi.config.joints.forEach((joint, j) => {
    names.insertCell().outerHTML = `<td class="sub">${joint.name}</td>`;
    values.insertCell().id = `g-${j}`;
  });
}

function showState(s) {
  for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) $(`T-${r}-${c}`).textContent = s.T[r][c].toFixed(4);
  ["x", "y", "z"].forEach((a, i) => { $(`pos-${a}`).textContent = (1000 * s.position[i]).toFixed(2); });
  ["roll", "pitch", "yaw"].forEach((a, i) => { $(`rpy-${a}`).textContent = (s.rpy[i] * DEG).toFixed(2); });
  $("manipulability").textContent = s.manipulability === null ? "n/a" : s.manipulability.toExponential(4);
  [0, 1, 2].forEach((i) => {
    $(`sf-${i}`).textContent = s.singularity_factors ? s.singularity_factors[i].toFixed(4) : "n/a";
  });
  $("sf-0").title = s.singularity_factors ? "" : "not generated for this robot (not the PUMA's class)";
  $("condA").textContent = s.cond_A === null ? "∞" : s.cond_A.toFixed(2);
  s.gravity.forEach((v, j) => { $(`g-${j}`).textContent = v.toFixed(3); });
}

// ---- Cartesian jog ---------------------------------------------------------------------
function buildJog() {
  const select = $("branch");
  select.innerHTML = "";
  const opt = (value, text) => { const o = document.createElement("option"); o.value = value; o.textContent = text; select.appendChild(o); };
  if (!hmi.config.has_ik) {
    opt("none", "no closed-form ik for this robot");
  } else {
    opt("nearest", "track nearest (ik_nearest from the current q)");
    hmi.config.branches.forEach((name, k) => opt(String(k), `branch ${k}: ${name}`));
  }
  const box = $("jog-buttons");
  box.innerHTML = "";
  for (const sign of ["-", "+"]) {
    for (const axis of ["x", "y", "z", "roll", "pitch", "yaw"]) {
      const b = document.createElement("button");
      b.id = `jog-${axis}${sign === "+" ? "-plus" : "-minus"}`;
      b.textContent = `${axis} ${sign}`;
      b.disabled = !hmi.config.has_ik;
      b.addEventListener("click", () => jog(axis, sign === "+" ? 1 : -1));
      box.appendChild(b);
    }
  }
  $("goto-branch").disabled = !hmi.config.has_ik;
  message("jog-message", hmi.config.has_ik ? "" : "Cartesian jog needs the generated ik", hmi.config.has_ik ? "" : "warn");
}

function branchValue() {
  const v = $("branch").value;
  return v === "nearest" ? "nearest" : Number(v);
}

async function jog(axis, sign) {
  if (hmi.sim || hmi.busy) return;
  hmi.busy = true;
  const linear = ["x", "y", "z"].includes(axis);
  const step = sign * (linear ? Number($("lin-step").value) / 1000 : Number($("ang-step").value) / DEG);
  try {
    const r = await call("/api/jog", { robot: hmi.config.robot, q: hmi.q, axis, step, branch: branchValue() });
    scene.showTarget(r.target, r.ok);
    const what = `${axis} ${sign > 0 ? "+" : "−"}${linear ? Math.abs(step * 1000) + " mm" : Math.abs(step * DEG).toFixed(1) + "°"}`;
    if (r.ok) {
      message("jog-message", `${what}: ${r.status} (${r.message})`, r.status === "OK" ? "ok" : "warn");
      await setQ(r.q);
    } else {
      message("jog-message", `${what} refused, arm kept: ${r.status}: ${r.message}`, "error");
    }
  } catch (err) {
    message("jog-message", err.message, "error");
  } finally {
    hmi.busy = false;
  }
}

async function gotoBranch() {
  if (hmi.sim || !hmi.state) return;
  const branch = branchValue();
  const r = await call("/api/ik", { robot: hmi.config.robot, T: hmi.state.T, q_ref: hmi.q, branch });
  if (r.ok) { message("jog-message", `same pose, ${r.message}`, "ok"); await setQ(r.q); }
  else message("jog-message", `pose kept: ${r.status}: ${r.message}`, "error");
}

// ---- simulation ------------------------------------------------------------------------
function buildSim() {
  const fill = (select, options) => {
    select.innerHTML = "";
    for (const [value, text] of Object.entries(options)) {
      const o = document.createElement("option"); o.value = value; o.textContent = text; select.appendChild(o);
    }
  };
  fill($("reference"), hmi.config.references);
  fill($("controller"), hmi.config.controllers);
  $("duration").max = hmi.config.max_duration;
  plots = new JointPlots($("plots"), hmi.config.joints);
}

function setRunning(running) {
  $("run").disabled = running;
  $("stop").disabled = !running;
  document.querySelectorAll("#joints input, #jog-buttons button, #goto-branch, #home, #zero, #robot")
    .forEach((el) => { el.disabled = running || (el.closest("#jog-buttons") && !hmi.config.has_ik); });
}

async function runSimulation() {
  const duration = Math.min(hmi.config.max_duration, Math.max(0.1, Number($("duration").value) || 1));
  $("duration").value = duration;
  const run = {
    reference: $("reference").value, controller: $("controller").value, duration,
    frames: [], samples: 0, computed: 0, shown: 0, done: false, stopped: false,
    abort: new AbortController(), started: null,
    q0: hmi.q.slice(),  // the run starts from the arm's current (jogged) pose
  };
  hmi.sim = run;
  setRunning(true);
  plots.clear(duration);
  scene.clearTrail();
  scene.showTarget(null);
  message("sim-status", "computing…", "warn");
  $("sim-notes").textContent = "";
  requestAnimationFrame(() => animate(run));
  let state = null;
  try {
    for (let start = 0; start < duration - 1e-9 && !run.stopped; start += CHUNK) {
      const end = Math.min(duration, start + CHUNK);
      const body = { robot: hmi.config.robot, reference: run.reference, controller: run.controller,
        duration, start, end, q0: run.q0, signal: run.abort.signal };
      if (start > 0) body.state = state;
      const chunk = await call("/api/simulate", body);
      if (run.stopped) break;
      if (start === 0) $("sim-notes").textContent = [chunk.reference, ...chunk.notes].join(" · ");
      const first = run.samples === 0 ? 0 : 1;  // chunks share their boundary sample
      const part = {};
      for (const key of ["t", "q", "q_des", "error"]) part[key] = chunk[key].slice(first);
      plots.append(part);
      run.frames.push(...chunk.frames.slice(first));
      run.samples += chunk.t.length - first;
      run.computed = chunk.t[chunk.t.length - 1];
      if (run.started === null) run.started = performance.now();
      state = chunk.state;
      if (chunk.stop_reason) { run.failure = chunk.stop_reason; break; }
      if (chunk.done) break;
    }
    run.done = true;
  } catch (err) {
    if (!run.stopped) { run.failure = err.message; run.done = true; }
  }
}

function animate(run) {
  if (hmi.sim !== run) return;
  const data = plots.data;
  if (run.started !== null && run.samples > 0) {
    const elapsed = (performance.now() - run.started) / 1000;
    let k = run.shown;
    while (k < run.samples && data.t[k] <= elapsed) k++;
    if (run.stopped) k = run.shown;
    for (let i = run.shown; i < k; i++) if (run.frames[i]) scene.addTrail(run.frames[i][run.frames[i].length - 1]);
    if (k > run.shown) {
      run.shown = k;
      plots.draw(k);
      const f = run.frames[k - 1];
      if (f) scene.update(f);
    }
    const t = data.t[run.shown - 1] || 0;
    if (!run.stopped) {
      const lag = run.shown >= run.samples && !run.done ? " (waiting for the simulation)" : "";
      message("sim-status", `running: t = ${t.toFixed(2)} / ${run.duration.toFixed(2)} s${lag}`, "warn");
    }
    if ((run.done && run.shown >= run.samples) || run.stopped) return finish(run);
  } else if (run.done) {
    return finish(run);
  }
  requestAnimationFrame(() => animate(run));
}

function rms(j, upto) {
  let s = 0, n = 0;
  for (let i = 0; i < upto; i++) { const e = plots.data.error[i]; if (e && e[j] !== null) { s += e[j] ** 2; n++; } }
  return n ? Math.sqrt(s / n) : NaN;
}

async function finish(run) {
  if (hmi.sim !== run) return;
  const t = plots.data.t[run.shown - 1] || 0;
  const errs = hmi.config.joints.map((j, i) => (isPrismatic(i) ? rms(i, run.shown).toExponential(1) + " m"
    : (rms(i, run.shown) * DEG).toFixed(3) + "°")).join(", ");
  if (run.failure) message("sim-status", `stopped by the simulation at t = ${t.toFixed(2)} s: ${run.failure}`, "error");
  else if (run.stopped) message("sim-status", `stopped by the user at t = ${t.toFixed(3)} s; RMS error ${errs}`, "warn");
  else message("sim-status", `done: ${t.toFixed(3)} s simulated; RMS error ${errs}`, "ok");
  hmi.lastRun = { shown: run.shown, samples: run.samples, stopped: run.stopped, failure: run.failure || null, t };
  hmi.lastRunData = plots.data;  // the run's samples (t, q, q_des, error), for the browser test
  hmi.sim = null;
  setRunning(false);
  const last = plots.data.q[run.shown - 1];
  if (last && last.every((v) => v !== null)) {
    hmi.q = last.map((v, j) => Math.min(hmi.config.joints[j].upper, Math.max(hmi.config.joints[j].lower, v)));
    showJoints(-1);
    await refresh();
  }
}

function stopSimulation() {
  const run = hmi.sim;
  if (!run) return;
  run.stopped = true;
  run.abort.abort();
  if (run.started === null) finish(run);
}

// ---- set-up ----------------------------------------------------------------------------
async function loadRobot(name) {
  const cfg = await call(`/api/config?robot=${encodeURIComponent(name)}`);
  hmi.config = cfg;
  document.title = `dhgen HMI: ${cfg.robot}`;
  $("description").textContent = `${cfg.description} · ${cfg.nq} joints, ${cfg.convention} DH`;
  const select = $("robot");
  select.innerHTML = "";
  cfg.robots.forEach((r) => { const o = document.createElement("option"); o.value = r; o.textContent = r; select.appendChild(o); });
  select.value = cfg.robot;
  buildJoints();
  buildReadouts();
  buildJog();
  buildSim();
  scene.build(cfg);
  hmi.cloud = false;
  $("workspace").textContent = "workspace cloud";
  message("sim-status", "", "");
  $("sim-notes").textContent = "";
  await setQ(cfg.home);
  const tool = hmi.state.frames[hmi.state.frames.length - 1];
  scene.resetCamera(Math.max(0.6, Math.hypot(tool[0][3], tool[1][3], tool[2][3])));
}

async function toggleCloud() {
  if (hmi.cloud) { scene.setCloud(null); hmi.cloud = false; $("workspace").textContent = "workspace cloud"; return; }
  $("workspace").textContent = "sampling…";
  const r = await call("/api/workspace", { robot: hmi.config.robot, count: 5000 });
  scene.setCloud(r.points);
  hmi.cloud = true;
  $("workspace").textContent = "hide workspace";
}

async function main() {
  scene = new ArmScene($("scene"));
  const wanted = new URLSearchParams(location.search).get("robot");
  const robots = await call("/api/robots");
  await loadRobot(wanted && robots.robots.includes(wanted) ? wanted : robots.default);
  $("robot").addEventListener("change", () => loadRobot($("robot").value));
  $("home").addEventListener("click", () => setQ(hmi.config.home));
  $("zero").addEventListener("click", () => setQ(hmi.config.joints.map((j) => Math.min(j.upper, Math.max(j.lower, 0)))));
  $("goto-branch").addEventListener("click", () => gotoBranch().catch((e) => message("jog-message", e.message, "error")));
  $("run").addEventListener("click", () => runSimulation());
  $("stop").addEventListener("click", stopSimulation);
  $("workspace").addEventListener("click", () => toggleCloud().catch((e) => message("connection", e.message, "error")));
  $("reset-camera").addEventListener("click", () => scene.resetCamera(1));
  for (const key of ["frames", "axes", "tool", "trail"]) {
    $(`show-${key}`).addEventListener("change", (ev) => { scene.show[key] = ev.target.checked; scene.applyVisibility(); });
  }
  document.body.dataset.ready = "1";
}

main().catch((err) => message("connection", `could not start: ${err.message}`, "error"));
