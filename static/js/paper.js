// The Paper tab's content: what Bejczy & Paul (1981) claim, step by step (§2–§5), and how the
// page draws what the API computed for the arm on screen beside it. The paper's own figures are
// quoted here (PAPER, with the place they are stated); every figure of the arm on screen comes
// from an API answer passed in. The controller (controllers/paper.js) fetches and calls these.

import { opsExplainer, opsTable } from "./opcounts.js";
import { annotate, termMaths } from "./equations.js";
import { copyText, el, epsilon, fmt, mathNode, pct } from "./util.js";
import { entry, paint } from "./vocabulary.js";
import { distinctNames, functionName } from "./zeromap.js";

// What the paper states, as it states it (its §4 list is the API's: /api/zeros `paper`).
export const PAPER = {
  wristFixed: { mul: 48, add: 26, trig: 2, where: "§4: the exact equations of the first three joints, wrist joints fixed" },
  d11Exact: { mul: 100, add: 75, trig: 10, where: "§4: D11 exact, “about”" },
  d11Simplified: { mul: 6, add: 4, trig: 2, accuracy: 0.95, where: "§4: D11 simplified, “about 95 percent accuracy”, no assumption on the motion" },
  armTypes: "RRPRRR", // the Stanford-Scheinman arm's joint types (app/dynamics/paper.py)
};

export const DOC = "/notes/paper-reproduction.md";
const STATED = "as the paper states it"; // the paper does not say how it counts
const doc = (words = "docs/paper-reproduction.md") => el("a", { href: DOC, target: "_blank", rel: "noopener", class: "doc-link" }, words);

export const STEPS = [
  { id: 1, section: "§2", title: "The state equations (Eqs. 1–4)", short: "equations" },
  { id: 2, section: "§2–§4", title: "Functions that vanish (Eqs. 5, 6 and the Stanford list)", short: "zeros" },
  { id: 3, section: "§4", title: "Joints 1–3 with the wrist fixed", short: "wrist fixed" },
  { id: 4, section: "§4", title: "D11 simplified", short: "D11" },
  { id: 5, section: "§5", title: "Slow and fast motion", short: "slow vs fast" },
  { id: 6, section: "§1, §5", title: "What simplification costs the controller", short: "control" },
  { id: 7, section: "§2", title: "One function derived term by term (Eqs. 2–4)", short: "derive" },
];

const sub = (text) => el("sub", {}, text);
// q̇ (U+0307) and q̈ (U+0308, one combining diaeresis: two U+0307 draw on top of each other
// with Debian's fonts), as the Glossary writes them
const dot = (n) => `q${n === 2 ? "\u0308" : "\u0307"}`;

function verdict(kind, ...children) {
  const word = { agrees: "Agrees with the paper", differs: "Differs from the paper", note: "Note" }[kind];
  return el("p", { class: `verdict ${kind}`, "data-verdict": kind }, el("b", {}, `${word}: `), ...children);
}

export function stanfordNote(armName, types, what) {
  return el("p", { class: "stanford-note", "data-stanford-specific": "true" },
    el("b", {}, "Stanford-specific: "),
    `${what} The arm on screen is ${armName} (${types}), not the Stanford-Scheinman arm (${PAPER.armTypes}): `,
    "the same step runs on it, and its numbers are not expected to match the paper's.");
}

// ------------------------------------------------------------------------ claims (static text)

export function claim(step) {
  const p = (...c) => el("p", {}, ...c);
  switch (step) {
    case 1: return [
      p("The force or torque at joint i is a sum of three kinds of function of the joint positions (Eq. 1):"),
      el("p", { class: "formula" }, "F", sub("i"), " = Σ", sub("j"), " D", sub("ij"), ` ${dot(2)}`, sub("j"),
        " + Σ", sub("j"), "Σ", sub("k"), " D", sub("ijk"), ` ${dot(1)}`, sub("j"), ` ${dot(1)}`, sub("k"), " + D", sub("i"), "   (1)"),
      el("ul", {},
        el("li", {}, "D", sub("ij"), " = Σ", sub("p ≥ max(i,j)"), " Trace(U", sub("pj"), " J", sub("p"), " U", sub("pi"), "ᵀ): inertia, effective (i = j) and coupling (Eq. 2)"),
        el("li", {}, "D", sub("ijk"), " = Σ", sub("p ≥ max(i,j,k)"), " Trace(U", sub("pjk"), " J", sub("p"), " U", sub("pi"), "ᵀ): centripetal (j = k) and Coriolis (Eq. 3)"),
        el("li", {}, "D", sub("i"), " = Σ", sub("p ≥ i"), " −m", sub("p"), " ḡ U", sub("pi"), " r̄", sub("p"), ": gravity loading (Eq. 4)")),
      p("An n-joint arm has n² functions D", sub("ij"), ", n³ functions D", sub("ijk"), " and n functions D", sub("i"),
        "; since D", sub("ij"), " = D", sub("ji"), " and D", sub("ijk"), " = D", sub("ikj"), " fewer are distinct."),
    ];
    case 2: return [
      p("Some functions are identically zero, whatever the joint values, and never need computing:"),
      el("ul", {},
        el("li", {}, el("b", {}, "Eq. 5"), " (§2): D", sub("ijk"), " ≡ 0 for i = j > k — the summation of Eq. 3 defines functions that do not exist for any arm."),
        el("li", {}, el("b", {}, "Eq. 6"), " (§3): for a linear (prismatic) joint j, D", sub("ijk"), " ≡ 0 for j ≤ k."),
        el("li", {}, "§3: further zeros follow from the arm's geometry and, once its parameters are known, from symmetry.")),
      p("§4: “for the last four joints of the Stanford-Scheinman arm the following functions are identically zero” — a list of 35, "
        + "“as shown in [8]”. The paper states no parameters for it: termscope finds all 35 with the wrist links symmetric "
        + "(centre of mass on the z axis, Ixx = Iyy), an assumption the paper's text does not spell out."),
    ];
    case 3: return [
      p(`“The exact dynamic equations for the first three joints of this arm — assuming only that the wrist joints are fixed — can be reduced to ${PAPER.wristFixed.mul} multiplications, ${PAPER.wristFixed.add} additions and ${PAPER.wristFixed.trig} trigonometric functions” (§4, Stanford-Scheinman arm), with every inertia, centripetal, Coriolis and gravity term and no numeric simplification.`),
      p("Fixing joints is joint locking: the links a locked joint no longer moves are lumped into the last moving link (app/analysis/lock.py). "
        + "Lock joints yourself with the control above; the whole page then shows the locked arm."),
    ];
    case 4: return [
      p(`D11, the effective inertia of joint 1, “can be reduced from about ${PAPER.d11Exact.add} additions, ${PAPER.d11Exact.mul} multiplications and ${PAPER.d11Exact.trig} trigonometric functions to ${PAPER.d11Simplified.add} additions, ${PAPER.d11Simplified.mul} multiplications and ${PAPER.d11Simplified.trig} trigonometric functions, without making any assumption on the motion of the full arm, and still retaining about ${Math.round(PAPER.d11Simplified.accuracy * 100)} percent accuracy” (§4).`),
      p("“No assumption on the motion”: the page simplifies over samples of the whole workspace (joints within their limits), not along the motion — "
        + "the request POST /api/simplify with a workspace, as `termscope simplify ARM --workspace --function D11`."),
    ];
    case 5: return [
      p("“For slow motion, the centripetal and Coriolis forces are insignificant” — gravity and inertia carry the load; "
        + "the significance of the terms depends on the speed of motion, and even for fast motion simplified equations represent the dynamics with good accuracy (§5)."),
      p("The page runs the motion on screen at a slow and a fast speed factor (the same path, time scaled) and ranks the kinds of term by their share of the load."),
    ];
    case 6: return [
      p("The paper simplifies the equations “for control”: a controller computing fewer terms in real time, with good accuracy (§1, §5). "
        + "It never runs a controller on them: how much tracking a dropped term costs is the question it leaves its readers."),
      p("The page tracks the motion on screen in closed loop on the exact model (computed torque, ω_n = 20 rad/s, ζ = 1, RK4 at 1 kHz), "
        + "with the exact model and with the models simplified at ε = 0.0005 … 0.2 as the controller's model: the tracking error against the model's operations. "
        + "The Control tab runs it with other laws and gains (docs/simulation.md)."),
    ];
    case 7: return [
      p("Eqs. 2–4 are sums over the links p from the largest index on: link p moves with joint j only if j ≤ p, so U", sub("pj"), " = ∂T", sub("0"), el("sup", {}, "p"), "/∂q", sub("j"), " = 0 for j > p."),
      el("ul", {},
        el("li", {}, "T", sub("0"), el("sup", {}, "p"), " = A", sub("1"), " ⋯ A", sub("p"), ": the 4 × 4 transforms of the DH table; U", sub("pj"), " = T", sub("0"), el("sup", {}, "j−1"), " Q", sub("j"), " T", sub("j−1"), el("sup", {}, "p"),
          " with Q", sub("j"), " the derivative operator of joint j"),
        el("li", {}, "J", sub("p"), " = ∫ r r", el("sup", {}, "T"), " dm: the pseudo-inertia of link p, its entries J", sub("xx"), " … m x̄ … m the parametric symbols (zero ones exact)"),
        el("li", {}, "each term Tr(U", sub("pj"), " J", sub("p"), " U", sub("pi"), "ᵀ) is multiplied out, then reduced by C² → 1 − S², which makes a function identically zero exactly when it reduces to 0")),
      p("Pick a function: the page writes its sum out on the arm on screen, term by term, says which terms vanish and why (the geometry, zero entries of J", sub("p"),
        ", or entries that cancel) and checks that the terms add up to the engine's function."),
    ];
    default: return [];
  }
}

// ------------------------------------------------------------------------ step 7: worked out

const WHY = { geometry: "geometry", inertia: "zero inertia entries", cancel: "entries cancel" };

// A printed form (app/dynamics/worked.py printed): its MathML, or its size when not typeset.
function form(printed, id, arm) {
  if (!printed) return el("span", { class: "hint" }, "—");
  if (!printed.typeset) return el("span", { class: "hint", "data-untypeset": String(printed.monomials) }, `${printed.monomials} monomials (not typeset past the limit)`);
  // focusable: a long form scrolls inside its box, and a keyboard must reach it (axe)
  return el("div", { class: "math terms", id, role: "math", tabindex: "0", "aria-label": printed.text || "" },
    ...termMaths(printed.mathml).map((t) => {
      annotate(t, arm); // the symbols as the Equations tab and the copied LaTeX write them
      return el("span", { class: "term" }, t);
    }));
}

// `names`: the arm's distinct functions; `chosen`: the one shown; `worked`: POST /api/worked.
export function renderWorked(root, { arm, mode, worked, names, chosen, onPick, vocabulary }) {
  const picker = el("select", { id: "paper-worked-select", "aria-label": "function to derive term by term", onchange: (e) => onPick(e.target.value) },
    ...names.map((fn) => el("option", { value: fn, selected: fn === chosen }, fn)));
  root.append(el("div", { class: "row wrap" }, el("label", {}, "function ", picker),
    el("span", { class: "hint" }, `${arm.name}, ${mode} mode (POST /api/worked)`)));
  if (!worked) return;
  const w = worked;
  const eq = { 2: "Eq. 2", 3: "Eq. 3", 4: "Eq. 4" }[w.equation];
  const label = (id) => entry(vocabulary, "zero_classes", id).label;
  root.append(el("p", { id: "paper-worked-sum", class: "worked-sum" }, `${eq}: `, mathNode(w.sum.mathml), ` (${w.sum.bound})`,
    w.name !== w.canonical ? ` — ${w.name} = ${w.canonical}, the same function` : "", "."));
  if (w.excluded.length) {
    const below = w.first === 2 ? "p = 1 does not enter" : `p = 1 … ${w.first - 1} do not enter`;
    root.append(el("p", { class: "hint", id: "paper-worked-excluded" },
      `${below}: for p < ${w.first} link p does not move with joint ${w.first}, so U`, sub(`p${w.first}`), " = ∂T", sub("0"), el("sup", {}, "p"), `/∂q`, sub(String(w.first)), " = 0."));
  }
  if (w.left_factor) root.append(el("p", { class: "hint" }, `${w.left_factor}: each term equals the paper's once C² + S² = 1.`));
  const rows = w.terms.map((t) => el("tr", { "data-p": String(t.p), "data-zero": String(t.zero), ...(t.why ? { "data-why": t.why } : {}) },
    el("th", { scope: "row", class: "nowrap" }, `p = ${t.p}`),
    el("td", {}, mathNode(t.mathml)),
    el("td", {}, t.too_large ? el("span", { class: "hint" }, t.reason) : form(t.before, `paper-worked-before-${t.p}`, arm),
      t.before?.monomials ? el("small", { class: "hint" }, ` ${t.before.monomials} monomials`) : ""),
    el("td", {}, t.too_large ? "" : form(t.after, `paper-worked-after-${t.p}`, arm),
      t.after && t.reduced ? el("small", { class: "hint" }, ` ${t.reduced} fewer by C² → 1 − S²`) : ""),
    el("td", { class: "worked-why" }, t.zero ? el("span", {}, el("b", {}, `vanishes ${t.vanishes}: `), `${WHY[t.why] || ""} — ${t.reason}`) : "")));
  root.append(el("table", { class: "data worked", id: "paper-worked-terms" },
    el("caption", {}, `the terms of ${w.canonical} (p = ${w.first} … ${w.n})`),
    el("thead", {}, el("tr", {}, ...["link", "term", "multiplied out", "after C² → 1 − S²", "vanishes?"].map((h) => el("th", { scope: "col" }, h)))),
    el("tbody", {}, rows)));
  const zeroCount = w.terms.filter((t) => t.zero).length;
  root.append(el("div", { class: "worked-total" }, el("b", {}, `${w.canonical} = `),
    w.total ? (w.total.monomials ? form(w.total, "paper-worked-total", arm) : el("span", { id: "paper-worked-total" }, "0")) : el("span", { class: "hint" }, "not summed: a term is too large to expand")));
  root.append(el("div", { class: "row wrap" },
    el("button", { class: "small", id: "paper-worked-copy", onclick: () => copyText(`${w.sum.latex} = ${w.total?.latex ?? ""}`) }, "copy LaTeX")));
  const verdictWords = w.agrees === true
    ? [`the ${w.terms.length} terms (${zeroCount} of them zero) add up to the engine's ${w.canonical} exactly${mode === "numeric" ? " (to round-off, numbers in place of the symbols)" : ""}`,
      w.zero ? `: identically zero, ${label(w.class)} — ${w.reason}` : "", "."]
    : w.agrees === false ? ["the terms do not add up to the engine's function: a bug; please report it."]
      : [`not checked against the engine: ${w.note || "a term is too large to expand"}.`];
  root.append(verdict(w.agrees === false ? "differs" : w.agrees ? "agrees" : "note", ...verdictWords));
}

// ------------------------------------------------------------------------ step 6: control

// The trade-off in words and a table; the plot goes in #paper-control-plot (the controller
// draws it: control-plots.js tradeoffPlot). `words`: control.js tradeoffWords of the rows.
export function renderControl(root, { result, words, motionWords }) {
  const { exact, cheapest, unfed, lost } = words;
  const ops = (r) => r.mul + r.add;
  const name = (r) => (r.threshold === null ? "exact" : `ε = ${epsilon(r.threshold)}`);
  root.append(el("p", { id: "paper-control-summary" }, `Along ${motionWords}: the exact model (${ops(exact)} operations) tracks within ${fmt(exact.max, 2)}`,
    cheapest ? `; the cheapest model within 1 mrad is ${name(cheapest)}, ${ops(cheapest)} operations (${fmt(cheapest.max, 3)})` : "; no simplified model tracks within 1 mrad", "."),
  el("div", { id: "paper-control-plot", class: "plot" }),
  el("table", { class: "data", id: "paper-control-rows" },
    el("caption", {}, "tracking error of the worst joint (POST /api/simulate/sweep)"),
    el("thead", {}, el("tr", {}, ...["model", "operations", "max error", "joints without feedback"].map((h) => el("th", { scope: "col" }, h)))),
    el("tbody", {}, result.rows.map((r) => el("tr", { "data-threshold": r.threshold === null ? "exact" : String(r.threshold) },
      el("th", { scope: "row" }, name(r)), el("td", { class: "num" }, ops(r)),
      el("td", { class: "num", "data-value": String(r.max) }, typeof r.max === "number" ? fmt(r.max, 3) : "diverged"),
      el("td", { class: "num" }, r.no_feedback || ""))))));
  if (unfed || lost) {
    root.append(verdict("note", unfed ? `from ${name(unfed)} the simplified model leaves ${unfed.no_feedback} joint(s) without feedback at the start: `
      + "a q̈ term insignificant in F_i (or never excited by the motion) can be the whole of a joint's loop gain — significance in the force is not significance for control. "
      + "The Control tab's inertia menu keeps M̂'s diagonal whole. " : "",
    lost ? `At ${name(lost)} the arm is lost (${typeof lost.max === "number" ? `error ${fmt(lost.max, 3)}` : "diverged"}).` : ""));
  } else {
    root.append(verdict("agrees", "every simplified model keeps every joint's feedback and tracks within 0.1: the paper's bargain holds on this arm and motion."));
  }
}

// ------------------------------------------------------------------------ step 1: the counts

// Per family: cells of the zero map (total), distinct functions, and how many of each are zero;
// the zero map's own counting (zeromap.js functionName / distinctNames).
export function functionCounts(n, zeros) {
  const isZero = (fn) => Boolean(zeros?.[fn]?.zero);
  const families = { dij: [], dijk: [], di: [] };
  for (let i = 1; i <= n; i++) {
    families.di.push(functionName(i));
    for (let j = 1; j <= n; j++) {
      families.dij.push(functionName(i, j));
      for (let k = 1; k <= n; k++) families.dijk.push(functionName(i, j, k));
    }
  }
  const distinct = new Set(distinctNames(n));
  const rows = Object.entries(families).map(([family, cells]) => {
    const names = [...new Set(cells)].filter((fn) => distinct.has(fn));
    return { family, total: cells.length, totalZero: cells.filter(isZero).length,
      distinct: names.length, distinctZero: names.filter(isZero).length };
  });
  const sum = (key) => rows.reduce((a, r) => a + r[key], 0);
  rows.push({ family: "all", total: sum("total"), totalZero: sum("totalZero"), distinct: sum("distinct"), distinctZero: sum("distinctZero") });
  return rows;
}

const FAMILY = { dij: ["D_ij", "Eq. 2", "n²"], dijk: ["D_ijk", "Eq. 3", "n³"], di: ["D_i", "Eq. 4", "n"], all: ["all", "Eq. 1", ""] };

export function renderCounts(root, { arm, mode, zeros }) {
  const n = arm.joints.length;
  const rows = functionCounts(n, zeros);
  const table = el("table", { class: "data paper-counts", id: "paper-counts" },
    el("caption", {}, `${arm.name}: ${n} joints, ${mode} mode`),
    el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "functions"), el("th", { scope: "col" }, "defined by"),
      el("th", { scope: "col", class: "num" }, "total (cells of the zero map)"), el("th", { scope: "col", class: "num" }, "of them zero"),
      el("th", { scope: "col", class: "num" }, "distinct"), el("th", { scope: "col", class: "num" }, "distinct zero"),
      el("th", { scope: "col", class: "num" }, "distinct to compute"))),
    el("tbody", {}, rows.map((r) => el("tr", { class: r.family === "all" ? "total" : "", "data-family": r.family },
      el("th", { scope: "row" }, FAMILY[r.family][0]), el("td", {}, `${FAMILY[r.family][1]}${FAMILY[r.family][2] ? ` (${FAMILY[r.family][2]})` : ""}`),
      el("td", { class: "num", "data-count": "total" }, r.total), el("td", { class: "num", "data-count": "total-zero" }, r.totalZero),
      el("td", { class: "num", "data-count": "distinct" }, r.distinct), el("td", { class: "num", "data-count": "distinct-zero" }, r.distinctZero),
      el("td", { class: "num", "data-count": "left" }, r.distinct - r.distinctZero)))));
  const all = rows.at(-1);
  root.append(table,
    el("p", {}, `Of the ${all.total} functions Eqs. 2–4 define for this arm, ${all.distinct} are distinct (D_ij = D_ji, D_ijk = D_ikj); `,
      `${all.distinctZero} of those are identically zero, so ${all.distinct - all.distinctZero} remain to be computed. `,
      "The zero map counts the same way: one cell per (i, j) or (i, j, k), each named by its distinct function."),
    verdict("agrees", "the symmetries D_ij = D_ji and D_ijk = D_ikj hold exactly for every arm (tests/dynamics/test_properties.py)."));
}

// ------------------------------------------------------------------------ step 2: the zeros

function classCounts(n, zeros) {
  const counts = new Map();
  for (const fn of distinctNames(n)) {
    const c = zeros?.[fn]?.class ?? "nonzero";
    if (c !== "nonzero") counts.set(c, (counts.get(c) || 0) + 1);
  }
  return counts;
}

export function renderZeros(root, { arm, zeros, vocabulary, focus, onFocus, locked, stanford }) {
  const n = arm.joints.length;
  const types = arm.joints.map((j) => j.type).join("");
  const label = (id) => entry(vocabulary, "zero_classes", id).label;
  const counts = classCounts(n, zeros);
  const order = (vocabulary?.zero_classes || []).map((c) => c.id);
  const ids = [...counts.keys()].sort((a, b) => (order.indexOf(a) + 1 || 99) - (order.indexOf(b) + 1 || 99));
  const prismatic = arm.joints.map((j, i) => (j.type === "P" ? i + 1 : null)).filter(Boolean);
  root.append(el("p", {}, `On ${arm.name}, by class (distinct functions): `,
    el("span", { id: "paper-zero-classes" }, ids.length ? ids.flatMap((id, i) => [i ? ", " : "",
      el("span", { class: "key", "data-class": id }, el("i", { class: "swatch zero", style: paint(id) }), ` ${label(id)}: ${counts.get(id)}`)]) : "none"), "."),
  el("p", {}, `Eq. 5 accounts for ${counts.get("eq5") || 0} of them on this arm (with D_ijk = D_ikj, also i = k > j); `,
    prismatic.length
      ? `Eq. 6 for ${counts.get("eq6") || 0}: joint${prismatic.length > 1 ? "s" : ""} ${prismatic.join(", ")} ${prismatic.length > 1 ? "are" : "is"} prismatic.`
      : "Eq. 6 for none: this arm has no prismatic joint."));
  const paper = zeros?.paper;
  if (!paper && locked && stanford) {
    root.append(el("p", { class: "stanford-note", id: "paper-zeros-locked" }, "Joints are locked in the page: the paper's list is for the whole six-joint Stanford arm. Unlock to set this arm against it."));
    return;
  }
  if (!paper) {
    root.append(stanfordNote(arm.name, types, "the paper's list of 35 zero functions is for the Stanford-Scheinman arm only (app/dynamics/paper.py, paper_applies): it is not set against this arm."),
      el("p", {}, "The zero map shows this arm's own zeros, each with its class and reason."),
      el("button", { id: "paper-show-map", onclick: () => onFocus(false, true) }, "Open the zero map"));
    return;
  }
  const found = new Set(paper.found);
  root.append(el("p", { class: "paper-found", id: "paper-found" },
    el("b", {}, `${paper.found.length} of ${paper.listed}`), ` functions of the paper's §4 list are found identically zero on ${arm.name}`,
    paper.missing.length ? el("span", { class: "missing" }, `; not zero here: ${paper.missing.join(", ")}`) : "", "."));
  const chips = el("ul", { class: "paper-zeros", id: "paper-zero-list", "aria-label": "the paper's §4 list with each function's class here" },
    [...paper.found, ...paper.missing].map((fn) => {
      const info = zeros[fn] || { class: "nonzero" };
      return el("li", { class: `chip${found.has(fn) ? "" : " missing"}`, style: paint(info.class), "data-name": fn, "data-class": info.class,
        title: `${fn}: ${label(info.class)}${info.reason ? ` — ${info.reason}` : ""}` }, fn, el("small", {}, label(info.class)));
    }));
  root.append(chips,
    el("div", { class: "row wrap" },
      el("button", { id: "paper-highlight", "aria-pressed": String(Boolean(focus)), onclick: () => onFocus(!focus, !focus) },
        focus ? "Stop highlighting on the zero map" : "Highlight the 35 on the zero map"),
      el("span", { class: "hint" }, "The zero map outlines them in their class colours and shows the other cells plain; hover a cell for its reason.")));
  const symmetric = Array.from({ length: n }, (_, i) => i + 1).filter((i) => (arm.joints[i - 1].symmetry || []).length);
  if (paper.missing.length) {
    root.append(verdict("differs", `${paper.missing.join(", ")} ${paper.missing.length > 1 ? "are" : "is"} not zero on the arm on screen. `,
      "The paper's list needs the wrist links symmetric (centre of mass on z, Ixx = Iyy; declared in the arm file's symmetry); see ", doc(), "."));
  } else {
    root.append(verdict("agrees", `all ${paper.listed} are found zero${symmetric.length ? ` (with the symmetry declared on link${symmetric.length > 1 ? "s" : ""} ${symmetric.join(", ")})` : ""}. `,
      "Some rest on a parameter written as zero rather than on geometry — the classes above say which; see ", doc(), "."));
  }
}

// ------------------------------------------------------------------------ step 3: wrist fixed

export function renderWrist(root, { arm, base, lockJoints, code, screenCode, pageLock, onLock, onUnlock, stanford }) {
  const types = base.joints.map((j) => j.type).join("");
  const locked = Object.keys(lockJoints);
  const rows = [{ label: `the paper (Stanford arm)`, form: STATED, ops: PAPER.wristFixed },
    { label: `${base.name}: ${locked.length ? `joints 1–3 with joint${locked.length > 1 ? "s" : ""} ${locked.join(", ")} fixed at 0` : "all joints (none to fix)"}`, form: "code", ops: code.ops }];
  if (screenCode) rows.push({ label: `the arm on screen (${arm.name})`, form: "code", ops: screenCode.ops });
  root.append(opsTable(rows, { id: "paper-wrist-ops", caption: "exact equations of motion, all terms (POST /api/codegen)" }),
    el("p", { class: "hint" }, `Generated ${code.form === "rnea" ? "recursive Newton–Euler" : "closed-form (Eq. 1)"} code, the cheaper of the forms tried`,
      code.alternatives ? ` (${Object.entries(code.alternatives).map(([f, o]) => `${f}: ${o.mul}/${o.add}/${o.trig}`).join(", ")})` : "", "."),
    opsExplainer(["code"]));
  const exactLock = pageLock && sameLock(pageLock.joints, lockJoints) && pageLock.base === base;
  root.append(el("div", { class: "row wrap" },
    locked.length && !exactLock ? el("button", { id: "paper-lock-wrist", class: "primary", onclick: () => onLock(lockJoints) },
      `Lock joint${locked.length > 1 ? "s" : ""} ${locked.join(", ")} at 0 in the page`) : "",
    pageLock ? el("button", { id: "paper-unlock-wrist", onclick: onUnlock }, "Unlock all joints") : "",
    exactLock ? el("span", { class: "hint" }, "Locked in the page: the editor, zero map, equations and significance show the three-joint arm.") : ""));
  const c = code.ops;
  if (!stanford) {
    root.append(stanfordNote(base.name, types, "48 / 26 / 2 counts the Stanford-Scheinman arm's first three joints."));
  } else if (c.mul === PAPER.wristFixed.mul && c.add === PAPER.wristFixed.add && c.trig === PAPER.wristFixed.trig) {
    root.append(verdict("agrees", "the same counts."));
  } else {
    const fewer = c.mul <= PAPER.wristFixed.mul && c.add <= PAPER.wristFixed.add;
    root.append(verdict("differs", `termscope counts ${c.mul} / ${c.add} / ${c.trig}, ${fewer ? "fewer than" : "not"} the paper's ${PAPER.wristFixed.mul} / ${PAPER.wristFixed.add} / ${PAPER.wristFixed.trig}. `,
      "The paper's arm (its references 7, 8) is not exactly the library's: where the wrist's centre of mass lies changes the count; see “Which Stanford arm” in ", doc(), "."));
  }
}

export function sameLock(a, b) {
  const ka = Object.keys(a || {}).sort();
  const kb = Object.keys(b || {}).sort();
  return ka.length === kb.length && ka.every((k, i) => k === kb[i] && Number(a[k]) === Number(b[k]));
}

// ------------------------------------------------------------------------ step 4: D11

export function renderD11(root, { arm, mode, simplified, exact, stanford, locked }) {
  const types = arm.joints.map((j) => j.type).join("");
  const acc = simplified.accuracy?.relative_to_peak;
  const s = simplified.ops?.simplified || {};
  root.append(
    el("p", { id: "paper-d11-summary" }, `Over ${simplified.samples} workspace samples D11 keeps `,
      el("b", {}, `${simplified.monomials?.kept} of ${simplified.monomials?.exact}`), " monomials at ",
      el("b", { id: "paper-d11-accuracy", "data-value": String(acc) }, pct(acc)), ` accuracy (target ${pct(simplified.target_accuracy)}: 1 − max|exact − simplified| / max|exact|)`,
      simplified.error?.worst !== undefined ? `; its worst error over the box of joint limits, found by search, is ${pct(simplified.error.worst)} of max |D11|.` : "."),
    el("div", { class: "side-by-side" },
      el("div", {}, el("h5", {}, "D11 exact, this arm's numbers"), mathBox(simplified.mathml?.exact, simplified.exact, "paper-d11-exact")),
      el("div", {}, el("h5", {}, "D11 simplified"), mathBox(simplified.mathml?.simplified, simplified.simplified, "paper-d11-simplified"))),
    opsTable([
      { label: "the paper, exact (about)", form: STATED, ops: PAPER.d11Exact },
      exact?.ops?.expanded ? { label: `exact (${mode} mode)`, form: "expanded", ops: exact.ops.expanded } : null,
      { label: "exact", form: "code", ops: simplified.ops?.exact },
      { label: `the paper, simplified (~${pct(PAPER.d11Simplified.accuracy)})`, form: STATED, ops: PAPER.d11Simplified },
      { label: `simplified (${pct(acc)})`, form: "code", ops: s, total: true },
    ].filter(Boolean), { id: "paper-d11-ops", caption: "D11: operations (POST /api/expressions and /api/simplify)" }),
    opsExplainer(["expanded", "code"]));
  if (locked) {
    root.append(el("p", { class: "stanford-note", id: "paper-d11-locked" }, "Joints are locked in the page: this is D11 of the locked arm. The paper's D11 is the whole arm's: unlock to compare."));
    return;
  }
  if (!stanford) {
    root.append(stanfordNote(arm.name, types, "6 / 4 / 2 at about 95 % is the Stanford-Scheinman arm's D11."));
    return;
  }
  const fewer = s.mul <= PAPER.d11Simplified.mul && s.add <= PAPER.d11Simplified.add && s.trig <= PAPER.d11Simplified.trig;
  root.append(verdict(fewer && acc >= PAPER.d11Simplified.accuracy ? "agrees" : "differs",
    `${s.mul} / ${s.add} / ${s.trig} at ${pct(acc)} against the paper's ${PAPER.d11Simplified.mul} / ${PAPER.d11Simplified.add} / ${PAPER.d11Simplified.trig} at about 95 %`,
    fewer ? " — fewer operations at no less accuracy. " : ". ",
    `The exact counts differ in form: the paper's “about ${PAPER.d11Exact.mul}” is an expanded count of its own D11; the representation (S₂² or C₂²) decides how far D11 simplifies; see `, doc(), "."));
}

// "D11 = …" wrapped between terms to the box's width (equations.js termMaths), never sideways.
function mathBox(mathml, text, id) {
  const box = el("div", { class: "math terms", id, role: "math", "aria-label": `D11 = ${text || ""}` },
    el("span", { class: "term lhs" }, "D", el("sub", {}, "11"), " ="));
  if (!mathml) return box.append(el("span", { class: "term mono" }, text || "")), box;
  const terms = termMaths(mathml);
  for (const term of terms) box.append(el("span", { class: "term" }, term));
  box.dataset.terms = String(terms.length);
  return box;
}

// ------------------------------------------------------------------------ step 5: speeds

export function renderSpeeds(root, { sweep, vocabulary, motionWords, threshold }) {
  const all = (vocabulary?.term_kinds || []).map((k) => k.id).filter((k) => sweep.kinds[k]);
  // a kind zero at every speed (a drive the arm has not) is named under the table, not ranked
  const kinds = all.filter((k) => sweep.kinds[k].some((v) => v !== 0));
  const absent = all.filter((k) => !kinds.includes(k));
  const speeds = sweep.speeds;
  const last = speeds.length - 1;
  const byShare = [...kinds].sort((a, b) => sweep.kinds[b][0] - sweep.kinds[a][0]);
  const label = (k) => entry(vocabulary, "term_kinds", k);
  const rank = (s, k) => 1 + kinds.filter((o) => sweep.kinds[o][s] > sweep.kinds[k][s]).length;
  const velocity = speeds.map((_, s) => (sweep.kinds.centripetal?.[s] || 0) + (sweep.kinds.coriolis?.[s] || 0));
  const gravity = sweep.kinds.gravity || speeds.map(() => 0);
  root.append(el("p", {}, `The motion on screen (${motionWords}) at speed factors ${speeds.slice(0, -1).join(", ")} and ${speeds[last]} (time scaled: ×${speeds[last]} is ${fmt(speeds[last] / speeds[0], 3)} times as fast as ×${speeds[0]}), `,
    "each kind's share of the load, joints weighted by load (POST /api/significance/speeds; docs/significance.md):"),
  el("table", { class: "data paper-speeds", id: "paper-speeds" },
    el("caption", {}, "share of the load, ranked at the slow speed (#: rank at each speed)"),
    el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "kind of term"), ...speeds.map((s, i) => el("th", { scope: "col", class: "num" }, `×${s}${i === 0 ? " (slow)" : i === last ? " (fast)" : ""}`)))),
    el("tbody", {}, byShare.map((k) => el("tr", { "data-kind": k },
      el("th", { scope: "row" }, el("i", { class: "swatch", style: `background:${label(k).colour}` }), ` ${label(k).label}`),
      ...speeds.map((_, s) => el("td", { class: "num", "data-speed": String(speeds[s]), "data-value": String(sweep.kinds[k][s]) }, fmt(sweep.kinds[k][s], 3),
        el("small", { class: "rank", title: "rank at this speed" }, ` #${rank(s, k)}`))))),
      el("tr", { class: "total", "data-kind": "velocity" }, el("th", { scope: "row" }, "centripetal + Coriolis"),
        ...velocity.map((v, s) => el("td", { class: "num", "data-speed": String(speeds[s]) }, fmt(v, 3)))))));
  if (absent.length) {
    root.append(el("p", { id: "paper-speeds-absent", class: "hint" },
      `zero at every speed (not in this arm, or not loaded along this motion): ${absent.map((k) => label(k).label).join(", ")}`));
  }
  const ratio = sweep.ratios?.velocity_to_gravity || [];
  const slowTop = byShare[0];
  const grows = velocity.every((v, s) => s === 0 || v >= velocity[s - 1]);
  const slowQuiet = velocity[0] < threshold;
  const none = velocity.every((v) => v === 0); // the motion makes no centripetal or Coriolis load
  root.append(el("p", { id: "paper-speeds-summary" }, `Gravity's share goes ${fmt(gravity[0], 3)} → ${fmt(gravity[last], 3)}; centripetal + Coriolis ${fmt(velocity[0], 3)} → ${fmt(velocity[last], 3)}`,
    !none && ratio.length && ratio[0] !== null ? ` (velocity/gravity ${fmt(ratio[0], 3)} → ${fmt(ratio[last], 3)}, growing as the speed squared)` : "", "."));
  if (none) {
    root.append(verdict("note", "along this motion the centripetal and Coriolis terms are zero at every speed (no D_ijk q̇_j q̇_k loads a joint on its path: "
      + "a planar arm stretched out and turning about joint 1 alone, say), so it cannot show them growing with speed. "
      + "Pick another motion on the Motion & significance tab, one that moves an elbow."));
    return;
  }
  if (!(gravity[0] > 0)) {
    root.append(verdict("note", "gravity does not load this arm's joints (its axes are parallel to gravity): at every speed inertia and velocity terms share the load, and the ratio of velocity to inertia terms does not change with time scaling."));
    return;
  }
  const agrees = slowTop === "gravity" && slowQuiet && grows;
  root.append(verdict(agrees ? "agrees" : "differs",
    slowTop === "gravity" ? "gravity dominates the slow motion" : `at the slow speed ${label(slowTop).label} leads, not gravity`,
    slowQuiet ? `, where centripetal and Coriolis terms together stay below the threshold ε = ${epsilon(threshold)}` : `; centripetal + Coriolis reach ${fmt(velocity[0], 3)} even then (ε = ${epsilon(threshold)})`,
    grows ? "; their share grows with speed." : "; their share does not grow with speed here.",
    " (Under time scaling velocity and inertia terms both grow as the speed squared: only gravity against the rest changes.)"));
}
