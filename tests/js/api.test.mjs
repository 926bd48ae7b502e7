// static/js/api.js without a server: unpackSeries decodes exactly what app/web/answers.py's
// packed_series / packed_positions encode (fixtures/python_side.json: the base64 and the
// numbers the server held), and what node's own base64 decoder gives for any bytes; api()
// against a stub fetch (bodies, errors, 204, an abort while the body is read); ApiError's
// messages; Latest and isAbort.

import assert from "node:assert/strict";
import { afterEach, beforeEach, describe, test } from "node:test";

import { page, pythonSide } from "./page.mjs";

const { ApiError, Latest, api, derive, get, isAbort, post, unpackSeries } = await page("api.js");

const packedOf = (typed, dtype) => ({ dtype, base64: Buffer.from(typed.buffer).toString("base64") });

describe("unpackSeries: the Python encoder's fixture", () => {
  test("each case decodes to exactly the numbers the server held (-0 and subnormals too)", () => {
    for (const c of pythonSide.series) assert.deepEqual(unpackSeries(structuredClone(c.packed)), c.values, c.name);
  });

  test("the fixture covers each base64 padding, both dtypes and a 2-D shape", () => {
    const items = pythonSide.series.flatMap((c) => [].concat(c.packed));
    const pads = new Set(items.filter((p) => p.base64).map((p) => p.base64.match(/=*$/)[0].length));
    assert.deepEqual([...pads].sort(), [0, 1, 2]);
    assert.deepEqual(new Set(items.map((p) => p.dtype)), new Set(["float32", "float64"]));
    assert.ok(items.some((p) => Array.isArray(p.shape)));
  });
});

describe("unpackSeries", () => {
  test("any bytes decode as node's base64 and typed arrays read them (NaN and ∞ bit patterns too)", () => {
    let seed = 2463534242; // xorshift32: the same bytes every run
    const byte = () => {
      seed ^= seed << 13; seed ^= seed >>> 17; seed ^= seed << 5;
      return seed & 255;
    };
    for (let length = 0; length < 40; length += 1) {
      const bytes = Uint8Array.from({ length: 8 * length }, byte);
      const f32 = new Float32Array(bytes.buffer);
      const f64 = new Float64Array(bytes.buffer);
      assert.deepEqual(unpackSeries(packedOf(f32, "float32")), Array.from(f32));
      assert.deepEqual(unpackSeries(packedOf(f64, "float64")), Array.from(f64));
    }
  });

  test("shape [rows, columns] gives rows of plain arrays", () => {
    const values = Float64Array.from([1, 2, 3, 4, 5, 6]);
    const rows = unpackSeries({ ...packedOf(values, "float64"), shape: [2, 3] });
    assert.deepEqual(rows, [[1, 2, 3], [4, 5, 6]]);
    assert.ok(Array.isArray(rows[0]) && !ArrayBuffer.isView(rows[0]));
  });

  test("replaces packed series in place anywhere in an answer, leaving the rest alone", () => {
    const answer = {
      threshold: 0.01, arm: "stanford", simplified: null,
      t: packedOf(Float64Array.from([0, 0.5]), "float64"),
      forces: [{ joint: 1, F: packedOf(Float32Array.from([0.1, -2]), "float32"), by_kind: { gravity: packedOf(Float32Array.from([0.25]), "float32") } }],
      note: { base64: "AAAA" }, // no dtype: not a packed series
    };
    const same = unpackSeries(answer);
    assert.equal(same, answer);
    assert.deepEqual(answer, {
      threshold: 0.01, arm: "stanford", simplified: null, t: [0, 0.5],
      // a float32 as its exact value, not the list form's decimal (format.js shortestFloat32 gives that)
      forces: [{ joint: 1, F: [Math.fround(0.1), -2], by_kind: { gravity: [0.25] } }],
      note: { base64: "AAAA" },
    });
    assert.notEqual(answer.forces[0].F[0], 0.1);
  });
});

describe("ApiError", () => {
  const detail = [
    { loc: ["body", "joints", 2, "mass"], msg: "must be positive" },
    { loc: ["body", "name"], msg: "field required" },
    { msg: "no location" },
  ];

  test("422 field messages: the path without 'body', one message each; text as it is; else the status", () => {
    const error = new ApiError(422, detail);
    assert.equal(error.message, "joints.2.mass: must be positive; name: field required; : no location");
    assert.deepEqual(error.fields(), [
      { path: "joints.2.mass", msg: "must be positive" },
      { path: "name", msg: "field required" },
      { path: "", msg: "no location" },
    ]);
    assert.equal(error.status, 422);
    assert.equal(new ApiError(409, "arm is locked").message, "arm is locked");
    assert.deepEqual(new ApiError(409, "arm is locked").fields(), []);
    assert.equal(new ApiError(502, null).message, "HTTP 502");
  });
});

describe("api() over a stub fetch", () => {
  let calls;
  let respond;
  const realFetch = globalThis.fetch;
  beforeEach(() => {
    calls = [];
    globalThis.fetch = async (path, init) => {
      calls.push({ path, ...init });
      return respond(path, init);
    };
  });
  afterEach(() => {
    globalThis.fetch = realFetch;
  });

  test("POST sends JSON with its content type and gives the parsed answer", async () => {
    respond = () => new Response('{"zero": ["D111"]}', { status: 200 });
    assert.deepEqual(await post("/api/zeros", { arm: { name: "x" } }, { headers: { "X-Test": "1" } }), { zero: ["D111"] });
    assert.equal(calls[0].method, "POST");
    assert.equal(calls[0].body, '{"arm":{"name":"x"}}');
    assert.deepEqual(calls[0].headers, { "Content-Type": "application/json", "X-Test": "1" });
  });

  test("GET sends no body and no content type; post() without a body sends {}; 204 and empty are null", async () => {
    respond = () => new Response("[]", { status: 200 });
    await get("/api/arms");
    assert.equal(calls[0].body, undefined);
    assert.deepEqual(calls[0].headers, {});
    await post("/api/derivations");
    assert.equal(calls[1].body, "{}");
    respond = () => new Response(null, { status: 204 });
    assert.equal(await api("DELETE", "/api/reports/1"), null);
    respond = () => new Response("", { status: 200 });
    assert.equal(await get("/api/x"), null);
  });

  test("a 422 becomes ApiError with the server's field messages", async () => {
    respond = () => new Response(JSON.stringify({ detail: [{ loc: ["body", "threshold"], msg: "too small" }] }), { status: 422 });
    await assert.rejects(post("/api/significance", {}), (error) => {
      assert.ok(error instanceof ApiError);
      assert.equal(error.status, 422);
      assert.equal(error.message, "threshold: too small");
      return true;
    });
  });

  test("a proxy's HTML error page says only its status; plain text is the message", async () => {
    respond = () => new Response("<html><body>502 Bad Gateway</body></html>", { status: 502 });
    await assert.rejects(get("/api/arms"), { name: "Error", status: 502, message: "HTTP 502", detail: null });
    respond = () => new Response("upstream timed out", { status: 504 });
    await assert.rejects(get("/api/arms"), { status: 504, message: "upstream timed out" });
  });

  test("aborted while the body was read: AbortError, never the data", async () => {
    const controller = new AbortController();
    respond = () => ({ status: 200, ok: true, text: async () => { controller.abort(); return '{"late": true}'; } });
    await assert.rejects(get("/api/zeros", { signal: controller.signal }), (error) => {
      assert.ok(isAbort(error));
      return true;
    });
  });

  test("derive(): a cached derivation is fetched at once by its escaped id", async () => {
    respond = (path) => new Response(JSON.stringify(path === "/api/derivations"
      ? { id: "node a.tok/1", status: "done" } : { status: "done", result: { n: 6 } }), { status: 200 });
    const progress = [];
    const final = await derive({ name: "stanford" }, "symbolic", (p) => progress.push(p));
    assert.deepEqual(final, { status: "done", result: { n: 6 } });
    assert.deepEqual(progress, [{ status: "done" }]);
    assert.equal(calls[1].path, "/api/derivations/node%20a.tok%2F1");
    assert.equal(calls[0].body, '{"arm":{"name":"stanford"},"mode":"symbolic"}');
  });
});

test("Latest: start() aborts the request before, only the latest one's finish clears busy; isAbort", () => {
  const latest = new Latest();
  assert.equal(latest.busy, false);
  const first = latest.start();
  const second = latest.start();
  assert.equal(first.aborted, true);
  assert.equal(second.aborted, false);
  latest.finish(first); // a superseded request ending changes nothing
  assert.equal(latest.busy, true);
  latest.finish(second);
  assert.equal(latest.busy, false);
  const third = latest.start();
  latest.abort();
  assert.equal(third.aborted, true);
  assert.equal(latest.busy, false);
  assert.equal(isAbort(new DOMException("gone", "AbortError")), true);
  assert.equal(isAbort(new ApiError(500, "boom")), false);
  assert.equal(isAbort(undefined), false);
});
