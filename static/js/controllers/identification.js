// Identification, under the zero map: the base parameters of the checked arm (POST
// /api/regressor, fetched for every arm that passes validation, so the panel follows every
// edit) and the simulated identification (POST /api/identify/simulate, a job of seconds run on
// request: answered 202 with its id, followed by its server-sent events, its progress and
// stage under the button and in the status bar, as the Control tab's sweep). Each view is
// marked stale while the arm on screen is not the one it was computed for.

import { ApiError, Latest, followJob, isAbort, post } from "../api.js";
import {
  SIMULATION_DEFAULTS, drawSimulated, renderBaseParameters, simulationSummary, simulationTable,
} from "../identification.js";
import { loadPlotly } from "../plotly.js";
import { seconds } from "../stopwatch.js";
import { $, clear, el, markStale, message, staleReason } from "../util.js";
import { say } from "./status.js";

export const tab = null; // lives in the Zero map tab (controllers/zeros.js is that tab's)

let store = null;
const baseRequest = new Latest();
const runRequest = new Latest();
let inputs = null;

export function mount(s) {
  store = s;
  buildSimulationForm();
  store.subscribe(["checked"], fetchBase);
  store.subscribe(["base"], refreshBase);
  store.subscribe(["identified"], refreshIdentified);
  store.subscribe(["arm"], mark);
  store.subscribe(["tab"], () => {
    const plot = $("#identified-plot");
    if (store.state.tab === "zeros" && plot?.data) window.Plotly?.Plots.resize(plot);
  });
  refresh();
}

async function fetchBase() {
  const { checked } = store.state;
  if (!checked) {
    baseRequest.abort();
    return;
  }
  const { arm } = checked;
  const signal = baseRequest.start();
  try {
    const answer = await post("/api/regressor", { arm }, { signal });
    if (!signal.aborted) store.set({ base: { arm, answer } });
  } catch (error) {
    if (!isAbort(error) && !signal.aborted) message("#base-parameters", `base parameters: ${error.message}`);
  } finally {
    baseRequest.finish(signal);
  }
}

function numberInput(id, label, value, attrs, title) {
  const input = el("input", { id, type: "number", class: "num", value: String(value), ...attrs, "aria-label": label });
  return { input, label: el("label", { title }, `${label} `, input) };
}

function buildSimulationForm() {
  const root = $("#simulated-identification");
  const noise = numberInput("identify-noise", "noise σ", SIMULATION_DEFAULTS.noise, { min: "0", step: "0.01" },
    "standard deviation of the Gaussian noise added to every joint's torque (N·m; N at a prismatic joint)");
  const samples = numberInput("identify-samples", "samples", SIMULATION_DEFAULTS.samples, { min: "2", max: "5000", step: "50" },
    "measured states over one period of the exciting trajectory");
  const seed = numberInput("identify-seed", "seed", SIMULATION_DEFAULTS.seed, { min: "0", step: "1" },
    "seeds the trajectory's random starts and the noise: the same seed, the same answer");
  const run = el("button", { id: "run-identify", class: "primary", type: "button", onclick: simulate }, "simulate identification");
  const bar = el("progress", { id: "identify-progress", max: 1, value: 0, hidden: true, "aria-label": "simulated identification's progress" });
  const stage = el("span", { id: "identify-stage", class: "why", "aria-live": "polite" });
  inputs = { noise: noise.input, samples: samples.input, seed: seed.input, run, bar, stage };
  root.append(
    el("h3", {}, "Simulated identification"),
    el("p", { class: "hint" }, "On the arm on screen: an exciting trajectory (periodic, least cond(W_B) within the joint limits, |q̇| ≤ 1, |q̈| ≤ 1), "
      + "the model's torques along it (Eq. 1 with the drives) plus seeded Gaussian noise, then least squares — identified against true base parameters."),
    el("div", { class: "row wrap" }, noise.label, samples.label, seed.label, run, bar, stage),
    el("div", { id: "identified-messages", class: "messages" }),
    el("div", { id: "identified-result" }));
  // plotly (3.5 MB) parsed while the panel is read, not while a job runs: its parse holds the
  // page's main thread for a second on a busy machine, and the job's events wait behind it
  // (the bar then jumps instead of moving)
  const seen = new IntersectionObserver((entries) => {
    if (!entries.some((e) => e.isIntersecting)) return;
    seen.disconnect();
    loadPlotly().catch(() => {});
  });
  seen.observe(root);
}

async function simulate() {
  const { arm } = store.state;
  if (!arm) return;
  const body = { arm, noise: Number(inputs.noise.value), samples: Number(inputs.samples.value), seed: Number(inputs.seed.value) };
  const signal = runRequest.start();
  const { bar, stage } = inputs;
  message("#identified-messages", "");
  inputs.run.disabled = true;
  bar.hidden = false;
  bar.value = 0;
  stage.textContent = "";
  const started = performance.now();
  try {
    const plotly = loadPlotly();
    const job = await post("/api/identify/simulate", body, { signal });
    const final = await followJob(`/api/identify/simulate/jobs/${encodeURIComponent(job.id)}`, (event) => {
      bar.value = event.progress ?? bar.value;
      const words = event.status === "queued" ? "queued (waiting for a worker)" : event.stage || event.status;
      stage.textContent = words;
      say(store, `simulating identification: ${words}`, event.progress ?? null);
    }, { signal });
    if (final.status !== "done") throw new ApiError(500, final.error || `simulated identification ${final.status}`);
    await plotly;
    const answer = final.result;
    if (signal.aborted) return;
    store.set({ identified: { arm, body, answer } });
    say(store, `identified ${answer.count} base parameters in ${seconds((performance.now() - started) / 1000)}`);
  } catch (error) {
    if (!isAbort(error) && !signal.aborted) {
      message("#identified-messages", `simulated identification: ${error.message}`);
      say(store, "");
    }
  } finally {
    runRequest.finish(signal);
    if (!runRequest.busy) {
      inputs.run.disabled = false;
      bar.hidden = true;
      stage.textContent = "";
    }
  }
}

function mark() {
  const { base, identified } = store.state;
  markStale($("#base-parameters"), base ? staleReason({ arm: base.arm }, store.state) : "");
  markStale($("#identified-result"), identified ? staleReason({ arm: identified.arm }, store.state) : "");
}

function refreshBase() {
  renderBaseParameters($("#base-parameters"), store.state.base?.answer || null);
  mark();
}

function refreshIdentified() {
  const { identified } = store.state;
  const root = clear($("#identified-result"));
  if (identified && window.Plotly) {
    const { answer } = identified;
    const plot = el("div", { id: "identified-plot", class: "plot" });
    root.append(el("ul", { class: "identified-summary" }, simulationSummary(answer).map((line) => el("li", {}, line))), plot, simulationTable(answer));
    drawSimulated(plot, answer);
  }
  mark();
}

export function refresh() {
  refreshBase();
  refreshIdentified();
}
