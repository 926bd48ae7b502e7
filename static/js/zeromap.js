// The zero map: grids of D_ij, of each D_i·· slice of D_ijk (j ≤ k; D_ijk = D_ikj), and of
// D_i, coloured by why a function vanishes (Eq. 5, Eq. 6, this arm's geometry, symmetries or
// parameter values) or, once a motion has been analysed, whether it is significant.

import { clear, el, pct } from "./util.js";

export const CLASSES = {
  eq5: { label: "zero by Eq. 5", colour: "#3b3f46" },
  eq6: { label: "zero by Eq. 6", colour: "#6b7a8f" },
  geometry: { label: "zero by geometry or parameters", colour: "#a9b7c6" },
  insignificant: { label: "insignificant (below ε)", colour: "#f1d68a" },
  significant: { label: "significant", colour: "#5fb37c" },
  nonzero: { label: "nonzero", colour: "#ffffff" },
};

// "geometry", "symmetry", "parameters" share one colour: zero for this arm, not in general.
export function displayClass(zeroClass, significance) {
  if (zeroClass === "eq5" || zeroClass === "eq6") return zeroClass;
  if (zeroClass && zeroClass !== "nonzero") return "geometry";
  if (significance) return significance.significant ? "significant" : "insignificant";
  return "nonzero";
}

export function name(...indices) {
  return `D${indices.join("")}`;
}

function cell(fn, info, significance, onSelect, selected) {
  const zeroClass = info?.class ?? (info?.zero ? "geometry" : "nonzero");
  const shown = displayClass(zeroClass, significance);
  const reasons = [info?.reason || (zeroClass === "nonzero" ? "not identically zero" : "")];
  if (significance && zeroClass === "nonzero") reasons.push(`largest share of a term using it: ${pct(significance.share)}`);
  const node = el("button", {
    class: `cell c-${shown}${selected === fn ? " selected" : ""}`,
    title: `${fn}: ${CLASSES[shown].label}${reasons[0] ? ` — ${reasons.filter(Boolean).join("; ")}` : ""}`,
    "data-name": fn, "data-class": zeroClass, "data-shown": shown,
    "data-zero": String(zeroClass !== "nonzero"),
    onclick: () => onSelect(fn),
  }, fn);
  return node;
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

// zeros: {name: {zero, class, reason}}; significance: {name: {share, significant}} or null.
export function renderZeroMap(root, n, zeros, significance, onSelect, selected) {
  clear(root);
  if (!zeros) return;
  const make = (fn) => cell(fn, zeros[fn], significance?.[fn], onSelect, selected);
  const blocks = [];
  blocks.push(grid("D_ij (row i, column j; D_ij = D_ji)", n,
    (i, j) => make(name(Math.min(i, j), Math.max(i, j))), "grid-dij"));
  for (let i = 1; i <= n; i++) {
    blocks.push(grid(`D_${i}jk (row j, column k; D_${i}jk = D_${i}kj)`, n,
      (j, k) => make(name(i, Math.min(j, k), Math.max(j, k))), `grid-d${i}jk`));
  }
  const gravity = el("table", { class: "grid", id: "grid-di" },
    el("tr", {}, ...Array.from({ length: n }, (_, k) => el("th", {}, String(k + 1)))),
    el("tr", {}, ...Array.from({ length: n }, (_, k) => el("td", {}, make(name(k + 1))))));
  blocks.push(el("figure", { class: "gridbox" }, el("figcaption", {}, "D_i (gravity loads)"), gravity));
  const legend = el("div", { class: "legend" }, ...Object.entries(CLASSES).map(([key, c]) =>
    el("span", { class: "key" }, el("i", { class: `swatch c-${key}` }), c.label)));
  const counts = countZeros(n, zeros);
  root.append(legend, el("p", { class: "hint", id: "zero-count" },
    `${counts.zero} of ${counts.total} distinct functions are identically zero ` +
    `(Eq. 5: ${counts.eq5}, Eq. 6: ${counts.eq6}, geometry or parameters: ${counts.other}).`),
  el("div", { class: "grids" }, blocks));
}

export function distinctNames(n) {
  const names = [];
  for (let i = 1; i <= n; i++) for (let j = i; j <= n; j++) names.push(name(i, j));
  for (let i = 1; i <= n; i++) for (let j = 1; j <= n; j++) for (let k = j; k <= n; k++) names.push(name(i, j, k));
  for (let i = 1; i <= n; i++) names.push(name(i));
  return names;
}

function countZeros(n, zeros) {
  const out = { total: 0, zero: 0, eq5: 0, eq6: 0, other: 0 };
  for (const fn of distinctNames(n)) {
    out.total += 1;
    const c = zeros[fn]?.class ?? "nonzero";
    if (c === "nonzero") continue;
    out.zero += 1;
    if (c === "eq5") out.eq5 += 1;
    else if (c === "eq6") out.eq6 += 1;
    else out.other += 1;
  }
  return out;
}

// From POST /api/zeros {zero: [...], reasons: {...}, classes: {...}} to {name: {zero, class, reason}}.
export function zerosFromApi(answer, n) {
  const out = {};
  const zeroSet = new Set(answer.zero || []);
  for (const fn of distinctNames(n)) {
    const zeroClass = answer.classes?.[fn] ?? (zeroSet.has(fn) ? "geometry" : "nonzero");
    out[fn] = { zero: zeroClass !== "nonzero", class: zeroClass, reason: answer.reasons?.[fn] || "" };
  }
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
