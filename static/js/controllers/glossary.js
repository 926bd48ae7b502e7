// The Glossary tab: the paper's functions (Eq. 1–4) and the term kinds of Eq. 1 (their labels,
// formulas and colours are the vocabulary's), for a student meeting them for the first time.

import { $, el } from "../util.js";

export const tab = "glossary";

let store = null;

const FUNCTIONS = [
  ["F_i", "the force (prismatic joint, N) or torque (revolute joint, N·m) the actuator of joint i must give (Eq. 1): F_i = Σ_j D_ij q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i"],
  ["D_ij", "inertia function (Eq. 2): how much joint j's acceleration q̈_j loads joint i (kg·m² between two revolute joints, kg·m between a revolute and a prismatic one, kg between two prismatic ones). D_ij = D_ji"],
  ["D_ii", "effective inertia of joint i: the inertia the joint's own actuator feels (it changes with the arm's pose)"],
  ["D_ij, i ≠ j", "coupling inertia: joint j's acceleration felt at joint i"],
  ["D_ijk", "velocity function (Eq. 3): the product of joint rates q̇_j q̇_k loads joint i with D_ijk q̇_j q̇_k. D_ijk = D_ikj"],
  ["D_ijj", "centripetal: joint j's rate squared, felt at joint i"],
  ["D_ijk, j ≠ k", "Coriolis: the product of two different joints' rates (counted twice in Eq. 1's double sum)"],
  ["D_i", "gravity loading (Eq. 4): the force or torque joint i holds against gravity at rest"],
  ["identically zero", "zero for every joint value, so it never needs computing (the zero map, Eqs. 5 and 6, §3–4)"],
  ["share", "a term's peak |value| along the motion (or over the workspace box) over its joint's reference R_i — the joint's torque rating when the arm file gives one (torque_limit), else its peak load max_t Σ|terms|; shown as a percentage (docs/significance.md)"],
  ["ε (threshold)", "a term whose peak |value| is below ε × peak |F_i| is dropped from the simplified model (the error dropping it alone leaves); the ranking's share uses the reference R_i instead"],
];

export function mount(s) {
  store = s;
  store.subscribe(["vocabulary"], refresh);
  refresh();
}

export function refresh() {
  const kinds = store.state.vocabulary?.term_kinds || [];
  $("#glossary").replaceChildren(
    el("h3", {}, "The functions of the paper"),
    el("dl", { id: "glossary-functions" }, FUNCTIONS.flatMap(([term, text]) => [el("dt", {}, term), el("dd", {}, text)])),
    el("h3", {}, "The kinds of term in F_i (the plots' colours)"),
    el("dl", { id: "glossary-kinds" }, kinds.flatMap((k) => [
      el("dt", { "data-kind": k.id }, el("i", { class: "swatch", style: `background:${k.colour}` }), ` ${k.label}`),
      el("dd", {}, k.formula || ""),
    ])),
    el("p", { class: "hint" }, "Symbols inside an equation (S₂, Jxx₅, d₃ …) are explained in the key under it on the Equations tab."));
}
