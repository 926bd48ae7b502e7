// Motion editor, significance ranking, plots of F_i by kind, shares against speed, the
// threshold slider (simplified model, accuracy, op counts) and the op-count tables.

import { motionOfType, poseNames } from "./motion.js";
import { FORMS, costlierThanExact, exactSimplifiedRows, opsExplainer, opsTable } from "./opcounts.js";
import { PLOT_CONFIG, SPEED_HINT, forcePlot, plotCsv, speedPlots } from "./plots.js";
import { DEG, clear, el, epsilon, fmt, pct } from "./util.js";
import { plain, termLabel } from "./format.js";

// the plots' traces, titles and layouts are plots.js's, shared with the saved report
export { forceTraces, keptAt, plotCsv } from "./plots.js";

// `kinds` below is the vocabulary's term_kinds [{id, label, formula, colour}], in report order.
const kindOf = (kinds, id) => kinds?.find((k) => k.id === id) || { id, label: id, colour: "#888" };

export function plotlyReady() {
  return typeof window.Plotly !== "undefined";
}

// ---------------------------------------------------------------- motion editor

// The menu shows what is sent: a name the arm does not have is listed (and marked) rather than
// the menu falling back to its first entry.
function poseOptions(arm, selected) {
  const names = poseNames(arm);
  const options = [...names, "custom"].map((p) => el("option", { value: p, selected: p === selected }, p));
  if (selected !== "custom" && !names.includes(selected)) {
    options.unshift(el("option", { value: selected, selected: true }, `${selected} (not a pose of this arm)`));
  }
  return options;
}

function poseText(arm, values) {
  return (values || []).map((v, i) => plain(arm.joints[i]?.type === "P" ? v : v * DEG, 5)).join(", "); // an input's text
}

function parsePose(arm, text) {
  const parts = String(text).split(",").map((s) => s.trim()).filter(Boolean).map(Number);
  return parts.map((v, i) => (arm.joints[i]?.type === "P" ? v : v / DEG));
}

export function renderMotionEditor(root, arm, motion, commit) {
  clear(root);
  if (!arm) return;
  const m = { ...motion };
  const update = (patch) => commit({ ...m, ...patch });
  const number = (key, label, attrs = {}) => el("label", {}, `${label} `, el("input", {
    type: "number", class: "num", value: m[key], "data-motion": key, step: "any", ...attrs,
    onchange: (e) => update({ [key]: Number(e.target.value) }),
  }));
  const poseField = (key, label) => {
    const isCustom = Array.isArray(m[key]);
    const select = el("select", { "data-motion": key, onchange: (e) => update({
      [key]: e.target.value === "custom" ? [...(arm.poses?.[poseNames(arm)[0]] || arm.joints.map(() => 0))] : e.target.value,
    }) }, poseOptions(arm, isCustom ? "custom" : m[key]));
    const custom = isCustom ? el("input", { class: "wide", value: poseText(arm, m[key]), title: "° for R joints, m for P joints",
      "data-motion": `${key}-values`, onchange: (e) => update({ [key]: parsePose(arm, e.target.value) }) }) : null;
    return el("label", {}, `${label} `, select, custom);
  };
  const type = el("select", { "data-motion": "type", onchange: (e) => {
    commit(motionOfType(arm, e.target.value, m));
  } }, el("option", { value: "quintic", selected: m.type === "quintic" }, "quintic (rest to rest)"),
  el("option", { value: "sinusoid", selected: m.type === "sinusoid" }, "sinusoid"),
  el("option", { value: "spline", selected: m.type === "spline" }, "spline through poses"));
  const fields = [el("label", {}, "type ", type)];
  if (m.type === "spline") {
    // via points by pose name, e.g. "home, reach, home" (the API names an unknown one)
    fields.push(el("label", { title: `poses of the arm: ${Object.keys(arm.poses || {}).join(", ")}` }, "via ",
      el("input", { class: "wide", value: (m.via || []).map((v) => (typeof v === "string" ? v : poseText(arm, v))).join(", "),
        "data-motion": "via", onchange: (e) => update({ via: e.target.value.split(",").map((v) => v.trim()).filter(Boolean) }) })));
  } else if (m.type === "sinusoid") {
    fields.push(poseField("centre", "centre"),
      el("label", { title: "radians for R, m for P (one value for all joints)" }, "amplitude ",
        el("input", { type: "number", class: "num", step: "any", value: m.amplitude, "data-motion": "amplitude",
          onchange: (e) => update({ amplitude: Number(e.target.value) }) })),
      number("frequency", "frequency (Hz)"));
  } else {
    fields.push(poseField("from", "from"), poseField("to", "to"));
  }
  fields.push(number("duration", "duration (s)", { min: 0.01 }), number("samples", "samples", { min: 2, max: 5000, step: 1 }),
    number("speed", "speed ×", { min: 0.01 }),
    el("label", { title: "a motion leaving the joint limits is an error unless allowed" }, el("input", {
      type: "checkbox", checked: m.on_limits === "warn", "data-motion": "on_limits",
      onchange: (e) => update({ on_limits: e.target.checked ? "warn" : undefined }),
    }), " allow leaving limits"));
  root.append(el("div", { class: "row wrap" }, fields));
}

export function motionSpec(motion) {
  const spec = { ...motion };
  for (const [k, v] of Object.entries(spec)) if (v === undefined || v === null || Number.isNaN(v)) delete spec[k];
  return spec;
}

// ---------------------------------------------------------------- plots

const cursors = [];

function downloadCsv(div, name) {
  const url = URL.createObjectURL(new Blob([plotCsv(div)], { type: "text/csv" }));
  const a = el("a", { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// jointTypes: "RRPRRR" (the unit of each F_i: N for prismatic joints, N·m for revolute ones).
export function renderForcePlots(root, report, kinds, jointTypes, onPick, eps = report?.threshold) {
  forgetPlots();
  clear(root);
  cursors.length = 0;
  if (!report) return;
  if (!plotlyReady()) {
    root.append(el("p", { class: "error" }, "plotly.min.js is not served at /vendor/plotly.min.js: plots unavailable."));
    return;
  }
  const t = report.t;
  for (const force of report.forces) {
    const div = el("div", { class: "plot", id: `plot-F${force.joint}`, "data-joint": force.joint });
    const cursor = el("div", { class: "cursor", "data-t": String(t[0]) });
    const csv = el("button", { type: "button", class: "csv", id: `csv-F${force.joint}`, title: `t and every series of this plot as CSV`,
      onclick: () => downloadCsv(div, `F${force.joint}.csv`) }, "CSV");
    root.append(el("div", { class: "plotbox" }, div, cursor, csv));
    const { traces, layout, at, served } = forcePlot(report, force, kinds, jointTypes, eps ?? 0);
    div.dataset.drawn = JSON.stringify([at.kinds, t.length, report.forces.length, Boolean(served)]);
    drawnLayouts.set(div, withoutTitle(layout));
    window.Plotly.newPlot(div, traces, layout, PLOT_CONFIG);
    watchPlot(div);
    div.on?.("plotly_click", (event) => {
      const x = event?.points?.[0]?.x;
      if (typeof x === "number") onPick?.(x);
    });
    cursors.push({ div, cursor });
  }
}

// A new ε on the plots already drawn, from the report in hand. The plots in view are redrawn
// at once: Plotly.update of the traces' style and the title when only which kinds are dropped
// changed, Plotly.react when a series did (F̂ and the error), Plotly.relayout of the title when
// the kept terms are the same, nothing when the title is too. Those out of view (at 1400×900
// the page as the analysis leaves it shows the top of F1, the rest below it) get their new
// figure at once too — their data and layout, which the CSV and the tests read — but are drawn
// only when they come near the view (an IntersectionObserver), once the slider has rested
// (REST_MS, one plot per idle moment), or before a resize or print (flushForcePlots): a slider
// step draws the plots in view and nothing else, and no step waits behind an unseen one.
// Which plots are in view comes from the observers, so a step reads no layout.
const pendingPlots = new Set(); // plot divs whose figure (div.data, div.layout) is not drawn yet
const shown = new Map();        // plot div → in the viewport (the observers' last word)
const REST_MS = 1000;           // the slider still this long: the plots out of view are drawn
let inViewObserver = null;      // the viewport: which plots a step draws at once
let nearObserver = null;        // the viewport and a margin: a plot scrolled towards is drawn

function observers() {
  if (inViewObserver || typeof IntersectionObserver === "undefined") return;
  inViewObserver = new IntersectionObserver((entries) => {
    for (const entry of entries) shown.set(entry.target, entry.isIntersecting);
  });
  nearObserver = new IntersectionObserver((entries) => {
    for (const entry of entries) if (entry.isIntersecting && pendingPlots.has(entry.target)) drawPlot(entry.target);
  }, { rootMargin: "300px 0px" });
}

export function watchPlot(div) {
  observers();
  inViewObserver?.observe(div);
  nearObserver?.observe(div);
}

// The plots are about to be replaced: nothing of theirs is pending or watched.
export function forgetPlots() {
  for (const div of shown.keys()) { inViewObserver?.unobserve(div); nearObserver?.unobserve(div); }
  shown.clear();
  pendingPlots.clear();
  cancelRest();
}

// In the viewport, as far as the observers know (a plot they have not reported on yet counts as
// in view: drawn at once, as before they existed).
const inView = (div) => shown.get(div) ?? true;

export function updateForcePlots(root, report, kinds, jointTypes, eps) {
  if (!report || !plotlyReady()) return;
  // every figure first, then the drawing: no style forced between plotly's writes
  const figures = [];
  for (const force of report.forces) {
    const div = root.querySelector(`#plot-F${force.joint}`);
    if (!div) continue;
    const { traces, layout, at, served } = forcePlot(report, force, kinds, jointTypes, eps);
    const key = JSON.stringify([at.kinds, report.t.length, report.forces.length, Boolean(served)]);
    figures.push({ div, traces, layout, key });
  }
  for (const { div, traces, layout, key } of figures) {
    const sameTerms = div.dataset.drawn === key;
    div.dataset.drawn = key;
    showFigure(div, sameTerms ? null : traces, layout);
  }
  restSoon();
}

// A plot's new figure (`traces` null: its traces as they are, only the layout new): drawn at once
// in view (as above), else set on the div and drawn later. The workspace box's plots too.
export function showFigure(div, traces, layout) {
  const pending = pendingPlots.has(div);
  if (inView(div)) {
    const restyle = !pending && traces ? styleChanges(div, traces, layout) : null;
    if (restyle) {
      // the same series, only which are dropped (name, opacity, dash) and the title: no recalc
      window.Plotly.update(div, restyle.changes, { "title.text": layout.title.text }, restyle.indices);
    } else if (pending || traces) {
      pendingPlots.delete(div);
      drawnLayouts.set(div, withoutTitle(layout));
      window.Plotly.react(div, traces || div.data, layout);
    } else if (div.layout?.title?.text !== layout.title.text) {
      window.Plotly.relayout(div, { "title.text": layout.title.text });
    }
    return;
  }
  // out of view: the figure now, the drawing later (Plotly.react diffs against what it drew)
  if (traces) div.data = traces;
  if (!traces && !pending && div.layout?.title?.text === layout.title.text) return;
  div.layout = layout;
  pendingPlots.add(div);
}

function drawPlot(div) {
  pendingPlots.delete(div);
  if (!div.isConnected) return;
  drawnLayouts.set(div, withoutTitle(div.layout));
  window.Plotly.react(div, div.data, div.layout);
}

// What a plot's new figure changes, when it is only the traces' style: {changes, indices} for
// Plotly.update (name, opacity, line.dash of the traces that differ), else null — another series
// (F̂ and the error: new arrays), another trace, or a layout that differs beyond its title.
const STYLE_KEYS = ["name", "opacity"];
const sameExcept = (a, b, skip) => {
  const keys = new Set([...Object.keys(a || {}), ...Object.keys(b || {})]);
  for (const key of keys) if (!skip.includes(key) && a?.[key] !== b?.[key]) return false;
  return true;
};
const withoutTitle = (layout) => JSON.stringify({ ...layout, title: { ...layout.title, text: null } });
const drawnLayouts = new WeakMap(); // plot div → withoutTitle of the layout last given to plotly (which then adds to it)

function styleChanges(div, traces, layout) {
  const drawn = div.data;
  if (!drawn || drawn.length !== traces.length || drawnLayouts.get(div) !== withoutTitle(layout)) return null;
  const changes = { name: [], opacity: [], "line.dash": [] };
  const indices = [];
  for (let i = 0; i < traces.length; i++) {
    const [old, now] = [drawn[i], traces[i]];
    if (!sameExcept(old, now, [...STYLE_KEYS, "line", "uid"]) || !sameExcept(old.line, now.line, ["dash"])) return null;
    if (STYLE_KEYS.every((key) => old[key] === now[key]) && old.line?.dash === now.line?.dash) continue;
    indices.push(i);
    changes.name.push(now.name);
    changes.opacity.push(now.opacity ?? 1);
    changes["line.dash"].push(now.line?.dash ?? "solid");
  }
  return { changes, indices };
}

let restFrame = null;
let restTimer = null;
let idleHandle = null;
const idle = (fn) => (window.requestIdleCallback ? window.requestIdleCallback(fn, { timeout: REST_MS }) : setTimeout(fn, 0));
const cancelIdle = (handle) => (window.cancelIdleCallback ? window.cancelIdleCallback(handle) : clearTimeout(handle));

function cancelRest() {
  if (restFrame !== null) cancelAnimationFrame(restFrame);
  if (restTimer !== null) clearTimeout(restTimer);
  if (idleHandle !== null) cancelIdle(idleHandle);
  restFrame = restTimer = idleHandle = null;
}

// The slider has rested REST_MS since the step was painted (two frames: however slow the frames,
// the rest never lands in the step's): the plots still pending are drawn, one per idle moment.
export function restSoon() {
  cancelRest();
  if (!pendingPlots.size) return;
  restFrame = requestAnimationFrame(() => {
    restFrame = requestAnimationFrame(() => {
      restFrame = null;
      restTimer = setTimeout(() => { restTimer = null; drawIdle(); }, REST_MS);
    });
  });
}

function drawIdle() {
  idleHandle = null;
  const div = pendingPlots.values().next().value;
  if (!div) return;
  drawPlot(div);
  if (pendingPlots.size) idleHandle = idle(drawIdle);
}

// Every plot drawn as its figure says, now (before a resize or print, or when a test reads the SVG).
export function flushForcePlots() {
  cancelRest();
  for (const div of [...pendingPlots]) drawPlot(div);
}

// a plot resized by plotly (responsive) or printed is drawn from its figure first
window.addEventListener("resize", flushForcePlots);
window.addEventListener("beforeprint", flushForcePlots);

let cursorFrame = null;
let cursorTime = 0;

// The time cursor: a line over each plot moved with a CSS transform (no plotly relayout per frame).
export function setCursor(t) {
  cursorTime = t;
  if (cursorFrame) return;
  cursorFrame = requestAnimationFrame(() => {
    cursorFrame = null;
    for (const { div, cursor } of cursors) {
      const layout = div._fullLayout;
      if (!div.isConnected || !layout?.xaxis?.l2p) continue;
      const size = layout._size;
      const x = size.l + layout.xaxis.l2p(cursorTime);
      cursor.style.transform = `translateX(${x}px)`;
      cursor.style.top = `${size.t}px`;
      cursor.style.height = `${size.h}px`;
      cursor.dataset.t = String(cursorTime);
    }
  });
}

export function renderSpeedPlot(root, sweep, kinds) {
  clear(root);
  if (!sweep) return;
  if (!plotlyReady()) {
    root.append(el("p", { class: "error" }, "plotly unavailable"));
    return;
  }
  const div = el("div", { class: "plot", id: "plot-speeds" });
  const ratios = el("div", { class: "plot", id: "plot-speed-ratios" });
  root.append(div, ratios, el("p", { class: "hint", id: "speed-hint" }, SPEED_HINT));
  const plots = speedPlots(sweep, kinds);
  window.Plotly.newPlot(div, plots.shares.traces, plots.shares.layout, PLOT_CONFIG);
  window.Plotly.newPlot(ratios, plots.ratios.traces, plots.ratios.layout, PLOT_CONFIG);
}

// ---------------------------------------------------------------- tables

// `along`: where the shares were measured (a workspace result says its box).
export function renderRanking(root, report, kinds, limit = 25, { along = "along the motion" } = {}) {
  clear(root);
  if (!report) return;
  // a kind no F_i has a term of (no rotor or friction in the arm file: the drive's) is named
  // apart, not listed at 0.00 %; a kind the motion leaves at 0 is still listed
  const absent = new Set(report.absent_kinds || []);
  const totals = el("div", { class: "legend", id: "kind-totals", title: "Σ_i RMS of the kind at joint i / Σ_i Σ_kinds RMS: joints weighted by their load" }, ...(kinds || []).filter((kind) => !absent.has(kind.id)).map((kind) =>
    el("span", { class: "key", "data-kind": kind.id, title: kind.formula || "" },
      el("i", { class: "swatch", style: `background:${kind.colour}` }), `${kind.label} ${pct(report.totals?.[kind.id])}`)));
  const missing = (kinds || []).filter((kind) => absent.has(kind.id));
  if (missing.length) {
    totals.append(el("span", { class: "hint", id: "kinds-absent", "data-kinds": missing.map((k) => k.id).join(" ") },
      `not in this arm: ${missing.map((k) => k.label).join(", ")}`));
  }
  const rows = (report.ranking || []).slice(0, limit).map((r, index) => el("tr", {},
    el("td", {}, String(index + 1)), el("td", {}, `F${r.joint}`), el("td", { "data-label": r.label }, termLabel(r.label)),
    el("td", {}, el("i", { class: "swatch", style: `background:${kindOf(kinds, r.kind).colour}` }), ` ${kindOf(kinds, r.kind).label}`),
    el("td", { class: "num" }, pct(r.share))));
  const table = el("table", { class: "data", id: "ranking" },
    el("thead", {}, el("tr", {}, el("th", {}, "#"), el("th", {}, "force"), el("th", {}, "term"), el("th", {}, "kind"), el("th", {}, "share"))),
    el("tbody", {}, rows));
  const warnings = (report.warnings || []).map((w) => el("p", { class: "warning" }, w));
  root.append(totals, ...warnings, table,
    el("p", { class: "hint", id: "share-hint" }, `share: a term's peak |value| ${along} over its joint's reference R_i — the joint's torque rating ` +
      `when the arm file gives one (torque_limit), else its peak load max_t Σ|terms| (the force if no term cancelled another; at most 100 %). ` +
      `Kind totals: joints weighted by their load (Σ_i RMS_kind,i / Σ_i Σ_kinds RMS). The threshold ε compares a term's peak with peak |F_i| ` +
      `(the error dropping it alone leaves). ${report.ranking?.length ?? 0} terms in all; definitions in docs/significance.md.`));
}

function opsCells(ops) {
  return ["mul", "add", "trig"].map((k) => el("td", { class: "num" }, ops?.[k] ?? "–"));
}

// `box`: the workspace box in words (with units) when the result is over one.
export function renderSimplified(root, report, { box = null } = {}) {
  clear(root);
  const s = report?.simplified;
  if (!s) {
    root.append(el("p", { class: "hint" }, "Run an analysis to see the simplified model."));
    return;
  }
  const motion = s.accuracy?.motion || {};
  // the table's errors are measured on the samples; the searched worst error (over the whole
  // box) is another figure, larger where the search found a state no sample hit: each says which
  const samples = report.t?.length ?? 0;
  const on = box ? `the ${samples} samples of the box` : `the ${samples} samples of the motion`;
  const accRows = Object.entries(motion).map(([f, a]) => el("tr", {}, el("td", {}, f),
    el("td", { class: "num" }, pct(a.max)), el("td", { class: "num" }, pct(a.rms))));
  const e = s.error;
  const bound = (v) => (v && v.every((x) => x === v[0]) ? fmt(v[0], 3) : (v || []).map((x) => fmt(x, 3)).join(", "));
  const overBox = e?.box?.along === "box";
  const where = box && overBox ? `over the box: ${box}`
    : overBox ? `over the box: q within the joint limits, |q̇| ≤ ${bound(e.box.velocity)}, |q̈| ≤ ${bound(e.box.acceleration)}`
    : `along the motion (${e?.box?.samples ?? 0} samples)`;
  const errorText = (e) => (overBox
    ? `Worst error anywhere in the box, found by search (not proven): ${pct(e.worst)} of max |F${e.joint}| ${where}${e.bound == null ? "" : `; proven bound ${pct(e.bound)}`}. `
      + `The table's errors are measured on ${on} only, so they can be smaller.`
    : `Worst error ${pct(e.worst)} of max |F${e.joint}| ${where}${e.bound == null ? "" : `; proven bound ${pct(e.bound)}`}.`);
  root.append(
    el("p", { id: "simplified-summary" }, `ε = ${epsilon(report.threshold)}: keeps ${s.kept.length} terms, drops ${s.dropped.length}.`),
    ...(e ? [el("p", { id: "simplified-error", class: "hint" }, errorText(e))] : []),
    el("table", { class: "data", id: "accuracy" },
      el("caption", {}, `Measured on ${on}`),
      el("thead", {}, el("tr", {}, el("th", {}, "force"), el("th", { title: `max |F − F_simplified| / max |F| over ${on}` }, "max error (samples)"),
        el("th", { title: "rms error / rms F" }, "rms error (samples)"))),
      el("tbody", {}, accRows)),
  );
  if (s.ops) {
    root.append(opsTable(exactSimplifiedRows(s.ops), { id: "ops-simplified" }),
      ...[costlierThanExact(s.ops)].filter(Boolean), opsExplainer(["code"]));
  }
}

export function renderOps(root, result, report = null) {
  clear(root);
  const simplified = report?.simplified?.ops;
  if (simplified) {
    root.append(el("div", { id: "ops-generated-box" }, el("h4", {}, `All F_i as generated code, exact and simplified at ε = ${epsilon(report.threshold)}`),
      opsTable(exactSimplifiedRows(simplified), { id: "ops-generated" }),
      ...[costlierThanExact(simplified)].filter(Boolean)),
      el("h4", {}, "Each F_i as derived"));
  }
  if (!result?.F_ops) {
    root.append(el("p", { class: "hint" }, "Operation counts appear when the derivation finishes."));
    return;
  }
  const rows = Object.entries(result.F_ops.each).map(([f, o]) => el("tr", {}, el("td", {}, f),
    ...opsCells(o.expanded), ...opsCells(o.cse)));
  const all = result.F_ops.all;
  rows.push(el("tr", { class: "total" }, el("td", {}, "all"), ...opsCells(all.expanded), ...opsCells(all.cse)));
  root.append(el("table", { class: "data", id: "ops-exact" },
    el("thead", {}, el("tr", {}, el("th", {}, ""), el("th", { colspan: 3, title: FORMS.expanded.explain }, FORMS.expanded.label),
      el("th", { colspan: 3, title: FORMS.cse.explain }, FORMS.cse.label)),
      el("tr", {}, el("th", {}, "force"), ...["mul", "add", "trig", "mul", "add", "trig"].map((k) => el("th", {}, k)))),
    el("tbody", {}, rows)),
  opsExplainer(simplified ? ["expanded", "cse", "code"] : ["expanded", "cse"]),
  el("p", { class: "hint" }, `derived in ${fmt(result.seconds, 3)} s on the server (${result.mode} parameters).`));
}

// The slider's grid: 25 steps a decade from 10⁻⁴ (0) to 1 (100), so the round values a lecture
// names are on it: 0.001 at 25, 0.01 at 50 (the default), 0.1 at 75.
export function thresholdFromSlider(v) {
  return Number((10 ** (-4 + Number(v) / 25)).toPrecision(12));
}

export function sliderFromThreshold(eps) {
  return Math.round((Math.log10(eps) + 4) * 25);
}
