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

export function pct(value) {
  if (value === null || value === undefined) return "–";
  return `${(100 * value).toFixed(value < 0.01 ? 2 : 1)} %`;
}

// The shortest decimal that reads back to the float32 `value` (a number that is exactly a
// float32: a packed series' value, api.js unpackSeries), as the list form of the answer writes
// it (orjson); any other number as String() writes it. For the CSV downloads, so that they read
// as before the page asked for packed series. (p digits round-trip ⇒ p + 1 do: a binary search.)
export function csvNumber(value) {
  if (typeof value !== "number" || value === 0 || !Number.isFinite(value) || Math.fround(value) !== value) return String(value);
  let low = 1;
  let high = 9; // 9 significant digits always read back to the same float32
  while (low < high) {
    const mid = (low + high) >> 1;
    if (Math.fround(Number(value.toPrecision(mid))) === value) high = mid;
    else low = mid + 1;
  }
  return String(Number(value.toPrecision(low)));
}
