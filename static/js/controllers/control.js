// The Control tab: what simplification costs a controller, for the arm and motion on screen.
// "run the sweep" asks the server for the trade-off (POST /api/simulate/sweep, a job whose
// progress shows under the button and in the status bar): the exact model and the models
// simplified at each ε tracking the motion in closed loop on the exact plant. Drawn: the
// trade-off (max tracking error against the model's operations; a point clicked, or the model
// menu, chooses a model), the chosen model's tracking error per joint over time, and a table;
// the 3D view plays the chosen model's simulated arm while this tab is shown
// (controllers/view3d.js). Writes state.control {arm, motion, options, result, chosen}; a new
// arm or motion marks it stale and aborts a sweep in flight.

import { Latest, isAbort } from "../api.js";
import { motionSpec } from "../analysis.js";
import { DEFAULTS, LAWS, TAB_KEEP_INERTIA, defaultChoice, runSweep, sweepBody, tradeoffWords } from "../control.js";
import { PLOT_CONFIG, themed } from "../plots.js";
import { errorPlot, modelName, operations, tradeoffPlot } from "../control-plots.js";
import { loadPlotly } from "../plotly.js";
import { $, el, epsilon, fmt, markStale, message, staleReason } from "../util.js";
import { say } from "./status.js";

export const tab = "control";

let store = null;
const request = new Latest();

export function mount(s) {
  store = s;
  build();
  store.subscribe(["arm", "motion"], () => {
    request.abort();
    buttons();
    mark();
  });
  store.subscribe(["checked", "armProblem"], buttons);
  store.subscribe(["control"], draw);
  store.subscribe(["tab"], () => { if (store.state.tab === "control") loadPlotly().catch(() => {}); });
  buttons();
  draw();
}

export function refresh() {
  draw();
}

function build() {
  const law = el("select", { id: "control-law", "aria-label": "control law" },
    LAWS.map((l) => el("option", { value: l.id, selected: l.id === DEFAULTS.controller }, l.label)));
  const number = (id, value, label, attrs) => el("label", { title: label }, `${id === "control-omega" ? "ω_n" : "ζ"} `,
    el("input", { id, type: "number", class: "num", value, "aria-label": label, ...attrs }));
  const keep = el("select", { id: "control-keep", "aria-label": "inertia kept whole" },
    el("option", { value: "" }, "as simplified"),
    ...[["diagonal", "M̂'s diagonal kept whole"], ["all", "all of M̂ kept whole"]].map(([value, label]) =>
      el("option", { value, selected: value === TAB_KEEP_INERTIA }, label)));
  $("#control").replaceChildren(
    el("p", { id: "control-intro", class: "hint" }),
    el("div", { class: "row wrap" },
      el("label", {}, "controller ", law),
      number("control-omega", DEFAULTS.omega, "natural frequency ω_n of the error dynamics, rad/s (default 20)", { min: 0.1, max: 1000, step: 1 }),
      number("control-zeta", DEFAULTS.zeta, "damping ratio ζ (default 1: critical)", { min: 0.01, max: 100, step: 0.1 }),
      el("label", { title: "a simplified model's inertia terms: as the threshold leaves them, or kept whole (every joint keeps its loop gain)" }, "inertia ", keep),
      el("button", { id: "run-control", class: "primary", onclick: run }, "run the sweep"),
      el("progress", { id: "control-progress", max: 1, value: 0, hidden: true }),
      el("span", { id: "control-stage", class: "why", "aria-live": "polite" })),
    el("div", { id: "control-messages", class: "messages" }),
    el("div", { id: "control-results" },
      el("p", { id: "control-summary" }),
      el("div", { id: "control-tradeoff", class: "plot", role: "group", "aria-label": "tracking error against the model's operations" }),
      el("div", { class: "row" }, el("label", {}, "model ", el("select", { id: "control-model", "aria-label": "model shown", onchange: (e) => choose(Number(e.target.value)) }))),
      el("div", { id: "control-error", class: "plot", role: "group", "aria-label": "the chosen model's tracking error per joint" }),
      el("div", { id: "control-table" })));
}

function buttons() {
  const { checked, armProblem } = store.state;
  const button = $("#run-control");
  const why = request.busy ? "" : !checked ? armProblem || "waiting for the server to check the arm" : "";
  button.disabled = Boolean(why) || request.busy;
  if (!request.busy) $("#control-stage").textContent = why;
  intro();
}

function intro() {
  const { arm, motion } = store.state;
  if (!arm) return;
  $("#control-intro").textContent = `${arm.name} tracking the motion on screen (${motion.type}, ${motion.duration ?? ""} s; set on the Motion & significance tab) `
    + "in closed loop on its exact plant, with the exact model and the models simplified at ε = "
    + "0.0005 … 0.2 (each chosen along the motion as the code generator chooses it), RK4 at 1 kHz, torques clipped at the arm's limits (docs/simulation.md).";
}

function options() {
  const number = (id, fallback) => {
    const v = Number($(id).value);
    return Number.isFinite(v) && v > 0 ? v : fallback;
  };
  return { controller: $("#control-law").value, omega: number("#control-omega", DEFAULTS.omega),
    zeta: number("#control-zeta", DEFAULTS.zeta), keep_inertia: $("#control-keep").value || null };
}

async function run() {
  const { checked, motion } = store.state;
  if (!checked) return;
  const arm = checked.arm;
  const signal = request.start();
  const o = options();
  const bar = $("#control-progress");
  bar.hidden = false;
  bar.value = 0;
  message("#control-messages", "");
  buttons();
  const began = performance.now();
  try {
    const result = await runSweep(sweepBody(arm, motionSpec(motion), o), (event) => {
      bar.value = event.progress ?? bar.value;
      const stage = event.status === "queued" ? "queued (waiting for a worker)" : event.stage || event.status;
      $("#control-stage").textContent = stage;
      say(store, `simulating: ${stage}`, event.progress ?? null);
    }, { signal });
    if (signal.aborted) return;
    store.set({ control: { arm, motion, options: o, result, chosen: defaultChoice(result.rows) } });
    say(store, `simulated ${result.rows.length} models in ${fmt((performance.now() - began) / 1000, 2)} s`);
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    message("#control-messages", `simulation failed: ${error.message}`);
    say(store, `simulation failed: ${error.message}`);
  } finally {
    request.finish(signal);
    if (!request.busy) {
      bar.hidden = true;
      buttons();
    }
  }
}

function choose(index) {
  const { control } = store.state;
  if (control && index !== control.chosen) store.set({ control: { ...control, chosen: index } });
}

function mark() {
  const { control } = store.state;
  markStale($("#control-results"), control ? staleReason({ arm: control.arm, motion: control.motion }, store.state) : "");
}

async function draw() {
  const { control } = store.state;
  const results = $("#control-results");
  results.hidden = !control;
  mark();
  if (!control) return;
  const { result, chosen, arm } = control;
  const { rows } = result;
  drawSummary(rows, control);
  $("#control-model").replaceChildren(...rows.map((r, i) => el("option", { value: i, selected: i === chosen },
    `${modelName(r)} (${operations(r)} operations)`)));
  drawTable(rows, chosen);
  if (!$("#tab-control").classList.contains("active")) return; // plotly sizes plots only while visible
  const Plotly = await loadPlotly();
  if (store.state.control !== control) return;
  const t = tradeoffPlot(rows, chosen);
  const tradeoff = $("#control-tradeoff");
  await Plotly.react(tradeoff, t.traces, themed(t.layout), PLOT_CONFIG);
  if (!tradeoff.dataset.wired) {
    tradeoff.dataset.wired = "1";
    tradeoff.on("plotly_click", (event) => {
      const index = event.points?.[0]?.customdata;
      if (Number.isInteger(index)) choose(index);
    });
  }
  const run = result.runs[chosen];
  const types = arm.joints.map((j) => j.type).join("");
  const e = errorPlot(result.t, run.error, { jointTypes: types, name: modelName(rows[chosen]) });
  await Plotly.react($("#control-error"), e.traces, themed(e.layout), PLOT_CONFIG);
  $("#control-results").dataset.done = "1";
}

function drawSummary(rows, control) {
  const { exact, cheapest, unfed, lost } = tradeoffWords(rows);
  const law = LAWS.find((l) => l.id === control.options.controller)?.id || control.options.controller;
  const parts = [`${law}, ω_n = ${control.options.omega} rad/s, ζ = ${control.options.zeta}`,
    control.options.keep_inertia ? `, inertia (${control.options.keep_inertia}) kept whole` : "", ". ",
    `The exact model (${operations(exact)} operations) tracks within ${fmt(exact.max, 2)}. `];
  if (cheapest) parts.push(`The cheapest model within 1 mrad: ${modelName(cheapest)}, ${operations(cheapest)} operations (max error ${fmt(cheapest.max, 3)}). `);
  else parts.push("No simplified model tracks within 1 mrad. ");
  if (unfed) {
    parts.push(`From ${modelName(unfed)} the model leaves ${unfed.no_feedback} joint(s) without feedback at the start: their q̈ terms were dropped `
      + "(small beside the joint's load, or never excited by a motion that holds the joint still); "
      + (control.options.keep_inertia ? "" : "the inertia menu keeps them whole. "));
  }
  if (lost) parts.push(`At ${modelName(lost)} the arm is lost (${typeof lost.max === "number" ? `error ${fmt(lost.max, 3)}` : "diverged"}).`);
  $("#control-summary").replaceChildren(...parts);
}

function drawTable(rows, chosen) {
  const cell = (v, attrs = {}) => el("td", { class: "num", ...attrs }, v);
  const table = el("table", { class: "data", id: "control-rows" },
    el("caption", {}, "each model: operations of its generated code, and the worst joint's tracking error"),
    el("thead", {}, el("tr", {}, ...["model", "mul", "add", "trig", "max error", "RMS error", "joints without feedback", "torque clipped"]
      .map((h) => el("th", { scope: "col" }, h)))),
    el("tbody", {}, rows.map((r, i) => el("tr", { "data-threshold": r.threshold === null ? "exact" : String(r.threshold),
      class: i === chosen ? "chosen" : undefined, onclick: () => choose(i) },
    el("th", { scope: "row" }, r.threshold === null ? "exact" : `ε = ${epsilon(r.threshold)}`),
    cell(r.mul), cell(r.add), cell(r.trig),
    cell(typeof r.max === "number" ? fmt(r.max, 3) : "diverged", { "data-value": String(r.max) }),
    cell(typeof r.rms === "number" ? fmt(r.rms, 3) : "—"),
    cell(r.no_feedback || ""), cell(r.clipped || "")))));
  $("#control-table").replaceChildren(table);
}
