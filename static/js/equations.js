// The equation of one selected function, for a student to read: "D11 =" and its terms, broken
// between terms to the width of the box (MathML has no line breaking in Chromium, so each term is
// its own <math> in a wrapping row); by default collected on the parameters as the paper writes
// it (the server's `collected`: J_xx5 (2 − S₂² …) + 2 m z̄₅ d₃ S₂ (…)), each group kept on one
// line where it fits and broken between its terms where it does not; a toggle shows one term per
// monomial instead; a key of every symbol that appears (meaning and unit, also on hover); exact
// (with the arm's numbers) and simplified side by side with the accuracy; the operation counts
// in the page's one vocabulary (opcounts.js).

import { post } from "./api.js";
import { FORMS, opsExplainer, opsTable } from "./opcounts.js";
import { clear, copyText, el, fmt, mathNode, pct } from "./util.js";

const MATHML_NS = "http://www.w3.org/1998/Math/MathML";
const SUB = "₀₁₂₃₄₅₆₇₈₉";
const sub = (digits) => String(digits).replace(/\d/g, (d) => SUB[d]);

// A function's name in LaTeX, as the screen writes it (D₁₂ → D_{12}).
export const lhsLatex = (fn) => (/^D\d+$/.test(fn) ? `D_{${fn.slice(1)}}` : `\\mathrm{${fn}}`);

// The copied equation, with its left-hand side: "D_{12} = …" ("\\approx" for a simplified one).
export function equationLatex(fn, latex, relation = "=") {
  return latex ? `${lhsLatex(fn)} ${relation} ${latex}` : "";
}

// latex: the source, or a function answering it when clicked (the form on screen).
function latexButton(latex, label = "copy LaTeX") {
  const source = typeof latex === "function" ? latex : () => latex;
  const button = el("button", { class: "small copy-latex", disabled: !source(), title: source() ? "copy the LaTeX source of the form shown" : "no LaTeX yet" }, label);
  button.addEventListener("click", async () => {
    const ok = await copyText(source() || "");
    button.textContent = ok ? "copied" : "copy failed";
    setTimeout(() => { button.textContent = label; }, 1200);
  });
  return button;
}

// ---------------------------------------------------------------- symbols

const AXIS = { x: "x", y: "y", z: "z" };

// What a symbol of the canonical form means (docs/notation.md), its unit, and how to write it.
export function symbolMeaning(name, arm) {
  let m;
  const joint = (i) => arm?.joints?.[Number(i) - 1];
  if ((m = /^([SC])(\d+)$/.exec(name))) {
    return { shown: `${m[1]}${sub(m[2])}`, unit: "–", meaning: `${m[1] === "S" ? "sin" : "cos"} θ${sub(m[2])}, joint ${m[2]}'s angle (θ = q + θ offset)` };
  }
  if ((m = /^d(\d+)$/.exec(name))) {
    return joint(m[1])?.type === "P"
      ? { shown: `d${sub(m[1])}`, unit: "m", meaning: `joint ${m[1]}'s extension: q${sub(m[1])} plus its d offset (a variable)` }
      : { shown: `d${sub(m[1])}`, unit: "m", meaning: `joint ${m[1]}'s offset d along z (DH, a constant)` };
  }
  if ((m = /^a(\d+)$/.exec(name))) return { shown: `a${sub(m[1])}`, unit: "m", meaning: `link ${m[1]}'s length a along x (DH)` };
  if ((m = /^(ca|sa)(\d+)$/.exec(name))) {
    return { shown: `${m[1] === "ca" ? "cos" : "sin"} α${sub(m[2])}`, unit: "–", meaning: `${m[1] === "ca" ? "cos" : "sin"} of joint ${m[2]}'s twist α (not a multiple of 90°)` };
  }
  if ((m = /^(cth|sth)(\d+)$/.exec(name))) {
    return { shown: `${m[1] === "cth" ? "cos" : "sin"} θ${sub(m[2])}`, unit: "–", meaning: `${m[1] === "cth" ? "cos" : "sin"} of prismatic joint ${m[2]}'s fixed angle θ` };
  }
  if ((m = /^m(\d+)$/.exec(name))) return { shown: `m${sub(m[1])}`, unit: "kg", meaning: `mass of link ${m[1]}` };
  if ((m = /^m([xyz])(\d+)$/.exec(name))) {
    return { shown: `m${m[1]}\u0304${sub(m[2])}`, unit: "kg·m", meaning: `first moment of link ${m[2]}: mass × centre of mass ${AXIS[m[1]]} (m ${m[1]}̄) in frame ${m[2]}` };
  }
  if ((m = /^J(xx|yy|zz)(\d+)$/.exec(name))) {
    const [p] = m[1];
    const rest = { x: "(−Ixx+Iyy+Izz)/2 + m x̄²", y: "(Ixx−Iyy+Izz)/2 + m ȳ²", z: "(Ixx+Iyy−Izz)/2 + m z̄²" }[p];
    return { shown: `J${m[2]},${m[1]}`, base: "J", index: `${m[2]},${m[1]}`, unit: "kg·m²", meaning: `second moment ∫${p}² dm of link ${m[2]} about frame ${m[2]}'s origin = ${rest}` };
  }
  if ((m = /^J(xy|xz|yz)(\d+)$/.exec(name))) {
    const [p, q] = m[1];
    return { shown: `J${m[2]},${m[1]}`, base: "J", index: `${m[2]},${m[1]}`, unit: "kg·m²", meaning: `product moment ∫${p}${q} dm of link ${m[2]} = −I${p}${q} + m ${p}̄ ${q}̄` };
  }
  if ((m = /^g([xyz])$/.exec(name))) return { shown: `g${m[1]}`, unit: "m/s²", meaning: `gravity, ${m[1]} component (base frame)` };
  return { shown: name, unit: "", meaning: "" };
}

// The symbols of a text form ("2*C2*S2*Jxx5 + …"), in a stable order: joint variables first.
export function symbolsOf(...texts) {
  const names = new Set();
  for (const text of texts) for (const m of String(text || "").matchAll(/[A-Za-z][A-Za-z]*\d*/g)) names.add(m[0]);
  const rank = (n) => (/^[SC]\d/.test(n) ? 0 : /^d\d/.test(n) ? 1 : /^(a|ca|sa|cth|sth)\d/.test(n) ? 2 : /^g/.test(n) ? 4 : 3);
  return [...names].filter((n) => !/^(e|E|sin|cos)$/.test(n))
    .sort((a, b) => rank(a) - rank(b) || a.localeCompare(b, "en", { numeric: true }));
}

function symbolKey(names, arm, parameters) {
  if (!names.length) return null;
  const rows = names.map((name) => {
    const s = symbolMeaning(name, arm);
    const value = parameters?.[name]?.value;
    return el("tr", { "data-symbol": name }, el("td", { class: "sym" }, s.base ? [s.base, el("sub", {}, s.index)] : s.shown), el("td", {}, s.meaning || parameters?.[name]?.definition || ""),
      el("td", {}, s.unit), el("td", { class: "num" }, value === undefined ? "" : fmt(value)));
  });
  return el("details", { class: "symbol-key", id: "symbol-key", open: true },
    el("summary", {}, `Key: the ${names.length} symbols above`),
    el("table", { class: "data" }, el("thead", {}, el("tr", {}, el("th", {}, "symbol"), el("th", {}, "meaning"), el("th", {}, "unit"),
      el("th", { class: "num", title: "this arm's value" }, "value"))), el("tbody", {}, rows)));
}

// The symbol a MathML node stands for: <msub><mi>Jxx</mi><mi>5</mi></msub> is Jxx5.
function symbolName(node) {
  if (node.localName === "msub" && node.children.length === 2) return `${node.children[0].textContent}${node.children[1].textContent}`;
  if (node.localName === "mi") return node.textContent;
  return null;
}

// The symbol as the copied LaTeX writes it (printing.latex_name): sympy's MathML sets Jxx5 as
// Jxx with subscript 5 and mx4 as mx with 4; the LaTeX, the symbol key and the identification
// panel write J_{5,xx} and m x̄_4.
function written(node, name, s) {
  if (node.localName !== "msub" || node.children.length !== 2) return;
  const [base, index] = node.children;
  if (s.base) {
    base.textContent = s.base;
    const row = document.createElementNS(MATHML_NS, "mrow");
    const [joint, axes] = s.index.split(",");
    const mn = document.createElementNS(MATHML_NS, "mn");
    mn.textContent = joint;
    const comma = document.createElementNS(MATHML_NS, "mo");
    comma.textContent = ",";
    comma.setAttribute("separator", "true");
    const mi = document.createElementNS(MATHML_NS, "mi");
    mi.textContent = axes;
    row.append(mn, comma, mi);
    index.replaceWith(row);
  } else if (/^m[xyz]\d+$/.test(name)) {
    base.textContent = `m${name[1]}\u0304`;
  }
}

// Hover and keyboard-free: every symbol in the typeset equation carries its meaning as a title
// (and data-symbol for the tooltip below). Exported: the worked derivation (paper.js) writes
// its terms with the same symbols.
export function annotate(math, arm) {
  // numbers to the page's precision (the copied LaTeX keeps every digit), minus as U+2212
  for (const node of math.querySelectorAll("mn")) {
    const text = node.textContent.trim();
    if (/^\d*\.\d+(e[-+]?\d+)?$/i.test(text)) node.textContent = fmt(Number(text));
  }
  for (const node of math.querySelectorAll("mo")) if (node.textContent.trim() === "-") node.textContent = "\u2212";
  for (const node of math.querySelectorAll("msub, mi")) {
    if (node.localName === "mi" && node.parentElement?.localName === "msub") continue;
    const name = symbolName(node);
    if (!name || /^\d/.test(name)) continue;
    const s = symbolMeaning(name, arm);
    if (!s.meaning) continue;
    written(node, name, s);
    node.setAttribute("data-symbol", name);
    node.setAttribute("title", `${s.shown}: ${s.meaning}${s.unit && s.unit !== "–" ? ` (${s.unit})` : ""}`);
  }
}

// ---------------------------------------------------------------- typesetting

// The function's name as the left-hand side: D11 → D₁₁ =.
function lhs(fn) {
  const m = /^D(\d+)$/.exec(fn);
  const math = document.createElementNS(MATHML_NS, "math");
  const msub = document.createElementNS(MATHML_NS, "msub");
  const base = document.createElementNS(MATHML_NS, "mi");
  base.textContent = "D";
  const index = document.createElementNS(MATHML_NS, "mn");
  index.textContent = m ? m[1] : fn;
  msub.append(base, index);
  const eq = document.createElementNS(MATHML_NS, "mo");
  eq.textContent = "=";
  math.append(msub, eq);
  return math;
}

const SIGNS = new Set(["+", "-", "−"]);

// The server's MathML split into its top-level terms, each "± term" a <math> of its own, so the
// row wraps between terms to the box's width (never sideways).
export function termMaths(markup) {
  const math = mathNode(markup);
  let top = math;
  while (top.children.length === 1 && top.firstElementChild.localName === "mrow") top = top.firstElementChild;
  const chunks = [];
  let current = [];
  for (const child of [...top.childNodes]) {
    if (child.nodeType === Node.ELEMENT_NODE && child.localName === "mo" && SIGNS.has(child.textContent.trim()) && current.length) {
      chunks.push(current);
      current = [];
    }
    current.push(child);
  }
  if (current.length) chunks.push(current);
  return chunks.map((nodes) => {
    const one = document.createElementNS(MATHML_NS, "math");
    const row = document.createElementNS(MATHML_NS, "mrow");
    row.append(...nodes);
    one.append(row);
    return one;
  });
}

// The collected form: one flex item per group (it wraps as a whole where it fits), its pieces
// ("J_xx5 (2", "− S₂²", …, "+ S₂² S₅²)") wrapping inside it where it does not.
function typesetCollected(fn, collected, arm, { id } = {}) {
  const box = el("div", { class: "math terms collected", id, role: "math", "data-form": "collected",
    "aria-label": `${fn} = ${collected.text || ""}` });
  box.append(el("span", { class: "term lhs" }, lhs(fn)));
  for (const group of collected.groups || []) {
    const pieces = group.map((markup) => {
      const math = mathNode(markup);
      annotate(math, arm);
      return el("span", { class: "term" }, math);
    });
    box.append(el("span", { class: pieces.length > 1 ? "group wrapped" : "group" }, pieces));
  }
  box.dataset.terms = String(collected.terms ?? (collected.groups || []).length);
  return box;
}

// How the exact equation is shown: "collected" (the paper's grouping) or "terms" (one term per
// monomial, the expanded canonical form); kept while other functions are picked.
let form = "collected";

function formToggle(onChange) {
  const choice = (value, label, title) => el("label", { title }, el("input", {
    type: "radio", name: "equation-form", value, checked: form === value,
    onchange: () => { form = value; onChange(); },
  }), ` ${label}`);
  return el("fieldset", { class: "equation-form", id: "equation-form" },
    el("legend", {}, "written"),
    choice("collected", "collected on the parameters", "grouped on the masses, moments, lengths and gravity, the joint variables' products together, as the paper writes it"),
    choice("terms", "one term per monomial", "the expanded canonical form the engine derives, term by term"));
}

function typeset(fn, markup, text, arm, { id } = {}) {
  const box = el("div", { class: "math terms", id, role: "math", "aria-label": `${fn} = ${text || ""}` });
  box.append(el("span", { class: "term lhs" }, lhs(fn)));
  if (markup) {
    const terms = termMaths(markup);
    for (const term of terms) {
      annotate(term, arm);
      box.append(el("span", { class: "term" }, term));
    }
    box.dataset.terms = String(terms.length);
  } else {
    box.append(el("span", { class: "term mono" }, text || ""));
  }
  return box;
}

// ---------------------------------------------------------------- the tab

// classLabel(id): the vocabulary's label of a zero class ("zero by Eq. 5"); context: {arm, mode,
// parameters} of the model (the symbol key's meanings and values).
// The exact block stays as it is when only the simplified answer arrives (the same function and
// exact answer): what the reader is looking at, hovering or has toggled is not rebuilt under them.
const shownExact = new WeakMap();

export function renderEquation(root, fn, exact, simplified, simplifyError, classLabel = (id) => id, context = {}) {
  const kept = exact && shownExact.get(root)?.fn === fn && shownExact.get(root)?.exact === exact
    ? root.querySelector("#equation-exact") : null;
  clear(root);
  shownExact.set(root, { fn, exact });
  if (!fn) {
    root.append(el("p", { class: "hint" }, "Pick a function in the zero map or the list."));
    return;
  }
  const { arm, mode, parameters } = context;
  if (kept) root.append(kept);
  else root.append(exactBlock(fn, exact, classLabel, arm, mode));
  simplifiedBlocks(root, fn, exact, simplified, simplifyError, arm, parameters);
}

function exactBlock(fn, exact, classLabel, arm, mode) {
  const block = el("section", { class: "equation", id: "equation-exact", "data-function": fn });
  block.append(el("h4", {}, `${fn} exact${mode ? ` (${mode === "symbolic" ? "nonzero parameters as symbols" : "this arm's numbers"})` : ""}`, " ",
    latexButton(exact ? () => equationLatex(fn, form === "collected" && exact.collected && !exact.zero && mode !== "numeric" ? exact.collected.latex : exact.latex) : null)));
  if (exact) {
    if (exact.zero) block.append(el("p", { class: "zero-note" }, `${fn} ≡ 0 (${classLabel(exact.class)}): ${exact.reason || ""}`));
    // numeric mode: the parameters are numbers, nothing to collect on (one term per monomial)
    const collectable = Boolean(exact.collected) && !exact.zero && mode !== "numeric";
    const shown = () => (form === "collected" && collectable
      ? typesetCollected(fn, exact.collected, arm, { id: "math-exact" })
      : typeset(fn, exact.mathml, exact.text, arm, { id: "math-exact" }));
    let box = shown();
    if (collectable) {
      block.append(formToggle(() => {
        const next = shown();
        box.replaceWith(next);
        box = next;
      }));
    }
    block.append(box);
    if (exact.ops) {
      block.append(opsTable([{ label: fn, form: "expanded", ops: exact.ops.expanded }, { label: fn, form: "cse", ops: exact.ops.cse }],
        { id: "ops-function" }));
    }
  } else {
    block.append(el("p", { class: "hint" }, "…"));
  }
  return block;
}

function simplifiedBlocks(root, fn, exact, simplified, simplifyError, arm, parameters) {
  const pair = el("section", { class: "equation pair", id: "equation-simplified", "data-function": fn });
  if (simplifyError) {
    pair.append(el("h4", {}, `${fn} simplified`), el("p", { class: "hint" }, simplifyError));
  } else if (simplified) {
    const acc = simplified.accuracy || {};
    const target = simplified.target_accuracy;
    pair.append(el("h4", {}, `${fn} with this arm's numbers, exact and simplified along the motion`),
      el("p", { class: "accuracy", id: "simplified-accuracy" },
        `Keeps ${simplified.monomials?.kept ?? "?"} of ${simplified.monomials?.exact ?? "?"} monomials: accuracy ${pct(acc.relative_to_peak)} of the peak `,
        `(target ${pct(target)}; 1 − max|exact − simplified| / max|exact| along the motion), `,
        `worst pointwise relative error ${fmt(acc.worst_pointwise_relative_error, 3)}.`),
      el("div", { class: "side-by-side" },
        el("div", { class: "col" }, el("h5", {}, "exact ", latexButton(equationLatex(fn, simplified.latex?.exact))),
          typeset(fn, simplified.mathml?.exact, simplified.exact, arm, { id: "math-numeric" })),
        el("div", { class: "col" }, el("h5", {}, "simplified ", latexButton(equationLatex(fn, simplified.latex?.simplified, "\\approx"))),
          typeset(fn, simplified.mathml?.simplified, simplified.simplified, arm, { id: "math-simplified" }))),
      opsTable([{ label: "exact", form: "code", ops: simplified.ops?.exact }, { label: "simplified", form: "code", ops: simplified.ops?.simplified }],
        { id: "ops-simplified-function" }));
  } else {
    pair.append(el("h4", {}, `${fn} simplified`), el("p", { class: "hint" }, "…"));
  }
  root.append(pair);
  if (exact?.ops || simplified?.ops) root.append(opsExplainer(Object.keys(FORMS)));
  const key = symbolKey(symbolsOf(exact?.text, simplified?.exact, simplified?.simplified), arm, parameters);
  if (key) root.append(key);
}

export async function fetchExact(arm, mode, fn, { signal } = {}) {
  const answer = await post("/api/expressions", { arm, mode, functions: [fn] }, { signal });
  return answer[fn];
}

export async function fetchSimplified(arm, motion, fn, accuracy, { signal } = {}) {
  return post("/api/simplify", { arm, motion, function: fn, accuracy }, { signal });
}
