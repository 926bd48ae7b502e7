// static/js/format.js: the numbers the page, its CSV downloads and a saved report print.
// fmt, plain, pct and the precision control against values worked out by hand; epsilon against app/reports/render.py's
// _number(v, 3), which its docstrings say it must agree with (fixtures/python_side.json);
// shortestFloat32 against the decimals orjson writes in the list form of the same series.

import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { page, pythonSide } from "./page.mjs";

const { MINUS, csvNumber, epsilon, float32Digits, fmt, getPrecision, minus, pct, plain, setPrecision, shortestFloat32, termLabel } = await page("format.js");

// every float32 series of the fixture: [values the decoder must give, the list form's numbers]
const float32Series = pythonSide.series
  .flatMap((c) => {
    const packed = [].concat(c.packed);
    const values = Array.isArray(c.packed) ? c.values : [c.values];
    const listed = Array.isArray(c.packed) ? JSON.parse(c.list) : [JSON.parse(c.list)];
    return packed.map((p, r) => ({ dtype: p.dtype, values: values[r], listed: listed[r], name: c.name }));
  })
  .filter((s) => s.dtype === "float32");

describe("fmt", () => {
  test("no value is a dash, text stays text, zero is 0, infinities as ∞", () => {
    for (const missing of [null, undefined, NaN]) assert.equal(fmt(missing), "–");
    assert.equal(fmt("n/a"), "n/a");
    assert.equal(fmt(0), "0");
    assert.equal(fmt(-0), "0"); // not "−0"
    assert.equal(fmt(-Infinity), "−∞");
  });

  test("3 significant digits by default, trailing zeros dropped, U+2212 for minus", () => {
    assert.equal(fmt(1234.5678), "1230");
    assert.equal(fmt(0.0015), "0.0015");
    assert.equal(fmt(0.00134), "0.00134");
    assert.equal(fmt(2.5), "2.5");
    assert.equal(fmt(-3.14159), "\u22123.14");
    assert.ok(!fmt(-3.14159).includes("-")); // no hyphen-minus
    assert.equal(fmt(2 / 3, 2), "0.67");
    assert.equal(fmt(1234.5678, 4), "1235"); // a caller's own digits
  });

  test("powers of ten written × 10ⁿ from 1e4 up and below 1e-3 (not e-notation, not plotly's 200μ)", () => {
    assert.equal(fmt(12345.6), "1.23 × 10⁴");
    assert.equal(fmt(-12345.6), "−1.23 × 10⁴");
    assert.equal(fmt(0.000285), "2.85 × 10⁻⁴");
    assert.equal(fmt(0.0002), "2 × 10⁻⁴");
    assert.equal(fmt(1e-5), "10⁻⁵"); // a mantissa of 1 is not written
    assert.equal(fmt(2.5e-12), "2.5 × 10⁻¹²");
    assert.equal(fmt(1e-3), "0.001"); // the boundary itself is plain
    assert.equal(fmt(9999.9), "10000"); // the test is on the unrounded value
  });
});

describe("the precision control", () => {
  test("setPrecision sets the digits of every fmt and pct that names none, within 1 … 8", () => {
    try {
      assert.equal(setPrecision(5), 5);
      assert.equal(getPrecision(), 5);
      assert.equal(fmt(Math.PI), "3.1416");
      assert.equal(pct(0.123456), "12.346 %");
      assert.equal(fmt(Math.PI, 2), "3.1"); // a caller's own digits win
      assert.equal(setPrecision(99), 8);
      assert.equal(setPrecision(0), 1);
      assert.equal(setPrecision("x"), 3); // not a number: the default
    } finally {
      setPrecision(3);
    }
    assert.equal(fmt(Math.PI), "3.14");
  });
});

test("plain: the same digits as an input field or a file reads them (ASCII minus, e-notation)", () => {
  assert.equal(plain(-3.14159), "-3.14");
  assert.equal(plain(0.000285), "0.000285");
  assert.equal(plain(12345.6), "12300");
  assert.equal(plain(-2.5e-7), "-2.5e-7");
  assert.equal(Number(plain(-2.5e-7)), -2.5e-7);
  assert.equal(plain(1234.5678, 5), "1234.6");
  assert.equal(plain(null), "");
  assert.equal(plain(0), "0");
});

test("minus: a hyphen as a sign becomes U+2212; a hyphen in a word stays", () => {
  assert.equal(MINUS, "\u2212");
  assert.equal(minus("-3 and 1e-4"), "−3 and 1e−4");
  assert.equal(minus("well-known (-2)"), "well-known (−2)");
});

describe("the saved report's numbers", () => {
  // app/reports/numbers.py prints a report's numbers; it must say what the page says
  test("fmt and pct agree with app/reports/numbers.py at the default precision", () => {
    assert.equal(getPrecision(), 3);
    const wrong = pythonSide.numbers.filter(([v, shown, share]) => fmt(v) !== shown || pct(v) !== share)
      .map(([v, shown, share]) => `${v}: page ${fmt(v)} / ${pct(v)}, report ${shown} / ${share}`);
    assert.deepEqual(wrong, []);
    assert.ok(pythonSide.numbers.length >= 15);
  });

  test("term labels in the Glossary's symbols, as app/reports/numbers.py term_label writes them", () => {
    const wrong = pythonSide.term_labels.filter(([label, text]) => termLabel(label) !== text);
    assert.deepEqual(wrong, []);
    assert.ok(pythonSide.term_labels.length >= 5);
  });
});

describe("epsilon", () => {
  test("agrees with the report's _number(ε, 3) (app/reports/render.py)", () => {
    const wrong = pythonSide.epsilon.filter(([v, text]) => epsilon(v) !== text)
      .map(([v, text]) => `${v}: page ${epsilon(v)}, report ${text}`);
    assert.deepEqual(wrong, []);
    assert.ok(pythonSide.epsilon.length >= 20); // the fixture holds the cases, not an empty list
  });

  // Where toPrecision and Python's rounding part (the fixture generator's EPSILON_DIFFERENCES):
  // exact binary ties (to even in Python) and values rounding up to 1e-4 (plain in %.3g).
  test("agrees with the report at exact ties and just under 1e-4", () => {
    const wrong = pythonSide.epsilon_differences.filter(([v, text]) => epsilon(v) !== text)
      .map(([v, text]) => `${v}: page ${epsilon(v)}, report ${text}`);
    assert.deepEqual(wrong, []);
  });

  test("3 significant digits, the slider's range plain", () => {
    assert.equal(epsilon(0.0123456), "0.0123");
    assert.equal(epsilon(0.00999999), "0.01");
    assert.equal(epsilon(0.0001), "0.0001");
    assert.equal(epsilon(0.5), "0.5");
  });

  test("outside [1e-4, 1e6): Python's %.3g exponent, two digits at least; zero and no number as fmt", () => {
    assert.equal(epsilon(1e-5), "1e-05");
    assert.equal(epsilon(1.234e-5), "1.23e-05");
    assert.equal(epsilon(-3.3e-7), "-3.3e-07");
    assert.equal(epsilon(2.5e7), "2.5e+07");
    assert.equal(epsilon(1.5e121), "1.5e+121");
    assert.equal(epsilon(0), "0");
    assert.equal(epsilon(null), "–");
    assert.equal(epsilon(NaN), "–");
    assert.equal(epsilon(Infinity), "Infinity");
  });
});

test("pct: a share as a percentage to 3 significant digits, U+2212 minus; no value is a dash", () => {
  assert.equal(pct(0.1234), "12.3 %");
  assert.equal(pct(1), "100 %");
  assert.equal(pct(0.95), "95 %"); // the paper's "about 95 percent", not "95.0 %"
  assert.equal(pct(0.005), "0.5 %");
  assert.equal(pct(0.00004), "0.004 %");
  assert.equal(pct(3.37e-9), "3.37 × 10⁻⁷ %");
  assert.equal(pct(-0.0123), "−1.23 %");
  assert.equal(pct(0), "0 %");
  assert.equal(pct(null), "–");
  assert.equal(pct(undefined), "–");
});

describe("shortestFloat32", () => {
  test("gives the list form's decimal for every float32 the server packs", () => {
    assert.ok(float32Series.length >= 5);
    for (const s of float32Series) {
      assert.deepEqual(s.values.map(shortestFloat32), s.listed, s.name);
    }
  });

  test("a tie at the last digit goes to even, as orjson's Ryu does (not toPrecision's away from zero)", () => {
    // 57.6015625 is a float32; 8 digits are the fewest that read back, and the 9th is a 5
    assert.equal(shortestFloat32(57.6015625), 57.601562);
    assert.equal(Number((57.6015625).toPrecision(8)), 57.601563); // what the tie code corrects
    assert.equal(shortestFloat32(1425.15625), 1425.1562);
    // an odd last digit is already what both round to
    assert.equal(shortestFloat32(311.484375), 311.48438);
  });

  test("each result reads back to the same float32 and is no longer than 9 digits", () => {
    for (const s of float32Series) {
      for (const v of s.values) {
        const short = shortestFloat32(v);
        assert.equal(Math.fround(short), v);
        assert.ok(String(Math.abs(short)).replace(/e.*$|\.|^0\.0*/g, "").length <= 9, `${v} → ${short}`);
      }
    }
  });

  test("a value that is not a float32, zero or not finite comes back as it is; csvNumber's text", () => {
    assert.equal(shortestFloat32(0.1), 0.1); // a float64 only
    assert.ok(Object.is(shortestFloat32(-0), -0));
    assert.equal(shortestFloat32(Infinity), Infinity);
    assert.ok(Number.isNaN(shortestFloat32(NaN)));
    assert.equal(shortestFloat32("1.5"), "1.5");
    assert.equal(csvNumber(Math.fround(0.1)), "0.1");
    assert.equal(csvNumber(Math.fround(-2.5e-7)), "-2.5e-7");
    assert.equal(csvNumber("F1 exact"), "F1 exact");
  });
});

test("float32Digits: 9 significant digits of a float32, which read back to it; anything else as it is", () => {
  assert.equal(float32Digits(Math.fround(0.1)), 0.100000001);
  assert.equal(float32Digits(Math.fround(1 / 3)), 0.333333343);
  for (const s of float32Series) for (const v of s.values) assert.equal(Math.fround(float32Digits(v)), v);
  assert.equal(float32Digits(0.1), 0.1);
  assert.equal(float32Digits(0), 0);
  assert.equal(float32Digits(-Infinity), -Infinity);
  assert.equal(float32Digits(null), null);
});

test("termLabel: the analysis' term labels in the Glossary's symbols (q̈ with U+0308, not two dots)", () => {
  assert.equal(termLabel("D12 qdd2"), "D₁₂ q\u0308₂");
  assert.equal(termLabel("D122 qd2^2"), "D₁₂₂ q̇₂²");
  assert.equal(termLabel("2 D123 qd2 qd3"), "2 D₁₂₃ q̇₂ q̇₃");
  assert.equal(termLabel("D1"), "D₁");
  assert.equal(termLabel("Ja2 qdd2"), "Jₐ,₂ q̈₂");
  assert.equal(termLabel("Bv2 qd2"), "b₂ q̇₂");
  assert.equal(termLabel("Fc2 sign(qd2)"), "f₂ sign(q̇₂)");
  assert.ok(!/qdd|qd\d|\^/.test(termLabel("D111 qd1^2 + D12 qdd2")));
});
