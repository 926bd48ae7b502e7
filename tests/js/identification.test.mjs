// static/js/identification.js's pure parts: the unidentifiable parameters grouped by the
// server's reason (one line per reason, in the answer's order) and the LaTeX every base
// parameter is copied as.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page } from "./page.mjs";

const { baseLatex, groupedReasons } = await page("identification.js");

const ANSWER = {
  identifiable: { unidentifiable: ["Jxy1", "mx1", "Jxz1", "m2"] },
  why: { Jxy1: "link 1 turns about the fixed axis 1", Jxz1: "link 1 turns about the fixed axis 1", mx1: "gravity is along axis 1" },
  base: [{ name: "Jzz1R", latex: "J_{1,zz} + \\frac{J_{a,1}}{2}" }, { name: "m2", latex: "m_{2}" }],
};

describe("identification panel", () => {
  test("reasons grouped in the answer's order; one without a reason says no effect", () => {
    assert.deepEqual([...groupedReasons(ANSWER)], [
      ["link 1 turns about the fixed axis 1", ["Jxy1", "Jxz1"]],
      ["gravity is along axis 1", ["mx1"]],
      ["no effect", ["m2"]]]);
  });

  test("every base parameter one aligned line of its server LaTeX", () => {
    assert.equal(baseLatex(ANSWER),
      "\\begin{aligned}\n\\mathrm{Jzz1R} &= J_{1,zz} + \\frac{J_{a,1}}{2} \\\\\n\\mathrm{m2} &= m_{2}\n\\end{aligned}");
  });
});
