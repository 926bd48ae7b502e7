// Predict, then reveal: a mode of the zero map for a class. The classes are hidden, students
// mark the functions they expect to be identically zero (a click marks a distinct function: D12
// marks its D21 cell too), and "reveal" scores the marks against the map the server computed —
// hits, misses, false alarms — each with its zero class, the class's description
// (GET /api/vocabulary) and the function's own reason (POST /api/zeros).

import { el } from "./util.js";
import { entry } from "./vocabulary.js";
import { distinctNames, ownReason } from "./zeromap.js";

// marked: a Set of function names; zeros: the map's {name: {zero, class, reason}}.
export function scorePrediction(marked, zeros, n) {
  const hits = [];
  const misses = [];
  const falseAlarms = [];
  let rejections = 0;
  for (const fn of distinctNames(n)) {
    const zero = Boolean(zeros?.[fn]?.zero);
    const mark = marked.has(fn);
    if (zero && mark) hits.push(fn);
    else if (zero) misses.push(fn);
    else if (mark) falseAlarms.push(fn);
    else rejections += 1;
  }
  return { hits, misses, falseAlarms, rejections, zero: hits.length + misses.length, total: distinctNames(n).length };
}

export const OUTCOME_MARK = { hit: "✓", miss: "○", "false-alarm": "✗" };

// The score and its reasons, grouped by zero class (a class's description said once).
export function renderScore(root, score, zeros, vocabulary) {
  const classOf = (fn) => zeros?.[fn]?.class ?? "nonzero";
  const label = (id) => entry(vocabulary, "zero_classes", id);
  const group = (names, id, title, what) => {
    if (!names.length) return el("section", { class: "predict-group", "data-outcome": id }, el("h5", {}, `${title}: none`));
    const byClass = new Map();
    for (const fn of names) byClass.set(classOf(fn), [...(byClass.get(classOf(fn)) || []), fn]);
    return el("details", { class: "predict-group", "data-outcome": id, open: true },
      el("summary", {}, el("b", {}, `${OUTCOME_MARK[id]} ${title}: ${names.length}`), el("span", { class: "hint" }, ` — ${what}`)),
      el("dl", {}, [...byClass].flatMap(([cls, fns]) => [
        el("dt", { "data-class": cls }, `${label(cls).label} (${fns.length})`,
          label(cls).description ? el("span", { class: "hint" }, ` — ${label(cls).description}`) : ""),
        el("dd", {}, el("ul", {}, fns.map((fn) => el("li", { "data-name": fn, "data-outcome": id },
          el("b", {}, fn), ownReason(label(cls).label, cls, zeros?.[fn]?.reason) ? `: ${ownReason(label(cls).label, cls, zeros[fn].reason)}` : "")))),
      ])));
  };
  const marked = score.hits.length + score.falseAlarms.length;
  root.replaceChildren(
    el("p", { id: "predict-summary", class: "predict-summary", "data-hits": String(score.hits.length),
      "data-misses": String(score.misses.length), "data-false-alarms": String(score.falseAlarms.length) },
    el("b", {}, `${score.hits.length} of ${score.zero}`), ` zero functions found; ${score.misses.length} missed, `,
    `${score.falseAlarms.length} false alarm${score.falseAlarms.length === 1 ? "" : "s"} (of ${marked} marked, ${score.total} distinct functions).`),
    group(score.hits, "hit", "Hits", "marked, and identically zero"),
    group(score.misses, "miss", "Misses", "identically zero, not marked"),
    group(score.falseAlarms, "false-alarm", "False alarms", "marked, but not identically zero"));
}
