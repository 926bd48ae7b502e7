// The Motion & significance tab: the motion editor, the significance analysis (plots of F_i by
// kind, ranking, simplified model), the threshold slider and shares against speed.
// A new arm, motion or threshold aborts the request in flight; an aborted one draws nothing.

import { Latest, isAbort, post } from "../api.js";
import * as A from "../analysis.js";
import { loadPlotly } from "../plotly.js";
import { $, debounce, markStale, message, staleReason } from "../util.js";
import { Stopwatch, seconds } from "../stopwatch.js";
import { say } from "./status.js";

export const tab = "analysis";

let store = null;
const significance = new Latest(); // POST /api/significance
const sweep = new Latest();        // POST /api/significance/speeds
let plotted = null;                // {arm, motion, kinds} of the plots drawn: a new ε keeps them
const ANALYSING = "analysing significance…";
const clock = new Stopwatch(); // from the request to the plots drawn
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
    if (store.state.analysed) analyse();
  });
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
  store.subscribe(["arm", "motion", "threshold", "significance", "sweep"], mark);
  store.subscribe(["tab"], () => { if (store.state.tab === "analysis") loadPlotly().catch(() => {}); });
  renderMotion();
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
  for (const id of ["#run-significance", "#run-speeds"]) {
    const button = $(id);
    const busyOnly = id === "#run-speeds" && checked; // shares against speed need no analysis first
    button.disabled = Boolean(why) && !busyOnly;
    if (button.disabled) button.setAttribute("aria-describedby", "run-why");
    else button.removeAttribute("aria-describedby");
  }
  $("#run-why").textContent = why;
}

export function refresh() {
  draw();
  if (window.Plotly && $("#tab-analysis").classList.contains("active")) {
    for (const p of document.querySelectorAll("#plots .plot")) window.Plotly.Plots.resize(p);
  }
}

// Is the report shown the one for the store's arm, motion and threshold?
function current() {
  const { significance: s, arm, motion, threshold } = store.state;
  return Boolean(s && s.arm === arm && s.motion === motion && s.threshold === threshold);
}

// One significance run for the store's arm, motion and threshold, however it was asked for
// (the button, a new arm or motion, the threshold slider); a newer one aborts it.
async function analyse() {
  analyseSoon.cancel();
  store.set({ analysed: true });
  const { arm, motion, threshold, checked } = store.state;
  if (!arm || checked?.arm !== arm) return; // runs once this arm has passed validation
  const signal = significance.start();
  loadPlotly().catch(() => {}); // (in parallel with the request; draw() waits for it)
  clock.begin("computing on the server");
  say(store, ANALYSING, 0.5);
  buttons();
  try {
    const report = await post("/api/significance", { arm, motion: A.motionSpec(motion), threshold }, { signal });
    if (signal.aborted) return;
    message("#analysis-messages", "");
    clock.stage("drawing");
    store.set({ significance: { arm, motion, threshold, report } });
    const times = clock.end();
    say(store, `analysed ${report.t.length} samples in ${seconds(times.total)}`, null, times);
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    message("#analysis-messages", `significance: ${error.message}`);
    say(store, "");
  } finally {
    significance.finish(signal);
    settle();
  }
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
  // a new ε restyles the plots drawn from the report in hand (which terms each keeps, F̂_i,
  // the error): no request; the tables wait for the report at that ε
  if (!s || !plotted || plotted.arm !== s.arm || plotted.motion !== s.motion || plotted.kinds !== kinds) {
    A.renderForcePlots($("#plots"), report, kinds, jointTypes, (t) => store.state.view?.seekTime(t), threshold);
    plotted = s ? { arm: s.arm, motion: s.motion, kinds } : null;
  } else {
    A.updateForcePlots($("#plots"), report, kinds, jointTypes, threshold);
  }
  A.renderRanking($("#ranking-box"), report, kinds);
  A.renderSimplified($("#simplified"), report);
}, () => store.state.significance);

// A result for another arm or motion is marked on every view it fills (ε: the tables only).
function mark() {
  const { significance: s, sweep: swept } = store.state;
  const plots = s ? staleReason({ arm: s.arm, motion: s.motion }, store.state) : "";
  const tables = s ? staleReason({ arm: s.arm, motion: s.motion, threshold: s.threshold }, store.state) : "";
  markStale($("#plots"), plots);
  markStale($("#ranking-box"), tables);
  markStale($("#simplified"), tables);
  markStale($("#speed-plot"), swept ? staleReason(sweptFor, store.state) : "");
}

const drawSweep = withPlotly(() => {
  A.renderSpeedPlot($("#speed-plot"), store.state.sweep, store.state.vocabulary?.term_kinds || []);
}, () => store.state.sweep);

function wire() {
  const { state } = store;
  $("#run-significance").addEventListener("click", analyse);
  $("#run-speeds").addEventListener("click", runSpeeds);
  $("#speeds").value = state.speeds;
  const slider = $("#threshold");
  const showEps = () => { $("#threshold-value").textContent = `ε = ${A.thresholdFromSlider(slider.value).toPrecision(2)}`; };
  slider.value = String(A.sliderFromThreshold(state.threshold));
  showEps();
  slider.addEventListener("input", () => {
    showEps();
    store.set({ threshold: A.thresholdFromSlider(slider.value) });
  });
}
