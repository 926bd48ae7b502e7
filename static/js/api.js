// The JSON API (docs/api-contract.md). Errors become ApiError with the 422 field messages.

export class ApiError extends Error {
  constructor(status, detail) {
    super(ApiError.describe(status, detail));
    this.status = status;
    this.detail = detail;
  }

  static describe(status, detail) {
    if (Array.isArray(detail)) {
      return detail.map((d) => `${(d.loc || []).filter((x) => x !== "body").join(".")}: ${d.msg}`).join("; ");
    }
    if (typeof detail === "string") return detail;
    return `HTTP ${status}`;
  }

  // [{path: "joints.2.mass", msg}] with the body prefix dropped.
  fields() {
    if (!Array.isArray(this.detail)) return [];
    return this.detail.map((d) => ({
      path: (d.loc || []).filter((x) => x !== "body").join("."),
      msg: d.msg,
    }));
  }
}

export async function api(method, path, body, { signal, headers = {} } = {}) {
  const response = await fetch(path, {
    method,
    headers: body === undefined ? headers : { "Content-Type": "application/json", ...headers },
    body: body === undefined ? undefined : JSON.stringify(body),
    signal,
  });
  if (response.status === 204) return null;
  let data = null;
  const text = await response.text();
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    // a proxy's own error page (HTML: its 502 while a process is away) says only its status
    data = text.trimStart().startsWith("<") ? null : text;
  }
  signal?.throwIfAborted(); // aborted while the body was read: the caller gets AbortError, never data
  if (!response.ok) throw new ApiError(response.status, data && data.detail !== undefined ? data.detail : data);
  return data;
}

export const get = (path, opts) => api("GET", path, undefined, opts);
export const post = (path, body, opts) => api("POST", path, body ?? {}, opts);
export const put = (path, body, opts) => api("PUT", path, body, opts);

// A significance answer asked for with series: "base64" (docs/api-contract.md, Encoding of the
// web answers) in the list form: each packed series {dtype, base64[, shape]} — the base64 of its
// values little-endian — becomes a plain array of its numbers (rows of a 2-D one), in place.
// The same numbers as the list form's, to float32 rounding: a float32 as its exact value, not
// the shortest decimal JSON writes (format.js shortestFloat32 gives that one, for the CSV
// downloads and a saved report); float64 exactly.
export function unpackSeries(value) {
  if (Array.isArray(value)) {
    for (let i = 0; i < value.length; i += 1) {
      if (value[i] !== null && typeof value[i] === "object") value[i] = unpackSeries(value[i]);
    }
    return value;
  }
  if (value === null || typeof value !== "object") return value;
  if (typeof value.base64 === "string" && typeof value.dtype === "string") return unpacked(value);
  for (const key of Object.keys(value)) value[key] = unpackSeries(value[key]);
  return value;
}

const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
const BASE64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
const SEXTET = new Uint8Array(128);
for (let i = 0; i < 64; i += 1) SEXTET[BASE64.charCodeAt(i)] = i;

// The bytes of base64 `text` (a table, not atob and a copy: half the time, in a fresh buffer
// that a Float32Array can view whole).
function base64Bytes(text) {
  const pad = text.endsWith("==") ? 2 : text.endsWith("=") ? 1 : 0;
  const bytes = new Uint8Array((text.length / 4) * 3 - pad);
  let j = 0;
  for (let i = 0; i < text.length; i += 4) {
    const v = (SEXTET[text.charCodeAt(i)] << 18) | (SEXTET[text.charCodeAt(i + 1)] << 12)
      | (SEXTET[text.charCodeAt(i + 2)] << 6) | SEXTET[text.charCodeAt(i + 3)];
    bytes[j++] = v >> 16;
    if (j < bytes.length) bytes[j++] = (v >> 8) & 255;
    if (j < bytes.length) bytes[j++] = v & 255;
  }
  return bytes;
}

function unpacked({ dtype, base64, shape }) {
  const bytes = base64Bytes(base64);
  const size = dtype === "float32" ? 4 : 8;
  const count = bytes.length / size;
  const view = new DataView(bytes.buffer);
  const typed = !LITTLE_ENDIAN ? null : size === 4 ? new Float32Array(bytes.buffer) : new Float64Array(bytes.buffer);
  const values = new Array(count); // a plain array (a loop: Array.from of a typed array is 10 x slower)
  for (let i = 0; i < count; i += 1) {
    values[i] = typed ? typed[i] : size === 4 ? view.getFloat32(4 * i, true) : view.getFloat64(8 * i, true);
  }
  if (!shape) return values;
  const [rows, columns] = shape;
  return Array.from({ length: rows }, (_, r) => values.slice(r * columns, (r + 1) * columns));
}

// Follow a job of the pool at `path` (`GET path/events`: onProgress({status, progress,
// stage}) on each change) until it ends, then its final status (`GET path`). Aborting `signal`
// stops following (the server's job ends, unfollowed, by its reaper or when done).
export async function followJob(path, onProgress, { signal } = {}) {
  await new Promise((resolve, reject) => {
    const source = new EventSource(`${path}/events`);
    const stop = () => {
      source.close();
      signal?.removeEventListener("abort", abort);
    };
    const abort = () => {
      stop();
      reject(signal.reason);
    };
    signal?.addEventListener("abort", abort, { once: true });
    source.onmessage = (event) => {
      let data = {};
      try {
        data = JSON.parse(event.data);
      } catch {
        return;
      }
      if (signal?.aborted) return;
      onProgress?.(data);
      if (["done", "failed", "cancelled"].includes(data.status)) {
        stop();
        resolve();
      }
    };
    source.onerror = () => {
      stop();
      resolve(); // the final status says how it ended
    };
  });
  return get(path, { signal });
}

// A derivation: POST, then follow its server-sent events until it ends; resolves with the
// finished job (GET /api/derivations/{id}). onProgress({status, progress, stage}). Aborting
// `signal` stops following (the job itself runs on: its result is cached for the same arm).
export async function derive(arm, mode, onProgress, { signal } = {}) {
  const job = await post("/api/derivations", { arm, mode }, { signal });
  // a job id is "<node>.<token>" when the server has a node name (TERMSCOPE_NODE)
  const path = `/api/derivations/${encodeURIComponent(job.id)}`;
  if (job.status === "done") { // derived before (a cache): the result is all there is to wait for
    onProgress?.({ status: "done" });
    return get(path, { signal });
  }
  const final = await followJob(path, onProgress, { signal });
  if (final.status !== "done") throw new ApiError(500, final.error || `derivation ${final.status}`);
  return final;
}

// The latest request of one kind (significance, zeros, …): start() aborts the one before and
// gives the new one's signal; a result whose signal was aborted is never drawn.
export class Latest {
  #controller = null;

  start() {
    this.#controller?.abort();
    this.#controller = new AbortController();
    return this.#controller.signal;
  }

  abort() {
    this.#controller?.abort();
    this.#controller = null;
  }

  // The request with `signal` has ended (only the latest one clears busy).
  finish(signal) {
    if (this.#controller?.signal === signal) this.#controller = null;
  }

  get busy() {
    return this.#controller !== null;
  }
}

// A superseded request: expected, never shown as an error.
export function isAbort(error) {
  return error?.name === "AbortError";
}
