// The console's shell: the tabs, who is connected and what they may do, the event
// stream shared by every view, and the world model every view reads.

import * as api from "./api.js";
import * as world from "./world.js";
import * as skills from "./skills.js";
import * as sequence from "./sequence.js";
import * as control from "./control.js";
import * as teach from "./teach.js";
import * as runs from "./runs.js";
import * as fleet from "./fleet.js";

const listeners = [];

/** The shared state of the views. */
export const state = {
  /** The world model snapshot (entities, relations, kinds). */
  model: { entities: [], relations: [], kinds: {} },
  /** Whether the caller may change things (not read-only). */
  canChange: true,
  /** The arm's reach in the base frame (`mount`, `radius`), if the robot says. */
  reach: null,
};

/** Calls `f` with every event of the stream. */
export function onEvent(f) {
  listeners.push(f);
}

/** Shows a message for people (errors: `alert` true). */
export function notice(text, alert) {
  const n = document.getElementById("notice");
  n.textContent = text;
  n.hidden = !text;
  n.className = alert ? "error" : "info";
}

/** Switches to the view named `name`. */
export function show(name) {
  for (const tab of document.querySelectorAll("[role=tab]")) {
    const on = tab.id === "tab-" + name;
    tab.setAttribute("aria-selected", on ? "true" : "false");
    tab.tabIndex = on ? 0 : -1;
    document.getElementById(tab.getAttribute("aria-controls")).hidden = !on;
  }
  document.dispatchEvent(new CustomEvent("view-shown", { detail: name }));
}

/** Whether `kind` is `ancestor` or below it in the model's kind tree. */
export function isA(kind, ancestor) {
  for (let k = kind; k; k = state.model.kinds[k]) {
    if (k === ancestor) return true;
  }
  return false;
}

/** Reads the world model again and redraws what shows it. */
export async function refreshModel() {
  state.model = await api.get("/world/snapshot");
  world.render();
  sequence.modelChanged();
}

function tokenDialog(why) {
  const d = document.getElementById("token-dialog");
  document.getElementById("token-why").textContent = why;
  d.showModal();
  return new Promise((resolve) => {
    d.addEventListener("close", () => resolve(document.getElementById("token").value.trim()), { once: true });
  });
}

function tabs() {
  for (const tab of document.querySelectorAll("[role=tab]")) {
    tab.addEventListener("click", () => show(tab.id.slice(4)));
    // Arrow keys move between the tabs shown, as in every tab list.
    tab.addEventListener("keydown", (e) => {
      const step = e.key === "ArrowRight" ? 1 : e.key === "ArrowLeft" ? -1 : 0;
      if (!step) return;
      const all = [...document.querySelectorAll("[role=tab]:not([hidden])")];
      const i = all.indexOf(tab);
      const next = all[(i + step + all.length) % all.length];
      next.focus();
      show(next.id.slice(4));
    });
  }
  show("world");
}

async function start() {
  api.onTokenNeeded(tokenDialog);
  tabs();
  const open = await api.get("/health");
  if (open.tokens && !open.role) {
    // A host that requires tokens says little without one: ask for it now.
    await api.get("/runs");
  }
  const h = await api.get("/health");
  state.canChange = h.role !== "read-only";
  state.reach = h["arm-reach"] || null;
  document.body.classList.toggle("read-only", !state.canChange);
  document.getElementById("identity").textContent =
    `${h.robot} in ${h.world} · ${h.role}${h.caller ? " (" + h.caller + ")" : ""}`;
  for (const m of [world, skills, sequence, control, teach, runs]) m.init();
  fleet.init(h.fleet === true);
  await refreshModel();
  await skills.refresh();
  await runs.refresh();
  // A step or the end of a run changed the world: read it again — at once, then at
  // most every 100 ms while steps keep coming, and once more after the last.
  let reading = false;
  let again = false;
  const read = async () => {
    if (reading) {
      again = true;
      return;
    }
    reading = true;
    try {
      await refreshModel();
    } catch (x) {
      notice(x.message, true);
    }
    await new Promise((res) => setTimeout(res, 100));
    reading = false;
    if (again) {
      again = false;
      read();
    }
  };
  api.follow((e) => {
    for (const f of listeners) f(e);
    if (e.type === "step" || e.type === "run") read();
  }, (up) => document.body.classList.toggle("offline", !up));
  document.body.dataset.ready = "true";
  // Time to interactive, for the console benchmark: every view has read the host.
  performance.mark("console-ready");
}

start().catch((e) => notice("The console could not start: " + e.message, true));
