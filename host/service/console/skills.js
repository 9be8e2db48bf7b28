// The Skills view: the registry — every skill with its versions and which is active;
// a skill's parameters, declarative preconditions and effects and imports; upload (a
// dropped or chosen .wasm), activate, roll back, unload, with the API's own errors.

import * as api from "./api.js";
import { state, onEvent, notice } from "./app.js";
import * as sequence from "./sequence.js";

/** The skills as `GET /skills` lists them. */
export let list = [];

function button(text, onClick, cls) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  if (cls) b.className = cls;
  b.dataset.changes = "";
  b.addEventListener("click", onClick);
  return b;
}

async function act(what, f) {
  try {
    await f();
    notice("");
  } catch (e) {
    notice(`${what}: ${e.message} (${e.code})`, true);
  }
  await refresh();
}

/** Reads the registry again and redraws the table and the palette. */
export async function refresh() {
  list = await api.get("/skills");
  document.querySelector("#skills-table caption").textContent =
    `${list.length} skill(s) loaded, ${list.filter((s) => s.active).length} active`;
  const body = document.querySelector("#skills-table tbody");
  body.replaceChildren(...list.map((s) => {
    const tr = document.createElement("tr");
    tr.dataset.skill = s.name;
    const name = document.createElement("td");
    const show = document.createElement("button");
    show.type = "button";
    show.className = "link";
    show.textContent = s.name;
    show.addEventListener("click", () => detail(s.name));
    name.appendChild(show);
    const active = document.createElement("td");
    active.className = "active-version";
    active.textContent = s.active || "none";
    const versions = document.createElement("td");
    const actions = document.createElement("td");
    for (const v of s.versions) {
      const span = document.createElement("span");
      span.className = "version" + (v.active ? " is-active" : "");
      span.textContent = v.version + (v.in_use ? ` (${v.in_use} running)` : "");
      versions.appendChild(span);
      if (!v.active) {
        actions.appendChild(button(`Activate ${v.version}`, () =>
          act(`activating ${s.name} ${v.version}`, () => api.postJson(`/skills/${s.name}/activate`, { version: v.version }))));
      }
      actions.appendChild(button(`Unload ${v.version}`, () =>
        act(`unloading ${s.name} ${v.version}`, () => api.call("DELETE", `/skills/${s.name}/${v.version}`)), "danger"));
    }
    if (s.versions.length > 1) {
      actions.prepend(button("Roll back", () => act(`rolling back ${s.name}`, () => api.call("POST", `/skills/${s.name}/rollback`))));
    }
    tr.append(name, active, versions, actions);
    return tr;
  }));
  sequence.skillsChanged(list);
}

async function detail(name) {
  const box = document.getElementById("skill-detail");
  try {
    const d = await api.get(`/skills/${encodeURIComponent(name)}`);
    box.replaceChildren();
    const h = document.createElement("h2");
    h.textContent = `${d.name} (active ${d.active || "none"})`;
    box.appendChild(h);
    for (const v of d.versions) {
      const sec = document.createElement("section");
      const t = document.createElement("h3");
      t.textContent = `${v.version}${v.active ? " — active" : ""}: ${v.descriptor.summary}`;
      const dl = document.createElement("dl");
      const row = (k, val) => {
        const dt = document.createElement("dt");
        dt.textContent = k;
        const dd = document.createElement("dd");
        dd.textContent = val;
        dl.append(dt, dd);
      };
      row("parameters", v.descriptor.parameters.map((p) => `${p.name}: ${p.type_name}`).join(", ") || "none");
      row("preconditions", v.descriptor.preconditions || "none");
      row("effects", v.descriptor.effects || "none");
      row("cost", v.descriptor.cost);
      row("needs", v.descriptor.capabilities.join(", ") || "nothing");
      row("imports", v.imports.map((i) => i.interface || i.name || i.class).join(", "));
      row("WIT", v.wit);
      row("size", `${(v.size / 1024).toFixed(0)} KiB, sha256 ${v.digest.slice(0, 12)}…`);
      const c = v.conformance;
      row("conformance", c ? `${c.passed ? "passed" : "FAILED"}: ${c.summary}`
        : d.gate !== null ? "not run on this profile yet"
          : "not checked: this host has no conformance cases (serve --gate DIR)");
      dl.lastElementChild.className = c ? (c.passed ? "conformance-ok" : "conformance-failed") : "";
      sec.append(t, dl);
      if (d.gate !== null) {
        const check = button(`Run the conformance cases of ${v.version}`, async () => {
          try {
            await api.call("POST", `/skills/${encodeURIComponent(d.name)}/${v.version}/conformance`);
            notice("");
          } catch (e) {
            notice(`conformance of ${d.name} ${v.version}: ${e.message} (${e.code})`, true);
          }
          await detail(d.name);
        });
        check.setAttribute("aria-label", `Run the conformance cases of ${d.name} ${v.version}`);
        sec.appendChild(check);
      }
      box.appendChild(sec);
    }
  } catch (e) {
    box.textContent = e.message;
  }
}

/** Uploads `file` (a .wasm); shows what the API said. */
export async function upload(file) {
  const out = document.getElementById("upload-result");
  out.className = "";
  out.textContent = `uploading ${file.name}…`;
  const activate = document.getElementById("upload-activate").checked;
  try {
    const bytes = await file.arrayBuffer();
    const r = await api.call("POST", "/skills" + (activate ? "?activate=true" : ""), bytes, "application/wasm");
    out.textContent = `loaded ${r.skill} ${r.version}${r.active ? " (active)" : ""}`;
  } catch (e) {
    out.className = "error";
    out.textContent = `${file.name} was refused: ${e.message} (${e.code})`;
  }
  await refresh();
}

export function init() {
  const drop = document.getElementById("drop-skill");
  drop.addEventListener("dragover", (e) => {
    e.preventDefault();
    drop.classList.add("over");
  });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => {
    e.preventDefault();
    drop.classList.remove("over");
    for (const f of e.dataTransfer.files) upload(f);
  });
  const input = document.getElementById("skill-file");
  input.addEventListener("change", () => {
    for (const f of input.files) upload(f);
    input.value = "";
  });
  onEvent((e) => {
    if (["loaded", "switched", "unloaded"].includes(e.type)) refresh();
  });
  void state;
}
