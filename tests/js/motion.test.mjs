// static/js/motion.js: the default motion of an arm (its first two poses, else zero → its one
// pose, else joint values inside the limits), whether a motion fits an arm, and the motion
// kept or replaced when the arm changes. Library arms as GET /api/arms/{name} sends them
// (fixtures/python_side.json); the others are made up here to reach each branch.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page, pythonSide } from "./page.mjs";

const { defaultMotion, fitMotion, motionFits, motionOfType, poseNames } = await page("motion.js");

const LIBRARY = pythonSide.arms;
const joint = (type, limits) => (limits ? { type, limits } : { type });

describe("defaultMotion", () => {
  test("every library arm: a quintic from its first pose to its second, which fits it", () => {
    assert.ok(Object.keys(LIBRARY).length >= 5);
    for (const [name, arm] of Object.entries(LIBRARY)) {
      const [first, second] = Object.keys(arm.poses); // the order the server sends them in
      const motion = defaultMotion(arm);
      assert.deepEqual(motion, { type: "quintic", from: first, to: second, duration: 2.0, samples: 300, speed: 1.0 }, name);
      assert.ok(motionFits(arm, motion), name);
    }
  });

  test("one pose: from all joints at zero to that pose", () => {
    const arm = { joints: [joint("R"), joint("P"), joint("R")], poses: { only: [0.1, 0.2, 0.3] } };
    const motion = defaultMotion(arm);
    assert.deepEqual([motion.from, motion.to], [[0, 0, 0], "only"]);
  });

  test("no poses: the middle of each joint's limits, then a quarter of the range further", () => {
    const arm = { joints: [joint("R", [-1, 3]), joint("P", ["0.2", "0.6"]), joint("R"), joint("P")] };
    const { from, to } = defaultMotion(arm);
    // [-1, 3]: 1, then 1 + 4/4 = 2; limits as text are read as numbers: 0.4, then 0.5;
    // no limits: 0 and 0.5 rad for a revolute joint, 0 and 0.1 m for a prismatic one
    const rounded = (values) => values.map((v) => Number(v.toFixed(12))); // 0.6 - 0.2 is not 0.4 in binary
    assert.deepEqual(rounded(from), [1, 0.4, 0, 0]);
    assert.deepEqual(rounded(to), [2, 0.5, 0.5, 0.1]);
    assert.ok(motionFits(arm, defaultMotion(arm)));
  });

  test("keeps duration, samples, speed and on_limits, nothing else", () => {
    const motion = defaultMotion(LIBRARY.stanford, { duration: 5, samples: 50, speed: 2, on_limits: "clip", type: "spline", from: "x" });
    assert.deepEqual(motion, { type: "quintic", from: "home", to: "reach", duration: 5, samples: 50, speed: 2, on_limits: "clip" });
  });
});

describe("motionFits", () => {
  const arm = { joints: [joint("R"), joint("R")], poses: { a: [0, 0], b: [1, 1] } };

  test("named poses must exist, value lists must have one value per joint", () => {
    assert.equal(motionFits(arm, { type: "quintic", from: "a", to: "b" }), true);
    assert.equal(motionFits(arm, { type: "quintic", from: "a", to: "c" }), false);
    assert.equal(motionFits(arm, { type: "quintic", from: [0, 1], to: "b" }), true);
    assert.equal(motionFits(arm, { type: "quintic", from: [0, 1, 2], to: "b" }), false);
    assert.equal(motionFits(null, { type: "quintic", from: "a", to: "b" }), false); // no arm yet
    assert.equal(motionFits(arm, null), false);
  });

  test("a spline is checked at every via pose, a sinusoid at its centre", () => {
    assert.equal(motionFits(arm, { type: "spline", via: ["a", [0.5, 0.5], "b"] }), true);
    assert.equal(motionFits(arm, { type: "spline", via: ["a", "home", "b"] }), false);
    assert.equal(motionFits(arm, { type: "sinusoid", centre: "b" }), true);
    assert.equal(motionFits(arm, { type: "sinusoid", centre: [1] }), false);
  });
});

describe("fitMotion", () => {
  test("the user's motion is kept (the same object) when it fits the new arm", () => {
    const motion = { type: "quintic", from: "home", to: "reach", duration: 3, samples: 100, speed: 1 };
    assert.equal(fitMotion(LIBRARY.stanford, motion), motion);
    assert.equal(fitMotion(null, motion), motion);
  });

  test("replaced by the arm's default, with its duration, samples and speed, when it does not", () => {
    // Stanford's home/reach do not exist on PUMA 560 (zero/qr/qn)
    const motion = { type: "quintic", from: "home", to: "reach", duration: 3, samples: 100, speed: 0.5 };
    assert.deepEqual(fitMotion(LIBRARY.puma560, motion),
      { type: "quintic", from: "zero", to: "qr", duration: 3, samples: 100, speed: 0.5 });
    // a 6-value list does not fit a 2-joint arm
    const listed = { type: "sinusoid", centre: [0, 0, 0, 0, 0, 0], duration: 1 };
    assert.deepEqual(fitMotion(LIBRARY.planar_2r, listed),
      { type: "quintic", from: "stretched", to: "elbow", duration: 1, samples: 300, speed: 1.0 });
  });
});

describe("motionOfType", () => {
  test("spline: there and back through the default's poses; sinusoid: about the first", () => {
    const keep = { duration: 4, samples: 120, speed: 1.5 };
    assert.deepEqual(motionOfType(LIBRARY.stanford, "spline", keep),
      { type: "spline", via: ["home", "reach", "home"], duration: 4, samples: 120, speed: 1.5 });
    assert.deepEqual(motionOfType(LIBRARY.stanford, "sinusoid", keep),
      { type: "sinusoid", centre: "home", amplitude: 0.3, frequency: 0.5, duration: 4, samples: 120, speed: 1.5 });
    assert.deepEqual(motionOfType(LIBRARY.stanford, "quintic", keep), defaultMotion(LIBRARY.stanford, keep));
  });

  test("each type fits every library arm", () => {
    for (const [name, arm] of Object.entries(LIBRARY)) {
      for (const type of ["quintic", "spline", "sinusoid"]) assert.ok(motionFits(arm, motionOfType(arm, type)), `${name} ${type}`);
    }
  });

  test("poseNames: the arm's poses in order, none for no arm", () => {
    assert.deepEqual(poseNames(LIBRARY.puma560), ["zero", "qr", "qn"]);
    assert.deepEqual(poseNames(undefined), []);
  });
});
