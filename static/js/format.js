// Numbers as the page and the report print them (no imports: the report inlines this module,
// app/reports/render.py).

export function fmt(value, digits = 4) {
  if (value === null || value === undefined || Number.isNaN(value)) return "–";
  if (typeof value !== "number") return String(value);
  if (value === 0) return "0";
  const abs = Math.abs(value);
  if (abs >= 1e4 || abs < 1e-3) return value.toExponential(digits - 1);
  return String(Number(value.toPrecision(digits)));
}

// The threshold ε, printed the same everywhere it is shown (the slider, the simplified model,
// the plot titles, the comparison's cards, a report's plots): 3 significant digits.
// ε as the saved report prints it too (app/reports/render.py _number, 3 digits): plain
// decimals from 1e-4 (the slider's least) up, else Python's "%.3g" form (1e-05).
export function epsilon(value) {
  if (typeof value !== "number" || !Number.isFinite(value) || value === 0) return fmt(value);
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

export function pct(value) {
  if (value === null || value === undefined) return "–";
  return `${(100 * value).toFixed(value < 0.01 ? 2 : 1)} %`;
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
