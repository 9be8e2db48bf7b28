// The Sequence view (the published sequencing tab): a palette of the active skills,
// dragged into a task, reordered and removed; each parameter given from a list of the
// world model's entities of its kind, by clicking the entity on the map, or left open
// ("?": bound when the step starts, or taught); the task checked against the world
// model, saved and loaded as the task file `skillhost run` reads.

import * as api from "./api.js";
import { state, show, isA, notice } from "./app.js";
import * as world from "./world.js";
import * as taskfile from "./taskfile.js";
import * as control from "./control.js";

const SAVED_KEY = "skillhost-saved-tasks";
/** The task being edited. */
let task = { name: "my-task", description: "", world: null, steps: [] };
/** Descriptors of the active skills, by name. */
const descriptors = new Map();
let active = [];

/** The task being edited (a copy). */
export function current() {
  return JSON.parse(JSON.stringify(task));
}

/** The task file of `t` (default: the one being edited). */
export function toml(t) {
  return taskfile.format(t || current());
}

async function descriptor(skill) {
  if (!descriptors.has(skill)) {
    const d = await api.get(`/skills/${encodeURIComponent(skill)}`);
    const v = d.versions.find((x) => x.active) || d.versions[d.versions.length - 1];
    descriptors.set(skill, v.descriptor);
  }
  return descriptors.get(skill);
}

/** The registry changed: the palette shows the active skills. */
export function skillsChanged(list) {
  descriptors.clear();
  active = list.filter((s) => s.active).map((s) => s.name);
  const palette = document.getElementById("palette");
  palette.replaceChildren(...active.map((name) => {
    const li = document.createElement("li");
    li.textContent = name;
    li.tabIndex = 0;
    li.dataset.skill = name;
    li.className = "palette-item";
    li.setAttribute("aria-label", `Add ${name} to the task`);
    li.addEventListener("keydown", (e) => {
      if (e.key === "Enter" || e.key === " ") {
        e.preventDefault();
        insert(task.steps.length, name);
      }
    });
    li.addEventListener("pointerdown", (e) => startDrag(e, { skill: name }));
    return li;
  }));
  render();
}

/** The world model changed: the entity lists follow. */
export function modelChanged() {
  render();
}

function insert(at, skill) {
  task.steps.splice(at, 0, { skill, args: {} });
  render();
}

function move(from, to) {
  const [s] = task.steps.splice(from, 1);
  task.steps.splice(Math.max(0, Math.min(to, task.steps.length)), 0, s);
  render();
}

// Dragging with pointer events (not HTML drag and drop): it works with a mouse, a pen
// and a finger alike, and a WebDriver moves it as a person would.
let drag = null;

function startDrag(e, what) {
  if (e.button !== 0) return;
  e.preventDefault();
  const ghost = document.createElement("div");
  ghost.className = "ghost";
  ghost.textContent = what.skill || task.steps[what.from].skill;
  document.body.appendChild(ghost);
  drag = { what, ghost };
  moveGhost(e);
  document.addEventListener("pointermove", moveGhost);
  document.addEventListener("pointerup", endDrag, { once: true });
}

function moveGhost(e) {
  if (!drag) return;
  drag.ghost.style.left = e.clientX + 8 + "px";
  drag.ghost.style.top = e.clientY + 8 + "px";
  const list = document.getElementById("task-steps");
  const r = list.getBoundingClientRect();
  list.classList.toggle("over", e.clientX >= r.left && e.clientX <= r.right && e.clientY >= r.top - 30 && e.clientY <= r.bottom + 30);
}

function dropIndex(y) {
  const items = [...document.querySelectorAll("#task-steps > li")];
  const k = items.findIndex((li) => {
    const b = li.getBoundingClientRect();
    return y < b.top + b.height / 2;
  });
  return k < 0 ? items.length : k;
}

function endDrag(e) {
  document.removeEventListener("pointermove", moveGhost);
  const list = document.getElementById("task-steps");
  const over = list.classList.contains("over");
  list.classList.remove("over");
  const d = drag;
  drag = null;
  if (!d) return;
  d.ghost.remove();
  if (!over) return;
  const at = dropIndex(e.clientY);
  if (d.what.skill) insert(at, d.what.skill);
  else move(d.what.from, at > d.what.from ? at - 1 : at);
}

function entitiesOf(kind) {
  return state.model.entities.filter((e) => isA(e.kind, kind)).map((e) => e.id).sort();
}

/** The text shown for an argument written as a table or array in a loaded file. */
function asWritten(v) {
  return taskfile.format({ name: "x", steps: [{ skill: "x", args: { v } }] }).split("\n").find((l) => l.startsWith("v = ")).slice(4);
}

async function parameterRow(step, index, p) {
  const row = document.createElement("div");
  row.className = "param";
  const id = `step-${index}-${p.name}`;
  const label = document.createElement("label");
  label.htmlFor = id;
  label.textContent = `${p.name} (${p.type_name})`;
  row.appendChild(label);
  const value = step.args[p.name];
  if (p.type_name === "number") {
    const input = document.createElement("input");
    input.type = "number";
    input.step = "any";
    input.id = id;
    input.value = typeof value === "number" ? value : "";
    input.addEventListener("change", () => {
      step.args[p.name] = input.value === "" ? undefined : Number(input.value);
      update();
    });
    row.appendChild(input);
    return row;
  }
  const select = document.createElement("select");
  select.id = id;
  const option = (v, text) => {
    const o = document.createElement("option");
    o.value = v;
    o.textContent = text;
    select.appendChild(o);
    return o;
  };
  option("", "— choose —");
  option("?", "? (open: bound when the step starts, or taught)");
  for (const e of entitiesOf(p.type_name)) option(e, e);
  if (value !== undefined && typeof value === "object") {
    option("@written", asWritten(value));
    select.value = "@written";
  } else if (typeof value === "string" && ![...select.options].some((o) => o.value === value)) {
    option(value, `${value} (not in the world model)`);
    select.value = value;
  } else {
    select.value = value === undefined ? "" : value;
  }
  select.addEventListener("change", () => {
    if (select.value !== "@written") step.args[p.name] = select.value || undefined;
    update();
  });
  const pick = document.createElement("button");
  pick.type = "button";
  pick.textContent = "Pick on map";
  pick.setAttribute("aria-label", `Pick ${p.name} of step ${index + 1} on the map`);
  pick.addEventListener("click", async () => {
    show("world");
    const id = await world.pick(`${p.name} (${p.type_name}) of step ${index + 1}, ${step.skill}`, (e) => isA(e.kind, p.type_name));
    show("sequence");
    if (id) {
      step.args[p.name] = id;
      render();
    }
  });
  row.append(select, pick);
  return row;
}

function stepButton(text, label, onClick) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  b.setAttribute("aria-label", label);
  b.addEventListener("click", onClick);
  return b;
}

let rendering = Promise.resolve();

/** Draws the task again. */
export function render() {
  rendering = rendering.then(draw).catch((e) => notice(e.message, true));
  return rendering;
}

async function draw() {
  const list = document.getElementById("task-steps");
  document.getElementById("task-name").value = task.name;
  const items = [];
  for (const [i, step] of task.steps.entries()) {
    const li = document.createElement("li");
    li.className = "step";
    li.dataset.skill = step.skill;
    const head = document.createElement("div");
    head.className = "step-head";
    const handle = document.createElement("span");
    handle.className = "handle";
    handle.textContent = "⠿";
    handle.title = "Drag to move";
    handle.addEventListener("pointerdown", (e) => startDrag(e, { from: i }));
    const name = document.createElement("strong");
    name.textContent = step.skill;
    head.append(handle, name,
      stepButton("↑", `Move step ${i + 1} up`, () => move(i, i - 1)),
      stepButton("↓", `Move step ${i + 1} down`, () => move(i, i + 1)),
      stepButton("✕", `Remove step ${i + 1}`, () => { task.steps.splice(i, 1); render(); }));
    li.appendChild(head);
    let d = null;
    try {
      d = await descriptor(step.skill);
    } catch (e) {
      const warn = document.createElement("p");
      warn.className = "error";
      warn.textContent = `${step.skill}: ${e.message}`;
      li.appendChild(warn);
    }
    if (d) {
      for (const p of d.parameters) li.appendChild(await parameterRow(step, i, p));
    }
    items.push(li);
  }
  list.replaceChildren(...items);
  document.getElementById("task-empty").hidden = task.steps.length > 0;
  update();
}

/** The file text follows the task. */
function update() {
  document.getElementById("task-toml").value = toml();
  control.sequenceChanged(current());
}

/** Replaces the task being edited. */
export function load(t) {
  task = t;
  if (!task.name) task.name = "task";
  render();
}

function saved() {
  try {
    return JSON.parse(localStorage.getItem(SAVED_KEY) || "{}");
  } catch (_) {
    return {};
  }
}

function listSaved() {
  const sel = document.getElementById("task-saved");
  sel.replaceChildren(...Object.keys(saved()).sort().map((n) => {
    const o = document.createElement("option");
    o.value = n;
    o.textContent = n;
    return o;
  }));
}

function result(text, error) {
  const out = document.getElementById("task-result");
  out.textContent = text;
  out.className = error ? "error" : "";
}

export function init() {
  document.getElementById("task-name").addEventListener("input", (e) => {
    task.name = e.target.value.trim() || "task";
    update();
  });
  document.getElementById("task-check").addEventListener("click", async () => {
    try {
      const r = await api.call("POST", "/tasks?check=true", toml(), "text/plain");
      result(`the task checks out against the world model: ${r.steps} steps`);
    } catch (e) {
      result(`${e.message} (${e.code})`, true);
    }
  });
  document.getElementById("task-run").addEventListener("click", async () => {
    try {
      await control.runTask(current());
      show("control");
    } catch (e) {
      result(`${e.message} (${e.code})`, true);
    }
  });
  document.getElementById("task-save").addEventListener("click", () => {
    const all = saved();
    const t = current();
    all[t.name] = toml(t);
    localStorage.setItem(SAVED_KEY, JSON.stringify(all));
    listSaved();
    document.getElementById("task-saved").value = t.name;
    result(`saved “${t.name}” in this browser`);
  });
  document.getElementById("task-load").addEventListener("click", () => {
    const name = document.getElementById("task-saved").value;
    const text = saved()[name];
    if (!text) return result("nothing saved under that name", true);
    try {
      load(taskfile.parse(text));
      result(`loaded “${name}”`);
    } catch (e) {
      result(e.message, true);
    }
  });
  document.getElementById("task-download").addEventListener("click", () => {
    const t = current();
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([toml(t)], { type: "text/plain" }));
    a.download = `${t.name}.toml`;
    a.click();
    URL.revokeObjectURL(a.href);
  });
  const file = document.getElementById("task-file");
  file.addEventListener("change", async () => {
    const f = file.files[0];
    if (!f) return;
    try {
      load(taskfile.parse(await f.text()));
      result(`opened ${f.name}`);
    } catch (e) {
      result(`${f.name}: ${e.message}`, true);
    }
    file.value = "";
  });
  listSaved();
  render();
}
