// The Teach view (the published teaching tab): the sequence's open parameters taught
// by gestures — step N of M, the skill and parameter being taught, the gestures that
// mean something now, each gesture's counter, the state machine's state, the entity
// the last pointing chose and its ray on the map — and the simulated instructor the
// operator directs (a gesture, a pointing at an entity clicked on the map, a script).

import * as api from "./api.js";
import { show, notice, refreshModel } from "./app.js";
import * as world from "./world.js";
import * as sequence from "./sequence.js";
import * as taskfile from "./taskfile.js";

let polling = null;
let last = null;

function text(id, t) {
  document.getElementById(id).textContent = t;
}

function describe(state) {
  if (!state) return "";
  if (typeof state === "string") return state;
  return `${state.state}${state.slot !== undefined ? " " + (state.slot + 1) : ""}`;
}

function render(v) {
  // A new state (following ended, say): the map shows where the robot is now.
  if (last && JSON.stringify(last.state) !== JSON.stringify(v.state)) {
    refreshModel().catch((e) => notice(e.message, true));
  }
  last = v;
  const n = v.slots.length;
  const k = v.slot;
  const slot = k !== null && k !== undefined ? v.slots[k] : null;
  text("teach-title", slot
    ? `Parameter ${k + 1} of ${n}: ${slot.parameter} (${slot.kind}) of step ${slot.step}, ${slot.skill}`
    : v.ended ? `Teaching ${v.state.state === "saved" ? "saved" : "ended"}` : `All ${n} parameters taught`);
  text("teach-state", `state: ${describe(v.state)} · ${v.t.toFixed(1)} s simulated${v.failure ? " · " + v.failure : ""}${v.instructor ? " · instructor: person " + v.instructor : ""}`);
  text("teach-expecting", v.expecting.join(", ") || "nothing");
  const bars = document.getElementById("teach-counters");
  bars.replaceChildren(...v.counters.map(([g, c]) => {
    const li = document.createElement("li");
    li.dataset.gesture = g;
    const name = document.createElement("span");
    name.textContent = g;
    const m = document.createElement("meter");
    m.min = 0;
    m.max = 1;
    m.value = c;
    m.setAttribute("aria-label", `${g} counter`);
    const val = document.createElement("span");
    val.textContent = c.toFixed(2);
    li.append(name, m, val);
    return li;
  }));
  text("teach-pointing", v.pointing ? `last pointing: ${v.pointing.chose}` : "");
  const slots = document.getElementById("teach-slots");
  slots.replaceChildren(...v.slots.map((s, i) => {
    const li = document.createElement("li");
    li.textContent = `step ${s.step} ${s.skill} ${s.parameter} (${s.kind}): ${v.values[i] || "?"}`;
    li.className = i === k ? "current" : v.values[i] ? "taught" : "";
    return li;
  }));
  const log = document.getElementById("teach-log");
  log.replaceChildren(...v.log.map((l) => {
    const li = document.createElement("li");
    li.textContent = `${l.t.toFixed(1)} s ${l.gesture}: ${l.outcomes.map((o) => o.kind + (o.entity ? " " + o.entity : "") + (o.why ? " — " + o.why : "")).join("; ")}`;
    return li;
  }));
  // A real person (no scripted instructor) has no script to show.
  text("teach-person", v.person ? `at (${v.person.at.map((x) => x.toFixed(2)).join(", ")}), showing ${v.person.showing}${v.person.doing ? ", doing " + v.person.doing : ""}; ${v.person.waiting} step(s) to go` : "a real person");
  document.getElementById("teach-use").hidden = !(v.ended && v.state.state === "saved");
  world.setTeaching({ person: v.person ? v.person.at : null, ray: v.pointing });
}

async function poll() {
  try {
    const v = await api.get("/teach");
    render(v);
    if (v.ended) stop();
  } catch (e) {
    if (e.code !== "no-teaching") notice(e.message, true);
    stop();
  }
}

function start() {
  if (!polling) polling = setInterval(poll, 200);
}

function stop() {
  clearInterval(polling);
  polling = null;
}

async function direct(body) {
  try {
    render(await api.postJson("/teach/instructor", body));
    start();
  } catch (e) {
    notice(`${e.message} (${e.code})`, true);
  }
}

export function init() {
  document.getElementById("teach-start").addEventListener("click", async () => {
    const x = document.getElementById("teach-x").value;
    const y = document.getElementById("teach-y").value;
    const body = { task: sequence.toml() };
    if (x !== "" && y !== "") body.at = [Number(x), Number(y)];
    try {
      render(await api.postJson("/teach", body));
      notice("");
      start();
    } catch (e) {
      notice(`${e.message} (${e.code})`, true);
    }
  });
  document.getElementById("teach-end").addEventListener("click", async () => {
    try {
      await api.call("DELETE", "/teach");
    } catch (e) {
      notice(e.message, true);
    }
    stop();
    world.setTeaching(null);
  });
  for (const b of document.querySelectorAll("[data-gesture]")) {
    b.addEventListener("click", () => direct({ gesture: b.dataset.gesture }));
  }
  document.getElementById("teach-point").addEventListener("click", async () => {
    show("world");
    const id = await world.pick("the instructor to point at", () => true);
    show("teach");
    if (id) direct({ "point-at": id });
  });
  document.getElementById("teach-play").addEventListener("click", () =>
    direct({ script: document.getElementById("teach-script").value }));
  document.getElementById("teach-use").addEventListener("click", () => {
    if (!last) return;
    try {
      sequence.load(taskfile.parse(last.task));
      show("sequence");
    } catch (e) {
      notice(e.message, true);
    }
  });
  poll();
}
