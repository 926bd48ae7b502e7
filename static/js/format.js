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
