// The Runs and events view: the run history with each run's report, and the raw event
// stream with a filter by type.

import * as api from "./api.js";
import { onEvent, notice } from "./app.js";

/** Events kept on the page. */
const KEEP = 500;
const events = [];

/** Reads the run history again. */
export async function refresh() {
  const list = await api.get("/runs");
  const body = document.querySelector("#runs-table tbody");
  body.replaceChildren(...list.slice().reverse().map((r) => {
    const tr = document.createElement("tr");
    const id = document.createElement("td");
    const b = document.createElement("button");
    b.type = "button";
    b.className = "link";
    b.textContent = `#${r.id}`;
    b.setAttribute("aria-label", `Show run ${r.id}'s report`);
    b.addEventListener("click", () => showReport(r.id));
    id.appendChild(b);
    const cells = [r.kind, r.name, r.state].map((t) => {
      const td = document.createElement("td");
      td.textContent = t;
      return td;
    });
    tr.append(id, ...cells);
    return tr;
  }));
}

async function showReport(id) {
  try {
    const r = await api.get(`/runs/${id}`);
    document.getElementById("run-report").textContent = JSON.stringify(r, null, 2);
  } catch (e) {
    notice(e.message, true);
  }
}

function draw() {
  const only = document.getElementById("event-filter").value;
  const list = document.getElementById("event-list");
  list.replaceChildren(...events.filter((e) => !only || e.type === only).slice(-100).reverse().map((e) => {
    const li = document.createElement("li");
    li.textContent = JSON.stringify(e);
    li.dataset.type = e.type;
    return li;
  }));
}

export function init() {
  document.getElementById("event-filter").addEventListener("change", draw);
  // Opened, the view reads the history as it is now (also after a read that failed).
  document.addEventListener("view-shown", (e) => {
    if (e.detail === "runs") refresh().catch((x) => notice(x.message, true));
  });
  let pending = null;
  onEvent((e) => {
    events.push(e);
    if (events.length > KEEP) events.shift();
    draw();
    if (e.type === "run" && !pending) {
      pending = setTimeout(() => {
        pending = null;
        refresh().catch((x) => notice(x.message, true));
      }, 200);
    }
  });
}
