// static/js/util.js's helpers that need no DOM (staleReason, debounce, latestOnly, DEG; el,
// mathNode and the rest build nodes) and stopwatch.js (the waits the page reports), on a
// clock of our own so each stage's seconds are known exactly.

import assert from "node:assert/strict";
import { after, afterEach, before, describe, test } from "node:test";
import { setTimeout as sleep } from "node:timers/promises";

import { page } from "./page.mjs";

const { DEG, debounce, latestOnly, staleReason } = await page("util.js");
const { Stopwatch, seconds } = await page("stopwatch.js");

describe("staleReason", () => {
  const stanford = { name: "stanford" };
  const now = { arm: stanford, mode: "symbolic", motion: { type: "quintic" }, threshold: 0.01 };

  test("nothing drawn, or drawn for what is on screen: not stale", () => {
    assert.equal(staleReason(null, now), "");
    assert.equal(staleReason({ arm: stanford, mode: "symbolic", motion: now.motion, threshold: 0.01 }, now), "");
  });

  test("another arm by name, or the same arm before an edit", () => {
    assert.equal(staleReason({ arm: { name: "puma560" } }, now), "computed for puma560, not the arm on screen");
    assert.equal(staleReason({ arm: { name: "stanford" } }, now), "computed for the arm before your edit"); // a copy: edited
    assert.equal(staleReason({ arm: null }, now), "computed for the arm before your edit");
  });

  test("mode, motion and threshold, the first that differs (ε as format.js prints it); only the keys the view depends on", () => {
    assert.equal(staleReason({ arm: stanford, mode: "numeric" }, now), "computed in numeric mode");
    assert.equal(staleReason({ mode: "symbolic", motion: { type: "quintic" } }, now), "computed for the previous motion");
    assert.equal(staleReason({ threshold: 0.0123456 }, now), "computed at ε = 0.0123");
    assert.equal(staleReason({ threshold: 2.5e-5 }, now), "computed at ε = 2.5e-05");
    assert.equal(staleReason({ threshold: 0.01 }, { ...now, arm: { name: "scara" }, mode: "numeric" }), "");
  });
});

describe("debounce", () => {
  test("a burst of calls runs once, with the last arguments, after the pause", async () => {
    const calls = [];
    const run = debounce((...args) => calls.push(args), 20);
    run(1);
    run(2);
    run(3, "last");
    assert.deepEqual(calls, []);
    await sleep(60);
    assert.deepEqual(calls, [[3, "last"]]);
  });

  test("flush runs now and drops the pending call; cancel drops it", async () => {
    const calls = [];
    const run = debounce((x) => calls.push(x), 20);
    run("pending");
    run.flush("now");
    assert.deepEqual(calls, ["now"]);
    run("cancelled");
    run.cancel();
    await sleep(60);
    assert.deepEqual(calls, ["now"]);
  });
});

describe("latestOnly", () => {
  test("one call in flight; of those made meanwhile only the latest runs, after it", async () => {
    const started = [];
    const releases = [];
    const call = latestOnly((x) => {
      started.push(x);
      return new Promise((resolve) => releases.push(resolve));
    });
    call(1);
    call(2);
    call(3);
    await sleep(0);
    assert.deepEqual(started, [1]);
    releases.shift()();
    await sleep(0);
    assert.deepEqual(started, [1, 3]);
    releases.shift()();
    await sleep(0);
    call(4); // nothing in flight: runs at once
    assert.deepEqual(started, [1, 3, 4]);
    releases.shift()();
  });

  test("a call that fails still lets the next one run", async () => {
    const started = [];
    const call = latestOnly(async (x) => {
      started.push(x);
      await sleep(5);
      if (x === 1) throw new Error("boom");
    });
    const first = call(1);
    call(2);
    await assert.rejects(first, /boom/);
    await sleep(20);
    assert.deepEqual(started, [1, 2]);
  });
});

test("DEG converts radians to degrees", () => {
  assert.equal(Math.PI * DEG, 180);
  assert.equal((Math.PI / 2) * DEG, 90);
});

describe("Stopwatch", () => {
  // the module reads performance.now at each call: a clock we set (in milliseconds)
  let clock = 0;
  before(() => { performance.now = () => clock; });
  after(() => { delete performance.now; }); // the prototype's own again
  afterEach(() => { clock = 0; });

  test("stages as they happen: each stage's seconds, the last one still running", () => {
    const watch = new Stopwatch();
    assert.deepEqual(watch.read(), { total: 0, stages: [] });
    watch.begin("pick");
    clock = 250;
    watch.stage("derive");
    clock = 250;
    watch.stage("derive"); // the current stage again: no new stage
    clock = 1750;
    assert.deepEqual(watch.read(), {
      total: 1.75,
      stages: [{ label: "pick", seconds: 0.25, current: false }, { label: "derive", seconds: 1.5, current: true }],
    });
    assert.equal(watch.running, true);
  });

  test("end gives the finished times, none current, and stops the run", () => {
    const watch = new Stopwatch();
    clock = 1000;
    watch.stage("load"); // no run yet: starts one
    clock = 3000;
    const times = watch.end();
    assert.deepEqual(times, { total: 2, stages: [{ label: "load", seconds: 2, current: false }] });
    assert.equal(watch.running, false);
  });

  test("a run begun with handoff is continued by restart(); otherwise restart starts afresh", () => {
    const watch = new Stopwatch();
    watch.begin("click", { handoff: true });
    clock = 100;
    watch.restart("arm");
    assert.deepEqual(watch.read(400).stages.map((s) => s.label), ["click", "arm"]);
    clock = 500;
    watch.restart("edit"); // the handoff is used up
    assert.deepEqual(watch.read(900), { total: 0.4, stages: [{ label: "edit", seconds: 0.4, current: true }] });
    watch.cancel();
    assert.equal(watch.running, false);
  });

  test("seconds: two decimals below 10 s, one from there", () => {
    assert.equal(seconds(3.14159), "3.14 s");
    assert.equal(seconds(12.345), "12.3 s");
    assert.equal(seconds(0), "0.00 s");
  });
});
