// Task files (TOML, as `skillhost run` and `POST /tasks` read them): the part the
// Sequence view edits — `name`, `description`, `world` and a list of `[[step]]`
// skill calls whose arguments are strings, numbers, booleans, flat arrays and flat
// inline tables. Control flow (`foreach`, `if`, `repeat-until`) is refused with a
// message: such files run as they are with `skillhost run`.

/** A task: `{ name, description, world, steps: [{ skill, args: { name: value } }] }`. */

function fail(line, message) {
  throw new Error(`line ${line}: ${message}`);
}

/** Reads one value starting at `s[i]`; returns `[value, next index]`. */
function value(s, i, line) {
  while (s[i] === " " || s[i] === "\t") i++;
  const c = s[i];
  if (c === '"') {
    let out = "";
    for (i++; i < s.length && s[i] !== '"'; i++) {
      if (s[i] === "\\") {
        i++;
        const esc = { n: "\n", t: "\t", '"': '"', "\\": "\\" }[s[i]];
        if (esc === undefined) fail(line, `unknown escape \\${s[i]}`);
        out += esc;
      } else out += s[i];
    }
    if (s[i] !== '"') fail(line, "a string is not closed");
    return [out, i + 1];
  }
  if (c === "{" || c === "[") {
    const table = c === "{";
    const close = table ? "}" : "]";
    const out = table ? {} : [];
    i++;
    for (;;) {
      while (s[i] === " " || s[i] === "\t") i++;
      if (s[i] === close) return [out, i + 1];
      if (table) {
        const m = /^([A-Za-z0-9_-]+)\s*=/.exec(s.slice(i));
        if (!m) fail(line, "expected `key = value` in an inline table");
        const [v, j] = value(s, i + m[0].length, line);
        if (typeof v === "object") fail(line, "nested tables are not supported here");
        out[m[1]] = v;
        i = j;
      } else {
        const [v, j] = value(s, i, line);
        out.push(v);
        i = j;
      }
      while (s[i] === " " || s[i] === "\t") i++;
      if (s[i] === ",") i++;
      else if (s[i] !== close) fail(line, `expected , or ${close}`);
    }
  }
  const m = /^(true|false|[-+]?[0-9][0-9_]*(\.[0-9_]+)?([eE][-+]?[0-9]+)?)/.exec(s.slice(i));
  if (!m) fail(line, `cannot read the value \`${s.slice(i).trim()}\``);
  const v = m[1] === "true" ? true : m[1] === "false" ? false : Number(m[1].replace(/_/g, ""));
  return [v, i + m[0].length];
}

/** Parses a task file; throws an Error naming the line. */
export function parse(text) {
  const task = { name: "", description: "", world: null, steps: [] };
  let step = null;
  text.split("\n").forEach((raw, k) => {
    const line = k + 1;
    const t = raw.trim();
    if (!t || t.startsWith("#")) return;
    if (t === "[[step]]") {
      step = { skill: null, args: {}, line };
      task.steps.push(step);
      return;
    }
    if (t.startsWith("[")) fail(line, `\`${t}\`: the console edits plain [[step]] lists only (run this file with skillhost run)`);
    const m = /^([A-Za-z0-9_-]+)\s*=/.exec(t);
    if (!m) fail(line, "expected `key = value`");
    let [v, rest] = value(t, m[0].length, line);
    const after = t.slice(rest).trim();
    if (after && !after.startsWith("#")) fail(line, `unexpected \`${after}\` after the value`);
    const key = m[1];
    if (!step) {
      if (key === "name" || key === "description" || key === "world") task[key] = v;
      else fail(line, `unknown key \`${key}\` (name, description, world)`);
      return;
    }
    if (["foreach", "if", "repeat-until"].includes(key)) {
      fail(line, `\`${key}\`: the console edits plain skill calls only (run this file with skillhost run)`);
    }
    if (key === "skill") step.skill = v;
    else step.args[key] = v;
  });
  task.steps.forEach((s, i) => {
    if (typeof s.skill !== "string") fail(s.line, `step ${i + 1} has no \`skill = "name"\``);
    delete s.line;
  });
  return task;
}

function quote(s) {
  return '"' + String(s).replace(/\\/g, "\\\\").replace(/"/g, '\\"').replace(/\n/g, "\\n") + '"';
}

function write(v) {
  if (typeof v === "string") return quote(v);
  if (Array.isArray(v)) return "[" + v.map(write).join(", ") + "]";
  if (v && typeof v === "object") {
    return "{ " + Object.entries(v).map(([k, x]) => `${k} = ${write(x)}`).join(", ") + " }";
  }
  return String(v);
}

/** Writes a task file. */
export function format(task) {
  const out = [`name = ${quote(task.name)}`];
  if (task.description) out.push(`description = ${quote(task.description)}`);
  if (task.world) out.push(`world = ${quote(task.world)}`);
  for (const s of task.steps) {
    out.push("", "[[step]]", `skill = ${quote(s.skill)}`);
    for (const [k, v] of Object.entries(s.args)) {
      if (v === undefined || v === null || v === "") continue;
      out.push(`${k} = ${write(v)}`);
    }
  }
  return out.join("\n") + "\n";
}
