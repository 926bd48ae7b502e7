// Numbers as the page and the report print them (no imports: the report inlines this module,
// app/reports/render.py). One format: `digits` significant digits (3 unless the page's precision
// control says otherwise: setPrecision), trailing zeros dropped, U+2212 for minus, powers of ten
// written × 10ⁿ outside [10⁻³, 10⁴), shares as percentages (pct). `plain` is the same number as
// an input field or a file wants it (ASCII minus, e-notation).

export const MINUS = "\u2212";
const SUPERSCRIPT = { "-": "\u207b", 0: "\u2070", 1: "\u00b9", 2: "\u00b2", 3: "\u00b3", 4: "\u2074", 5: "\u2075", 6: "\u2076", 7: "\u2077", 8: "\u2078", 9: "\u2079" };
const superscript = (n) => String(n).replace(/[-\d]/g, (c) => SUPERSCRIPT[c]);

let precision = 3; // significant digits when a caller names none (the page's precision control)

export function setPrecision(digits) {
  const d = Math.round(Number(digits));
  precision = Number.isFinite(d) ? Math.min(8, Math.max(1, d)) : 3;
  return precision;
}

export const getPrecision = () => precision;

// "-" → "−" in a number's text (a minus sign, not a hyphen)
export const minus = (text) => String(text).replace(/^-|(?<=[e(\s])-/g, MINUS);

// A number to read: `digits` significant digits, U+2212 minus, 2.85 × 10⁻⁴ outside [1e-3, 1e4).
export function fmt(value, digits = precision) {
  if (value === null || value === undefined || Number.isNaN(value)) return "–";
  if (typeof value !== "number") return String(value);
  if (value === 0) return "0";
  if (!Number.isFinite(value)) return value > 0 ? "∞" : `${MINUS}∞`;
  const abs = Math.abs(value);
  const sign = value < 0 ? MINUS : "";
  const rounded = Number(abs.toPrecision(digits));
  if (abs >= 1e4 || abs < 1e-3) {
    const [mantissa, exponent] = abs.toExponential(digits - 1).split("e");
    const m = String(Number(mantissa));
    return `${sign}${m === "1" ? "" : `${m} × `}10${superscript(Number(exponent))}`;
  }
  return `${sign}${String(rounded)}`;
}

// The same number for an input field, a CSV or a file: ASCII minus, e-notation (what Number() reads).
export function plain(value, digits = precision) {
  if (value === null || value === undefined || Number.isNaN(value)) return "";
  if (typeof value !== "number") return String(value);
  if (value === 0) return "0";
  const abs = Math.abs(value);
  if (abs >= 1e4 || abs < 1e-3) return String(Number(value.toExponential(digits - 1)));
  return String(Number(value.toPrecision(digits)));
}

// The threshold ε, printed the same everywhere it is shown (the slider, the simplified model,
// the plot titles, the comparison's cards, a report's plots): 3 significant digits.
// ε as the saved report prints it too (app/reports/render.py _number, 3 digits): plain
// decimals from 1e-4 (the slider's least) up, else Python's "%.3g" form (1e-05).
export function epsilon(value) {
  if (typeof value !== "number" || Number.isNaN(value)) return fmt(value);
  if (!Number.isFinite(value) || value === 0) return String(value === 0 ? 0 : value);
  const rounded = roundHalfEven(value, 3);
  // Python's %.3g writes a value rounded up to 1e-4 (from [9.995e-5, 1e-4)) plainly too
  if (Math.abs(rounded) >= 1e-4 && Math.abs(value) < 1e6) return String(rounded);
  const [mantissa, exponent] = rounded.toExponential().split("e");
  return `${mantissa}e${exponent[0] === "-" ? "-" : "+"}${exponent.replace(/^[+-]/, "").padStart(2, "0")}`;
}

// ``value`` to ``digits`` significant digits as Python rounds it: the exact binary value
// correctly rounded, an exact tie to even (0.3125 → 0.312; toPrecision gives 0.313).
function roundHalfEven(value, digits) {
  const rounded = Number(value.toPrecision(digits));
  const exact = Math.abs(value).toPrecision(100); // every digit of the double, exactly
  const figures = exact.replace(/e.*$/, "").replace(".", "").replace(/^0+/, "");
  if (!/^5(0*)$/.test(figures.slice(digits))) return rounded;
  if (Number(figures[digits - 1]) % 2 === 1) return rounded; // odd: up, as toPrecision
  const power = Math.floor(Math.log10(Math.abs(value))) - digits + 1; // even: cut
  return Number((Math.trunc(value / 10 ** power) * 10 ** power).toPrecision(digits));
}

// A share as a percentage, to the same significant digits: 0.1234 → "12.3 %", 0.95 → "95 %",
// 0.00004 → "0.004 %", below 10⁻³ % as fmt writes powers of ten; no value is a dash.
export function pct(value, digits = precision) {
  if (value === null || value === undefined || Number.isNaN(value)) return "–";
  if (typeof value !== "number") return String(value);
  const percent = 100 * value;
  if (percent === 0) return "0 %";
  const abs = Math.abs(percent);
  const text = abs < 1e-3 ? fmt(percent, digits) : `${percent < 0 ? MINUS : ""}${String(Number(abs.toPrecision(digits)))}`;
  return `${text} %`;
}

// A number that is exactly a float32 (a packed series' value, api.js unpackSeries) as the
// shortest decimal that reads back to that float32 — the number the list form of the answer
// writes (orjson) and JSON.parse gives; any other value as it is. (p digits round-trip ⇒
// p + 1 do: a binary search; a tie rounded to even, as Ryu does.) For what leaves the page:
// the CSV downloads, a saved report.
export function shortestFloat32(value) {
  if (typeof value !== "number" || value === 0 || !Number.isFinite(value) || Math.fround(value) !== value) return value;
  let low = 1;
  let high = 9; // 9 significant digits always read back to the same float32
  while (low < high) {
    const mid = (low + high) >> 1;
    if (Math.fround(Number(value.toPrecision(mid))) === value) high = mid;
    else low = mid + 1;
  }
  const digits = Math.abs(value).toExponential(99); // its exact digits (a float32 has few)
  if (digits[low + 1] === "5" && /^0*$/.test(digits.slice(low + 2, digits.indexOf("e")))) {
    // a tie: toPrecision rounds it away from zero, the list form (orjson's Ryu) to even
    const kept = digits.slice(0, low + 1).replace(".", "");
    if (Number(kept.at(-1)) % 2 === 0) {
      const even = Number(`${value < 0 ? "-" : ""}${kept[0]}.${kept.slice(1)}e${digits.slice(digits.indexOf("e") + 1)}`);
      if (Math.fround(even) === value) return even;
    }
  }
  return Number(value.toPrecision(low));
}

// A CSV field: a number as the list form writes it (shortestFloat32), anything else as text.
export const csvNumber = (value) => String(shortestFloat32(value));

// A float32 value (a packed series') in 9 significant digits, which read back to the same
// float32: half the JSON of its exact value, at a toPrecision each (shortestFloat32 costs
// several). Any other value as it is. For what the page sends on (the 3D view's series).
export function float32Digits(value) {
  if (typeof value !== "number" || value === 0 || !Number.isFinite(value) || Math.fround(value) !== value) return value;
  return Number(value.toPrecision(9));
}

// A term's label as the analysis writes it ("D122 qd2^2", "Ja2 qdd2", "Fc2 sign(qd2)") in the
// Glossary's symbols, for the screen: "D₁₂₂ q̇₂²", "Jₐ,₂ q̈₂", "f₂ sign(q̇₂)". The API's label
// stays the key (CSV, comparisons).
const SUB_DIGITS = "₀₁₂₃₄₅₆₇₈₉";
const subscript = (digits) => digits.replace(/\d/g, (d) => SUB_DIGITS[d]);

export function termLabel(label) {
  return String(label ?? "")
    .replace(/\bqdd(\d+)/g, (_, j) => `q\u0308${subscript(j)}`)
    .replace(/\bqd(\d+)\^2/g, (_, j) => `q\u0307${subscript(j)}²`)
    .replace(/\bqd(\d+)/g, (_, j) => `q\u0307${subscript(j)}`)
    .replace(/\bD(\d+)\b/g, (_, ij) => `D${subscript(ij)}`)
    .replace(/\bJa(\d+)\b/g, (_, j) => `Jₐ,${subscript(j)}`)
    .replace(/\bBv(\d+)\b/g, (_, j) => `b${subscript(j)}`)
    .replace(/\bFc(\d+)\b/g, (_, j) => `f${subscript(j)}`);
}
