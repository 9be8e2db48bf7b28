// The Fleet view, shown when the host is part of a fleet: the live hosts with their
// robots, labels and versions, the hosts lost, the rollouts and the fleet's goals
// (`GET /fleet`), read again every two seconds while the view is open.

import * as api from "./api.js";

/** How often the open view reads the fleet again [ms]. */
const EVERY = 2000;
let timer = null;

function cells(tr, values) {
  for (const v of values) {
    const td = document.createElement("td");
    td.textContent = v;
    tr.appendChild(td);
  }
  return tr;
}

function row(values, data) {
  const tr = document.createElement("tr");
  Object.assign(tr.dataset, data || {});
  return cells(tr, values);
}

function ago(ms) {
  const s = Math.max(0, (Date.now() - ms) / 1000);
  return s < 90 ? `${s.toFixed(0)} s ago` : `${(s / 60).toFixed(0)} min ago`;
}

/** Reads the fleet and redraws the view. */
export async function refresh() {
  const state = document.getElementById("fleet-state");
  let f;
  try {
    f = await api.get("/fleet");
  } catch (e) {
    state.className = "error";
    state.textContent = e.message;
    return;
  }
  state.className = "";
  state.textContent = `${f.hosts.length} live host(s), ${f.lost.length} lost, ${f.rollouts.length} rollout(s)`;
  const hosts = f.hosts.map((h) => row([
    h.id,
    h.profile,
    Object.entries(h.labels).map(([k, v]) => `${k}=${v}`).join(", "),
    Object.entries(h.skills).map(([s, v]) => `${s} ${v || "(none active)"}`).join(", "),
    Object.entries(h.applied).map(([s, a]) => `${s} ${a.version}: ${a.state}`).join(", "),
    `${h.runs} (${h.queued} waiting)`,
    ago(h.at_ms),
  ], { host: h.id, live: "true" }));
  const lost = f.lost.map((m) => {
    const tr = row([m.id, m.profile, Object.entries(m.labels).map(([k, v]) => `${k}=${v}`).join(", "), "", "", "", "lost"],
      { host: m.id, live: "false" });
    tr.className = "lost";
    return tr;
  });
  document.querySelector("#fleet-hosts tbody").replaceChildren(...hosts, ...lost);
  document.querySelector("#fleet-rollouts tbody").replaceChildren(...f.rollouts.slice().reverse().map((r) => row([
    r.id,
    `${r.spec.skill}@${r.spec.version}`,
    r.spec.selector || "every host",
    r.state + (r.reason ? ` — ${r.reason}` : ""),
    `${Math.min(r.wave + 1, r.waves.length)}/${r.waves.length}`,
    r.log.length ? r.log[r.log.length - 1] : "",
  ], { rollout: r.id, state: r.state })));
  document.querySelector("#fleet-goals tbody").replaceChildren(...f.goals.slice().reverse().map((g) => row([
    g.goal,
    g.state,
    g.host || "",
    g.reason || "",
  ], { goal: g.id, state: g.state })));
}

/** Shows the Fleet tab when the host is part of a fleet (`/health`'s `fleet`). */
export function init(inFleet) {
  document.getElementById("tab-fleet").hidden = !inFleet;
  if (!inFleet) return;
  // One read at a time: the next starts EVERY ms after the last ended (a fleet slow
  // to answer is not asked again meanwhile), and only while the view is open.
  let open = false;
  // Each opening starts one chain of reads; a chain from an earlier opening stops.
  let opening = 0;
  const again = async (mine) => {
    await refresh();
    if (open && mine === opening) timer = setTimeout(() => again(mine), EVERY);
  };
  document.addEventListener("view-shown", (e) => {
    const shown = e.detail === "fleet";
    if (shown && !open) {
      open = true;
      opening += 1;
      again(opening);
    } else if (!shown && open) {
      open = false;
      clearTimeout(timer);
    }
  });
}
