// static/js/zeromap.js's pure helpers (the grids themselves need a DOM): function names as the
// server gives them (app.dynamics.model.canonical_function_name, in fixtures/python_side.json),
// the class a cell shows, a cell's tooltip without repeating its label (on the zero
// classifier's real reasons for the Stanford arm), the API answer turned into the map's
// shape; and paper.js functionCounts, the Paper tab's table of counts built on those names.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page, pythonSide } from "./page.mjs";

const { cellTitle, displayClass, distinctNames, functionName, ownReason, zerosFromApi, zerosFromModel } = await page("zeromap.js");
const { functionCounts } = await page("paper.js");

const label = (id) => pythonSide.vocabulary.zero_classes.find((c) => c.id === id).label;

describe("function names", () => {
  test("each grid position named as the server names it (D21 → D12, D132 → D123)", () => {
    const { canonical } = pythonSide.names;
    assert.equal(canonical.length, 3 * 3 + 3 ** 3 + 3);
    for (const [indices, name] of canonical) assert.equal(functionName(...indices), name, indices.join(","));
  });

  test("distinctNames: every function once, in the server's order", () => {
    assert.deepEqual(distinctNames(pythonSide.names.n), pythonSide.names.distinct);
    assert.deepEqual(distinctNames(2), ["D11", "D12", "D22", "D111", "D112", "D122", "D211", "D212", "D222", "D1", "D2"]);
  });

  test("a 6-joint arm has 21 + 6·21 + 6 = 153 distinct functions", () => {
    const names = distinctNames(6);
    assert.equal(names.length, 153);
    assert.equal(new Set(names).size, 153);
  });
});

describe("displayClass", () => {
  test("a nonzero function with a result shows its significance; a zero one its class", () => {
    assert.equal(displayClass("nonzero", { significant: true, share: 0.2 }), "significant");
    assert.equal(displayClass("nonzero", { significant: false, share: 0.001 }), "insignificant");
    assert.equal(displayClass("nonzero", null), "nonzero");
    assert.equal(displayClass("eq5", { significant: true }), "eq5");
  });
});

describe("ownReason", () => {
  test("the equation is not said twice; its parenthesis becomes the reason's head", () => {
    assert.equal(ownReason(label("eq5"), "eq5", "Eq. 5 (D_iii): does not exist physically for any arm"),
      "D_iii: does not exist physically for any arm");
    assert.equal(ownReason(label("eq6"), "eq6", "Eq. 6: joint 3 is prismatic and 3 = min(j, k), so U_p33 = 0"),
      "joint 3 is prismatic and 3 = min(j, k), so U_p33 = 0");
  });

  test("'zero by …' / 'zero because …' is dropped under a 'zero by …' label", () => {
    assert.equal(ownReason(label("symmetry"), "symmetry", "zero by the declared symmetries (link 6: Ixx=Iyy (declared))"),
      "the declared symmetries (link 6: Ixx=Iyy (declared))");
    assert.equal(ownReason(label("inertial_zeros"), "inertial_zeros", "zero because inertial parameters are written as zero: link 6: m x̄ = 0"),
      "inertial parameters are written as zero: link 6: m x̄ = 0");
  });

  test("no reason where it only repeats the label or the class (any case), or is empty; 'zero' stripped only under a 'zero …' label", () => {
    assert.equal(ownReason("nonzero", "nonzero", "nonzero"), "");
    assert.equal(ownReason("significant", "nonzero", "Nonzero"), "");
    assert.equal(ownReason("zero by Eq. 5", "eq5", "  "), "");
    assert.equal(ownReason("zero by Eq. 5", "eq5", undefined), "");
    assert.equal(ownReason("insignificant (below ε)", "nonzero", "zero by luck"), "zero by luck");
  });

  test("the server's own reasons (Stanford arm): each class's words left out, something left", () => {
    const classes = pythonSide.reasons.map((r) => r.class);
    for (const id of ["eq5", "eq6", "geometry", "symmetry", "inertial_zeros"]) assert.ok(classes.includes(id), id);
    for (const { name, class: id, reason } of pythonSide.reasons) {
      const own = ownReason(label(id), id, reason);
      if (id === "nonzero") {
        assert.equal(own, "", name);
        continue;
      }
      assert.ok(own.length > 10, `${name}: "${own}"`);
      assert.doesNotMatch(own, /^(zero\b|Eq\.)/i, `${name}: "${own}"`);
    }
  });
});

describe("cellTitle", () => {
  test("the function, its label, then each reason once", () => {
    assert.equal(
      cellTitle("D133", "zero by Eq. 6", "eq6", "Eq. 6: joint 3 is prismatic", ["listed as zero in the paper (§4)"]),
      "D133: zero by Eq. 6 — joint 3 is prismatic; listed as zero in the paper (§4)");
    assert.equal(cellTitle("D12", "significant", "nonzero", "nonzero", ["largest share of a term using it: 12.3 %"]),
      "D12: significant — largest share of a term using it: 12.3 %");
    // no reasons: no dash
    assert.equal(cellTitle("D11", "nonzero", "nonzero", "nonzero"), "D11: nonzero");
    assert.equal(cellTitle("D1", "nonzero", "nonzero", "", ["", null]), "D1: nonzero");
  });
});

describe("zerosFromApi and zerosFromModel", () => {
  const answer = {
    zero: ["D12", "D111"],
    classes: { D12: "geometry", D111: "eq5" },
    reasons: { D12: "zero by the arm's kinematic geometry", D111: "Eq. 5 (D_iii): does not exist" },
    paper: { found: ["D111"], missing: ["D22"], listed: 2 },
  };

  test("every distinct function, nonzero unless classed", () => {
    const zeros = zerosFromApi(answer, 2);
    assert.deepEqual(Object.keys(zeros), distinctNames(2));
    assert.deepEqual(zeros.D12, { zero: true, class: "geometry", reason: "zero by the arm's kinematic geometry" });
    assert.deepEqual(zeros.D11, { zero: false, class: "nonzero", reason: "" });
  });

  test("the paper's §4 list marks its cells (found or missing) and rides along unlisted", () => {
    const zeros = zerosFromApi(answer, 2);
    assert.equal(zeros.D111.paper, true);
    assert.equal(zeros.D22.paper, true); // missing: listed by the paper, not zero here
    assert.equal(zeros.D12.paper, undefined);
    assert.equal(Object.keys(zeros).includes("paper"), false);
    assert.deepEqual(zeros.paper, answer.paper);
    assert.equal(zerosFromApi({ classes: {} }, 1).paper, undefined);
  });

  test("zerosFromModel keeps zero, class and reason of each function", () => {
    const result = { functions: { D11: { zero: false, class: "nonzero", reason: "nonzero", expr: "m1*l1**2" } } };
    assert.deepEqual(zerosFromModel(result), { D11: { zero: false, class: "nonzero", reason: "nonzero" } });
    assert.deepEqual(zerosFromModel({}), {});
  });
});

describe("paper.js functionCounts", () => {
  test("cells counted with their twins, distinct functions once", () => {
    const zeros = { D12: { zero: true }, D111: { zero: true }, D212: { zero: true }, D11: { zero: false } };
    // D_ij: D11 D12 D21 D22 → D12 and its twin D21 zero; distinct D11 D12 D22
    // D_ijk: 8 cells, D111 and D212 (twice: D221 = D212) zero; 6 distinct
    assert.deepEqual(functionCounts(2, zeros), [
      { family: "dij", total: 4, totalZero: 2, distinct: 3, distinctZero: 1 },
      { family: "dijk", total: 8, totalZero: 3, distinct: 6, distinctZero: 2 },
      { family: "di", total: 2, totalZero: 0, distinct: 2, distinctZero: 0 },
      { family: "all", total: 14, totalZero: 5, distinct: 11, distinctZero: 3 },
    ]);
  });

  test("a 6-joint arm: n² + n³ + n = 258 cells, 153 distinct", () => {
    const all = functionCounts(6, null).at(-1);
    assert.deepEqual(all, { family: "all", total: 258, totalZero: 0, distinct: 153, distinctZero: 0 });
  });
});
