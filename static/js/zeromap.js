// The zero map: grids of D_ij, of each D_i·· slice of D_ijk, and of D_i, coloured by why a
// function vanishes (the server's zero classes: Eq. 5, Eq. 6, this arm's geometry, declared
// symmetries or parameter values) or, once a motion has been analysed, whether it is
// significant. Labels and colours are the vocabulary's (vocabulary.js).

import { clear, el, pct } from "./util.js";
import { entry, paint } from "./vocabulary.js";

// The server's name of the function at grid position (i, j) or (i, j, k): it names each
// function once, D_ij with i ≤ j (D_ji = D_ij) and D_ijk with j ≤ k (D_ikj = D_ijk).
export function functionName(i, j, k) {
  if (j === undefined) return `D${i}`;
  if (k === undefined) return `D${Math.min(i, j)}${Math.max(i, j)}`;
  return `D${i}${Math.min(j, k)}${Math.max(j, k)}`;
}

// Every distinct function of an n-joint arm, in the server's order.
export function distinctNames(n) {
  const names = [];
  for (let i = 1; i <= n; i++) for (let j = i; j <= n; j++) names.push(functionName(i, j));
  for (let i = 1; i <= n; i++) for (let j = 1; j <= n; j++) for (let k = j; k <= n; k++) names.push(functionName(i, j, k));
  for (let i = 1; i <= n; i++) names.push(functionName(i));
  return names;
}

// What a cell shows: its zero class, or for a nonzero function with a significance result the
// overlay's "significant" / "insignificant".
export function displayClass(zeroClass, significance) {
  if (zeroClass !== "nonzero" || !significance) return zeroClass;
  return significance.significant ? "significant" : "insignificant";
}

function describe(vocabulary, id) {
  const known = vocabulary?.zero_classes?.some((c) => c.id === id);
  return entry(vocabulary, known ? "zero_classes" : "overlay", id);
}

// The server's reason without what the class's label already says: "nonzero" under the label
// "nonzero" is no reason; "zero by the declared symmetries (…)" under "zero by symmetry" is
// "the declared symmetries (…)"; "Eq. 6: joint 3 is prismatic …" under "zero by Eq. 6" is
// "joint 3 is prismatic …".
export function ownReason(label, zeroClass, reason) {
  let text = String(reason || "").trim();
  const same = (a, b) => a.toLowerCase() === b.toLowerCase();
  if (!text || same(text, label) || same(text, zeroClass)) return "";
  if (/^zero\b/i.test(label)) text = text.replace(/^zero\s+(?:by|because|for)\s+/i, "");
  const equation = /\bEq\. ?\d+\b/.exec(label)?.[0];
  if (equation && text.startsWith(equation)) {
    text = text.slice(equation.length).replace(/^\s*\(([^)]*)\):\s*/, "$1: ").replace(/^\s*:\s*/, "");
  }
  return text;
}

// A cell's tooltip: the function, the class it is shown in, and each reason once.
export function cellTitle(fn, label, zeroClass, reason, extras = []) {
  const reasons = [ownReason(label, zeroClass, reason), ...extras].filter(Boolean);
  return `${fn}: ${label}${reasons.length ? ` — ${reasons.join("; ")}` : ""}`;
}

// Predict, then reveal (predict.js): while predicting the classes are hidden and a cell is a
// toggle (marked: expected zero); once revealed each cell shows its class and its outcome.
const OUTCOME = { hit: "✓", miss: "○", "false-alarm": "✗" };

function predictCell(fn, info, predict) {
  const zeroClass = info?.class ?? "nonzero";
  const marked = predict.marked.has(fn);
  if (!predict.revealed) {
    return el("button", { class: `cell predict${marked ? " marked" : ""}`, "aria-pressed": String(marked),
      title: `${fn}: ${marked ? "marked as identically zero (click to unmark)" : "click to mark as identically zero"}`,
      "data-name": fn, "data-shown": "hidden", onclick: () => predict.onToggle(fn) }, fn);
  }
  const zero = zeroClass !== "nonzero";
  const result = zero ? (marked ? "hit" : "miss") : marked ? "false-alarm" : "";
  const label = describe(predict.vocabulary, zeroClass).label;
  return el("button", { class: `cell revealed${result ? ` ${result}` : ""}`, style: paint(zeroClass),
    title: cellTitle(fn, label, zeroClass, info?.reason, result ? [{ hit: "you marked it: a hit", miss: "not marked: a miss", "false-alarm": "marked, but not zero: a false alarm" }[result]] : []),
    "data-name": fn, "data-class": zeroClass, "data-shown": zeroClass, "data-outcome": result, "data-zero": String(zero),
    onclick: () => predict.onSelect(fn) }, result ? `${OUTCOME[result]}${fn}` : fn);
}

function cell(fn, info, significance, onSelect, selected, vocabulary) {
  const zeroClass = info?.class ?? "nonzero";
  const shown = displayClass(zeroClass, significance);
  const extras = [];
  if (significance && zeroClass === "nonzero") extras.push(`largest share of a term using it: ${pct(significance.share)}`);
  if (info?.paper) extras.push("listed as zero in the paper (§4)");
  return el("button", {
    class: `cell${selected === fn ? " selected" : ""}${info?.paper ? " paper" : ""}`, style: paint(shown),
    title: cellTitle(fn, describe(vocabulary, shown).label, zeroClass, info?.reason, extras),
    "data-name": fn, "data-class": zeroClass, "data-shown": shown, "data-paper": String(Boolean(info?.paper)),
    "data-zero": String(zeroClass !== "nonzero"),
    onclick: () => onSelect(fn),
  }, fn);
}

function grid(title, n, make, id) {
  const table = el("table", { class: "grid", id });
  const header = el("tr", {}, el("th", {}, ""), ...Array.from({ length: n }, (_, k) => el("th", {}, String(k + 1))));
  table.append(header);
  for (let r = 1; r <= n; r++) {
    table.append(el("tr", {}, el("th", {}, String(r)), ...Array.from({ length: n }, (_, c) => el("td", {}, make(r, c + 1)))));
  }
  return el("figure", { class: "gridbox" }, el("figcaption", {}, title), table);
}

// zeros: {name: {zero, class, reason}}; significance: {name: {share, significant}} or null;
// predict: {marked: Set, revealed, onToggle(fn)} while the class predicts (predict.js), else null.
export function renderZeroMap(root, n, zeros, significance, onSelect, selected, vocabulary, predict = null) {
  clear(root);
  if (!zeros) return;
  const shownClasses = new Set();
  const make = (...indices) => {
    const fn = functionName(...indices);
    const node = predict ? predictCell(fn, zeros[fn], { ...predict, vocabulary, onSelect })
      : cell(fn, zeros[fn], significance?.[fn], onSelect, selected, vocabulary);
    shownClasses.add(node.dataset.shown);
    return node;
  };
  const blocks = [];
  blocks.push(grid("D_ij (row i, column j; D_ij = D_ji)", n, (i, j) => make(i, j), "grid-dij"));
  for (let i = 1; i <= n; i++) {
    blocks.push(grid(`D_${i}jk (row j, column k; D_${i}jk = D_${i}kj)`, n, (j, k) => make(i, j, k), `grid-d${i}jk`));
  }
  const gravity = el("table", { class: "grid", id: "grid-di" },
    el("tr", {}, ...Array.from({ length: n }, (_, k) => el("th", {}, String(k + 1)))),
    el("tr", {}, ...Array.from({ length: n }, (_, k) => el("td", {}, make(k + 1)))));
  blocks.push(el("figure", { class: "gridbox" }, el("figcaption", {}, "D_i (gravity loads)"), gravity));
  // the legend names each class shown, in the vocabulary's order
  const known = [...(vocabulary?.zero_classes || []), ...(vocabulary?.overlay || [])];
  const unknown = [...shownClasses].filter((id) => !known.some((c) => c.id === id)).map((id) => describe(vocabulary, id));
  const legend = el("div", { class: "legend", id: "zero-legend" }, ...[...known, ...unknown]
    .filter((c) => shownClasses.has(c.id))
    .map((c) => el("span", { class: "key", "data-class": c.id, title: c.description || (vocabulary?.overlay?.some((o) => o.id === c.id) ? OVERLAY_HELP : "") },
      el("i", { class: "swatch zero", style: paint(c.id) }), c.label)));
  // the paper's §4 list, beside the class legend (not a class: an outline over the colours)
  const paper = zeros.paper;
  const paperKey = paper ? el("p", { class: "key paper-key", id: "paper-key", title: "the 35 functions Bejczy & Paul list as identically zero for the Stanford arm (§4)" },
    el("i", { class: "swatch zero paper" }), ` outlined: the paper's §4 list — ${paper.found.length} of ${paper.listed} found zero here`
      + (paper.missing.length ? ` (not zero here: ${paper.missing.join(", ")})` : "")) : "";
  if (predict && !predict.revealed) {  // nothing that gives the answer away: no legend, no count
    root.append(el("p", { class: "hint", id: "zero-count" }, `${predict.marked.size} of ${distinctNames(n).length} distinct functions marked as identically zero.`),
      el("div", { class: "grids predicting" }, blocks));
    return;
  }
  root.append(legend, paperKey, legendHelp(vocabulary, shownClasses, unknown),
    el("p", { class: "hint", id: "zero-count" }, countText(n, zeros, vocabulary)),
    el("div", { class: "grids" }, blocks));
}

// What the colours mean, for a newcomer: every class the vocabulary knows with its description
// (the classes on this map first), folded away once read (the state is kept across redraws).
let helpOpen = false;
const OVERLAY_HELP = "shown once a motion is analysed: a nonzero function coloured by whether a term using it reaches the threshold ε";

function legendHelp(vocabulary, shownClasses, unknown) {
  const all = [...(vocabulary?.zero_classes || []), ...(vocabulary?.overlay || []).map((c) => ({ ...c, overlay: true })), ...unknown];
  const ordered = [...all.filter((c) => shownClasses.has(c.id)), ...all.filter((c) => !shownClasses.has(c.id))];
  const help = el("details", { class: "legend-help", id: "zero-legend-help", open: helpOpen },
    el("summary", {}, "What do the colours mean?"),
    el("dl", {}, ordered.flatMap((c) => [
      el("dt", { "data-class": c.id, class: shownClasses.has(c.id) ? "" : "absent" },
        el("i", { class: "swatch zero", style: paint(c.id) }), ` ${c.label}`, shownClasses.has(c.id) ? "" : " (none on this map)"),
      el("dd", { "data-class": c.id }, c.description || (c.overlay ? OVERLAY_HELP : "")),
    ])),
    el("p", { class: "hint" }, "Hover a cell for its own reason: which joint, parameter or symmetry makes it vanish."));
  help.addEventListener("toggle", () => { helpOpen = help.open; });
  return help;
}

function countText(n, zeros, vocabulary) {
  const names = distinctNames(n);
  const counts = new Map();
  for (const fn of names) {
    const c = zeros[fn]?.class ?? "nonzero";
    if (c !== "nonzero") counts.set(c, (counts.get(c) || 0) + 1);
  }
  const zero = [...counts.values()].reduce((a, b) => a + b, 0);
  const order = (vocabulary?.zero_classes || []).map((c) => c.id);
  const ids = [...counts.keys()].sort((a, b) => (order.indexOf(a) + 1 || 99) - (order.indexOf(b) + 1 || 99));
  const parts = ids.map((id) => `${describe(vocabulary, id).label}: ${counts.get(id)}`);
  return `${zero} of ${names.length} distinct functions are identically zero${parts.length ? ` (${parts.join(", ")})` : ""}.`;
}

// From POST /api/zeros {zero: [...], reasons: {...}, classes: {...}} to {name: {zero, class, reason}}.
export function zerosFromApi(answer, n) {
  const out = {};
  for (const fn of distinctNames(n)) {
    const zeroClass = answer.classes?.[fn] ?? "nonzero";
    out[fn] = { zero: zeroClass !== "nonzero", class: zeroClass, reason: answer.reasons?.[fn] || "" };
  }
  // the paper's §4 list (Stanford-shaped arms only): its cells are outlined on the map
  for (const fn of [...(answer.paper?.found || []), ...(answer.paper?.missing || [])]) {
    if (out[fn]) out[fn].paper = true;
  }
  if (answer.paper) Object.defineProperty(out, "paper", { value: answer.paper, enumerable: false });
  return out;
}

// From a derivation result (describe_model) to the same shape.
export function zerosFromModel(result) {
  const out = {};
  for (const [fn, f] of Object.entries(result.functions || {})) {
    out[fn] = { zero: f.zero, class: f.class, reason: f.reason };
  }
  return out;
}
