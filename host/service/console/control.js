// The Control view: run the whole sequence, one step of it at a time, or a goal;
// abort; the run's live report (each step's outcome and failure reason, simulated
// time, world changes) and, for a goal, the planner's plan and replans.

import * as api from "./api.js";
import { onEvent, notice } from "./app.js";
import * as taskfile from "./taskfile.js";

let sequence = { name: "task", steps: [] };
/** The next step "Run the next step" runs (0-based). */
let next = 0;
/** The run shown: its id, how many steps it has (tasks), and whether it ended. */
let run = null;
/** Recent events: a run's first ones can arrive before its id does. */
const recent = [];

/** The Sequence view's task changed. */
export function sequenceChanged(t) {
  sequence = t;
  if (next > t.steps.length) next = 0;
  label();
}

function label() {
  const b = document.getElementById("run-next");
  const s = sequence.steps[next];
  b.textContent = s ? `Run step ${next + 1} of ${sequence.steps.length} (${s.skill})` : "Run the next step";
  b.disabled = !s;
}

function text(id, t) {
  document.getElementById(id).textContent = t;
}

/** Shows run `id` (of `total` steps, if known) from now on. */
function watch(id, total, kind) {
  run = { id, total, kind, done: 0, ended: false };
  text("run-id", `#${id}`);
  text("run-state", "queued");
  text("run-progress", total ? `0/${total} steps` : "");
  document.getElementById("run-steps").replaceChildren();
  document.getElementById("run-plan").replaceChildren();
  for (const e of recent.filter((x) => x.id === id)) handle(e);
}

/** Runs task `t`; resolves when it is queued. */
export async function runTask(t, kind) {
  const r = await api.call("POST", "/tasks", taskfile.format(t), "text/plain");
  watch(r.id, t.steps.length, kind || "task");
  return r.id;
}

function stepLine(e) {
  const li = document.createElement("li");
  li.className = e.succeeded ? "ok" : "failed";
  li.dataset.step = e.step;
  li.textContent = `${e.skill} ${e.version}: ${e.summary}`;
  return li;
}

async function report(id) {
  let r;
  try {
    r = await api.get(`/runs/${id}`);
  } catch (e) {
    notice(e.message, true);
    return;
  }
  if (!run || run.id !== id) return;
  const rep = r.report || {};
  const list = document.getElementById("run-steps");
  if (Array.isArray(rep.steps)) {
    list.replaceChildren(...rep.steps.map((s) => {
      const li = document.createElement("li");
      const res = s.result || {};
      const out = res.outcome || {};
      const ok = out.result === "succeeded";
      li.className = ok ? "ok" : "failed";
      li.dataset.step = s.step;
      const args = (s.arguments || []).map((a) => `${a.name}=${typeof a.value === "string" ? a.value : JSON.stringify(a.value)}`).join(" ");
      li.textContent = `${s.skill} ${args}: ${out.summary || out.reason || res.result || ""} (${(s.sim_time || 0).toFixed(1)} s simulated)`;
      if (s.changes && s.changes.length) {
        const c = document.createElement("div");
        c.className = "changes";
        c.textContent = s.changes.join(", ");
        li.appendChild(c);
      }
      return li;
    }));
  }
  if (Array.isArray(rep.steps) && run.total) {
    const ok = rep.steps.filter((s) => (s.result || {}).outcome && s.result.outcome.result === "succeeded").length;
    text("run-progress", `${ok}/${run.total} steps`);
  }
  const failure = rep.failure ? ` — ${typeof rep.failure === "string" ? rep.failure : JSON.stringify(rep.failure)}` : "";
  const time = rep.sim_time !== undefined ? ` · ${rep.sim_time.toFixed(1)} s simulated` : "";
  text("run-state", `${r.state}${failure}${time}`);
  if (Array.isArray(rep.decisions)) {
    const plan = document.getElementById("run-plan");
    const h = document.createElement("h3");
    h.textContent = "Planner and monitor";
    const ol = document.createElement("ol");
    for (const d of rep.decisions) {
      const li = document.createElement("li");
      li.textContent = typeof d === "string" ? d : d.summary || JSON.stringify(d);
      ol.appendChild(li);
    }
    plan.replaceChildren(h, ol);
  }
}

export function init() {
  document.getElementById("run-sequence").addEventListener("click", () =>
    runTask(sequence).then(() => { next = 0; label(); }).catch((e) => notice(`${e.message} (${e.code})`, true)));
  document.getElementById("run-next").addEventListener("click", async () => {
    const s = sequence.steps[next];
    if (!s) return;
    try {
      await runTask({ name: `${sequence.name}-step-${next + 1}`, steps: [s] }, "step");
      run.step = next;
    } catch (e) {
      notice(`${e.message} (${e.code})`, true);
    }
  });
  document.getElementById("run-reset").addEventListener("click", () => { next = 0; label(); });
  document.getElementById("run-goal").addEventListener("click", async () => {
    const goal = document.getElementById("goal").value.trim();
    if (!goal) return notice("write a goal first, e.g. (and (at BOX-1 SHELF-1) (hand-empty))", true);
    try {
      const r = await api.postJson("/goals", { goal });
      watch(r.id, 0, "goal");
    } catch (e) {
      notice(`${e.message} (${e.code})`, true);
    }
  });
  document.getElementById("run-abort").addEventListener("click", async () => {
    if (!run) return;
    try {
      await api.call("POST", `/runs/${run.id}/cancel`);
    } catch (e) {
      notice(`${e.message} (${e.code})`, true);
    }
  });
  onEvent((e) => {
    recent.push(e);
    if (recent.length > 200) recent.shift();
    handle(e);
  });
  label();
}

/** Shows event `e` if it is of the run shown. */
function handle(e) {
  {
    if (!run || e.id !== run.id) return;
    if (e.type === "step") {
      run.done += e.succeeded ? 1 : 0;
      document.getElementById("run-steps").appendChild(stepLine(e));
      text("run-progress", run.total ? `${run.done}/${run.total} steps` : `${run.done} steps`);
    }
    if (e.type === "run") {
      text("run-state", e.state);
      if (!["queued", "running"].includes(e.state)) {
        run.ended = true;
        if (run.kind === "step" && e.state === "succeeded" && run.step === next) {
          next += 1;
          label();
        }
        report(e.id);
      }
    }
  }
}
