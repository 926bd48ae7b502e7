// The Control plots' traces and layouts, shared by the page (controllers/control.js, the Paper
// tab's step 6) and the saved report (report-plots.js, inlined by app/reports/render.py): the
// trade-off (the worst joint's max tracking error against the controller model's operations,
// one point per model of a sweep of ε) and one model's tracking error per joint over time.
// Pure builders of plotly objects; imports only format.js (the report's inlining joins the
// modules and drops their import lines).

import { epsilon, fmt } from "./format.js";

// A model's operations as the trade-off counts them: multiplications + additions (trig apart).
export const operations = (row) => (row.mul ?? 0) + (row.add ?? 0);

// The model's name in words: "exact" or "ε = 0.01".
export const modelName = (row) => (row.threshold === null || row.threshold === undefined ? "exact" : `ε = ${epsilon(row.threshold)}`);

const INK = "#1d232b";
const ACCENT = "#2563eb";
const WARN = "#c2410c";

// The trade-off: x = operations, y = max |q_d − q| of the worst joint (log). A diverged model
// (max null) is drawn at the top of the axis as ×; a model whose loop lost a joint's feedback
// (no_feedback > 0) as an open marker. `chosen`: the index of the highlighted row.
export function tradeoffPlot(rows, chosen = null, { title = "what simplification costs the controller" } = {}) {
  const finite = rows.map((r) => r.max).filter((v) => typeof v === "number" && v > 0);
  const top = finite.length ? Math.max(...finite) * 10 : 1;
  const bottom = finite.length ? Math.min(...finite) / 10 : 1e-12;
  const point = (r) => (typeof r.max === "number" ? Math.max(r.max, bottom) : top);
  const text = rows.map((r) => `${modelName(r)}: ${r.mul} mul + ${r.add} add${r.trig !== undefined ? ` + ${r.trig} trig` : ""}<br>`
    + (typeof r.max === "number" ? `max error ${fmt(r.max, 3)}, RMS ${fmt(r.rms, 3)}` : "diverged")
    + (r.no_feedback ? `<br>${r.no_feedback} joint(s) without feedback at the start` : "")
    + (r.clipped ? `<br>torque clipped ${r.clipped} times` : ""));
  const simplified = rows.map((r, i) => i).filter((i) => rows[i].threshold !== null && rows[i].threshold !== undefined);
  const exact = rows.map((r, i) => i).filter((i) => !simplified.includes(i));
  const symbol = (r) => (typeof r.max !== "number" ? "x" : r.no_feedback ? "circle-open" : "circle");
  const traces = [
    { type: "scatter", mode: "lines+markers+text", name: "simplified at ε",
      x: simplified.map((i) => operations(rows[i])), y: simplified.map((i) => point(rows[i])),
      text: simplified.map((i) => epsilon(rows[i].threshold)), textposition: "top center",
      hovertext: simplified.map((i) => text[i]), hoverinfo: "text", customdata: simplified,
      marker: { size: simplified.map((i) => (i === chosen ? 14 : 9)), symbol: simplified.map((i) => symbol(rows[i])),
        color: simplified.map((i) => (rows[i].no_feedback || typeof rows[i].max !== "number" ? WARN : ACCENT)) },
      line: { color: ACCENT, width: 1 } },
    { type: "scatter", mode: "markers+text", name: "exact", x: exact.map((i) => operations(rows[i])),
      y: exact.map((i) => point(rows[i])), text: exact.map(() => "exact"), textposition: "top center",
      hovertext: exact.map((i) => text[i]), hoverinfo: "text", customdata: exact,
      marker: { size: exact.map((i) => (i === chosen ? 16 : 11)), symbol: "diamond", color: INK } },
  ];
  const layout = {
    title: { text: title, font: { size: 14 } },
    xaxis: { title: { text: "controller model's operations (mul + add, log)" }, type: "log" },
    yaxis: { title: { text: "max tracking error, worst joint (rad or m)" }, type: "log", exponentformat: "power" },
    margin: { l: 70, r: 20, t: 40, b: 50 }, height: 340, showlegend: true,
    legend: { orientation: "h", y: -0.25 },
  };
  return { traces, layout };
}

// One model's tracking error q_d − q per joint over time (rad; m for prismatic joints).
export function errorPlot(t, error, { jointTypes = "", name = "" } = {}) {
  const n = error[0]?.length || 0;
  const traces = Array.from({ length: n }, (_, j) => ({
    type: "scatter", mode: "lines", name: `joint ${j + 1}${jointTypes[j] === "P" ? " (m)" : ""}`,
    x: t, y: error.map((row) => row[j]),
  }));
  const layout = {
    title: { text: `tracking error q_d − q per joint${name ? `: ${name}` : ""}`, font: { size: 14 } },
    xaxis: { title: { text: "t (s)" } },
    yaxis: { title: { text: "error (rad; m for prismatic joints)" }, exponentformat: "power" },
    margin: { l: 70, r: 20, t: 40, b: 50 }, height: 300,
  };
  return { traces, layout };
}
