// One operation-count vocabulary for the whole page (docs/operation-counts.md): three forms of
// the same formula, always named the same, with one line saying how they differ wherever
// counts appear. The Stanford arm's D11 costs 137 products expanded, 56 with shared subexpressions
// (symbolic) and 18 as generated code (its numbers): different forms, not a contradiction.

import { el } from "./util.js";

// The forms and the generated code's row names are the server's vocabulary (GET /api/vocabulary,
// app/dynamics/vocabulary.py: the report and the CLI say the same), filled in by useCountWords
// at start-up; until then (or when the vocabulary did not load) a form or row shows its id.
export const FORMS = {};
const ROWS = {};

export function useCountWords(vocabulary) {
  for (const f of vocabulary?.count_forms || []) FORMS[f.id] = { label: f.label, explain: f.explain };
  for (const r of vocabulary?.count_rows || []) ROWS[r.id] = r.label;
}

// The name of the counts `which` of a report's ops ("exact", "exact_closed_form", "simplified"):
// the exact F by its form (app.dynamics.vocabulary.count_row_label).
export const rowLabel = (which, ops) => ROWS[which === "exact" && ops?.exact_form === "rnea" ? "exact_rnea" : which] || which;

export const KINDS = [["mul", "multiplications"], ["add", "additions"], ["trig", "sin/cos"]];

// A table of counts: rows [{label, form, ops}] (form a key of FORMS: its label is the row's
// second column), columns mul / add / trig.
export function opsTable(rows, { id, caption } = {}) {
  return el("table", { class: "data ops", id },
    caption ? el("caption", {}, caption) : null,
    el("thead", {}, el("tr", {}, el("th", {}, ""), el("th", {}, "form"),
      ...KINDS.map(([k, words]) => el("th", { class: "num", title: words }, k)))),
    el("tbody", {}, rows.map((r) => el("tr", { class: r.total ? "total" : "" }, el("td", {}, r.label),
      el("td", { title: FORMS[r.form]?.explain || "" }, FORMS[r.form]?.label || r.form),
      ...KINDS.map(([k]) => el("td", { class: "num" }, r.ops?.[k] ?? "–"))))));
}

// The one line explaining the forms (those given, in FORMS' order).
export function opsExplainer(forms = Object.keys(FORMS)) {
  return el("p", { class: "hint ops-explained" },
    forms.filter((f) => FORMS[f]).flatMap((f, i) => [i ? " · " : "", el("b", {}, FORMS[f].label), `: ${FORMS[f].explain}`]),
    " (docs/operation-counts.md).");
}

// The exact F's row name: its form when it is Newton–Euler.
export const exactLabel = (ops) => rowLabel("exact", ops);

// The rows of the exact and simplified F as generated code (a significance report's
// simplified.ops, or a simplify report's ops): the exact F is the cheaper of the closed form
// and recursive Newton–Euler; when that is Newton–Euler, the closed form's row is shown too,
// since the simplified model is the closed form with terms dropped.
export function exactSimplifiedRows(ops) {
  const rnea = ops.exact_form === "rnea";
  return [
    { label: exactLabel(ops), form: "code", ops: ops.exact },
    ...(rnea && ops.exact_closed_form ? [{ label: rowLabel("exact_closed_form", ops), form: "code", ops: ops.exact_closed_form }] : []),
    { label: rowLabel("simplified", ops), form: "code", ops: ops.simplified },
  ];
}

// One line when the simplified closed form costs more than the exact Newton–Euler code (many
// joints: Newton–Euler's cost grows with n, the closed form's much faster); else null.
export function costlierThanExact(ops) {
  if (ops?.exact_form !== "rnea" || !ops.simplified || ops.simplified.mul <= ops.exact.mul) return null;
  return el("p", { class: "hint", "data-ops-note": "costlier" },
    `The simplified closed form costs more multiplications (${ops.simplified.mul}) than the exact `
    + `Newton–Euler code (${ops.exact.mul}): for this arm and ε, dropping terms pays against the `
    + `closed form (${ops.exact_closed_form?.mul ?? "?"} exact), not against the recursive form.`);
}
