// The Zero map tab: POST /api/zeros for the checked arm (then the derivation's own
// classification once it is in), drawn with the significance overlay once analysed. A cell
// opens its function in the Equations tab. "Predict, then reveal" (predict.js) hides the classes:
// a click marks a function expected to be zero, "reveal" scores the marks with the reasons.

import { Latest, isAbort, post } from "../api.js";
import { renderScore, scorePrediction } from "../predict.js";
import { $, el, markStale, message, staleReason } from "../util.js";
import { renderZeroMap, zerosFromApi, zerosFromModel } from "../zeromap.js";

export const tab = "zeros";

let store = null;
const request = new Latest();
let answer = null; // the /api/zeros answer for the checked arm
let answerFor = null; // {arm, mode} of `answer`
let shownFor = null;  // {arm, mode} the published zeros are for: another one on screen marks the map stale
let predict = null;   // {marked: Set, revealed, arm} while predicting; the marks belong to one arm

export function mount(s) {
  store = s;
  store.subscribe(["checked"], fetchZeros);
  store.subscribe(["model"], publish);
  store.subscribe(["zeros", "significance", "selected", "vocabulary"], refresh);
  store.subscribe(["arm", "mode"], mark);
  store.subscribe(["arm"], () => { if (predict && predict.arm !== store.state.arm) startPredict(predict.active); });
  $("#zeromap").before(el("div", { class: "row wrap zero-tools", id: "zero-tools" }));
  $("#zeromap").after(el("div", { id: "predict-score", class: "predict-score", "aria-live": "polite" }));
  refresh();
}

// ------------------------------------------------------------------------ predict, then reveal

function startPredict(active = true) {
  predict = active ? { active, marked: new Set(), revealed: false, arm: store.state.arm } : null;
  refresh();
}

function toggle(fn) {
  if (!predict || predict.revealed) return;
  if (predict.marked.has(fn)) predict.marked.delete(fn);
  else predict.marked.add(fn);
  refresh();
  document.querySelector(`#zeromap [data-name="${fn}"]`)?.focus(); // the map is redrawn: keep the keyboard's place
}

function reveal() {
  if (!predict) return;
  predict.revealed = true;
  refresh();
}

function drawTools() {
  const tools = $("#zero-tools");
  const score = $("#predict-score");
  if (!tools) return;
  if (!predict) {
    tools.replaceChildren(el("button", { id: "predict-start", title: "hide the classes, mark the functions you expect to be identically zero, then reveal the answer", onclick: () => startPredict() },
      "predict, then reveal"));
    score.replaceChildren();
    return;
  }
  const { zeros, arm, vocabulary } = store.state;
  tools.replaceChildren(
    el("span", { class: "predict-help" }, predict.revealed ? "Revealed: ✓ hit, ○ missed, ✗ false alarm." : "Predict: click each function you expect to be identically zero, then reveal."),
    predict.revealed ? "" : el("button", { id: "predict-reveal", class: "primary", disabled: !zeros, onclick: reveal }, "reveal"),
    el("button", { id: "predict-again", onclick: () => startPredict() }, predict.revealed ? "predict again" : "clear marks"),
    el("button", { id: "predict-leave", onclick: () => startPredict(false) }, "leave"));
  if (predict.revealed && zeros) renderScore(score, scorePrediction(predict.marked, zeros, arm?.joints.length || 0), zeros, vocabulary);
  else score.replaceChildren();
}

async function fetchZeros() {
  const { checked } = store.state;
  answer = null;
  if (!checked) {
    request.abort();
    return;
  }
  const { arm, mode } = checked;
  const signal = request.start();
  try {
    const zeros = await post("/api/zeros", { arm, mode }, { signal });
    if (signal.aborted) return;
    answer = zerosFromApi(zeros, arm.joints.length);
    answerFor = { arm, mode };
    publish();
  } catch (error) {
    if (!isAbort(error) && !signal.aborted) message("#validation", `zeros: ${error.message}`);
  } finally {
    request.finish(signal);
  }
}

// zeros = the answer, completed by the finished derivation of the same arm (model is reset
// when a new derivation starts, answer when a new arm is checked).
function publish() {
  const { model, checked } = store.state;
  if (!checked || (!answer && !model?.functions)) return;
  // (the model is reset when a derivation starts, so a model present is the checked arm's)
  shownFor = answer && !model?.functions ? answerFor : { arm: checked.arm, mode: checked.mode };
  const merged = { ...answer, ...(model?.functions ? zerosFromModel(model) : {}) };
  if (answer?.paper) {  // the paper's §4 marks stay on the derivation's cells
    for (const fn of Object.keys(merged)) if (answer[fn]?.paper) merged[fn] = { ...merged[fn], paper: true };
    Object.defineProperty(merged, "paper", { value: answer.paper, enumerable: false });
  }
  store.set({ zeros: merged });
  mark();
}

function mark() {
  markStale($("#zeromap"), store.state.zeros ? staleReason(shownFor, store.state) : "");
}

export function refresh() {
  const { arm, zeros, significance, selected, vocabulary } = store.state;
  renderZeroMap($("#zeromap"), arm?.joints.length || 0, zeros, significance?.report.function_significance || null,
    (fn) => store.set({ selected: fn, tab: "equations" }), selected, vocabulary,
    predict ? { marked: predict.marked, revealed: predict.revealed, onToggle: toggle } : null);
  drawTools();
  mark();
}
