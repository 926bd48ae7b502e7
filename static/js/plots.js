// The significance plots' traces, titles and layouts, shared by the page (analysis.js) and the
// saved report (report-plots.js, inlined by app/reports/render.py): the same titles, the
// vocabulary's colours (GET /api/vocabulary), units, dashed dropped kinds and F vs F̂ overlays
// in both. Pure builders of plotly objects: no DOM but the page's colours (CSS variables, with
// the light theme's values where there are none, as in the report). Imports only format.js (the
// report's inlining joins the modules and drops their import lines).

import { csvNumber, epsilon, fmt, pct } from "./format.js";

// The plots follow the page's colours (dark mode included): transparent paper, the page's ink.
export function theme() {
  const css = getComputedStyle(document.documentElement);
  const fg = css.getPropertyValue("--fg").trim() || "#1d232b";
  const line = css.getPropertyValue("--line").trim() || "#d7dbe0";
  // powers of ten as fmt writes them (2 × 10⁻⁴), not plotly's SI prefixes ("200μ"); U+2212 minus
  const axis = { gridcolor: line, zerolinecolor: line, exponentformat: "power", separatethousands: false };
  return { paper_bgcolor: "rgba(0,0,0,0)", plot_bgcolor: "rgba(0,0,0,0)", font: { color: fg }, xaxis: { ...axis }, yaxis: { ...axis } };
}

export function themed(layout) {
  const t = theme();
  return { ...t, ...layout, xaxis: { ...t.xaxis, ...layout.xaxis }, yaxis: { ...t.yaxis, ...layout.yaxis } };
}

// the ink of F_i and F̂_i: the page's --fg; in the report (no CSS variables) the light theme's
export const inkColour = () => getComputedStyle(document.documentElement).getPropertyValue("--fg").trim() || "#1d232b";

// jointTypes: "RRPRRR" (the unit of each F_i: N for prismatic joints, N·m for revolute ones).
export const unitOf = (jointTypes, joint) => (jointTypes?.[joint - 1] === "P" ? "N" : "N·m");

// ---------------------------------------------------------------- slide-ready images

// The figure as a slide wants it, whatever the page's theme: white paper, dark ink, the grid
// light (a dark-mode plot's light text would vanish on a white slide).
export function slideFigure(gd) {
  const layout = JSON.parse(JSON.stringify(gd.layout || {}));
  const ink = "#1d232b";
  const grid = "#d7dbe0";
  Object.assign(layout, { paper_bgcolor: "#ffffff", plot_bgcolor: "#ffffff", font: { ...(layout.font || {}), color: ink } });
  for (const key of Object.keys(layout).filter((k) => /^[xy]axis\d*$/.test(k))) {
    layout[key] = { ...layout[key], gridcolor: grid, zerolinecolor: grid, linecolor: grid };
  }
  const full = gd._fullLayout || {};
  layout.width = full.width || gd.clientWidth || 700;
  layout.height = full.height || gd.clientHeight || 400;
  return { data: gd.data || [], layout };
}

// A file name from the plot's id ("plot-F2" → "termscope-F2").
export const imageName = (gd) => `termscope-${String(gd.id || "plot").replace(/^plot-/, "") || "plot"}`;

// Download the plot as "svg" or "png" (twice the pixels on screen, for a projector).
export async function downloadPlot(gd, format) {
  const Plotly = window.Plotly;
  const figure = slideFigure(gd);
  const url = await Plotly.toImage(figure, { format, width: figure.layout.width, height: figure.layout.height, scale: format === "png" ? 2 : 1 });
  const a = document.createElement("a");
  a.href = url;
  a.download = `${imageName(gd)}.${format}`;
  document.body.append(a);
  a.click();
  a.remove();
}

// the modebar's two buttons (plotly's own camera button is replaced by them)
const ICON = (letters) => ({ width: 1000, height: 1000, path: {
  svg: "M100 150h800v700H100zM180 230v540h640V230zM260 650l140-220 110 150 80-100 150 170z",
  png: "M100 150h800v700H100zM180 230v540h640V230zM330 330a70 70 0 1 1 0.1 0zM260 690l160-200 120 130 90-90 110 160z",
}[letters] });

export const PLOT_CONFIG = {
  displaylogo: false, responsive: true, modeBarButtonsToRemove: ["select2d", "lasso2d", "toImage"],
  modeBarButtonsToAdd: [
    { name: "download-svg", title: "download the plot as SVG (for a slide)", icon: ICON("svg"), click: (gd) => downloadPlot(gd, "svg") },
    { name: "download-png", title: "download the plot as PNG (2× the screen's pixels)", icon: ICON("png"), click: (gd) => downloadPlot(gd, "png") },
  ],
};

// Which terms of each F_i the simplified model at ε keeps: the server's criterion (kept_terms:
// of_peak_F ≥ ε), so a new ε restyles the plots from the report already here, with no request.
export function keptAt(force, eps) {
  const kinds = {};
  let droppedPeak = 0;
  let kept = 0;
  for (const term of force.terms || []) {
    const k = (kinds[term.kind] ||= { kept: 0, dropped: 0 });
    if (term.of_peak_F >= eps) { k.kept += 1; kept += 1; } else { k.dropped += 1; droppedPeak += term.peak; }
  }
  // Σ dropped peaks bounds |F − F̂| at every t (triangle inequality): a figure known without a request
  return { kinds, kept, total: (force.terms || []).length, bound: force.peak > 0 ? droppedPeak / force.peak : 0 };
}

// The server's F̂_i, when the report in hand is for this very ε.
export const servedHat = (report, eps, joint) => (report.threshold === eps ? report.simplified?.F?.[joint - 1] : null) || null;

// The traces of one joint at ε. F̂_i is the server's (simplified.F) at the report's own ε; at
// another ε, until its report arrives, it is drawn only where the per-kind series give it exactly
// (every kind kept whole or dropped whole).
export function forceTraces(force, t, kinds, eps, ink, unit, served) {
  const at = keptAt(force, eps);
  const traces = [{ x: t, y: force.F, name: `F${force.joint} exact`, meta: unit, line: { color: ink, width: 2.5 } }];
  let exact = true;
  let hat = force.F.map(() => 0);
  for (const kind of kinds || []) {
    const y = force.by_kind?.[kind.id];
    const k = at.kinds[kind.id] || { kept: 0, dropped: 0 };
    if (!y || (k.kept + k.dropped === 0 && !y.some((v) => v !== 0))) continue; // none at this joint (no drive)
    const gone = k.kept === 0 && k.dropped > 0; // every term of the kind dropped at ε
    if (k.kept > 0 && k.dropped > 0) exact = false;
    if (!gone) hat = hat.map((v, i) => v + y[i]);
    traces.push({ x: t, y, name: gone ? `${kind.label} (dropped)` : kind.label, meta: unit, opacity: gone ? 0.35 : 1,
      line: { color: kind.colour, width: 1.5, dash: gone ? "dash" : "solid" } });
  }
  if (served) { hat = served; exact = true; }
  if (exact) {
    traces.push({ x: t, y: hat, name: `F̂${force.joint} simplified`, meta: unit, line: { color: ink, width: 1.5, dash: "dot" } });
    traces.push({ x: t, y: force.F.map((v, i) => Math.abs(v - hat[i])), name: `|F${force.joint} − F̂${force.joint}|`, meta: unit,
      yaxis: "y2", line: { color: "#8a8f96", width: 1 }, fill: "tozeroy", fillcolor: "rgba(138,143,150,0.1)" }); // grey: no kind's colour
  }
  return { traces, at, exact };
}

export function forceTitle(force, at, exact, eps, report) {
  const measured = report.threshold === eps ? report.simplified?.accuracy?.motion?.[`F${force.joint}`] : null;
  const error = measured ? `max error ${pct(measured.max)}` : `error ≤ ${pct(at.bound)}`;
  const hat = exact ? "" : " (no F̂: a kind partly kept)";
  return `F${force.joint} vs F̂ at ε = ${epsilon(eps)}: ${at.kept} of ${at.total} terms kept, ${error}${hat}`;
}

export function forceLayout(force, unit, title) {
  return themed({
    title: { text: title, font: { size: 12 } },
    margin: { l: 55, r: 62, t: 30, b: 30 }, height: 250, showlegend: force.joint === 1,
    legend: { orientation: "h", y: -0.25, font: { size: 10 } },
    xaxis: { title: { text: "t (s)", standoff: 2 } }, yaxis: { title: { text: `F${force.joint} (${unit})` } },
    // ticks of its own from 0 (plotly 4 puts an overlaying axis's ticks on the other's grid
    // lines by default, tickmode "sync": 0.0038, 0.043, … with no 0, and 0.087 … 0.93 for an
    // error that is 0 throughout)
    yaxis2: { title: { text: `|F − F̂| (${unit})` }, overlaying: "y", side: "right", showgrid: false, rangemode: "tozero",
      tickmode: "auto", nticks: 5, tickformat: ".2~g", exponentformat: "power", automargin: true }, // short ticks: clear of the axis title
  });
}

// One joint's plot at ε, as plotly draws it: {traces, layout, at, exact}.
export function forcePlot(report, force, kinds, jointTypes, eps) {
  const unit = unitOf(jointTypes, force.joint);
  const served = servedHat(report, eps, force.joint);
  const { traces, at, exact } = forceTraces(force, report.t, kinds, eps, inkColour(), unit, served);
  return { traces, layout: forceLayout(force, unit, forceTitle(force, at, exact, eps, report)), at, exact, served };
}

// The plotted series as CSV: t and every trace as drawn, each header naming the series and unit.
export function plotCsv(div) {
  const data = div.data || [];
  const t = data[0]?.x || [];
  const quote = (s) => `"${String(s).replaceAll('"', '""')}"`;
  const header = ["t (s)", ...data.map((d) => `${d.name} (${d.meta || ""})`)].map(quote).join(",");
  const rows = t.map((x, i) => [x, ...data.map((d) => d.y[i])].map(csvNumber).join(","));
  return [header, ...rows].join("\n") + "\n";
}

// ---------------------------------------------------------------- shares against speed

export const SPEED_HINT = "Share of a kind: Σ over joints of its RMS contribution / Σ over joints and kinds (joints weighted by their load, " +
  "N·m and N added as they are). Under time scaling q̇ ∝ s, q̈ ∝ s²: velocity and inertia terms both grow as s², " +
  "so velocity/inertia stays flat and only gravity against the rest changes (velocity/gravity ∝ s²) — the paper's §5. " +
  "Per-joint RMS values: the API's joints[].rms (docs/significance.md).";

// The sweep's two plots: {shares: {traces, layout}, ratios: {traces, layout}}.
// The speed axis: log, ticked at the factors that were run (×0.25 … ×4), not plotly's 2 … 9 minor ticks.
const speedAxis = (speeds) => ({ title: { text: "speed factor (time scaled)" }, type: "log",
  tickmode: "array", tickvals: speeds, ticktext: speeds.map((s) => `×${s}`), minor: { showgrid: false } });

export function speedPlots(sweep, kinds) {
  // a kind zero at every speed (a drive the arm has not) is not drawn
  const traces = (kinds || []).filter((kind) => sweep.kinds?.[kind.id]?.some((v) => v !== 0)).map((kind) => ({
    x: sweep.speeds, y: sweep.kinds[kind.id], name: kind.label, mode: "lines+markers", line: { color: kind.colour },
  }));
  const shares = { traces, layout: themed({
    title: { text: "share of each kind against speed factor (joints weighted by load)", font: { size: 13 } },
    margin: { l: 50, r: 10, t: 30, b: 40 }, height: 280,
    xaxis: speedAxis(sweep.speeds), yaxis: { title: { text: "share" }, tickformat: ".0%" },
  }) };
  const names = { velocity_to_gravity: "velocity / gravity", velocity_to_inertia: "velocity / inertia" };
  const ratioTraces = Object.entries(names).filter(([id]) => sweep.ratios?.[id]).map(([id, name]) => ({
    x: sweep.speeds, y: sweep.ratios[id], name, mode: "lines+markers", line: { dash: id === "velocity_to_inertia" ? "dot" : "solid" },
  }));
  const ratios = { traces: ratioTraces, layout: themed({
    title: { text: "centripetal + Coriolis against gravity and against inertia (RMS, summed over joints)", font: { size: 13 } },
    margin: { l: 50, r: 10, t: 30, b: 40 }, height: 240,
    xaxis: speedAxis(sweep.speeds), yaxis: { title: { text: "ratio" }, type: "log" },
  }) };
  return { shares, ratios };
}
