// The Motion & significance tab: the motion editor, the significance analysis (plots of F_i by
// kind, ranking, simplified model), the threshold slider and shares against speed.
// A new arm, motion or threshold aborts the request in flight; an aborted one draws nothing.
// The analysis runs along the motion or over the workspace box (state.sampling; workspace.js):
// the box's results are per-sample distributions, labelled with the box's conditions.

import { Latest, isAbort, post, unpackSeries } from "../api.js";
import * as A from "../analysis.js";
import { loadPlotly } from "../plotly.js";
import { $, debounce, epsilon, markStale, message, staleReason } from "../util.js";
import { Stopwatch, seconds } from "../stopwatch.js";
import { say } from "./status.js";
import * as W from "../workspace.js";
import { motionWords } from "../compare.js";
import { getPrecision } from "../format.js";

export const tab = "analysis";

let store = null;
const significance = new Latest(); // POST /api/significance
const sweep = new Latest();        // POST /api/significance/speeds
let plotted = null;                // {arm, motion, workspace, kinds} of the plots drawn: a new ε keeps them
const ANALYSING = "analysing significance…";
const clock = new Stopwatch(); // from the click (or the change that asked) to the tables drawn
let timing = null;                 // the significance result the clock waits to see drawn
let sweptFor = null;               // {arm, motion} of the sweep shown

export function mount(s) {
  store = s;
  wire();
  store.subscribe(["arm", "motion"], renderMotion);
  store.subscribe(["arm"], () => {
    significance.abort();
    sweep.abort();
    settle();
  });
  store.subscribe(["motion"], () => {
    sweep.abort();
    if (store.state.analysed && store.state.sampling === "motion") analyse();
  });
  store.subscribe(["arm", "sampling", "workspace"], renderAlong);
  store.subscribe(["sampling", "workspace"], (state, changed) => {
    if (changed.has("sampling")) buttons();
    if (state.analysed && (changed.has("sampling") || state.sampling === "workspace")) analyse();
  });
  // ε set elsewhere (a test, the Paper tab): the slider and its label follow
  store.subscribe(["threshold"], syncSlider);
  store.subscribe(["threshold"], () => {
    if (!store.state.analysed) return;
    significance.abort(); // its ε is no longer the one asked for
    settle();
    draw(); // the plots follow ε at once, from the report in hand
    analyseSoon(); // the tables' accuracy and op counts need the server
  });
  // the arm passed validation: analyse it if significance was asked for and is not shown for it
  store.subscribe(["checked"], () => { if (store.state.checked && store.state.analysed && !current()) analyse(); });
  store.subscribe(["checked", "armProblem"], buttons);
  store.subscribe(["significance", "vocabulary"], draw);
  store.subscribe(["sweep", "vocabulary"], drawSweep);
  store.subscribe(["time"], () => A.setCursor(store.state.time));
  store.subscribe(["arm", "motion", "threshold", "significance", "sweep", "sampling", "workspace"], mark);
  store.subscribe(["tab"], () => { if (store.state.tab === "analysis") loadPlotly().catch(() => {}); });
  renderMotion();
  renderAlong();
  draw();
  drawSweep();
  buttons();
}

// A disabled action says why, beside it and to assistive technology (aria-describedby).
function buttons() {
  const { checked, armProblem } = store.state;
  let why = "";
  if (significance.busy) why = "an analysis is running: the button returns when it is done";
  else if (!checked) why = armProblem || "waiting for the server to check the arm";
  const overBox = store.state.sampling === "workspace";
  for (const id of ["#run-significance", "#run-speeds"]) {
    const button = $(id);
    const busyOnly = id === "#run-speeds" && checked; // shares against speed need no analysis first
    button.disabled = (Boolean(why) && !busyOnly) || (id === "#run-speeds" && overBox);
    if (button.disabled) button.setAttribute("aria-describedby", "run-why");
    else button.removeAttribute("aria-describedby");
  }
  // speeds scale a motion in time: the box has no time to scale
  $("#run-why").textContent = why || (overBox ? "shares against speed scale a motion in time: choose “along a motion” for them" : "");
}

export function refresh() {
  draw();
  if (window.Plotly && $("#tab-analysis").classList.contains("active")) {
    A.flushForcePlots(); // a plot out of view still to draw is drawn at its new size
    for (const p of document.querySelectorAll("#plots .plot")) window.Plotly.Plots.resize(p);
  }
}

// Is the report shown the one for the store's arm, motion and threshold?
function current() {
  const { significance: s, arm, threshold } = store.state;
  return Boolean(s && s.arm === arm && !alongChanged(s) && s.threshold === threshold);
}

// How the samples of result `s` differ from the ones asked for now ("" when they are the same).
function alongChanged(s) {
  const { sampling, motion, workspace } = store.state;
  if ((s.sampling || "motion") !== sampling) {
    return sampling === "workspace" ? "computed along a motion, not over the box" : "computed over the workspace box, not along the motion";
  }
  if (sampling === "workspace") return s.workspace === workspace ? "" : "computed for the previous box";
  return s.motion === motion ? "" : "computed for the previous motion";
}

// One significance run for the store's arm, motion and threshold, however it was asked for
// (the button, a new arm or motion, the threshold slider); a newer one aborts it.
async function analyse() {
  analyseSoon.cancel();
  store.set({ analysed: true });
  const { arm, motion, threshold, checked, sampling, workspace } = store.state;
  if (!arm || checked?.arm !== arm) return; // runs once this arm has passed validation
  const overBox = sampling === "workspace";
  const signal = significance.start();
  loadPlotly().catch(() => {}); // (in parallel with the request; draw() waits for it)
  clock.restart("computing on the server"); // a click's run continues: its wait began at the click
  say(store, ANALYSING, 0.5);
  buttons();
  try {
    const along = overBox ? { workspace: W.workspaceSpec(arm, workspace) } : { motion: A.motionSpec(motion) };
    // the series packed (base64 of float32): no decimals to write on the server or parse here
    const report = unpackSeries(await post("/api/significance", { arm, ...along, threshold, series: "base64" }, { signal }));
    if (signal.aborted) return;
    message("#analysis-messages", "");
    clock.stage(A.plotlyReady() ? "drawing" : "loading the plotting library, drawing");
    timing = overBox
      ? { arm, motion: null, threshold, report, sampling, workspace, spec: along.workspace }
      : { arm, motion, threshold, report, sampling };
    say(store, "drawing the plots and tables…", 0.9, clock.read());
    store.set({ significance: timing }); // the clock stops once its tables are drawn (drawn())
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    clock.cancel();
    message("#analysis-messages", `significance: ${error.message}`);
    say(store, "");
  } finally {
    significance.finish(signal);
    settle();
  }
}

// The tables of result `s` are on screen: the status line says how long the user waited, from
// the click to here (the server's time, plotly's loading and the drawing included), once the
// frame that shows them has been painted.
function drawn(s) {
  if (!s || s !== timing || !clock.running) return; // a result cleared (an edit) is timed no more
  timing = null;
  requestAnimationFrame(() => setTimeout(() => {
    if (!clock.running) return;
    const times = clock.end();
    say(store, `analysed ${s.report.t.length} samples in ${seconds(times.total)} (from the click to the tables)`, null, times);
  }, 0));
}

// The button: the wait starts at the click, even while the arm is still being checked (the
// run then starts once it is; analyse() continues this clock).
function clickAnalyse() {
  clock.begin("waiting for the arm to be checked", { handoff: true });
  analyse();
}

const analyseSoon = debounce(analyse, 300); // while the slider moves

// Nothing in flight any more (aborted, none after it): the button and status line are free.
function settle() {
  buttons();
  if (significance.busy) return;
  if (store.state.status.text === ANALYSING) say(store, "");
}

async function runSpeeds() {
  const text = $("#speeds").value;
  const speeds = text.split(",").map((s) => Number(s.trim())).filter((v) => v > 0);
  store.set({ speeds: text });
  const { arm, motion } = store.state;
  const signal = sweep.start();
  say(store, "sweeping speeds…", 0.5);
  try {
    const answer = await post("/api/significance/speeds", { arm, motion: A.motionSpec(motion), speeds }, { signal });
    if (signal.aborted) return;
    sweptFor = { arm, motion };
    store.set({ sweep: answer });
    say(store, "");
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    message("#analysis-messages", `speeds: ${error.message}`);
    say(store, "");
  } finally {
    sweep.finish(signal);
  }
}

function renderMotion() {
  const { arm, motion } = store.state;
  A.renderMotionEditor($("#motion-editor"), arm, motion, (m) => store.set({ motion: m }));
}

// Plots wait for plotly (plotly.js): loaded once, when first wanted; if it cannot be, the
// plots say so (analysis.js) and the tables are drawn all the same.
function withPlotly(draw, wanted) {
  return () => {
    if (!wanted() || A.plotlyReady() || plotlyFailed) return draw();
    loadPlotly().then(draw, () => { plotlyFailed = true; draw(); });
  };
}
let plotlyFailed = false;

const draw = withPlotly(() => {
  const { significance: s, vocabulary, threshold } = store.state;
  const kinds = vocabulary?.term_kinds || [];
  const report = s?.report || null;
  const jointTypes = s ? s.arm.joints.map((j) => j.type).join("") : "";
  if (s?.sampling === "workspace") {
    drawBox(s, kinds, threshold);
    return;
  }
  // a new ε restyles the plots drawn from the report in hand (which terms each keeps, F̂_i,
  // the error): no request; the tables wait for the report at that ε
  if (!s || !plotted || plotted.arm !== s.arm || plotted.motion !== s.motion || plotted.kinds !== kinds) {
    A.renderForcePlots($("#plots"), report, kinds, jointTypes, (t) => store.state.view?.seekTime(t), threshold);
    plotted = s ? { arm: s.arm, motion: s.motion, workspace: null, kinds } : null;
  } else {
    A.updateForcePlots($("#plots"), report, kinds, jointTypes, threshold);
  }
  if (!tablesShow(s, kinds)) return;
  A.renderRanking($("#ranking-box"), report, kinds);
  A.renderSimplified($("#simplified"), report);
  $("#along-words").textContent = s ? `along ${motionWords(s.arm, s.motion)}` : "";
  drawn(s);
}, () => store.state.significance);

// The tables (ranking, simplified model, the samples' words) show one result: a new ε alone
// leaves them as drawn (marked stale until the report at that ε is in), not rebuilt per slider
// step; the header's digits control rebuilds them (their numbers are printed to it).
let tabled = { s: undefined, kinds: undefined, digits: undefined };
function tablesShow(s, kinds) {
  const digits = getPrecision();
  if (tabled.s === s && tabled.kinds === kinds && tabled.digits === digits) return false;
  tabled = { s, kinds, digits };
  return true;
}

// A result over the workspace box: per-sample distributions (no time axis), the tables
// labelled with the box's conditions.
function drawBox(s, kinds, threshold) {
  const words = W.boxWords(s.arm, s.spec);
  if (!plotted || plotted.arm !== s.arm || plotted.workspace !== s.workspace || plotted.kinds !== kinds) {
    W.renderSamplePlots($("#plots"), s.report, kinds, threshold);
    plotted = { arm: s.arm, motion: null, workspace: s.workspace, kinds };
  } else {
    W.updateSamplePlots($("#plots"), s.report, kinds, threshold);
  }
  if (!tablesShow(s, kinds)) return;
  A.renderRanking($("#ranking-box"), s.report, kinds, 25, { along: `over the ${s.report.t.length} samples of the workspace box` });
  A.renderSimplified($("#simplified"), s.report, { box: words });
  $("#along-words").textContent = `over the workspace box: ${words}`;
  drawn(s);
}

// A result for another arm or motion is marked on every view it fills (ε: the tables only).
function mark() {
  const { significance: s, sweep: swept } = store.state;
  const along = s ? alongChanged(s) : "";
  const plots = s ? staleReason({ arm: s.arm }, store.state) || along : "";
  const tables = s ? staleReason({ arm: s.arm }, store.state) || along || staleReason({ threshold: s.threshold }, store.state) : "";
  markStale($("#plots"), plots);
  markStale($("#ranking-box"), tables);
  markStale($("#simplified"), tables);
  markStale($("#along-words"), plots);
  markStale($("#speed-plot"), swept ? staleReason(sweptFor, store.state) : "");
}

const drawSweep = withPlotly(() => {
  A.renderSpeedPlot($("#speed-plot"), store.state.sweep, store.state.vocabulary?.term_kinds || []);
}, () => store.state.sweep);

function wire() {
  const { state } = store;
  $("#run-significance").addEventListener("click", clickAnalyse);
  $("#run-speeds").addEventListener("click", runSpeeds);
  for (const input of document.querySelectorAll("input[name='sampling']")) {
    input.addEventListener("change", () => { if (input.checked) store.set({ sampling: input.value }); });
  }
  $("#speeds").value = state.speeds;
  const slider = $("#threshold");
  slider.value = String(A.sliderFromThreshold(state.threshold));
  showEps(state.threshold); // the ε in use (0.01), not the slider step's nearest (0.00995)
  slider.addEventListener("input", () => {
    const eps = A.thresholdFromSlider(slider.value);
    showEps(eps);
    store.set({ threshold: eps });
  });
}

function syncSlider() {
  const slider = $("#threshold");
  const eps = store.state.threshold;
  if (A.thresholdFromSlider(slider.value) === eps) return; // moved by the slider itself
  slider.value = String(A.sliderFromThreshold(eps));
  showEps(eps);
}

// The slider's readout: ε as every other place prints it (format.js epsilon).
function showEps(eps) {
  $("#threshold-value").textContent = `ε = ${epsilon(eps)}`;
}

// The choice of samples (a motion or the workspace box) and the box's editor.
function renderAlong() {
  const { arm, sampling, workspace } = store.state;
  const overBox = sampling === "workspace";
  $("#motion-editor").hidden = overBox;
  $("#workspace-editor").hidden = !overBox;
  for (const input of document.querySelectorAll("input[name='sampling']")) input.checked = input.value === sampling;
  if (overBox) W.renderBoxEditor($("#workspace-editor"), arm, workspace, (ws) => store.set({ workspace: ws }));
}
