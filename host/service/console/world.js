// The World view: a top-down map of the world model (fixtures, items with their ids
// and full/empty, the rack's contents, the robot's footprint, the path it drove), the
// simulator's truth over it on request with the differences marked. A click on an
// entity answers a pending "pick on the map" of the Sequence view.

import * as api from "./api.js";
import { state, onEvent, notice, isA } from "./app.js";

const SVG = "http://www.w3.org/2000/svg";
/** Pixels per metre. */
const SCALE = 90;
/** An item this far from its true place counts as misplaced in the model [m]. */
const MOVED = 0.05;

let truth = null;
let trail = [];
let currentStep = "";
let picking = null;
/** The teaching's instructor and last pointing, drawn over the map. */
let teaching = null;

/** Shows the instructor at `t.person` and the last pointing's ray `t.ray` (or nothing). */
export function setTeaching(t) {
  teaching = t;
  render();
}

function el(name, attrs, parent) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

/** The yaw of a pose's quaternion [x, y, z, w] [rad]. */
function yaw(q) {
  const [x, y, z, w] = q;
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

function floorOf() {
  // The map spans every entity with a margin.
  let [w, h] = [2, 2];
  for (const e of state.model.entities) {
    w = Math.max(w, e.pose.translation[0] + 1);
    h = Math.max(h, e.pose.translation[1] + 1);
  }
  return [w, h];
}

/** A rectangle of size `size` at `pose`, in map coordinates (y up). */
function rect(g, pose, size, cls, id) {
  const [x, y] = pose.translation;
  const a = (-yaw(pose.rotation) * 180) / Math.PI;
  const r = el("rect", {
    x: -size[0] / 2, y: -size[1] / 2, width: size[0], height: size[1], class: cls,
    transform: `translate(${x} ${y}) rotate(${-a})`,
  }, g);
  if (id) r.dataset.entity = id;
  return r;
}

function label(g, x, y, text, cls) {
  const t = el("text", { x, y: -y, class: cls || "label", transform: "scale(1 -1)" }, g);
  t.textContent = text;
  return t;
}

/** The differences between the model and the truth: one line each. */
function differences() {
  if (!truth) return [];
  const out = [];
  const model = new Map(state.model.entities.map((e) => [e.id, e]));
  for (const it of truth.items || []) {
    const m = model.get(it.id);
    if (!it.present) {
      if (m) out.push({ id: it.id, what: `${it.id} is gone, the model still has it` });
      continue;
    }
    if (!m) {
      out.push({ id: it.id, what: `${it.id} is not in the model` });
      continue;
    }
    const [tx, ty] = it.pose.translation;
    const [mx, my] = m.pose.translation;
    const d = Math.hypot(tx - mx, ty - my);
    if (d > MOVED) out.push({ id: it.id, what: `${it.id} is ${d.toFixed(2)} m from where the model has it` });
    const full = m.attributes && m.attributes.full;
    if (typeof full === "boolean" && full !== it.full) {
      out.push({ id: it.id, what: `${it.id} is ${it.full ? "full" : "empty"}, the model says ${full ? "full" : "empty"}` });
    }
  }
  return out;
}

/** Adds the robot's pose in the model to the path it drove. */
function keepTrail() {
  const robot = state.model.entities.find((x) => x.kind === "robot");
  if (!robot) return;
  const p = robot.pose.translation.slice(0, 2);
  const last = trail[trail.length - 1];
  if (!last || Math.hypot(last[0] - p[0], last[1] - p[1]) > 0.01) trail.push(p);
}

/** Draws the map again (the model may have changed: the path grows). */
export function render() {
  keepTrail();
  const svg = document.getElementById("map");
  svg.replaceChildren();
  // The model revision drawn (tests and the console benchmark read it).
  svg.dataset.revision = state.model.revision;
  const [w, h] = floorOf();
  svg.setAttribute("viewBox", `0 0 ${w * SCALE} ${h * SCALE}`);
  svg.setAttribute("width", w * SCALE);
  svg.setAttribute("height", h * SCALE);
  const g = el("g", { transform: `translate(0 ${h * SCALE}) scale(${SCALE} ${-SCALE})` }, svg);
  el("rect", { x: 0, y: 0, width: w, height: h, class: "floor" }, g);
  const diffs = differences();
  const wrong = new Set(diffs.map((d) => d.id));
  const entities = state.model.entities;
  const holding = new Set(state.model.relations.filter((r) => r.name === "holding").map((r) => r.object));
  const order = (e) => (e.kind === "robot" ? 0 : isItem(e) ? 2 : 1);
  for (const e of [...entities].sort((a, b) => order(a) - order(b))) {
    const size = e.size || [0.2, 0.2, 0.2];
    let cls = "fixture";
    if (e.kind === "robot") cls = "robot";
    else if (isItem(e)) cls = "item" + (e.attributes && e.attributes.full ? " full" : " empty");
    if (holding.has(e.id)) cls += " held";
    if (wrong.has(e.id)) cls += " wrong";
    if (picking && picking.accepts(e)) cls += " pickable";
    const r = rect(g, e.pose, size, cls, e.id);
    r.setAttribute("tabindex", picking && picking.accepts(e) ? "0" : "-1");
    r.setAttribute("role", "button");
    r.setAttribute("aria-label", `${e.id} (${e.kind})`);
    const [x, y] = e.pose.translation;
    if (e.kind !== "robot") label(g, x, y + (isItem(e) ? 0 : size[1] / 2 + 0.08), e.id, isItem(e) ? "label small" : "label");
    if (e.kind === "robot") {
      // Its heading.
      const a = yaw(e.pose.rotation);
      el("line", { x1: x, y1: y, x2: x + 0.5 * Math.cos(a), y2: y + 0.5 * Math.sin(a), class: "heading" }, g);
      // Where the arm reaches from here: a circle around its mount.
      if (state.reach) {
        const [mx, my] = state.reach.mount;
        const cx = x + mx * Math.cos(a) - my * Math.sin(a);
        const cy = y + mx * Math.sin(a) + my * Math.cos(a);
        el("circle", { cx, cy, r: state.reach.radius, class: "reach" }, g);
      }
    }
  }
  if (trail.length > 1) {
    el("polyline", { points: trail.map((p) => p.join(",")).join(" "), class: "trail" }, g);
  }
  if (document.getElementById("show-truth").checked && truth) {
    for (const it of truth.items || []) {
      if (!it.present) continue;
      const [x, y] = it.pose.translation;
      el("circle", { cx: x, cy: y, r: 0.06, class: "truth" + (wrong.has(it.id) ? " wrong" : "") }, g);
    }
    if (truth.base_true) {
      const [x, y] = truth.base_true.translation;
      el("circle", { cx: x, cy: y, r: 0.1, class: "truth robot-truth" }, g);
    }
  }
  if (teaching && teaching.person) {
    const [x, y] = teaching.person;
    el("circle", { cx: x, cy: y, r: 0.18, class: "person" }, g);
    label(g, x, y + 0.25, "instructor", "label");
    if (teaching.ray) {
      const o = teaching.ray.origin;
      const d = teaching.ray.direction;
      el("line", { x1: o[0], y1: o[1], x2: o[0] + 4 * d[0], y2: o[1] + 4 * d[1], class: "ray" }, g);
    }
  }
  if (currentStep) label(g, 0.2, h - 0.3, currentStep, "label step");
  document.getElementById("world-diff").textContent = document.getElementById("show-truth").checked
    ? diffs.length ? `${diffs.length} difference(s): ${diffs.map((d) => d.what).join("; ")}` : "the model agrees with the truth"
    : "";
  const list = document.getElementById("entity-list");
  list.replaceChildren(...entities.map((e) => {
    const li = document.createElement("li");
    const full = e.attributes && typeof e.attributes.full === "boolean" ? (e.attributes.full ? ", full" : ", empty") : "";
    const on = state.model.relations.filter((r) => r.subject === e.id && r.name === "attached").map((r) => " on " + r.object).join("");
    li.textContent = `${e.id} (${e.kind}${full}${on})`;
    if (wrong.has(e.id)) li.className = "wrong";
    return li;
  }));
}

function isItem(e) {
  return isA(e.kind, "item");
}

/** Asks the operator to click an entity `accepts` allows; resolves to its id, or null. */
export function pick(what, accepts) {
  if (picking) picking.done(null);
  return new Promise((resolve) => {
    picking = {
      accepts,
      done: (id) => {
        picking = null;
        document.getElementById("pick-hint").hidden = true;
        render();
        resolve(id);
      },
    };
    document.getElementById("pick-for").textContent = what;
    document.getElementById("pick-hint").hidden = false;
    render();
  });
}

async function loadTruth() {
  try {
    truth = await api.get("/truth");
  } catch (e) {
    truth = null;
    if (e.code === "no-truth") {
      document.getElementById("show-truth").disabled = true;
      document.getElementById("show-truth").parentElement.title = e.message;
    } else {
      notice(e.message, true);
    }
  }
  render();
}

export function init() {
  const svg = document.getElementById("map");
  const choose = (target) => {
    const id = target && target.dataset ? target.dataset.entity : null;
    if (!picking || !id) return;
    const e = state.model.entities.find((x) => x.id === id);
    if (e && picking.accepts(e)) picking.done(id);
  };
  svg.addEventListener("click", (ev) => choose(ev.target));
  svg.addEventListener("keydown", (ev) => {
    if (ev.key === "Enter" || ev.key === " ") choose(ev.target);
  });
  document.getElementById("pick-cancel").addEventListener("click", () => picking && picking.done(null));
  document.getElementById("show-truth").addEventListener("change", () => loadTruth());
  onEvent((e) => {
    if (e.type === "step") {
      currentStep = `run ${e.id} step ${e.step}: ${e.skill} — ${e.summary}`;
      // Each step says where the robot ended up: the path, however fast steps come.
      if (e.robot) {
        const p = e.robot.slice(0, 2);
        const last = trail[trail.length - 1];
        if (!last || Math.hypot(last[0] - p[0], last[1] - p[1]) > 0.01) trail.push(p);
      }
      if (document.getElementById("show-truth").checked) loadTruth();
    }
    if (e.type === "run" && e.state === "running") {
      const robot = state.model.entities.find((x) => x.kind === "robot");
      trail = robot ? [robot.pose.translation.slice(0, 2)] : [];
    }
  });
}
