// termscope page: wires the arm editor, zero map, equations, motion analysis, op counts and
// the 3D view to the JSON API (docs/api-contract.md). No build step: plain ES modules.

import { ApiError, derive, get, post } from "./api.js";
import * as A from "./analysis.js";
import { normaliseArm, renderEditor, showErrors } from "./editor.js";
import { fetchExact, fetchSimplified, renderEquation } from "./equations.js";
import * as store from "./store.js";
import { $, clear, debounce, downloadText, el } from "./util.js";
import { View3D, legend } from "./view3d.js";
import { distinctNames, renderZeroMap, zerosFromApi, zerosFromModel } from "./zeromap.js";
import yaml from "../vendor/js-yaml.js";

const { state } = store;
const page = {
  zeros: null, model: null, report: null, sweep: null, selected: null,
  generation: 0, valid: false, view: null, armList: [],
};
window.termscope = page; // for the browser tests and the curious

// ------------------------------------------------------------------ status

function status(text, progress = null) {
  $("#status-text").textContent = text || "";
  const bar = $("#progress");
  bar.hidden = progress === null;
  if (progress !== null) bar.value = progress;
  document.body.dataset.busy = progress !== null ? "1" : "";
}

function message(box, text, kind = "error") {
  clear($(box));
  if (text) $(box).append(el("p", { class: kind, role: kind === "error" ? "alert" : undefined }, text));
}

// ------------------------------------------------------------------ arm

async function loadLibraryArm(name, { record = true } = {}) {
  const arm = await get(`/api/arms/${encodeURIComponent(name)}`);
  page.report = null;
  store.setArm(normaliseArm(arm), { name, fromLibrary: true, record });
}

function renderArmBits() {
  renderEditor($("#editor"), state.arm, (arm) => store.setArm(arm));
  $("#arm-badge").textContent = state.arm
    ? `${state.arm.joints.map((j) => j.type).join("")}${state.modified ? " · edited" : ""}` : "";
  const select = $("#arm-select");
  select.value = state.modified || !state.armName ? "" : state.armName;
  $("#undo").disabled = state.undo.length === 0;
  A.renderMotionEditor($("#motion-editor"), state.arm, state.motion, (m) => store.set("motion", m));
}

// Validate, then zeros, derivation (progress bar), and a significance re-run if one was shown.
const recompute = debounce(async () => {
  const generation = ++page.generation;
  const stale = () => generation !== page.generation;
  const arm = state.arm;
  const mode = state.mode;
  if (!arm) return;
  try {
    await post("/api/arms/validate", { arm });
    showErrors($("#editor"), $("#validation"), []);
    page.valid = true;
  } catch (error) {
    if (stale()) return;
    page.valid = false;
    if (error instanceof ApiError && error.status === 422) {
      showErrors($("#editor"), $("#validation"), error.fields().map(armField));
      status("the arm is not valid");
    } else {
      message("#validation", error.message);
    }
    return;
  }
  if (stale()) return;
  page.view?.show(arm, { pose: arm.poses?.home ? "home" : undefined });
  status("finding zero functions…", 0);
  try {
    const zeros = await post("/api/zeros", { arm, mode });
    if (stale()) return;
    page.zeros = zerosFromApi(zeros, arm.joints.length);
    renderZeros();
  } catch (error) {
    if (!stale()) message("#validation", `zeros: ${error.message}`);
  }
  if (page.hadReport) runSignificance();
  try {
    const job = await derive(arm, mode, (event) => {
      if (!stale()) status(`deriving (${event.stage || event.status})…`, event.progress ?? 0);
    });
    if (stale()) return;
    page.model = job.result;
    if (page.model?.functions) {
      page.zeros = { ...page.zeros, ...zerosFromModel(page.model) };
      renderZeros();
    }
    A.renderOps($("#ops"), page.model, page.report);
    fillFunctions();
    status(`derived ${arm.name} (${mode}) in ${page.model?.seconds ?? "?"} s`);
    page.done = `${arm.name}|${mode}|${generation}`;
    if (page.selected) selectFunction(page.selected);
  } catch (error) {
    if (!stale()) status(`derivation failed: ${error.message}`);
  }
}, 250);

function armField({ path, msg }) {
  const parts = path.split(".");
  const at = parts.indexOf("joints");
  const tail = at >= 0 ? parts.slice(at) : parts.filter((p) => p !== "arm" && !/^(Arm|str)$/.test(p));
  return { path: tail.join("."), msg };
}

function renderZeros() {
  const n = state.arm?.joints.length || 0;
  renderZeroMap($("#zeromap"), n, page.zeros, page.report?.function_significance || null,
    (fn) => selectFunction(fn, true), page.selected);
}

// ------------------------------------------------------------------ equations

function fillFunctions() {
  const select = $("#function-select");
  clear(select);
  for (const fn of distinctNames(state.arm.joints.length)) {
    const zero = page.zeros?.[fn]?.zero;
    select.append(el("option", { value: fn }, zero ? `${fn} (0)` : fn));
  }
  if (page.selected) select.value = page.selected;
}

async function selectFunction(fn, switchTab = false) {
  page.selected = fn;
  $("#function-select").value = fn;
  if (switchTab) showTab("equations");
  renderZeros();
  const arm = state.arm;
  const generation = page.generation;
  renderEquation($("#equation"), fn, null, null);
  let exact = null;
  try {
    exact = await fetchExact(arm, state.mode, fn);
  } catch (error) {
    renderEquation($("#equation"), fn, null, null, error.message);
    return;
  }
  if (generation !== page.generation || page.selected !== fn) return;
  renderEquation($("#equation"), fn, exact, null);
  if (exact?.zero) {
    renderEquation($("#equation"), fn, exact, null, "identically zero: nothing to simplify");
    return;
  }
  try {
    const simple = await fetchSimplified(arm, A.motionSpec(state.motion), fn, Number($("#accuracy").value) || 0.95);
    if (generation === page.generation && page.selected === fn) renderEquation($("#equation"), fn, exact, simple);
  } catch (error) {
    if (page.selected === fn) renderEquation($("#equation"), fn, exact, null, `simplified: ${error.message}`);
  }
}

// ------------------------------------------------------------------ significance

async function runSignificance() {
  if (!page.valid) return;
  const arm = state.arm;
  const generation = page.generation;
  const body = { arm, motion: A.motionSpec(state.motion), threshold: state.threshold };
  status("analysing significance…", 0.5);
  $("#run-significance").disabled = true;
  try {
    const report = await post("/api/significance", body);
    if (generation !== page.generation) return;
    report.joint_types = arm.joints.map((j) => j.type).join("");
    page.report = report;
    page.hadReport = true;
    message("#analysis-messages", "");
    A.renderForcePlots($("#plots"), report, (t) => page.view?.seekTime(t));
    A.renderRanking($("#ranking-box"), report);
    A.renderSimplified($("#simplified"), report);
    A.renderOps($("#ops"), page.model, report);
    renderZeros();
    status(`analysed ${report.t.length} samples`);
    page.view?.show(arm, { t: report.t, q: report.q, forces: report.forces });
  } catch (error) {
    message("#analysis-messages", `significance: ${error.message}`);
    status("");
  } finally {
    $("#run-significance").disabled = false;
  }
}

const rethreshold = debounce(async () => {
  if (!page.report || !page.valid) return;
  const generation = page.generation;
  try {
    const report = await post("/api/significance", { arm: state.arm, motion: A.motionSpec(state.motion), threshold: state.threshold });
    if (generation !== page.generation) return;
    report.joint_types = page.report.joint_types;
    page.report = report;
    A.renderSimplified($("#simplified"), report);
    A.renderRanking($("#ranking-box"), report);
    A.renderOps($("#ops"), page.model, report);
    renderZeros();
  } catch (error) {
    message("#analysis-messages", `threshold: ${error.message}`);
  }
}, 300);

async function runSpeeds() {
  const speeds = $("#speeds").value.split(",").map((s) => Number(s.trim())).filter((v) => v > 0);
  store.set("speeds", $("#speeds").value);
  status("sweeping speeds…", 0.5);
  try {
    page.sweep = await post("/api/significance/speeds", { arm: state.arm, motion: A.motionSpec(state.motion), speeds });
    A.renderSpeedPlot($("#speed-plot"), page.sweep);
    status("");
  } catch (error) {
    message("#analysis-messages", `speeds: ${error.message}`);
    status("");
  }
}

// ------------------------------------------------------------------ report, import, export

async function saveReport() {
  if (!state.arm) return;
  const report = page.report ? { ...page.report, q: undefined } : null;
  const results = {
    significance: report,
    zeros: page.zeros,
    ops: page.model?.F_ops || null,
    speeds: page.sweep,
  };
  try {
    const saved = await post("/api/reports", {
      title: `${state.arm.name}${page.report ? ` along a ${state.motion.type} motion` : ""}`,
      arm: state.arm, motion: A.motionSpec(state.motion), thresholds: { significance: state.threshold }, results,
    });
    const link = $("#permalink");
    link.href = saved.url;
    link.textContent = `report ${saved.id}`;
    link.hidden = false;
    status("report saved");
  } catch (error) {
    status(`save failed: ${error.message}`);
  }
}

function exportName(ext) {
  return `${(state.arm?.name || "arm").replace(/[^A-Za-z0-9_-]+/g, "_")}.${ext}`;
}

async function importFile(file) {
  const text = await file.text();
  try {
    const data = /\.json$/i.test(file.name) ? JSON.parse(text) : yaml.load(text);
    if (!data || typeof data !== "object" || !Array.isArray(data.joints)) throw new Error("expected an arm with joints");
    page.report = null;
    store.setArm(normaliseArm(data), { name: null });
  } catch (error) {
    message("#validation", `import ${file.name}: ${error.message}`);
  }
}

// ------------------------------------------------------------------ tabs and boot

function showTab(name) {
  for (const b of document.querySelectorAll("nav.tabs button")) b.classList.toggle("active", b.dataset.tab === name);
  for (const t of document.querySelectorAll(".tab")) t.classList.toggle("active", t.id === `tab-${name}`);
  if (name === "analysis" && window.Plotly) for (const p of document.querySelectorAll("#plots .plot")) window.Plotly.Plots.resize(p);
}

function wire() {
  $("#arm-select").addEventListener("change", (e) => { if (e.target.value) loadLibraryArm(e.target.value); });
  $("#mode-select").addEventListener("change", (e) => store.set("mode", e.target.value));
  $("#undo").addEventListener("click", () => store.undo());
  document.addEventListener("keydown", (e) => {
    if ((e.ctrlKey || e.metaKey) && e.key === "z" && !/INPUT|SELECT|TEXTAREA/.test(document.activeElement?.tagName)) {
      e.preventDefault();
      store.undo();
    }
  });
  $("#import").addEventListener("change", (e) => { if (e.target.files[0]) importFile(e.target.files[0]); e.target.value = ""; });
  $("#export-json").addEventListener("click", () => downloadText(exportName("json"), JSON.stringify(state.arm, null, 2), "application/json"));
  $("#export-yaml").addEventListener("click", () => downloadText(exportName("yaml"), yaml.dump(state.arm, { flowLevel: 3, lineWidth: 100 }), "text/yaml"));
  $("#save-report").addEventListener("click", saveReport);
  $("#run-significance").addEventListener("click", runSignificance);
  $("#run-speeds").addEventListener("click", runSpeeds);
  $("#function-select").addEventListener("change", (e) => selectFunction(e.target.value));
  $("#accuracy").addEventListener("change", () => page.selected && selectFunction(page.selected));
  const slider = $("#threshold");
  const showEps = () => { $("#threshold-value").textContent = `ε = ${A.thresholdFromSlider(slider.value).toPrecision(2)}`; };
  slider.value = String(A.sliderFromThreshold(state.threshold));
  showEps();
  slider.addEventListener("input", () => {
    showEps();
    state.threshold = A.thresholdFromSlider(slider.value);
    store.save();
    rethreshold();
  });
  for (const b of document.querySelectorAll("nav.tabs button")) b.addEventListener("click", () => showTab(b.dataset.tab));
  store.onChange((what) => {
    if (what === "arm" || what === "mode") {
      renderArmBits();
      recompute();
    } else if (what === "motion") {
      renderArmBits();
      if (page.hadReport) runSignificance();
    }
  });
}

async function boot() {
  store.restore();
  wire();
  $("#mode-select").value = state.mode;
  $("#speeds").value = state.speeds;
  try {
    A.setKinds(await get("/api/view/kinds"));
  } catch {
    /* keep the built-in colours */
  }
  try {
    page.armList = await get("/api/arms");
  } catch (error) {
    status(`cannot list arms: ${error.message}`);
    page.armList = [];
  }
  const select = $("#arm-select");
  select.append(el("option", { value: "" }, "(edited)"),
    ...page.armList.map((a) => el("option", { value: a.name }, `${a.title || a.name} (${a.joint_types})`)));
  try {
    page.view = new View3D($("#view3d"), { onTime: (t) => A.setCursor(t) });
    await page.view.start();
    legend($("#view-legend-box"), A.KINDS);
  } catch (error) {
    $("#view3d").append(el("p", { class: "error" }, `3D view unavailable: ${error.message}`));
    page.view = null;
  }
  const wanted = new URL(location.href).searchParams.get("arm");
  if (!state.arm || (wanted && wanted !== state.armName)) {
    const name = wanted || (page.armList.find((a) => a.name === "puma560") || page.armList[0])?.name;
    if (name) await loadLibraryArm(name, { record: Boolean(state.arm) });
  } else {
    renderArmBits();
    recompute();
  }
  document.body.dataset.ready = "1";
}

boot();
