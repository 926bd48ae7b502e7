// The base parameters beside the zero map, and the simulated identification panel: pure
// renderers of the API's answers (POST /api/regressor, POST /api/identify/simulate;
// docs/identification.md). The expressions arrive typeset from the server (the core's
// printing, app/dynamics/printing.py): MathML shown through util.js mathNode, LaTeX copied.

import { PLOT_CONFIG, themed } from "./plots.js";
import { clear, copyText, el, fmt, mathNode } from "./util.js";

// ---------------------------------------------------------------- base parameters

// {reason: [names]} of the standard parameters without effect, in the answer's order.
export function groupedReasons(answer) {
  const groups = new Map();
  for (const name of answer.identifiable.unidentifiable) {
    const why = answer.why[name] || "no effect";
    if (!groups.has(why)) groups.set(why, []);
    groups.get(why).push(name);
  }
  return groups;
}

// LaTeX of every base parameter, one aligned line each (the copy button's text).
export function baseLatex(answer) {
  const lines = answer.base.map((b) => `\\mathrm{${b.name}} &= ${b.latex}`);
  return `\\begin{aligned}\n${lines.join(" \\\\\n")}\n\\end{aligned}`;
}

function copyButton(text) {
  const button = el("button", { type: "button", class: "small", title: "copy the LaTeX of every base parameter" }, "copy LaTeX");
  button.addEventListener("click", async () => {
    button.textContent = (await copyText(text)) ? "copied" : "copy failed";
    setTimeout(() => { button.textContent = "copy LaTeX"; }, 1200);
  });
  return button;
}

export function renderBaseParameters(root, answer) {
  clear(root);
  if (!answer) return;
  const { count, standard, rank_test: rank, regrouping_rules: rules } = answer;
  const unidentifiable = answer.identifiable.unidentifiable;
  root.append(el("h3", {}, "Base parameters ",
    el("span", { class: "count", id: "base-count" }, `${count} of ${standard.length}`)));
  root.append(el("p", { class: "hint" },
    `F = Y_B(q, q̇, q̈) β: only these ${count} combinations of the ${standard.length} standard parameters act on the joint forces `
    + `(rank of Y over ${rank.states} random states; kept ≥ ${fmt(rank.smallest_kept, 2)}, dropped ≤ ${fmt(rank.largest_dropped, 2)}; `
    + `Khalil's regrouping rules explain ${rules.explained} of the ${rules.null_space} combinations without effect). `,
    copyButton(baseLatex(answer))));
  const rows = answer.base.map((b) => el("tr", { "data-name": b.name },
    el("td", { class: "mono" }, b.name),
    el("td", { class: "expr", title: b.expression }, mathNode(b.mathml)),
    el("td", { class: "num" }, fmt(b.value))));
  // a scrolling region: focusable, so the keyboard scrolls it too (axe: scrollable-region-focusable)
  root.append(el("div", { class: "base-table", tabindex: "0", role: "region", "aria-label": "base parameters" }, el("table", { class: "data", id: "base-list" },
    el("thead", {}, el("tr", {}, el("th", {}, "β"), el("th", {}, "= in the standard parameters"), el("th", { class: "num" }, "value (arm)"))),
    el("tbody", {}, rows))));
  const without = el("div", { id: "unidentifiable" }, el("h4", {}, `Unidentifiable: ${unidentifiable.length}`));
  if (!unidentifiable.length) without.append(el("p", { class: "hint" }, "every standard parameter acts on some joint force."));
  for (const [why, names] of groupedReasons(answer)) {
    without.append(el("p", { class: "why" }, el("span", { class: "mono" }, names.join(", ")), ` — ${why}`));
  }
  root.append(without);
  const only = answer.identifiable.only_in_combinations;
  root.append(el("details", { class: "combinations" },
    el("summary", {}, `Only in combinations: ${only.length}; alone: ${answer.identifiable.alone.length}`),
    el("p", {}, "only in combinations: ", el("span", { class: "mono" }, only.join(", ") || "none")),
    el("p", {}, "identifiable alone: ", el("span", { class: "mono" }, answer.identifiable.alone.join(", ") || "none"))));
}

// ---------------------------------------------------------------- simulated identification

export const SIMULATION_DEFAULTS = { noise: 0.05, samples: 300, seed: 0 };

// The plot: true β as bars and β̂ ± σ as points (top), and the error in standard deviations
// (bottom), where the small parameters a linear scale hides are as legible as the large ones.
export function simulatedFigure(answer) {
  const names = answer.base.map((b) => b.name);
  const ink = getComputedStyle(document.documentElement).getPropertyValue("--fg").trim() || "#1d232b";
  const inStd = answer.base.map((b) => (b.std > 0 ? (b.estimate - b.true) / b.std : 0));
  const traces = [
    { type: "bar", x: names, y: answer.base.map((b) => b.true), name: "true β (arm file)", marker: { color: "#93c5fd" } },
    { type: "scatter", mode: "markers", x: names, y: answer.base.map((b) => b.estimate), name: "identified β̂ ± σ",
      marker: { color: "#c2410c", size: 6 }, error_y: { type: "data", array: answer.base.map((b) => b.std), visible: true, color: "#c2410c", thickness: 1.5, width: 3 } },
    { type: "scatter", mode: "markers", x: names, y: inStd, name: "(β̂ − β) / σ", xaxis: "x", yaxis: "y2",
      marker: { color: ink, size: 5 }, showlegend: true },
  ];
  const band = (k, colour) => ({ type: "rect", xref: "paper", yref: "y2", x0: 0, x1: 1, y0: -k, y1: k, fillcolor: colour, line: { width: 0 }, layer: "below" });
  const layout = themed({
    title: { text: `${answer.arm}: identified against true base parameters (noise σ = ${fmt(answer.noise)}, ${answer.states} samples)`, font: { size: 13 } },
    height: 420, margin: { l: 60, r: 10, t: 40, b: 80 }, barmode: "overlay",
    legend: { orientation: "h", y: 1.08, x: 0 },
    xaxis: { type: "category", tickangle: -60, tickfont: { size: 9 }, anchor: "y2" },
    yaxis: { domain: [0.42, 1], title: { text: "β" } },
    yaxis2: { domain: [0, 0.34], title: { text: "error / σ" }, zeroline: true },
    shapes: [band(2, "rgba(148,163,184,0.18)"), band(1, "rgba(148,163,184,0.28)")],
  });
  layout.yaxis2 = { ...themed({}).yaxis, ...layout.yaxis2 };
  return { traces, layout };
}

export function simulationSummary(answer) {
  const joints = answer.residual_rms.map((r, i) => `${fmt(r, 3)} (of τ RMS ${fmt(answer.tau_rms[i], 3)})`).join(", ");
  return [
    `cond(W_B) ${fmt(answer.condition_number, 4)} (the exciting trajectory's search: ${fmt(answer.excitation.condition_number, 4)}), ${answer.states} samples over ${fmt(answer.excitation.period)} s`,
    `residual RMS per joint ${joints}`,
    `${answer.within_one_std} of ${answer.count} within ±1σ, ${answer.within_two_std} within ±2σ; largest error ${fmt(100 * answer.max_error_relative, 3)} % of the largest |β|`,
  ];
}

export function simulationTable(answer) {
  return el("details", { class: "simulated-table" }, el("summary", {}, "the numbers"),
    el("table", { class: "data" },
      el("thead", {}, el("tr", {}, ...["β", "true", "identified", "σ", "%σ", "error / σ"].map((h) => el("th", {}, h)))),
      el("tbody", {}, answer.base.map((b) => el("tr", {},
        el("td", { class: "mono" }, b.name), el("td", { class: "num" }, fmt(b.true)), el("td", { class: "num" }, fmt(b.estimate)),
        el("td", { class: "num" }, fmt(b.std, 2)), el("td", { class: "num" }, b.relative_std_percent === null ? "–" : fmt(b.relative_std_percent, 2)),
        el("td", { class: "num" }, b.std > 0 ? fmt((b.estimate - b.true) / b.std, 2) : "–"))))));
}

export function drawSimulated(plot, answer) {
  const { traces, layout } = simulatedFigure(answer);
  window.Plotly.react(plot, traces, layout, PLOT_CONFIG);
}
