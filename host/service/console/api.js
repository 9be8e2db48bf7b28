// The host's HTTP API and event stream, with the bearer token the host may require.
// Every call the console makes goes through here: anything it does, the API does.

const TOKEN_KEY = "skillhost-token";

/** An error the API answered: its HTTP status, code and message. */
export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

let askToken = null;

/** Sets how the console asks for a token (a dialog); it resolves to the token. */
export function onTokenNeeded(ask) {
  askToken = ask;
}

function headers(extra) {
  const h = Object.assign({}, extra);
  const t = sessionStorage.getItem(TOKEN_KEY);
  if (t) h["Authorization"] = "Bearer " + t;
  return h;
}

/** Calls the API; resolves to the parsed JSON, rejects with an ApiError. */
export async function call(method, path, body, contentType) {
  for (;;) {
    const init = { method, headers: headers(contentType ? { "Content-Type": contentType } : {}) };
    if (body !== undefined) init.body = body;
    let r, text;
    for (let attempt = 1; ; attempt++) {
      try {
        r = await fetch(path, init);
        text = await r.text();
        break;
      } catch (e) {
        // A read that met a connection closing under it is tried once more; then the
        // browser's bare "Failed to fetch" is said with the call it was.
        if (method === "GET" && attempt === 1) {
          await new Promise((res) => setTimeout(res, 250));
          continue;
        }
        throw new Error(`${method} ${path}: ${e.message} (is the host running and reachable?)`);
      }
    }
    let json = null;
    try { json = text ? JSON.parse(text) : null; } catch (_) { json = null; }
    if (r.ok) return json;
    const e = json && json.error ? json.error : { code: "http-" + r.status, message: text || r.statusText };
    if (r.status === 401 && askToken) {
      sessionStorage.removeItem(TOKEN_KEY);
      sessionStorage.setItem(TOKEN_KEY, await askToken(e.message));
      continue;
    }
    throw new ApiError(r.status, e.code, e.message);
  }
}

export const get = (path) => call("GET", path);
export const postJson = (path, value) => call("POST", path, JSON.stringify(value), "application/json");

/**
 * Follows the event stream (Server-Sent Events over fetch, so that the token goes
 * in a header), calling `handle` with each event; reconnects after a break.
 */
export async function follow(handle, status) {
  for (;;) {
    try {
      const r = await fetch("/events", { headers: headers({ Accept: "text/event-stream" }) });
      if (!r.ok) throw new Error("HTTP " + r.status);
      status(true);
      const reader = r.body.getReader();
      const decoder = new TextDecoder();
      let buffer = "";
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buffer += decoder.decode(value, { stream: true });
        let cut;
        while ((cut = buffer.indexOf("\n\n")) >= 0) {
          const chunk = buffer.slice(0, cut);
          buffer = buffer.slice(cut + 2);
          const data = chunk.split("\n").filter((l) => l.startsWith("data:")).map((l) => l.slice(5).trim()).join("\n");
          if (data) {
            try { handle(JSON.parse(data)); } catch (e) { console.error(e); }
          }
        }
      }
    } catch (e) {
      console.warn("event stream:", e);
    }
    status(false);
    await new Promise((res) => setTimeout(res, 1000));
  }
}
