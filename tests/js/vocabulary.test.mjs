// static/js/vocabulary.js and opcounts.js over the server's vocabulary (GET /api/vocabulary,
// app/dynamics/vocabulary.py, in fixtures/python_side.json): entries and their grey fallback,
// the cell colours' CSS variables with a text colour that agrees with Python's ink(), and the
// operation-count rows named as app.dynamics.vocabulary.count_row_label names them.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page, pythonSide } from "./page.mjs";

const { EMPTY, applyPalette, entry, loadVocabulary, paint } = await page("vocabulary.js");
const { FORMS, KINDS, costlierThanExact, exactLabel, exactSimplifiedRows, rowLabel, useCountWords } = await page("opcounts.js");

const VOCABULARY = pythonSide.vocabulary;

// a stand-in for document.documentElement: what applyPalette sets, by property
function paletteOf(vocabulary) {
  const set = {};
  applyPalette(vocabulary, { style: { setProperty: (name, value) => { set[name] = value; } } });
  return set;
}

describe("entry and paint", () => {
  test("a known id is the vocabulary's own entry; an unknown one (or no vocabulary yet) its id, in grey", () => {
    const eq6 = entry(VOCABULARY, "zero_classes", "eq6");
    assert.equal(eq6, VOCABULARY.zero_classes.find((c) => c.id === "eq6"));
    assert.equal(eq6.label, "zero by Eq. 6");
    assert.deepEqual(entry(VOCABULARY, "zero_classes", "eq9"), { id: "eq9", label: "eq9", colour: "#888888" });
    assert.deepEqual(entry(null, "overlay", "significant"), { id: "significant", label: "significant", colour: "#888888" });
  });

  test("paint refers to the class's two CSS variables", () => {
    assert.equal(paint("eq5"), "--fill: var(--zero-eq5); --ink: var(--zero-eq5-ink)");
  });
});

describe("applyPalette", () => {
  test("every zero class and overlay state gets its colour and the ink Python's ink() picks", () => {
    const set = paletteOf(VOCABULARY);
    const ink = Object.fromEntries(pythonSide.ink);
    const ids = [...VOCABULARY.zero_classes, ...VOCABULARY.overlay];
    assert.ok(ids.length >= 9);
    for (const { id, colour } of ids) {
      assert.equal(set[`--zero-${id}`], colour, id);
      assert.equal(set[`--zero-${id}-ink`], ink[colour], id);
    }
    assert.equal(Object.keys(set).length, 2 * ids.length);
  });

  test("black or white by WCAG contrast, agreeing with Python at the grey where they swap", () => {
    // #757575 and #767676 straddle the luminance (0.179) where both contrasts are equal
    const colours = pythonSide.ink.map(([colour]) => colour);
    assert.ok(colours.includes("#757575") && colours.includes("#767676"));
    const set = paletteOf({ zero_classes: pythonSide.ink.map(([colour], i) => ({ id: `c${i}`, colour })) });
    pythonSide.ink.forEach(([colour, ink], i) => assert.equal(set[`--zero-c${i}-ink`], ink, colour));
    assert.equal(set[`--zero-c${colours.indexOf("#757575")}-ink`], "#fff");
    assert.equal(set[`--zero-c${colours.indexOf("#767676")}-ink`], "#000");
  });

  test("the mid-grey #6b7a8f takes black (4.8:1, white only 4.4:1); a colour not #rrggbb inherits", () => {
    const set = paletteOf({ zero_classes: [{ id: "a", colour: "#6b7a8f" }, { id: "b", colour: "red" }, { id: "c", colour: "#fff" }],
      overlay: [{ id: "d", colour: "0000ff" }] });
    assert.equal(set["--zero-a-ink"], "#000");
    assert.equal(set["--zero-b-ink"], "inherit");
    assert.equal(set["--zero-c-ink"], "inherit");
    assert.equal(set["--zero-d-ink"], "#fff"); // blue, without its '#'
  });
});

describe("loadVocabulary", () => {
  test("a list the server leaves out is empty, not missing", async () => {
    const realFetch = globalThis.fetch;
    globalThis.fetch = async () => new Response(JSON.stringify({ modes: VOCABULARY.modes }), { status: 200 });
    try {
      const vocabulary = await loadVocabulary();
      assert.deepEqual(Object.keys(vocabulary).sort(), Object.keys(EMPTY).sort());
      assert.deepEqual(vocabulary.modes, VOCABULARY.modes);
      assert.deepEqual(vocabulary.zero_classes, []);
    } finally {
      globalThis.fetch = realFetch;
    }
    assert.deepEqual(Object.keys(EMPTY).sort(), Object.keys(VOCABULARY).sort()); // every list the server sends
  });
});

// opcounts.js keeps the words in module state: the first test runs before useCountWords
describe("opcounts", () => {
  const pythonLabel = (which, form) => pythonSide.count_row_labels.find(([w, f]) => w === which && f === form)[2];

  test("until the vocabulary is in, a row shows its id", () => {
    assert.equal(rowLabel("simplified", {}), "simplified");
    assert.equal(exactLabel({ exact_form: "rnea" }), "exact");
    assert.deepEqual(FORMS, {});
  });

  test("row names agree with count_row_label for every row and form", () => {
    useCountWords(VOCABULARY);
    assert.ok(pythonSide.count_row_labels.length >= 12);
    for (const [which, form, label] of pythonSide.count_row_labels) {
      assert.equal(rowLabel(which, { exact_form: form }), label, `${which} ${form}`);
    }
  });

  test("FORMS: each count form's label and explanation", () => {
    assert.deepEqual(Object.keys(FORMS), VOCABULARY.count_forms.map((f) => f.id));
    assert.equal(FORMS.cse.label, VOCABULARY.count_forms.find((f) => f.id === "cse").label);
    assert.ok(FORMS.code.explain.length > 0);
    assert.deepEqual(KINDS.map(([k]) => k), ["mul", "add", "trig"]);
  });

  test("exactSimplifiedRows: a Newton–Euler exact F also shows the closed form it is cut from", () => {
    const ops = { exact_form: "rnea", exact: { mul: 90 }, exact_closed_form: { mul: 400 }, simplified: { mul: 120 } };
    assert.deepEqual(exactSimplifiedRows(ops), [
      { label: pythonLabel("exact", "rnea"), form: "code", ops: ops.exact },
      { label: pythonLabel("exact_closed_form", "rnea"), form: "code", ops: ops.exact_closed_form },
      { label: pythonLabel("simplified", "rnea"), form: "code", ops: ops.simplified },
    ]);
  });

  test("exactSimplifiedRows: a closed-form exact F, or no closed form counted: two rows", () => {
    const lagrange = { exact_form: "lagrange", exact: { mul: 50 }, exact_closed_form: { mul: 50 }, simplified: { mul: 20 } };
    assert.deepEqual(exactSimplifiedRows(lagrange).map((r) => r.label), [pythonLabel("exact", "lagrange"), pythonLabel("simplified", "lagrange")]);
    const rnea = { exact_form: "rnea", exact: { mul: 90 }, simplified: { mul: 20 } };
    assert.equal(exactSimplifiedRows(rnea).length, 2);
  });

  test("costlierThanExact: no note unless the simplified closed form costs more than Newton–Euler", () => {
    assert.equal(costlierThanExact({ exact_form: "lagrange", exact: { mul: 10 }, simplified: { mul: 99 } }), null);
    assert.equal(costlierThanExact({ exact_form: "rnea", exact: { mul: 90 }, simplified: { mul: 90 } }), null);
    assert.equal(costlierThanExact({ exact_form: "rnea", exact: { mul: 90 } }), null);
    assert.equal(costlierThanExact(undefined), null);
  });
});
