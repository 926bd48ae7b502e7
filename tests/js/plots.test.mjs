// static/js/plots.js's builders that need no page colours (the page and the saved report both
// draw with them): which terms ε keeps and the error bound known without a request, the
// traces of one joint (F, each kind, F̂ only where it is known exactly), the plot title, and
// the CSV of what is drawn. Term shares and peaks are binary fractions, so sums are exact.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page } from "./page.mjs";

const { forceTitle, forceTraces, keptAt, plotCsv, servedHat, unitOf } = await page("plots.js");

// joint 2: F peaks at 8; two gravity terms and two Coriolis terms (share of peak F, own peak)
const FORCE = {
  joint: 2, peak: 8, F: [1, 2],
  by_kind: { gravity: [0.75, 1.5], coriolis: [0.25, 0.5], viscous_friction: [0, 0] },
  terms: [
    { kind: "gravity", of_peak_F: 0.5, peak: 4 },
    { kind: "gravity", of_peak_F: 1 / 128, peak: 0.0625 },
    { kind: "coriolis", of_peak_F: 1 / 32, peak: 0.25 },
    { kind: "coriolis", of_peak_F: 1 / 64, peak: 0.125 },
  ],
};
const KINDS = [
  { id: "gravity", label: "gravity", colour: "#9467bd" },
  { id: "coriolis", label: "Coriolis", colour: "#d62728" },
  { id: "centripetal", label: "centripetal", colour: "#2ca02c" }, // no series at this joint
  { id: "viscous_friction", label: "viscous friction", colour: "#e377c2" }, // zero throughout: no drive
];
const T = [0, 0.5];
const names = (traces) => traces.map((tr) => tr.name);

describe("keptAt", () => {
  test("a term is kept when its share of peak F reaches ε (equal counts)", () => {
    const at = keptAt(FORCE, 1 / 64);
    assert.deepEqual(at.kinds, { gravity: { kept: 1, dropped: 1 }, coriolis: { kept: 2, dropped: 0 } });
    assert.equal(at.kept, 3);
    assert.equal(at.total, 4);
  });

  test("the bound: the dropped terms' peaks over peak F", () => {
    assert.equal(keptAt(FORCE, 1 / 64).bound, 0.0625 / 8);
    assert.equal(keptAt(FORCE, 0.02).bound, (0.0625 + 0.125) / 8);
    assert.equal(keptAt(FORCE, 0).bound, 0);
    assert.deepEqual(keptAt({ peak: 0, terms: [] }, 0.01), { kinds: {}, kept: 0, total: 0, bound: 0 });
  });
});

describe("forceTraces", () => {
  test("ε keeps every term: F̂ is the kinds' sum and the error is 0", () => {
    const { traces, exact } = forceTraces(FORCE, T, KINDS, 0.001, "#000", "N·m", null);
    assert.equal(exact, true);
    assert.deepEqual(names(traces), ["F2 exact", "gravity", "Coriolis", "F̂2 simplified", "|F2 − F̂2|"]);
    assert.deepEqual(traces[3].y, [1, 2]);
    assert.deepEqual(traces[4].y, [0, 0]);
    assert.equal(traces[4].yaxis, "y2");
  });

  test("a kind dropped whole is dashed and left out of F̂", () => {
    const { traces, exact } = forceTraces(FORCE, T, KINDS, 0.6, "#000", "N", null);
    assert.equal(exact, true);
    assert.deepEqual(names(traces), ["F2 exact", "gravity (dropped)", "Coriolis (dropped)", "F̂2 simplified", "|F2 − F̂2|"]);
    assert.equal(traces[1].line.dash, "dash");
    assert.equal(traces[1].opacity, 0.35);
    assert.deepEqual(traces[3].y, [0, 0]);
    assert.deepEqual(traces[4].y, [1, 2]);
    assert.ok(traces.every((tr) => tr.meta === "N"));
  });

  test("a kind partly kept: no F̂ unless the server's own is given", () => {
    const partly = forceTraces(FORCE, T, KINDS, 0.02, "#000", "N·m", null);
    assert.equal(partly.exact, false);
    assert.deepEqual(names(partly.traces), ["F2 exact", "gravity", "Coriolis"]);
    const served = forceTraces(FORCE, T, KINDS, 0.02, "#000", "N·m", [0.5, 1.75]);
    assert.equal(served.exact, true);
    assert.deepEqual(served.traces.at(-2).y, [0.5, 1.75]);
    assert.deepEqual(served.traces.at(-1).y, [0.5, 0.25]);
  });
});

describe("titles, units and the served F̂", () => {
  test("the title: ε, terms kept, the measured error at the report's ε, else the bound", () => {
    const report = { threshold: 0.02, simplified: { accuracy: { motion: { F2: { max: 0.0123 } } } } };
    const at = keptAt(FORCE, 0.02);
    assert.equal(forceTitle(FORCE, at, true, 0.02, report), "F2 vs F̂ at ε = 0.02: 2 of 4 terms kept, max error 1.23 %");
    const other = keptAt(FORCE, 1 / 64);
    assert.equal(forceTitle(FORCE, other, false, 1 / 64, report),
      "F2 vs F̂ at ε = 0.0156: 3 of 4 terms kept, error ≤ 0.781 % (no F̂: a kind partly kept)");
  });

  test("servedHat: the server's F̂ of the joint only at the report's own ε; the joint's unit", () => {
    const report = { threshold: 0.01, simplified: { F: [[1], [2]] } };
    assert.deepEqual(servedHat(report, 0.01, 2), [2]);
    assert.equal(servedHat(report, 0.02, 2), null);
    assert.equal(servedHat({ threshold: 0.01, simplified: null }, 0.01, 1), null);
    // unitOf: N at a prismatic joint, N·m otherwise
    assert.equal(unitOf("RRPRRR", 3), "N");
    assert.equal(unitOf("RRPRRR", 1), "N·m");
    assert.equal(unitOf(undefined, 1), "N·m");
  });
});

describe("plotCsv", () => {
  test("t and every trace as drawn, quoted headers with units, float32 as their shortest decimal", () => {
    const div = { data: [
      { x: [0, 0.5], y: [Math.fround(0.1), 2], name: 'F1 "exact"', meta: "N·m" },
      { x: [0, 0.5], y: [0.25, Math.fround(-1e-7)], name: "|F1 − F̂1|" },
    ] };
    assert.equal(plotCsv(div), '"t (s)","F1 ""exact"" (N·m)","|F1 − F̂1| ()"\n0,0.1,0.25\n0.5,2,-1e-7\n');
  });

  test("nothing drawn: the time column's header only", () => {
    assert.equal(plotCsv({}), '"t (s)"\n');
  });
});
