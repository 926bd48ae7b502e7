// Compare: "pin" the significance result on screen — its arm, motion or
// workspace box, threshold, parameter mode and lock — and see the next result beside it (two
// arms, or two thresholds). The pinned one is a frozen snapshot in state.pinned: later edits
// never mark it stale (it says it is a snapshot); the live card follows the page's usual stale
// rules (another arm, motion, box: marked until the new result is in; another ε: its kept terms
// follow at once, its op counts and worst error wait for the server's answer at that ε).
// Unpinning returns to the single view.

import * as C from "../compare.js";
import { loadPlotly } from "../plotly.js";
import { $, epsilon, markStale, staleReason } from "../util.js";

export const tab = null; // drawn inside the Motion & significance tab (its controller refreshes that tab)

let store = null;

export function mount(s) {
  store = s;
  $("#pin-result").addEventListener("click", toggle);
  store.subscribe(["pinned", "significance", "threshold", "vocabulary", "arm", "motion", "sampling", "workspace"], render);
  store.subscribe(["pinned", "significance", "arm", "motion", "sampling", "workspace", "threshold"], button);
  store.subscribe(["tab"], () => {
    if (store.state.tab === "analysis" && store.state.pinned && window.Plotly) {
      const plot = $("#plot-compare-shares");
      if (plot) window.Plotly.Plots.resize(plot);
    }
  });
  render();
  button();
}

export function refresh() {
  render();
}

// Why the result on screen cannot be pinned ("" when it can).
function whyNot() {
  const s = store.state.significance;
  if (!s) return "nothing to pin yet: analyse significance first";
  if (liveStale(s)) return "the result on screen is stale: pin it once the new one is in";
  return "";
}

function button() {
  const pin = $("#pin-result");
  const pinned = Boolean(store.state.pinned);
  const why = pinned ? "" : whyNot();
  pin.textContent = pinned ? "unpin (single view)" : "pin this result";
  pin.setAttribute("aria-pressed", String(pinned));
  pin.title = pinned ? "drop the snapshot and return to the single view" : "keep this result on screen and compare the next one with it";
  pin.disabled = Boolean(why);
  $("#pin-why").textContent = why;
  if (why) pin.setAttribute("aria-describedby", "pin-why");
  else pin.removeAttribute("aria-describedby");
}

// The result on screen as a frozen snapshot: the objects it was computed for (the store never
// mutates them: every change is a new object) and the page's mode and lock at that moment.
function snapshot(s) {
  const { mode, armName, modified } = store.state;
  return Object.freeze({
    arm: s.arm, armName, modified, mode, lock: store.state.lock ?? null,
    sampling: s.sampling || "motion", motion: s.motion, spec: s.spec || null, workspace: s.workspace || null,
    threshold: s.threshold, report: s.report, taken: new Date(),
  });
}

function toggle() {
  if (store.state.pinned) {
    store.set({ pinned: null });
    $("#pin-result").focus();
    return;
  }
  if (whyNot()) return;
  store.set({ pinned: snapshot(store.state.significance) });
  $("#compare").scrollIntoView({ block: "start" }); // the keyboard stays on the button
}

// The live result's stale reason (the page's rules: arm, then the samples, then ε for the tables).
function liveStale(s) {
  const { sampling, motion, workspace } = store.state;
  const arm = staleReason({ arm: s.arm }, store.state);
  if (arm) return arm;
  if ((s.sampling || "motion") !== sampling) return sampling === "workspace" ? "computed along a motion, not over the box" : "computed over the workspace box, not along the motion";
  if (sampling === "workspace" && s.workspace !== workspace) return "computed for the previous box";
  if (sampling !== "workspace" && s.motion !== motion) return "computed for the previous motion";
  return "";
}

const shortLabel = (words) => `${words.arm}, ${words.threshold.replace("threshold ", "")}`;

function render() {
  const { pinned, significance: s, vocabulary, threshold } = store.state;
  const box = $("#compare");
  const tab = $("#tab-analysis");
  box.hidden = !pinned;
  tab.classList.toggle("comparing", Boolean(pinned));
  if (!pinned) {
    box.replaceChildren();
    return;
  }
  const kinds = vocabulary?.term_kinds || [];
  if (!box.firstChild) {
    box.append(
      Object.assign(document.createElement("h3"), { id: "compare-title", textContent: "Compare: the pinned result beside the live one" }),
      Object.assign(document.createElement("div"), { className: "compare-cards", id: "compare-cards" }),
      Object.assign(document.createElement("div"), { id: "compare-plot" }));
    const cards = $("#compare-cards");
    for (const role of ["pinned", "live"]) {
      const card = document.createElement("section");
      card.className = `compare-card ${role}`;
      card.id = `compare-${role}`;
      card.setAttribute("aria-labelledby", `compare-${role}-h`);
      cards.append(card);
    }
  }
  const pinnedWords = C.conditions(pinned, vocabulary);
  const mine = C.summarise(pinned.report, pinned.threshold, kinds);
  const live = s ? liveResult(s) : null;
  const liveWords = live ? C.conditions(live, vocabulary) : null;
  const theirs = live ? C.summarise(s.report, threshold, kinds) : null;
  const stale = s ? liveStale(s) : "";
  const pendingEps = Boolean(s && s.threshold !== threshold);
  const pinnedCard = $("#compare-pinned");
  const liveCard = $("#compare-live");
  C.renderCard(pinnedCard, { role: "pinned", words: pinnedWords, me: mine, other: stale ? null : theirs, eps: pinned.threshold, kinds,
    note: `snapshot taken at ${pinned.taken.toLocaleTimeString()}: later edits do not change it.` });
  if (live) {
    C.renderCard(liveCard, { role: "live", words: { ...liveWords, threshold: `threshold ε = ${epsilon(threshold)}` }, me: theirs, other: stale ? null : mine,
      eps: threshold, kinds, pending: pendingEps, note: "follows the page: arm, motion or box, and ε." });
  } else {
    C.renderCard(liveCard, { role: "live", words: { arm: store.state.arm?.name || "" }, me: null, kinds,
      note: "no live result yet: it appears when the analysis of the arm on screen is in (analyse significance)." });
  }
  liveCard.dataset.arm = live ? live.arm.name : "";
  pinnedCard.dataset.arm = pinned.arm.name;
  markStale(liveCard, stale);
  const labels = { pinned: shortLabel(pinnedWords), live: liveWords ? `${liveWords.arm}, ε = ${epsilon(threshold)}` : "" };
  const plot = () => C.renderSharesPlot($("#compare-plot"), mine, stale ? null : theirs, kinds, labels);
  loadPlotly().then(plot, plot); // plotly comes on demand (plotly.js); without it the plot says nothing
}

// The live result with the page's mode and lock (as a snapshot would record them now).
function liveResult(s) {
  const { mode, modified } = store.state;
  return { arm: s.arm, mode, modified, lock: store.state.lock ?? null, sampling: s.sampling || "motion",
    motion: s.motion, spec: s.spec || null, threshold: s.threshold };
}
