// ffplan page: the form, the calls to /v1/feasibility and /v1/plan, the animation and the plots.
// Plain browser JavaScript: no build step, no library, nothing fetched from elsewhere.
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";
const BODY_NAMES = ["base", "link 1", "link 2"];
const BODY_KEYS = [
  ["mass_kg", "mass"],
  ["inertia_kgm2", "inertia"],
  ["l_m", "l"],
  ["r_m", "r"],
];
const ENDPOINT_FIELDS = {
  joint: [
    ["theta0_deg", "θ0 [deg]"],
    ["theta1_deg", "θ1 [deg]"],
    ["theta2_deg", "θ2 [deg]"],
  ],
  end_effector: [
    ["theta0_deg", "θ0 [deg]"],
    ["end_effector_m.0", "x [m]"],
    ["end_effector_m.1", "y [m]"],
    ["elbow", "elbow"],
  ],
};

const $ = (sel, root = document) => root.querySelector(sel);
const $$ = (sel, root = document) => Array.from(root.querySelectorAll(sel));

const state = {
  presets: null,
  plan: null, // the last PlanResponse
  system: null, // the system the last plan was made for
  limits: null, // the limits the last plan was made for
  playing: false,
  time: 0, // current animation time [s]
  lastFrame: null,
  raf: 0,
};

// ---------------------------------------------------------------- formatting

function fixed(value, digits) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  let s = value.toFixed(digits);
  if (/^-0(\.0*)?$/.test(s)) s = s.slice(1); // never show "-0.0"
  return s;
}

function deg(value, digits = 1) {
  return `${fixed(value, digits)}°`;
}

function num(value, digits = 4) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  const a = Math.abs(value);
  if (a !== 0 && (a >= 1e5 || a < 1e-3)) return value.toExponential(3);
  return fixed(value, digits).replace(/(\.\d*?)0+$/, "$1").replace(/\.$/, "");
}

function interval(pair, digits = 1) {
  return pair ? `[${deg(pair[0], digits)}, ${deg(pair[1], digits)}]` : "–";
}

// ---------------------------------------------------------------- field paths

// "limits.torque_nm[0]" and "limits.torque_nm.0" both become "limits.torque_nm.0".
function normalisePath(path) {
  return String(path).replace(/\[(\d+)\]/g, ".$1").replace(/^\./, "");
}

function setPath(obj, path, value) {
  const parts = normalisePath(path).split(".");
  let cur = obj;
  parts.forEach((part, i) => {
    const key = /^\d+$/.test(part) ? Number(part) : part;
    if (i === parts.length - 1) {
      cur[key] = value;
    } else {
      if (cur[key] === undefined || cur[key] === null) cur[key] = /^\d+$/.test(parts[i + 1]) ? [] : {};
      cur = cur[key];
    }
  });
}

function getPath(obj, path) {
  return normalisePath(path)
    .split(".")
    .reduce((cur, part) => (cur === undefined || cur === null ? undefined : cur[/^\d+$/.test(part) ? Number(part) : part]), obj);
}

// ---------------------------------------------------------------- building the form

function el(tag, attrs = {}, children = []) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null) continue;
    if (k === "text") node.textContent = v;
    else node.setAttribute(k, v);
  }
  for (const child of children) node.append(child);
  return node;
}

function errorSlot(path) {
  return el("span", { class: "field-error", "data-error-for": normalisePath(path), role: "status" });
}

function numberInput(path, label) {
  const input = el("input", { type: "number", step: "any", "data-field": normalisePath(path), name: path });
  return el("label", {}, [label, input, errorSlot(path)]);
}

function buildBodies() {
  const tbody = $("#bodies");
  BODY_NAMES.forEach((name, i) => {
    const row = el("tr", {}, [el("th", { text: name, scope: "row" })]);
    for (const [key] of BODY_KEYS) {
      const path = `system.bodies.${i}.${key}`;
      const input = el("input", {
        type: "number",
        step: "any",
        "data-field": path,
        "aria-label": `${name} ${key}`,
      });
      row.append(el("td", {}, [input, errorSlot(path)]));
    }
    tbody.append(row);
    tbody.append(el("tr", {}, [el("td", { colspan: "5" }, [errorSlot(`system.bodies.${i}`)])]));
  });
}

function buildEndpoint(which, form) {
  const box = $(`.endpoint[data-endpoint="${which}"] .endpoint-fields`);
  box.replaceChildren();
  box.className = "endpoint-fields grid2";
  for (const [key, label] of ENDPOINT_FIELDS[form]) {
    const path = `${which}.${key}`;
    if (key === "elbow") {
      const select = el("select", { "data-field": path, name: path }, [
        el("option", { value: "positive", text: "positive (q2 ≥ 0)" }),
        el("option", { value: "negative", text: "negative (q2 ≤ 0)" }),
      ]);
      box.append(el("label", {}, [label, select, errorSlot(path)]));
    } else {
      const text = which === "goal" && key === "theta0_deg" ? `${label} (empty: free)` : label;
      box.append(numberInput(path, text));
    }
  }
  box.append(errorSlot(`${which}.end_effector_m`));
  $(`.endpoint[data-endpoint="${which}"] .endpoint-fields > .field-error[data-error-for="${which}.end_effector_m"]`)?.classList.add("inline");
}

// Switch an endpoint between joint and end-effector form, converting what is filled in
// (end effector: eq. 4 with a = 0; joint: the inverse kinematics on the chosen elbow branch).
function switchEndpointForm(which, form) {
  const before = readEndpointAs(which, form === "joint" ? "end_effector" : "joint");
  buildEndpoint(which, form);
  const system = readSystem();
  const ok = system.bodies.every((b) => BODY_KEYS.every(([k]) => Number.isFinite(b[k])));
  if (!ok) return;
  const [b, c] = derivedReach(system);
  const r = Math.PI / 180;
  writeValue(`${which}.theta0_deg`, before.theta0_deg);
  if (form === "end_effector" && Number.isFinite(before.theta1_deg) && Number.isFinite(before.theta2_deg)) {
    const x = b * Math.cos(before.theta1_deg * r) + c * Math.cos(before.theta2_deg * r);
    const y = b * Math.sin(before.theta1_deg * r) + c * Math.sin(before.theta2_deg * r);
    writeValue(`${which}.end_effector_m.0`, Number(x.toFixed(6)));
    writeValue(`${which}.end_effector_m.1`, Number(y.toFixed(6)));
    const q2 = Math.atan2(Math.sin((before.theta2_deg - before.theta1_deg) * r), Math.cos((before.theta2_deg - before.theta1_deg) * r));
    fieldInput(`${which}.elbow`).value = q2 < 0 ? "negative" : "positive";
  } else if (form === "joint" && Array.isArray(before.end_effector_m)) {
    const [x, y] = before.end_effector_m;
    if (!Number.isFinite(x) || !Number.isFinite(y)) return;
    const cos = Math.min(1, Math.max(-1, (x * x + y * y - b * b - c * c) / (2 * b * c)));
    const q2 = (before.elbow === "negative" ? -1 : 1) * Math.acos(cos);
    const t1 = Math.atan2(y, x) - Math.atan2(c * Math.sin(q2), b + c * Math.cos(q2));
    writeValue(`${which}.theta1_deg`, Number((t1 / r).toFixed(6)));
    writeValue(`${which}.theta2_deg`, Number(((t1 + q2) / r).toFixed(6)));
  }
}

function readEndpointAs(which, form) {
  const out = {};
  for (const [key] of ENDPOINT_FIELDS[form]) {
    const path = `${which}.${key}`;
    const input = fieldInput(path);
    if (!input) continue;
    setPath(out, key, key === "elbow" ? input.value : readNumber(path));
  }
  return out;
}

function endpointForm(which) {
  return $(`input[name="${which}-form"]:checked`).value;
}

function fieldInput(path) {
  return $(`[data-field="${normalisePath(path)}"]`);
}

function readNumber(path) {
  const input = fieldInput(path);
  if (!input || input.value.trim() === "") return null;
  const v = Number(input.value);
  return Number.isFinite(v) ? v : input.value; // a non-number goes to the API, which names the field
}

function writeValue(path, value) {
  const input = fieldInput(path);
  if (input) input.value = value === null || value === undefined ? "" : String(value);
}

// ---------------------------------------------------------------- request <-> form

function readSystem() {
  const bodies = BODY_NAMES.map((_, i) => {
    const body = {};
    for (const [key] of BODY_KEYS) body[key] = readNumber(`system.bodies.${i}.${key}`);
    return body;
  });
  return { bodies };
}

function readEndpoint(which) {
  const out = {};
  const form = endpointForm(which);
  for (const [key] of ENDPOINT_FIELDS[form]) {
    const path = `${which}.${key}`;
    const value = key === "elbow" ? fieldInput(path).value : readNumber(path);
    setPath(out, key, value);
  }
  return out;
}

function pairOrNull(a, b) {
  const x = readNumber(a);
  const y = readNumber(b);
  return x === null && y === null ? null : [x, y];
}

// The joint ranges and the keep-out radius: what /v1/feasibility takes of the limits.
function readRanges() {
  return {
    q1_deg: pairOrNull("limits.q1_deg.0", "limits.q1_deg.1"),
    q2_deg: pairOrNull("limits.q2_deg.0", "limits.q2_deg.1"),
    keep_out_radius_m: readNumber("limits.keep_out_radius_m"),
  };
}

function readRequest() {
  const objective = $("#objective").value;
  const body = {
    system: readSystem(),
    start: readEndpoint("start"),
    goal: readEndpoint("goal"),
    duration_s: readNumber("duration_s"),
    objective,
    b4: objective === "fixed_b4" ? readNumber("b4") : null,
    method: $("#method").value,
    allow_cycles: $("#allow-cycles").checked,
    max_sweep_deg: readNumber("max_sweep_deg") ?? 180,
    attitude: $("#attitude").value,
    limits: {
      torque_nm: pairOrNull("limits.torque_nm.0", "limits.torque_nm.1"),
      joint_rate_deg_s: pairOrNull("limits.joint_rate_deg_s.0", "limits.joint_rate_deg_s.1"),
      ...readRanges(),
    },
    samples: 201,
  };
  if (body.duration_s === null) delete body.duration_s;
  return body;
}

function setEndpointForm(which, form) {
  const radio = $(`input[name="${which}-form"][value="${form}"]`);
  radio.checked = true;
  buildEndpoint(which, form);
}

function fillEndpoint(which, config) {
  const form = config.end_effector_m ? "end_effector" : "joint";
  setEndpointForm(which, form);
  for (const [key] of ENDPOINT_FIELDS[form]) writeValue(`${which}.${key}`, getPath(config, key));
}

function fillSystem(system) {
  system.bodies.forEach((body, i) => {
    for (const [key] of BODY_KEYS) writeValue(`system.bodies.${i}.${key}`, body[key]);
  });
}

function fillRequest(body) {
  fillSystem(body.system || state.presets.system);
  fillEndpoint("start", body.start);
  fillEndpoint("goal", body.goal);
  writeValue("duration_s", body.duration_s ?? 10);
  $("#objective").value = body.objective || "min_peak_torque";
  writeValue("b4", body.b4 ?? "");
  $("#method").value = body.method || "auto";
  $("#allow-cycles").checked = body.allow_cycles ?? true;
  writeValue("max_sweep_deg", body.max_sweep_deg ?? 180);
  $("#attitude").value = body.attitude || "angle";
  const limits = body.limits || {};
  writeValue("limits.torque_nm.0", limits.torque_nm?.[0]);
  writeValue("limits.torque_nm.1", limits.torque_nm?.[1]);
  writeValue("limits.joint_rate_deg_s.0", limits.joint_rate_deg_s?.[0]);
  writeValue("limits.joint_rate_deg_s.1", limits.joint_rate_deg_s?.[1]);
  for (const name of ["q1_deg", "q2_deg"]) {
    writeValue(`limits.${name}.0`, limits[name]?.[0]);
    writeValue(`limits.${name}.1`, limits[name]?.[1]);
  }
  writeValue("limits.keep_out_radius_m", limits.keep_out_radius_m);
  syncObjective();
}

function syncObjective() {
  const fixedB4 = $("#objective").value === "fixed_b4";
  $("#b4").disabled = !fixedB4;
}

function applyPreset(name) {
  const preset = state.presets.examples[name];
  clearErrors();
  fillRequest(preset.body);
  $$(".preset").forEach((b) => b.setAttribute("aria-pressed", String(b.dataset.preset === name)));
  $("#preset-note").textContent = `${preset.summary}${preset.description ? ": " + preset.description : ""}`;
}

// ---------------------------------------------------------------- errors next to their fields

function clearErrors() {
  $$(".field-error").forEach((slot) => (slot.textContent = ""));
  $$("[aria-invalid]").forEach((input) => input.removeAttribute("aria-invalid"));
}

// The slot for a field path: its own, else its nearest named ancestor's, else the general one.
function slotFor(path) {
  let p = normalisePath(path);
  if (p === "body") p = "";
  while (p) {
    const slot = $(`.field-error[data-error-for="${p}"]`);
    if (slot) return { slot, path: p };
    p = p.includes(".") ? p.slice(0, p.lastIndexOf(".")) : "";
  }
  return { slot: $("#general-error"), path: "" };
}

function showError(path, message) {
  const { slot } = slotFor(path);
  slot.textContent = slot.textContent ? `${slot.textContent}; ${message}` : message;
  const input = fieldInput(path);
  if (input) input.setAttribute("aria-invalid", "true");
}

// Where a refusal without an ``errors`` list belongs.
const CODE_FIELDS = {
  outside_physical_bounds: "goal.theta0_deg",
  unreachable_pose: "goal",
  limits_infeasible: "limits",
  no_single_step_solution: "method",
  elbow_sign_change: "method",
  singular_endpoint: "method",
  no_arm_rotation: "method",
  restriction_violated: "b4",
};

function showProblem(problem) {
  if (Array.isArray(problem.errors) && problem.errors.length) {
    for (const err of problem.errors) showError(err.field, err.message);
    return;
  }
  const message = problem.detail || problem.title || "the request failed";
  showError(CODE_FIELDS[problem.code] || "", message);
}

async function post(url, body) {
  let response;
  try {
    response = await fetch(url, {
      method: "POST",
      headers: { "Content-Type": "application/json", Accept: "application/json" },
      body: JSON.stringify(body),
    });
  } catch (err) {
    return { ok: false, problem: { detail: `the service cannot be reached (${err.message})` } };
  }
  let data = null;
  try {
    data = await response.json();
  } catch (err) {
    data = { detail: `the service answered ${response.status} without a JSON body` };
  }
  return response.ok ? { ok: true, data } : { ok: false, problem: data };
}

function busy(text) {
  $("#busy").textContent = text;
  $("#check-button").disabled = Boolean(text);
  $("#plan-button").disabled = Boolean(text);
}

// ---------------------------------------------------------------- Check

function describe(dl, rows) {
  dl.replaceChildren();
  for (const [term, value, cls, id] of rows) {
    dl.append(el("dt", { text: term }));
    dl.append(el("dd", { text: value, class: cls, id }));
  }
  dl.hidden = false;
}

function showFeasibility(report) {
  $("#feas-empty").hidden = true;
  const single = report.single_step || {};
  describe($("#feas-out"), [
    ["verdict", report.verdict.replace("_", " "), `verdict-${report.verdict}`, "feas-verdict"],
    ["why", report.reason, null, "feas-reason"],
    ["requested Δθ0", report.delta_theta0_deg === null ? "free" : deg(report.delta_theta0_deg, 2), null, "feas-delta"],
    ["tight bounds", interval(report.bounds_deg?.tight, 2), null, "feas-tight"],
    ["paper bounds", interval(report.bounds_deg?.paper, 2), null, "feas-paper"],
    ["Δθ1, Δq2", report.delta_theta1_deg === null ? "–" : `${deg(report.delta_theta1_deg)}, ${deg(report.delta_q2_deg)}`, null, "feas-joints"],
    ["one step reaches θ0_fin", interval(single.theta0_final_range_deg, 2), null, "feas-range"],
    ["feasible b4", single.b4_range ? `[${num(single.b4_range[0])}, ${num(single.b4_range[1])}]` : "–", null, "feas-b4"],
    ["cycles", cyclesText(report.multi_step), null, "feas-cycles"],
  ]);
  if (report.verdict === "infeasible") showError(report.bounds_deg ? "goal.theta0_deg" : "goal", report.reason);
}

async function check() {
  clearErrors();
  busy("checking…");
  const body = readRequest();
  const answer = await post("/v1/feasibility", {
    system: body.system,
    start: body.start,
    goal: body.goal,
    allow_cycles: body.allow_cycles,
    max_sweep_deg: body.max_sweep_deg,
    attitude: body.attitude,
    limits: readRanges(),
  });
  busy("");
  if (answer.ok) showFeasibility(answer.data);
  else showProblem(answer.problem);
}

// ---------------------------------------------------------------- Plan

async function planIt() {
  clearErrors();
  pause();
  busy("planning…");
  const body = readRequest();
  const answer = await post("/v1/plan", body);
  busy("");
  if (!answer.ok) {
    showProblem(answer.problem);
    $("#summary-out").hidden = true;
    $("#summary-empty").hidden = false;
    $("#summary-empty").textContent = `Refused: ${answer.problem.detail || answer.problem.title || "error"}`;
    return;
  }
  state.plan = answer.data;
  state.system = body.system;
  state.limits = body.limits;
  showSummary(answer.data, body);
  setupAnimation();
  drawPlots();
  state.time = 0;
  play();
}

function cyclesText(multi) {
  if (!multi || multi.max_rotation_per_cycle_deg === null) return "not allowed";
  const per = `at most ${deg(multi.max_rotation_per_cycle_deg, 2)} per cycle`;
  return multi.cycles === null ? `cannot reach (${per})` : `${multi.cycles} needed (${per})`;
}

function stepsText(segments) {
  if (segments.length <= 3) return segments.map((s) => `${s.kind.replace("_", " ")} ${num(s.duration_s, 2)} s`).join(" → ");
  const counts = {};
  for (const s of segments) counts[s.kind] = (counts[s.kind] || 0) + 1;
  return `${segments.length}: ` + Object.entries(counts).map(([k, n]) => `${n} ${k.replace("_", " ")}`).join(", ");
}

// The smallest distance to each given range and to the keep-out circle.
function marginsText(margins) {
  const parts = [];
  if (margins?.q1_deg !== null && margins?.q1_deg !== undefined) parts.push(`q1 ${deg(margins.q1_deg, 2)}`);
  if (margins?.q2_deg !== null && margins?.q2_deg !== undefined) parts.push(`q2 ${deg(margins.q2_deg, 2)}`);
  if (margins?.keep_out_m !== null && margins?.keep_out_m !== undefined) parts.push(`keep-out ${num(margins.keep_out_m, 3)} m`);
  return parts.length ? parts.join(", ") : "– (no ranges)";
}

function showSummary(plan, body) {
  $("#summary-empty").hidden = true;
  const theta0In = plan.trajectory.theta0_deg[0];
  const solverText = `${plan.solver.name} (${plan.solver.status}), ${plan.solver.iterations} iterations, ${num(plan.solver.solve_time_ms, 1)} ms`;
  describe($("#summary-out"), [
    ["status", plan.status, "status-ok", "sum-status"],
    ["method", plan.method.replace("_", " "), null, "sum-method"],
    ["duration", `${num(plan.duration_s, 3)} s`, null, "sum-duration"],
    ["θ0_fin", deg(plan.theta0_final_deg), null, "sum-theta0"],
    ["Δθ0", deg(plan.theta0_final_deg - theta0In, 2), null, "sum-delta"],
    ["b4", plan.b4 === null ? `– (${plan.method.replace("_", " ")})` : num(plan.b4), null, "sum-b4"],
    ["cycles", plan.cycles ? `${plan.cycles}: ${plan.cycle_rotation_deg.map((r) => deg(r, 1)).join(", ")}` : "0", null, "sum-cycles"],
    ["peak torques", `|τ1| = ${num(plan.peak_torque_nm[0], 3)} N m, |τ2| = ${num(plan.peak_torque_nm[1], 3)} N m`, null, "sum-torque"],
    ["peak joint rates", `|q̇1| = ${num(plan.peak_joint_rate_deg_s[0], 2)} °/s, |q̇2| = ${num(plan.peak_joint_rate_deg_s[1], 2)} °/s`, null, "sum-rate"],
    ["certificate", `cos q2 ∈ [${num(plan.certificate.x_min)}, ${num(plan.certificate.x_max)}]${plan.certificate.exact ? " (exact)" : ""}`, null, "sum-cert"],
    ["bounds on Δθ0", `tight ${interval(plan.bounds_deg.tight)}, paper ${interval(plan.bounds_deg.paper)}`, null, "sum-bounds"],
    ["steps", stepsText(plan.segments), null, "sum-steps"],
    ["margins", marginsText(plan.margins), null, "sum-margins"],
    ["solver", solverText, null, "sum-solver"],
  ]);
}

// ---------------------------------------------------------------- the robot (same geometry as figures/geometry.py)

function robotPose(system, t0deg, t1deg, t2deg) {
  const r = Math.PI / 180;
  const [b0, b1, b2] = system.bodies;
  const m0 = b0.mass_kg, m1 = b1.mass_kg, m2 = b2.mass_kg;
  const total = m0 + m1 + m2;
  const e = (a) => [Math.cos(a * r), Math.sin(a * r)];
  const e0 = e(t0deg), e1 = e(t1deg), e2 = e(t2deg);
  const k0 = (m1 + m2) * b0.r_m, k1 = m1 * b1.l_m + m2 * (b1.l_m + b1.r_m), k2 = m2 * b2.l_m;
  const base = [0, 1].map((i) => -(k0 * e0[i] + k1 * e1[i] + k2 * e2[i]) / total);
  const shoulder = [0, 1].map((i) => base[i] + b0.r_m * e0[i]);
  const elbow = [0, 1].map((i) => shoulder[i] + (b1.l_m + b1.r_m) * e1[i]);
  const ee = [0, 1].map((i) => elbow[i] + (b2.l_m + b2.r_m) * e2[i]);
  return { base, shoulder, elbow, ee, theta0: t0deg };
}

function baseSide(system) {
  const b0 = system.bodies[0];
  return Math.sqrt((6 * b0.inertia_kgm2) / b0.mass_kg);
}

function baseCorners(centre, theta0deg, side) {
  const a = (theta0deg * Math.PI) / 180;
  const c = Math.cos(a), s = Math.sin(a), h = side / 2;
  return [[-h, -h], [h, -h], [h, h], [-h, h]].map(([x, y]) => [centre[0] + c * x - s * y, centre[1] + s * x + c * y]);
}

function sampleAt(traj, t) {
  const ts = traj.t_s;
  const n = ts.length;
  if (t <= ts[0]) return { i: 0, f: 0 };
  if (t >= ts[n - 1]) return { i: n - 2, f: 1 };
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) lo = mid; else hi = mid;
  }
  return { i: lo, f: (t - ts[lo]) / (ts[lo + 1] - ts[lo]) };
}

function lerp(arr, at) {
  return arr[at.i] + (arr[at.i + 1] - arr[at.i]) * at.f;
}

function setupAnimation() {
  const plan = state.plan;
  const traj = plan.trajectory;
  const side = baseSide(state.system);
  let reach = 0;
  for (let i = 0; i < traj.t_s.length; i += 1) reach = Math.max(reach, Math.hypot(traj.x_e_m[i], traj.y_e_m[i]));
  const span = Math.max(reach, side) * 1.15 + side * 0.3;
  $("#robot").setAttribute("viewBox", `${-span} ${-span} ${2 * span} ${2 * span}`);
  const [b, c] = derivedReach(state.system);
  $("#r-max").setAttribute("r", String(b + c));
  const radius = state.limits?.keep_out_radius_m;
  const disc = $("#keep-out");
  disc.setAttribute("r", Number.isFinite(radius) ? String(radius) : "0");
  disc.setAttribute("visibility", Number.isFinite(radius) ? "visible" : "hidden");
  $("#ee-path").setAttribute("points", traj.x_e_m.map((x, i) => `${x.toFixed(4)},${traj.y_e_m[i].toFixed(4)}`).join(" "));
  drawGhost("ghost-start", 0);
  drawGhost("ghost-goal", traj.t_s.length - 1);
  $("#time-slider").disabled = false;
  $("#play-button").disabled = false;
  renderFrame();
}

// A faint pose of the robot at sample i (the start and the goal).
function drawGhost(id, i) {
  const traj = state.plan.trajectory;
  const pose = robotPose(state.system, traj.theta0_deg[i], traj.theta1_deg[i], traj.theta2_deg[i]);
  const group = document.getElementById(id);
  const corners = baseCorners(pose.base, traj.theta0_deg[i], baseSide(state.system));
  group.querySelector("polygon").setAttribute("points", corners.map(([x, y]) => `${x.toFixed(5)},${y.toFixed(5)}`).join(" "));
  const [l1, l2] = group.querySelectorAll("line");
  for (const [line, a, b] of [[l1, pose.shoulder, pose.elbow], [l2, pose.elbow, pose.ee]]) {
    line.setAttribute("x1", a[0].toFixed(5));
    line.setAttribute("y1", a[1].toFixed(5));
    line.setAttribute("x2", b[0].toFixed(5));
    line.setAttribute("y2", b[1].toFixed(5));
  }
}

function derivedReach(system) {
  const [b0, b1, b2] = system.bodies;
  const m0 = b0.mass_kg, m1 = b1.mass_kg, m2 = b2.mass_kg, total = m0 + m1 + m2;
  const b = (b1.r_m * (m0 + m1) + b1.l_m * m0) / total;
  const c = (b2.l_m * (m0 + m1)) / total + b2.r_m;
  return [b, c];
}

function setLine(id, a, b) {
  const line = document.getElementById(id);
  line.setAttribute("x1", a[0].toFixed(5));
  line.setAttribute("y1", a[1].toFixed(5));
  line.setAttribute("x2", b[0].toFixed(5));
  line.setAttribute("y2", b[1].toFixed(5));
}

function renderFrame() {
  const plan = state.plan;
  if (!plan) return;
  const traj = plan.trajectory;
  const at = sampleAt(traj, state.time);
  const t0 = lerp(traj.theta0_deg, at), t1 = lerp(traj.theta1_deg, at), t2 = lerp(traj.theta2_deg, at);
  const pose = robotPose(state.system, t0, t1, t2);
  const side = baseSide(state.system);
  const corners = baseCorners(pose.base, t0, side);
  $("#keep-out").setAttribute("cx", pose.base[0].toFixed(5)); // the disc moves with the base's CM
  $("#keep-out").setAttribute("cy", pose.base[1].toFixed(5));
  const base = $("#robot-base");
  base.setAttribute("points", corners.map(([x, y]) => `${x.toFixed(5)},${y.toFixed(5)}`).join(" "));
  base.dataset.theta0Deg = t0.toFixed(4);
  const a = (t0 * Math.PI) / 180;
  setLine("robot-base-axis", pose.base, [pose.base[0] + (side / 2) * Math.cos(a), pose.base[1] + (side / 2) * Math.sin(a)]);
  setLine("robot-link1", pose.shoulder, pose.elbow);
  setLine("robot-link2", pose.elbow, pose.ee);
  $("#robot-elbow").setAttribute("cx", pose.elbow[0].toFixed(5));
  $("#robot-elbow").setAttribute("cy", pose.elbow[1].toFixed(5));
  $("#robot-ee").setAttribute("cx", pose.ee[0].toFixed(5));
  $("#robot-ee").setAttribute("cy", pose.ee[1].toFixed(5));
  $("#time-readout").textContent = `t = ${fixed(state.time, 2)} s`;
  $("#theta0-readout").textContent = `θ0 = ${deg(t0)}`;
  const slider = $("#time-slider");
  slider.value = String(Math.round((1000 * state.time) / plan.duration_s));
  for (const cursor of $$(".cursor")) {
    const x = cursor.__scaleX(state.time);
    cursor.setAttribute("x1", x);
    cursor.setAttribute("x2", x);
  }
}

// Playback: the whole manoeuvre in 3 to 8 s of real time.
function playbackRate() {
  const T = state.plan.duration_s;
  return T / Math.min(8, Math.max(3, T / 2));
}

function tick(now) {
  if (!state.playing) return;
  if (state.lastFrame !== null) state.time += ((now - state.lastFrame) / 1000) * playbackRate();
  state.lastFrame = now;
  if (state.time >= state.plan.duration_s) {
    state.time = state.plan.duration_s;
    renderFrame();
    pause();
    return;
  }
  renderFrame();
  state.raf = requestAnimationFrame(tick);
}

function play() {
  if (!state.plan) return;
  if (state.time >= state.plan.duration_s) state.time = 0;
  state.playing = true;
  state.lastFrame = null;
  $("#play-button").textContent = "Pause";
  state.raf = requestAnimationFrame(tick);
}

function pause() {
  state.playing = false;
  cancelAnimationFrame(state.raf);
  $("#play-button").textContent = "Play";
}

// ---------------------------------------------------------------- plots

function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return ticks;
}

function svg(tag, attrs = {}, text) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== undefined) node.textContent = text;
  return node;
}

// ``bands``: [{key, lo, hi, color}] shaded behind the series; a band's ends widen the axis by at most half
// the data's span (a wide range does not flatten the curves), the rest is clipped to the plot.
function linePlot(target, t, series, ylabel, extra = [], bands = []) {
  const box = target.viewBox.baseVal;
  const W = box.width, H = box.height;
  const m = { l: 52, r: 96, t: 10, b: 30 };
  target.replaceChildren();
  const all = series.flatMap((s) => s.values).concat(extra.map((e) => e.value));
  let lo = Math.min(...all), hi = Math.max(...all);
  const span = hi - lo || 1;
  for (const band of bands) {
    lo = Math.min(lo, Math.max(band.lo, lo - 0.5 * span));
    hi = Math.max(hi, Math.min(band.hi, hi + 0.5 * span));
  }
  const pad = 0.06 * (hi - lo || 1);
  lo -= pad; hi += pad;
  const T = t[t.length - 1];
  const sx = (v) => m.l + ((W - m.l - m.r) * v) / T;
  const sy = (v) => H - m.b - ((H - m.t - m.b) * (v - lo)) / (hi - lo);
  for (const v of niceTicks(lo, hi)) {
    target.append(svg("line", { class: "grid", x1: m.l, x2: W - m.r, y1: sy(v), y2: sy(v) }));
    target.append(svg("text", { x: m.l - 6, y: sy(v) + 4, "text-anchor": "end" }, num(v, 2)));
  }
  for (const v of niceTicks(0, T)) {
    target.append(svg("line", { class: "grid", x1: sx(v), x2: sx(v), y1: m.t, y2: H - m.b }));
    target.append(svg("text", { x: sx(v), y: H - m.b + 14, "text-anchor": "middle" }, num(v, 2)));
  }
  for (const band of bands) {
    const top = sy(Math.min(hi, band.hi)), bottom = sy(Math.max(lo, band.lo));
    target.append(svg("rect", { class: "range", "data-range": band.key, x: m.l, y: top, width: W - m.l - m.r, height: Math.max(0, bottom - top), fill: band.color }));
  }
  target.append(svg("rect", { class: "axis", x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b }));
  target.append(svg("text", { x: W - m.r, y: H - 4, "text-anchor": "end" }, "t [s]"));
  target.append(svg("text", { x: 12, y: (H - m.b + m.t) / 2, transform: `rotate(-90 12 ${(H - m.b + m.t) / 2})`, "text-anchor": "middle" }, ylabel));
  for (const e of extra) {
    target.append(svg("line", { class: "limit", x1: m.l, x2: W - m.r, y1: sy(e.value), y2: sy(e.value), stroke: e.color }));
  }
  series.forEach((s, k) => {
    const d = s.values.map((v, i) => `${i ? "L" : "M"}${sx(t[i]).toFixed(1)},${sy(v).toFixed(1)}`).join("");
    target.append(svg("path", { class: "series", d, stroke: s.color, "stroke-dasharray": s.dash || "none", "data-series": s.key }));
    const y = m.t + 12 + 16 * k;
    target.append(svg("line", { x1: W - m.r + 8, x2: W - m.r + 26, y1: y - 4, y2: y - 4, stroke: s.color, "stroke-width": 2, "stroke-dasharray": s.dash || "none" }));
    target.append(svg("text", { x: W - m.r + 30, y }, s.label));
  });
  const cursor = svg("line", { class: "cursor", x1: sx(0), x2: sx(0), y1: m.t, y2: H - m.b });
  cursor.__scaleX = sx;
  target.append(cursor);
}

function drawPlots() {
  const traj = state.plan.trajectory;
  const angles = [
    { key: "theta0", label: "θ0 (base)", values: traj.theta0_deg, color: "#d62728" },
    { key: "theta1", label: "θ1", values: traj.theta1_deg, color: "#1f77b4" },
    { key: "theta2", label: "θ2", values: traj.theta2_deg, color: "#2ca02c" },
    { key: "q2", label: "q2", values: traj.q2_deg, color: "#ff7f0e", dash: "5 3" },
  ];
  const bands = [];
  const ranges = state.limits || {};
  if (Array.isArray(ranges.q1_deg) && ranges.q1_deg.every(Number.isFinite)) {
    angles.push({ key: "q1", label: "q1", values: traj.q1_deg, color: "#9467bd", dash: "5 3" });
    bands.push({ key: "q1", lo: ranges.q1_deg[0], hi: ranges.q1_deg[1], color: "#9467bd" });
  }
  if (Array.isArray(ranges.q2_deg) && ranges.q2_deg.every(Number.isFinite)) {
    bands.push({ key: "q2", lo: ranges.q2_deg[0], hi: ranges.q2_deg[1], color: "#ff7f0e" });
  }
  linePlot($("#angle-plot"), traj.t_s, angles, "angle [deg]", [], bands);
  const body = readRequest();
  const limits = body.limits.torque_nm;
  const extra = [];
  if (limits && limits.every((v) => Number.isFinite(v))) {
    extra.push({ value: limits[0], color: "#1f77b4" }, { value: -limits[0], color: "#1f77b4" });
    extra.push({ value: limits[1], color: "#ff7f0e" }, { value: -limits[1], color: "#ff7f0e" });
  }
  linePlot($("#torque-plot"), traj.t_s, [
    { key: "tau1", label: "τ1", values: traj.tau1_nm, color: "#1f77b4" },
    { key: "tau2", label: "τ2", values: traj.tau2_nm, color: "#ff7f0e" },
  ], "torque [N m]", extra);
}

// ---------------------------------------------------------------- start

async function start() {
  buildBodies();
  buildEndpoint("start", "joint");
  buildEndpoint("goal", "joint");
  for (const which of ["start", "goal"]) {
    $$(`input[name="${which}-form"]`).forEach((radio) =>
      radio.addEventListener("change", () => switchEndpointForm(which, endpointForm(which))),
    );
  }
  $("#objective").addEventListener("change", syncObjective);
  $$(".preset").forEach((button) => button.addEventListener("click", () => applyPreset(button.dataset.preset)));
  $("#check-button").addEventListener("click", check);
  $("#plan-button").addEventListener("click", planIt);
  $("#play-button").addEventListener("click", () => (state.playing ? pause() : play()));
  $("#time-slider").addEventListener("input", (event) => {
    if (!state.plan) return;
    pause();
    state.time = (Number(event.target.value) / 1000) * state.plan.duration_s;
    renderFrame();
  });
  const response = await fetch("/static/presets.json");
  state.presets = await response.json();
  applyPreset("A");
  document.body.dataset.ready = "true";
}

document.addEventListener("DOMContentLoaded", start);
