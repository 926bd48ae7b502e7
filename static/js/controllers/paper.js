// The Paper tab: a guided walk through Bejczy & Paul's §2–§5 on the arm on screen, one step at
// a time (paperStep), each with what the paper claims and what the API computes for the checked
// arm: /api/zeros (steps 1, 2), /api/codegen with `lock` (3), /api/expressions and /api/simplify
// over the workspace (4), /api/significance/speeds (5). Results are marked stale when the arm,
// mode or motion changes, and requests for an old arm are aborted.
//
// Joint locking: the lock bar holds joints of the arm fixed (POST /api/lock) and puts the locked
// arm on screen (store.setArm: undoable, and every view follows it by the store's rules); `lock`
// remembers the arm it was locked from ({base, baseName, baseModified, joints, arm}) so the bar
// shows which joints are held and can unlock. Step 2 drives the zero map's highlight of the
// paper's list (paperFocus).

import { Latest, isAbort, post } from "../api.js";
import { motionSpec } from "../analysis.js";
import { runSweep, sweepBody, tradeoffWords } from "../control.js";
import { tradeoffPlot } from "../control-plots.js";
import { PLOT_CONFIG, themed } from "../plots.js";
import { loadPlotly } from "../plotly.js";
import { normaliseArm } from "../editor.js";
import * as P from "../paper.js";
import { mountPresentation } from "../present.js";
import { claimsExport } from "../claims.js";
import { whatIfBar } from "../whatif.js";
import { $, DEG, clear, el, fmt, markStale, staleReason } from "../util.js";
import { distinctNames, zerosFromApi } from "../zeromap.js";

export const tab = "paper";

const SLOW_FAST = [0.1, 1, 3]; // speed factors of step 5 (those of benchmarks.bench_analysis)
const WORKSPACE = {};          // step 4: the API's default workspace samples (the CLI's --workspace)

let store = null;
const requests = new Map(P.STEPS.map((s) => [s.id, new Latest()]));
const shown = new Map();       // step → {arm, mode[, motion]} its result was drawn for
const results = new Map();     // step → the data drawn
let zerosAnswer = null;        // {arm, mode, zeros} of the last /api/zeros answer (steps 1, 2)
let lockDraft = {};            // the lock bar's ticks before "apply": {joint: degrees}

const depends = (step) => (step === 5 || step === 6 ? ["arm", "mode", "motion"] : ["arm", "mode"]);

export function mount(s) {
  store = s;
  reconcileLock();
  build();
  store.subscribe(["arm"], reconcileLock);
  // requests for the arm (or mode) before are cancelled; a new motion concerns step 5 only
  store.subscribe(["arm", "mode"], () => { for (const r of requests.values()) r.abort(); });
  store.subscribe(["motion"], () => { requests.get(5).abort(); requests.get(6).abort(); });
  store.subscribe(["arm", "mode", "motion"], markAll);
  store.subscribe(["arm"], () => { if (!store.state.lock) lockDraft = {}; }); // ticks belong to one arm
  store.subscribe(["arm", "lock"], drawLockBar);
  store.subscribe(["arm", "mode", "lock"], drawIntro);
  store.subscribe(["checked", "armProblem", "motion", "tab", "paperStep"], update);
  store.subscribe(["paperStep"], showStep);
  store.subscribe(["paperFocus", "zeros", "tab"], drawFocus);
  // the highlight is the §4 list's: an arm without it (joints locked, another arm) ends it,
  // rather than leaving a note on the zero map that there is nothing to highlight
  store.subscribe(["arm"], () => {
    const types = (store.state.arm?.joints || []).map((j) => j.type).join("");
    if (store.state.paperFocus && types !== P.PAPER.armTypes) store.set({ paperFocus: false });
  });
  store.subscribe(["vocabulary", "paperFocus"], () => redraw());
  store.subscribe(["threshold"], () => draw(5)); // the one step that shows ε (a slider step redraws no other)
  // step 7: another function picked (its own select, or the Equations tab's button) is fetched
  store.subscribe(["workedFunction"], () => { requests.get(7).abort(); shown.delete(7); update(); });
  mountPresentation(store, { go });
  $("#work-it")?.addEventListener("click", () => {
    const fn = store.state.selected;
    if (fn) store.set({ workedFunction: fn, tab: "paper", paperStep: 7 });
  });
  store.subscribe(["selected"], () => { const b = $("#work-it"); if (b) b.disabled = !store.state.selected; });
  drawIntro();
  drawLockBar();
  showStep();
  drawFocus();
}

export function refresh() {
  update();
}

// ------------------------------------------------------------------------ layout

function build() {
  const root = $("#paper");
  const steps = P.STEPS.map((s) => el("section", { class: "paper-step", id: `paper-step-${s.id}`, "data-step": String(s.id), "aria-labelledby": `paper-step-${s.id}-title`, hidden: true },
    el("h3", { id: `paper-step-${s.id}-title` }, `${s.id}. ${s.section} ${s.title}`),
    el("div", { class: "paper-pair" },
      el("div", { class: "claim" }, el("h4", {}, "The paper claims"), ...P.claim(s.id)),
      el("div", { class: "computed" }, el("h4", {}, "This page computes, live"),
        el("div", { class: "result", id: `paper-result-${s.id}`, "aria-live": "polite" })))));
  const nav = el("nav", { class: "paper-nav", "aria-label": "steps of the walk" },
    el("button", { id: "paper-prev", onclick: () => go(-1) }, "← previous"),
    el("ol", {}, P.STEPS.map((s) => el("li", {}, el("button", { class: "step-pill", "data-goto": String(s.id), title: `${s.section} ${s.title}`,
      onclick: () => store.set({ paperStep: s.id }) }, el("b", {}, String(s.id)), ` ${s.section} ${s.short}`)))),
    el("button", { id: "paper-next", onclick: () => go(1) }, "next →"));
  root.replaceChildren(el("p", { id: "paper-intro", class: "paper-intro" }), el("div", { id: "paper-lock", class: "lock-bar" }), nav, ...steps,
    el("div", { class: "row wrap paper-export" }, claimsExport()));
}

function go(by) {
  const next = Math.min(P.STEPS.length, Math.max(1, (store.state.paperStep || 1) + by));
  store.set({ paperStep: next });
}

function showStep() {
  const current = store.state.paperStep || 1;
  for (const s of P.STEPS) $(`#paper-step-${s.id}`).hidden = s.id !== current;
  for (const b of document.querySelectorAll("#paper .paper-nav [data-goto]")) {
    if (Number(b.dataset.goto) === current) b.setAttribute("aria-current", "step");
    else b.removeAttribute("aria-current");
  }
  $("#paper-prev").disabled = current === 1;
  $("#paper-next").disabled = current === P.STEPS.length;
}

function drawIntro() {
  const { arm, mode } = store.state;
  const intro = $("#paper-intro");
  if (!arm) return;
  const types = arm.joints.map((j) => j.type).join("");
  intro.replaceChildren(`A walk through Bejczy & Paul, “Simplified Robot Arm Dynamics for Control” (1981), §2–§5, on the arm on screen: `,
    el("b", { id: "paper-arm" }, arm.name), ` (${types}, ${mode} mode). Each step sets what the paper claims beside what the API computes for this arm now; `,
    "where the two differ the step says so, with the reason in ", el("a", { href: P.DOC, target: "_blank", rel: "noopener" }, "docs/paper-reproduction.md"), ".",
    introNote(arm, types));
}

function introNote(arm, types) {
  const { lock } = store.state;
  if (lock?.arm === arm) {
    return el("span", { class: "stanford-note", id: "paper-locked-note" }, ` Joints ${Object.keys(lock.joints).join(", ")} of ${lock.base.name} are locked in the page: `,
      "every step runs on the locked arm; step 3 also counts the paper's own case from the unlocked arm, and steps 2 and 4 compare with the paper only once unlocked.");
  }
  if (types === P.PAPER.armTypes) return "";
  return el("span", { class: "stanford-note", "data-stanford-specific": "true" },
    ` The paper's figures are for the Stanford-Scheinman arm (${P.PAPER.armTypes}); on ${arm.name} each step says which claims are Stanford-specific.`);
}

// ------------------------------------------------------------------------ the lock bar

// `lock` belongs to the arm it produced: another arm on screen (an edit, a library pick, undo)
// ends it. After a reload the restored arm is a copy: the same JSON keeps the lock.
function reconcileLock() {
  const { lock, arm } = store.state;
  if (!lock || lock.arm === arm) return;
  if (arm && JSON.stringify(lock.arm) === JSON.stringify(arm)) store.set({ lock: { ...lock, arm } });
  else store.set({ lock: null });
}

const baseArm = () => store.state.lock?.base || store.state.arm;

function drawLockBar() {
  const root = $("#paper-lock");
  const { lock } = store.state;
  const base = baseArm();
  if (!base) {
    clear(root);
    return;
  }
  const held = lock?.joints || {};
  if (!Object.keys(lockDraft).length || lock) lockDraft = Object.fromEntries(Object.entries(held).map(([j, v]) => [j, shownValue(base, j, v)]));
  const boxes = base.joints.map((joint, i) => {
    const j = String(i + 1);
    const on = j in lockDraft;
    const unit = joint.type === "P" ? "m" : "°";
    const value = el("input", { type: "number", class: "num", step: joint.type === "P" ? "0.01" : "1", value: on ? lockDraft[j] : 0,
      "aria-label": `joint ${j} held at (${unit})`, "data-lock-value": j, disabled: !on });
    const box = el("input", { type: "checkbox", "data-lock-joint": j, checked: on, "aria-label": `lock joint ${j}` });
    box.addEventListener("change", () => {
      if (box.checked) lockDraft[j] = Number(value.value) || 0;
      else delete lockDraft[j];
      value.disabled = !box.checked;
    });
    value.addEventListener("change", () => { if (j in lockDraft) lockDraft[j] = Number(value.value) || 0; });
    return el("span", { class: `lock-joint${j in held ? " held" : ""}`, "data-joint": j },
      el("label", {}, box, ` ${j} ${joint.type}`), " at ", value, ` ${unit}`);
  });
  const words = lockWords(held, base);
  root.replaceChildren(
    el("span", { class: "lock-title" }, "Joint locking"),
    el("span", { class: "lock-joints" }, boxes),
    el("button", { id: "lock-apply", onclick: () => applyLock({ ...lockDraft }) }, "lock ticked joints"),
    lock ? el("button", { id: "lock-clear", onclick: unlock }, "unlock all") : "",
    el("span", { id: "lock-state", class: `lock-state${lock ? " on" : ""}`, "data-locked": Object.keys(held).join(","), role: "status" },
      lock ? `Locked in the page: ${words}. The editor, zero map, equations, significance and 3D view show ${store.state.arm?.name}.`
        : "No joint locked: the page shows the whole arm."));
}

const round = (v) => Math.round(v * 1000) / 1000;
const prismatic = (arm, j) => arm.joints[Number(j) - 1]?.type === "P";
// a held value as the bar shows it: degrees for a revolute joint, metres for a prismatic one
const shownValue = (arm, j, v) => (prismatic(arm, j) ? Number(v) : round(Number(v) * DEG));

function lockWords(joints, arm) {
  const entries = Object.entries(joints);
  if (!entries.length) return "none";
  return entries.map(([j, v]) => `joint ${j} at ${fmt(shownValue(arm, j, v), 4)}${prismatic(arm, j) ? " m" : "°"}`).join(", ");
}

// joints: {joint: degrees (or metres, prismatic)} on the base arm; {} unlocks.
async function applyLock(degrees, { signal } = {}) {
  const base = baseArm();
  const { lock } = store.state;
  if (!Object.keys(degrees).length) return unlock();
  const joints = Object.fromEntries(Object.entries(degrees).map(([j, v]) => [j, prismatic(base, j) ? Number(v) : Number(v) / DEG]));
  const state = $("#lock-state");
  try {
    const locked = normaliseArm(await post("/api/lock", { arm: base, lock: joints }, { signal }));
    const from = lock || { base, baseName: store.state.armName, baseModified: store.state.modified };
    store.set({ significance: null, sweep: null }); // another arm: its analysis goes (as arm.js does)
    store.setArm(locked, { name: null });
    store.set({ lock: { base: from.base, baseName: from.baseName, baseModified: from.baseModified, joints, arm: store.state.arm } });
  } catch (error) {
    if (!isAbort(error) && state) state.textContent = `cannot lock: ${error.message}`;
  }
}

function unlock() {
  const { lock } = store.state;
  lockDraft = {};
  if (!lock) return drawLockBar();
  store.set({ significance: null, sweep: null });
  store.setArm(lock.base, { name: lock.baseName, fromLibrary: Boolean(lock.baseName) && !lock.baseModified });
  store.set({ lock: null });
}

// ------------------------------------------------------------------------ the zero map's highlight

function setFocus(on, open) {
  store.set({ paperFocus: on, ...(open ? { tab: "zeros" } : {}) });
}

function drawFocus() {
  const { paperFocus, zeros } = store.state;
  const map = $("#zeromap");
  const paper = zeros?.paper;
  map?.classList.toggle("paper-focus", Boolean(paperFocus && paper));
  const bar = $("#paper-focus-bar");
  if (!bar) return;
  bar.hidden = !paperFocus;
  if (!paperFocus) return clear(bar);
  bar.replaceChildren(
    el("span", {}, paper
      ? `Highlighting the paper's §4 list (from the Paper tab): ${paper.found.length} of ${paper.listed} found zero here, outlined in their class colours; the other cells are shown plain.`
      : "The paper's §4 list is for the Stanford-Scheinman arm (RRPRRR): nothing of it to highlight on this arm."),
    el("button", { class: "small", id: "paper-focus-off", onclick: () => setFocus(false) }, "stop highlighting"),
    el("button", { class: "small", id: "paper-focus-back", onclick: () => store.set({ tab: "paper", paperStep: 2 }) }, "back to the Paper tab"));
}

// ------------------------------------------------------------------------ the steps

function staleFor(step) {
  return staleReason(shown.get(step) || null, store.state);
}

function markAll() {
  for (const s of P.STEPS) markStale($(`#paper-result-${s.id}`), staleFor(s.id));
}

// Compute the step on screen when the tab is shown and the arm is checked, unless it is current.
function update() {
  const { tab: current, checked, paperStep } = store.state;
  markAll();
  const step = paperStep || 1;
  if (current === "paper" && !checked && !results.has(step)) {
    $(`#paper-result-${step}`).replaceChildren(el("p", { class: "hint" }, store.state.armProblem || "waiting for the server to check the arm…"));
  }
  if (current !== "paper" || !checked) return;
  if (shown.has(step) && !staleFor(step)) return;
  if (requests.get(step).busy) return;
  run(step);
}

function forState(step, arm) {
  const { mode, motion } = store.state;
  return Object.fromEntries(depends(step).map((k) => [k, { arm, mode, motion }[k]]));
}

async function run(step) {
  const { checked } = store.state;
  const { arm, mode } = checked;
  const box = $(`#paper-result-${step}`);
  const request = requests.get(step);
  const signal = request.start();
  const forNow = forState(step, arm);
  if (!shown.has(step)) box.replaceChildren(el("p", { class: "hint" }, "computing…"));
  box.dataset.busy = "1";
  try {
    const data = await compute(step, arm, mode, signal);
    if (signal.aborted) return;
    results.set(step, data);
    shown.set(step, forNow);
    draw(step);
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    shown.set(step, forNow);
    box.replaceChildren(el("p", { class: "error", role: "alert" }, `step ${step}: ${error.message}`));
  } finally {
    request.finish(signal);
    delete box.dataset.busy;
    markStale(box, staleFor(step));
  }
}

async function zerosOf(arm, mode, signal) {
  if (zerosAnswer?.arm === arm && zerosAnswer.mode === mode) return zerosAnswer.zeros;
  const answer = await post("/api/zeros", { arm, mode }, { signal });
  zerosAnswer = { arm, mode, zeros: zerosFromApi(answer, arm.joints.length) };
  return zerosAnswer.zeros;
}

async function compute(step, arm, mode, signal) {
  const { lock, motion } = store.state;
  switch (step) {
    case 1:
    case 2:
      return { arm, mode, zeros: await zerosOf(arm, mode, signal), base: lock?.arm === arm ? lock.base : arm, locked: lock?.arm === arm };
    case 3: {
      // the paper's case on the unlocked arm: joints after the third fixed at 0
      const base = lock?.arm === arm ? lock.base : arm;
      const lockJoints = Object.fromEntries(base.joints.slice(3).map((_, i) => [String(i + 4), 0]));
      const code = await post("/api/codegen", Object.keys(lockJoints).length ? { arm: base, lock: lockJoints } : { arm: base }, { signal });
      const pageLock = lock?.arm === arm ? lock : null;
      const screenCode = pageLock && !P.sameLock(pageLock.joints, lockJoints) ? await post("/api/codegen", { arm }, { signal }) : null;
      return { arm, base, lockJoints, code, screenCode, pageLock };
    }
    case 4: {
      const [exact, simplified] = await Promise.all([
        post("/api/expressions", { arm, mode, functions: ["D11"] }, { signal }),
        post("/api/simplify", { arm, workspace: WORKSPACE, function: "D11", accuracy: P.PAPER.d11Simplified.accuracy }, { signal })]);
      return { arm, mode, exact: exact.D11, simplified, locked: lock?.arm === arm, base: lock?.arm === arm ? lock.base : arm };
    }
    case 5: {
      const spec = motionSpec(motion);
      const sweep = await post("/api/significance/speeds", { arm, motion: spec, speeds: SLOW_FAST }, { signal });
      return { arm, sweep, motionWords: motionWords(spec) };
    }
    case 7: {
      const name = workedName(arm);
      return { arm, mode, name, worked: await post("/api/worked", { arm, mode, function: name }, { signal }) };
    }
    case 6: {
      const spec = motionSpec(motion);
      const box = $("#paper-result-6");
      const result = await runSweep(sweepBody(arm, spec), (event) => {
        if (!signal.aborted && !results.has(6)) box.replaceChildren(el("p", { class: "hint", id: "paper-control-progress" }, `simulating: ${event.stage || event.status} (${Math.round(100 * (event.progress || 0))} %)`));
      }, { signal });
      return { arm, result, words: tradeoffWords(result.rows), motionWords: motionWords(spec) };
    }
    default:
      return null;
  }
}

// The function step 7 works out: the one asked for (its select, the Equations tab), if this arm
// has it, else D12 (Eq. 2 with a vanishing term on most arms), D11 for one joint.
function workedName(arm) {
  const names = distinctNames(arm.joints.length);
  const asked = store.state.workedFunction;
  if (asked && names.includes(asked)) return asked;
  return names.includes("D12") ? "D12" : "D11";
}

function motionWords(m) {
  if (m.type === "quintic" || m.type === "cubic" || m.type === "trapezoid") return `${m.type} from “${m.from}” to “${m.to}”, ${m.duration} s, ${m.samples} samples`;
  return `${m.type}${m.duration ? `, ${m.duration} s` : ""}${m.samples ? `, ${m.samples} samples` : ""}`;
}

function redraw() {
  for (const step of results.keys()) draw(step);
}

function draw(step) {
  const data = results.get(step);
  const box = $(`#paper-result-${step}`);
  if (!data || !box) return;
  const { vocabulary, paperFocus, threshold } = store.state;
  const stanford = (data.base || data.arm).joints.map((j) => j.type).join("") === P.PAPER.armTypes;
  clear(box);
  if (step === 7) {
    P.renderWorked(box, { ...data, chosen: data.name, names: distinctNames(data.arm.joints.length), vocabulary,
      onPick: (fn) => store.set({ workedFunction: fn }) });
  } else if (step === 1) P.renderCounts(box, data);
  else if (step === 2) P.renderZeros(box, { ...data, stanford, vocabulary, focus: paperFocus, onFocus: setFocus });
  else if (step === 3) P.renderWrist(box, { ...data, stanford, onLock: (joints) => applyLock(joints), onUnlock: unlock });
  else if (step === 4) P.renderD11(box, { ...data, stanford });
  else if (step === 5) P.renderSpeeds(box, { ...data, vocabulary, threshold });
  else if (step === 6) {
    P.renderControl(box, data);
    loadPlotly().then((Plotly) => {
      const plot = $("#paper-control-plot");
      if (!plot || results.get(6) !== data) return;
      const { traces, layout } = tradeoffPlot(data.result.rows);
      Plotly.newPlot(plot, traces, themed(layout), PLOT_CONFIG);
    }).catch(() => {});
  }
  const whatIf = whatIfBar(step, store, { onRun: () => {  // step 5: the motion at that speed, analysed
    store.set({ tab: "analysis" });
    setTimeout(() => $("#run-significance")?.click(), 0);
  } });
  if (whatIf) box.append(whatIf);
  box.dataset.arm = data.arm.name;
  box.dataset.done = "1";
  markStale(box, staleFor(step));
}
