// The Paper tab's claims as a table for a slide or a handout: each step's claim, what the paper
// states, what the page computed for the arm on screen (the step's verdict, as drawn) and the
// verdict — as CSV and as a LaTeX tabular. A step not computed yet says so.

import { STEPS } from "./paper.js";
import { downloadText, el } from "./util.js";

// What the paper states, per step (its figures: paper.js PAPER; docs/paper-reproduction.md).
export const STATED = {
  1: "F_i = Σ D_ij q̈_j + Σ Σ D_ijk q̇_j q̇_k + D_i; n² + n³ + n functions, D_ij = D_ji, D_ijk = D_ikj",
  2: "35 functions of the Stanford-Scheinman arm's last four joints are identically zero (§4)",
  3: "joints 1–3, wrist fixed, exact: 48 mult, 26 add, 2 trig (§4)",
  4: "D11 from about 100 mult, 75 add, 10 trig to 6 mult, 4 add, 2 trig at about 95 % accuracy (§4)",
  5: "slow motion: centripetal and Coriolis terms insignificant; significance grows with speed (§5)",
  6: "simplified equations for control (§1, §5); no controller run",
};

const WORD = { agrees: "agrees", differs: "differs", note: "note" };

// The rows from the Paper tab as drawn (root: #paper); the live text is the verdict's, else the
// result's first paragraph.
export function claimRows(root = document.querySelector("#paper")) {
  return STEPS.map((s) => {
    const result = root?.querySelector(`#paper-result-${s.id}`);
    const verdict = result?.querySelector(".verdict");
    const done = result?.dataset.done === "1";
    const stale = result?.classList.contains("stale") ? ` [${result.dataset.stale}]` : "";
    const live = !done ? "not computed yet (open the step)"
      : (verdict ? verdict.textContent.replace(/^[^:]*:\s*/, "") : result.querySelector("p")?.textContent || "").replace(/\s+/g, " ").trim() + stale;
    return { step: s.id, section: s.section, claim: s.title, paper: STATED[s.id] || "", live,
      verdict: done ? (WORD[verdict?.dataset.verdict] || "") : "", arm: result?.dataset.arm || "" };
  });
}

const HEADER = ["step", "section", "claim", "the paper", "this page (arm)", "verdict"];

const csvField = (v) => `"${String(v).replaceAll('"', '""')}"`;

export function claimsCsv(rows) {
  const lines = [HEADER.map(csvField).join(",")];
  for (const r of rows) lines.push([r.step, r.section, r.claim, r.paper, r.arm ? `${r.live} (${r.arm})` : r.live, r.verdict].map(csvField).join(","));
  return `${lines.join("\n")}\n`;
}

// Text into LaTeX: its special characters escaped, the page's symbols as LaTeX maths.
const LATEX_CHARS = { "\\": "\\textbackslash{}", "&": "\\&", "%": "\\%", $: "\\$", "#": "\\#", _: "\\_", "{": "\\{", "}": "\\}",
  "~": "\\textasciitilde{}", "^": "\\textasciicircum{}", "−": "$-$", "×": "$\\times$", "≤": "$\\le$", "≥": "$\\ge$", "≡": "$\\equiv$",
  "Σ": "$\\Sigma$", "ε": "$\\varepsilon$", "…": "\\ldots{}", "→": "$\\to$", "²": "$^2$", "³": "$^3$", "|": "$|$", "–": "--", "—": "---",
  "q̈": "$\\ddot q$", "q̇": "$\\dot q$", "“": "``", "”": "''", "≈": "$\\approx$", "°": "$^\\circ$", "§": "\\S{}" };

export function latexText(text) {
  return String(text).replace(/q[\u0307\u0308]\u0307?|[\\&%$#_{}~^−×≤≥≡Σε…→²³|–—“”≈°§]/g, (c) => {
    if (c.startsWith("q")) return c.length === 2 && c[1] === "\u0307" ? LATEX_CHARS["q̇"] : LATEX_CHARS["q̈"];
    return LATEX_CHARS[c];
  });
}

export function claimsLatex(rows) {
  const body = rows.map((r) => `${[r.step, r.section, r.claim, r.paper, r.arm ? `${r.live} (${r.arm})` : r.live, r.verdict].map(latexText).join(" & ")} \\\\`);
  return ["% termscope: the paper's claims against the arm on screen (Bejczy & Paul 1981)".replace("&", "\\&"),
    "\\begin{tabular}{l l p{0.18\\linewidth} p{0.26\\linewidth} p{0.3\\linewidth} l}",
    "\\hline",
    `${HEADER.map(latexText).join(" & ")} \\\\`,
    "\\hline",
    ...body,
    "\\hline",
    "\\end{tabular}", ""].join("\n");
}

// The two buttons, for the Paper tab's bar.
export function claimsExport() {
  return el("span", { class: "claims-export", id: "claims-export" },
    el("button", { class: "small", id: "claims-latex", title: "the claims table (each step's claim, the paper's figure, this page's result, the verdict) as a LaTeX tabular",
      onclick: () => downloadText("termscope-claims.tex", claimsLatex(claimRows()), "application/x-tex") }, "claims as LaTeX"),
    el("button", { class: "small", id: "claims-csv", title: "the claims table as CSV",
      onclick: () => downloadText("termscope-claims.csv", claimsCsv(claimRows()), "text/csv") }, "claims as CSV"));
}
