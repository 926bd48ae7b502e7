// The workspace box in the page (docs/motions.md, "Workspace sampling"): the paper's analysis
// "without making any assumption on the motion" (§4) — N samples with q uniform within the
// joint limits, |q̇_i| ≤ v_i, |q̈_i| ≤ a_i — sent to POST /api/significance in place of a
// motion. The editor shows revolute bounds in °/s and °/s² (as the arm editor shows degrees)
// and keeps them in rad/s, rad/s² (what the API takes); prismatic joints in m/s, m/s².
// A workspace has no time axis: its plots are per-sample distributions (box plots), not time
// series, and its CSV is one row per sample.

import { forceTraces, forgetPlots, keptAt, plotlyReady, restSoon, showFigure, watchPlot } from "./analysis.js";
import { PLOT_CONFIG } from "./plots.js";
import { DEG, clear, el, epsilon, fmt, pct } from "./util.js";
import { csvNumber, plain } from "./format.js";

export const DEFAULT_WORKSPACE = { samples: 500, seed: 0, velocity: null, acceleration: null, joints: null };
export const SAMPLE_LIMIT = 5000; // the page's cap on N (the API's is larger; the plots draw every sample)
const MAX_BOUND = 1e6; // the API's largest bound on |q̇|, |q̈| (MAX_RATE, app/analysis/motion/spec.py)

const typesOf = (arm) => (arm?.joints || []).map((j) => j.type).join("");
const revolute = (joint) => joint?.type !== "P";

// The per-joint bounds (SI) the box has for `arm`: the ones edited for an arm of the same joint
// types, else the API's defaults (1 rad/s or m/s, 1 rad/s² or m/s²).
export function boxBounds(arm, ws) {
  const n = arm?.joints?.length || 0;
  const fits = ws?.joints === typesOf(arm);
  const pick = (values) => (fits && Array.isArray(values) && values.length === n ? [...values] : Array(n).fill(1));
  return { velocity: pick(ws?.velocity), acceleration: pick(ws?.acceleration) };
}

// The workspace spec the API takes (docs/motions.md): per-joint bounds in SI units.
export function workspaceSpec(arm, ws) {
  const { velocity, acceleration } = boxBounds(arm, ws);
  return { samples: ws?.samples ?? DEFAULT_WORKSPACE.samples, seed: ws?.seed ?? 0, velocity, acceleration };
}

// The unit a joint's bound is shown in: order 1 is a velocity, 2 an acceleration.
export function boundUnit(joint, order) {
  const power = order === 2 ? "²" : "";
  return revolute(joint) ? `°/s${power}` : `m/s${power}`;
}

const shown = (joint, value) => (revolute(joint) ? value * DEG : value);
const stored = (joint, value) => (revolute(joint) ? value / DEG : value);

function span(numbers) {
  const parts = [];
  for (const n of numbers) {
    const last = parts.at(-1);
    if (last && n === last[1] + 1) last[1] = n;
    else parts.push([n, n]);
  }
  return parts.map(([a, b]) => (a === b ? `${a}` : b === a + 1 ? `${a}, ${b}` : `${a}–${b}`)).join(", ");
}

// "57.3 °/s" when every joint has the same bound, else "57.3 °/s (joints 1, 2, 4–6), 1 m/s (joint 3)".
function boundWords(arm, values, order) {
  const groups = new Map();
  arm.joints.forEach((joint, i) => {
    const text = `${fmt(shown(joint, values[i]), 4)} ${boundUnit(joint, order)}`;
    if (!groups.has(text)) groups.set(text, []);
    groups.get(text).push(i + 1);
  });
  if (groups.size === 1) return [...groups.keys()][0];
  return [...groups].map(([text, joints]) => `${text} (joint${joints.length > 1 ? "s" : ""} ${span(joints)})`).join(", ");
}

// The box's conditions in words, as every workspace result is labelled.
export function boxWords(arm, spec) {
  if (!arm || !spec) return "";
  return `q within the joint limits, |q̇| ≤ ${boundWords(arm, spec.velocity, 1)}, |q̈| ≤ ${boundWords(arm, spec.acceleration, 2)}, `
    + `${spec.samples} samples (seed ${spec.seed})`;
}

function limitText(joint) {
  if (!Array.isArray(joint.limits)) return revolute(joint) ? "±180° (no limits)" : "−0.5 … 0.5 m (no limits)";
  const [lo, hi] = joint.limits.map(Number);
  return revolute(joint) ? `${fmt(lo * DEG, 4)}° … ${fmt(hi * DEG, 4)}°` : `${fmt(lo, 4)} … ${fmt(hi, 4)} m`;
}

// A number field that commits a valid value (> 0, or ≥ `min`) and says beside itself why not.
function numberField(attrs, value, check, commit) {
  const note = el("span", { class: "field-error", id: `${attrs["data-ws"]}-error`, "aria-live": "polite" });
  const input = el("input", { type: "number", class: "num", step: "any", value, ...attrs,
    onchange: (e) => {
      const v = Number(e.target.value);
      const why = e.target.value.trim() === "" || !Number.isFinite(v) ? "a number, please" : check(v);
      e.target.classList.toggle("invalid", Boolean(why));
      note.textContent = why;
      if (why) e.target.setAttribute("aria-describedby", note.id);
      else { e.target.removeAttribute("aria-describedby"); commit(v); }
    } });
  return [input, note];
}

// The box editor: per joint its limits (read only: the arm editor's) and the two bounds, then
// N and the seed. `commit(ws)` with the new box (bounds in SI, tagged with the joint types).
export function renderBoxEditor(root, arm, ws, commit) {
  const focused = root.contains(document.activeElement) ? document.activeElement.dataset.ws : null;
  clear(root);
  if (!arm) return;
  const joints = typesOf(arm);
  const spec = workspaceSpec(arm, ws);
  const update = (patch) => commit({ ...DEFAULT_WORKSPACE, ...ws, velocity: spec.velocity, acceleration: spec.acceleration, joints, ...patch });
  const bound = (key, order, i) => {
    const joint = arm.joints[i];
    const unit = boundUnit(joint, order);
    // the API's range, 0 … 1e6 rad/s (m/s), in the unit shown; 0 holds the joint's rate at zero
    const check = (v) => (v < 0 ? "must be ≥ 0" : stored(joint, v) > MAX_BOUND ? `at most ${fmt(shown(joint, MAX_BOUND), 3)} ${unit}` : "");
    return el("td", {}, numberField({ "data-ws": `${key}-${i + 1}`, min: 0,
      "aria-label": `joint ${i + 1}: |${order === 1 ? "q̇" : "q̈"}| bound (${unit})` },
    plain(shown(joint, spec[key][i]), 4), check, (v) => {
      const values = [...spec[key]];
      values[i] = stored(joint, v);
      update({ [key]: values });
    }), ` ${unit}`);
  };
  const rows = arm.joints.map((joint, i) => el("tr", {},
    el("th", { scope: "row" }, `${i + 1} (${joint.type})`),
    el("td", { class: "limits" }, limitText(joint)), bound("velocity", 1, i), bound("acceleration", 2, i)));
  const whole = (v) => (Number.isInteger(v) && v >= 1 && v <= SAMPLE_LIMIT ? "" : `a whole number 1…${SAMPLE_LIMIT}`);
  root.append(el("div", { class: "box-layout" },
    el("table", { class: "data box-editor", id: "box-editor", "aria-describedby": "box-about" },
      el("caption", {}, "the workspace box"),
      el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "joint"), el("th", { scope: "col" }, "q within"),
        el("th", { scope: "col" }, "|q̇| ≤"), el("th", { scope: "col" }, "|q̈| ≤"))),
      el("tbody", {}, rows)),
    el("div", { class: "box-side" },
      el("p", { class: "hint", id: "box-about" }, "Every sample has q uniform within the joint limits (the arm editor's) and each q̇_i, q̈_i "
        + "uniform within ± its bound, all independent: the paper's analysis “without making any assumption on the motion” (§4). "
        + "The simplified model's worst error is searched over the same box."),
      el("div", { class: "row wrap" },
        el("label", {}, "samples N ", ...numberField({ "data-ws": "samples", min: 1, max: SAMPLE_LIMIT, step: 1 },
          spec.samples, whole, (v) => update({ samples: v }))),
        el("label", { title: "the random generator's seed: the same seed draws the same samples" }, "seed ",
          ...numberField({ "data-ws": "seed", min: 0, step: 1 }, spec.seed,
            (v) => (Number.isInteger(v) && v >= 0 ? "" : "a whole number ≥ 0"), (v) => update({ seed: v })))),
      el("button", { type: "button", id: "box-defaults", title: "1 rad/s (57.3 °/s) and 1 rad/s² for every joint, 500 samples, seed 0 (the CLI's --workspace)",
        onclick: () => commit({ ...DEFAULT_WORKSPACE }) }, "reset to the defaults (1 rad/s, 1 rad/s², 500 samples)"))));
  // an edit redraws the editor: the keyboard stays where it was
  if (focused) root.querySelector(`[data-ws="${focused}"]`)?.focus();
}

// ---------------------------------------------------------------- per-sample plots

const ink = () => getComputedStyle(document.documentElement).getPropertyValue("--fg").trim() || "#111";

function theme() {
  const css = getComputedStyle(document.documentElement);
  const fg = css.getPropertyValue("--fg").trim() || "#1d232b";
  const line = css.getPropertyValue("--line").trim() || "#d7dbe0";
  return { fg, line };
}

// The box plots of one joint: each series of the time plots (forceTraces: exact F_i, each kind —
// dropped ones faded —, F̂_i and |F_i − F̂_i|) as its distribution over the samples.
function boxTraces(force, report, kinds, eps) {
  const served = report.threshold === eps ? report.simplified?.F?.[force.joint - 1] || null : null;
  const { traces, at, exact } = forceTraces(force, report.t, kinds, eps, ink(), force.unit, served);
  return {
    at, exact,
    traces: traces.map((tr) => ({
      type: "box", y: tr.y, name: tr.name, meta: tr.meta, yaxis: tr.yaxis, opacity: tr.opacity,
      boxpoints: false, boxmean: true, hoverinfo: "y+name",
      marker: { color: tr.line.color }, line: { color: tr.line.color, width: 1.2 },
      fillcolor: tr.line.dash === "dash" ? "rgba(0,0,0,0)" : undefined,
    })),
  };
}

function boxTitle(force, report, at, exact, eps) {
  const measured = report.threshold === eps ? report.simplified?.accuracy?.motion?.[`F${force.joint}`] : null;
  const error = measured ? `max error ${pct(measured.max)}` : `error ≤ ${pct(at.bound)}`;
  return `F${force.joint} at ε = ${epsilon(eps)}: ${at.kept} of ${at.total} terms kept, ${error}${exact ? "" : " (no F̂: a kind partly kept)"}`
    + `<br><span style="font-size:10px">distribution over the ${report.t.length} samples of the box</span>`;
}

function boxLayout(force, title) {
  const { fg, line } = theme();
  const unit = force.unit || "N·m";
  return {
    paper_bgcolor: "rgba(0,0,0,0)", plot_bgcolor: "rgba(0,0,0,0)", font: { color: fg },
    title: { text: title, font: { size: 12 } }, height: 270, showlegend: false,
    margin: { l: 55, r: 55, t: 42, b: 70 },
    xaxis: { tickangle: -25, tickfont: { size: 10 }, gridcolor: line, automargin: true },
    yaxis: { title: { text: `F${force.joint} (${unit})` }, gridcolor: line, zerolinecolor: line, exponentformat: "power" },
    // its own ticks from 0, not the left axis's grid lines (plotly 4's "sync"): as plots.js
    yaxis2: { title: { text: `|F − F̂| (${unit})` }, overlaying: "y", side: "right", showgrid: false, rangemode: "tozero",
      tickmode: "auto", nticks: 5, tickformat: ".2~g", exponentformat: "power" }, // powers of ten, not plotly's "500μ"
  };
}

// The plotted series as CSV, one row per sample: the sample's q, then every series as drawn,
// each header naming the series and its unit.
export function sampleCsv(div, report) {
  const data = div.data || [];
  const quote = (s) => `"${String(s).replaceAll('"', '""')}"`;
  const n = report.q?.[0]?.length || 0;
  const units = (report.forces || []).map((f) => (f.unit === "N" ? "m" : "rad"));
  const header = ["sample", ...Array.from({ length: n }, (_, i) => `q${i + 1} (${units[i] || ""})`),
    ...data.map((d) => `${d.name} (${d.meta || ""})`)].map(quote).join(",");
  const rows = report.t.map((s, i) => [s, ...(report.q?.[i] || []), ...data.map((d) => d.y[i])].map(csvNumber).join(","));
  return [header, ...rows].join("\n") + "\n";
}

function download(name, text) {
  const url = URL.createObjectURL(new Blob([text], { type: "text/csv" }));
  const a = el("a", { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// Every joint's distributions over the box samples at ε (the same ids as the time plots:
// #plot-F<j>, #csv-F<j>), under a line stating the box.
export function renderSamplePlots(root, report, kinds, eps) {
  forgetPlots();
  clear(root);
  if (!report) return;
  if (!plotlyReady()) {
    root.append(el("p", { class: "error" }, "plotly.min.js is not served at /vendor/plotly.min.js: plots unavailable."));
    return;
  }
  root.append(el("p", { class: "hint", id: "sample-plots-hint" },
    "A workspace box has no time axis: each box shows one series' distribution over the samples "
    + "(median, quartiles, whiskers to the extremes within 1.5 IQR, dashed line the mean). CSV: one row per sample, with its q."));
  for (const force of report.forces) {
    const div = el("div", { class: "plot", id: `plot-F${force.joint}`, "data-joint": force.joint, "data-over": "workspace" });
    const csv = el("button", { type: "button", class: "csv", id: `csv-F${force.joint}`, title: "every sample's q and every series of this plot as CSV",
      onclick: () => download(`F${force.joint}-workspace.csv`, sampleCsv(div, report)) }, "CSV");
    root.append(el("div", { class: "plotbox" }, div, csv));
    const { traces, at, exact } = boxTraces(force, report, kinds, eps);
    div.dataset.drawn = JSON.stringify([at.kinds, Boolean(report.threshold === eps)]);
    window.Plotly.newPlot(div, traces, boxLayout(force, boxTitle(force, report, at, exact, eps)),
      PLOT_CONFIG);
    watchPlot(div);
  }
}

// A new ε on the distributions drawn: restyled from the report in hand, no request; those out
// of view are drawn when they come near it or the slider rests (analysis.js showFigure).
export function updateSamplePlots(root, report, kinds, eps) {
  if (!report || !plotlyReady()) return;
  for (const force of report.forces) {
    const div = root.querySelector(`#plot-F${force.joint}`);
    if (!div) continue;
    const { traces, at, exact } = boxTraces(force, report, kinds, eps);
    const title = boxTitle(force, report, at, exact, eps);
    const key = JSON.stringify([at.kinds, Boolean(report.threshold === eps)]);
    const sameTerms = div.dataset.drawn === key;
    div.dataset.drawn = key;
    showFigure(div, sameTerms ? null : traces, boxLayout(force, title));
  }
  restSoon();
}

// How many terms the model at ε keeps, over all joints (from the report in hand).
export function keptCount(report, eps) {
  let kept = 0;
  let total = 0;
  for (const force of report?.forces || []) {
    const at = keptAt(force, eps);
    kept += at.kept;
    total += at.total;
  }
  return { kept, total };
}
