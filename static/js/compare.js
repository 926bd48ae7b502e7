// Two significance results side by side: a pinned snapshot, frozen and
// labelled with its conditions in words, and the live result the page follows. Each card shows
// the kind shares (joints weighted by load), the simplified model at its ε (terms kept, worst
// error, operation counts as generated code) and the top of the ranking; a number that differs
// from the other card's is highlighted and carries its difference in words (Δ), not colour only.
// Kinds, their labels and colours come from the vocabulary (GET /api/vocabulary).

import { plotlyReady } from "./analysis.js";
import { FORMS, KINDS, exactLabel, rowLabel } from "./opcounts.js";
import { termLabel } from "./format.js";
import { PLOT_CONFIG } from "./plots.js";
import { DEG, clear, el, epsilon, fmt, pct } from "./util.js";
import { boxWords, keptCount } from "./workspace.js";

export const TOP = 10; // ranking rows per card

const kindOf = (kinds, id) => kinds?.find((k) => k.id === id) || { id, label: id, colour: "#888888" };

function poseWords(arm, pose) {
  if (!Array.isArray(pose)) return String(pose);
  return `(${pose.map((v, i) => (arm.joints[i]?.type === "P" ? `${fmt(v, 3)} m` : `${fmt(v * DEG, 3)}°`)).join(", ")})`;
}

// A motion in words: "a quintic motion home → reach in 2 s (300 samples)"; at speed ×3 "in 0.667 s
// (2 s at speed ×3; 300 samples)", the time its axis spans.
export function motionWords(arm, m) {
  if (!m) return "";
  // the time axis is duration / speed: say that, not "2 s at speed ×3" over a 0.67 s axis
  const speed = m.speed ?? 1;
  const timing = speed === 1 ? `in ${fmt(m.duration)} s (${m.samples} samples)`
    : `in ${fmt(m.duration / speed)} s (${fmt(m.duration)} s at speed ×${fmt(speed)}; ${m.samples} samples)`;
  if (m.type === "sinusoid") {
    return `a sinusoid about ${poseWords(arm, m.centre)}, amplitude ${fmt(m.amplitude, 3)} rad, ${fmt(m.frequency, 3)} Hz, ${timing}`;
  }
  if (m.type === "spline") return `a spline through ${(m.via || []).map((p) => poseWords(arm, p)).join(" → ")} ${timing}`;
  if (m.type === "samples") return `the given samples (${(m.q || []).length})`;
  return `a ${m.type || "quintic"} motion ${poseWords(arm, m.from)} → ${poseWords(arm, m.to)} ${timing}`;
}

function lockWords(lock) {
  const joints = lock?.joints;
  if (typeof joints === "string" && joints) return `joints ${joints} locked`;
  if (!joints || typeof joints !== "object") return "";
  const entries = Array.isArray(joints) ? joints.map((j) => [j, null]) : Object.entries(joints);
  if (!entries.length) return "";
  const at = (v) => (typeof v === "number" ? ` at ${fmt(v * DEG, 3)}°` : v == null ? "" : ` at ${v}`);
  return `joints ${entries.map(([j, v]) => `${j}${at(v)}`).join(", ")} locked`;
}

// What a result was computed for, from the page's state when it was taken: {arm, mode, sampling,
// motion, spec, threshold, lock}. Returns the lines of its label.
export function conditions(result, vocabulary) {
  const { arm, mode, sampling, motion, spec, threshold, lock } = result;
  const modeLabel = vocabulary?.modes?.find((m) => m.id === mode)?.label || mode || "";
  const armLine = `${arm?.name || "arm"}${result.modified ? " (edited)" : ""}${lockWords(lock) ? `, ${lockWords(lock)}` : ""}`;
  const along = sampling === "workspace" ? `over the workspace box: ${boxWords(arm, spec)}` : `along ${motionWords(arm, motion)}`;
  return { arm: armLine, mode: modeLabel ? `parameters: ${modeLabel}` : "", along, threshold: `threshold ε = ${epsilon(threshold)}` };
}

// The numbers a card shows, from a report at ε (kept terms at `eps` from the report in hand; the
// op counts and worst error are the report's, at its own ε).
export function summarise(report, eps, kinds) {
  const shares = Object.fromEntries((kinds || []).map((k) => [k.id, report.totals?.[k.id] ?? null]));
  const { kept, total } = keptCount(report, eps);
  const simplified = report.simplified || null;
  const units = Object.fromEntries((report.forces || []).map((f) => [f.joint, f.unit]));
  return {
    shares, kept, total, servedAt: report.threshold, absent: report.absent_kinds || [],
    ops: simplified?.ops || null, worst: simplified?.error ? { value: simplified.error.worst, joint: simplified.error.joint } : null,
    ranking: (report.ranking || []).slice(0, TOP).map((r, i) => ({ ...r, rank: i + 1, unit: units[r.joint] || "" })),
    all: report.ranking || [],
  };
}

const termKey = (r) => `F${r.joint}|${r.label}`;

function delta(value, other, format) {
  if (other === undefined || other === null || value === null || value === undefined) return null;
  const d = value - other;
  if (Math.abs(d) < 5e-4 && format === "pp") return null; // below the table's last digit
  if (d === 0) return null;
  if (format === "pp") return `Δ ${d > 0 ? "+" : "−"}${(100 * Math.abs(d)).toFixed(1)} pp`;
  return `Δ ${d > 0 ? "+" : "−"}${fmt(Math.abs(d), 4)}`;
}

// A table cell with the value and, when it differs from the other card's, its difference (the
// live card says it in words; the pinned card's cell is highlighted). `data-value`: the raw number.
let sayDelta = true;
function cell(text, diff, value, attrs = {}) {
  return el("td", { class: `num${diff ? " differs" : ""}`, "data-value": value ?? "", ...attrs }, text,
    diff && sayDelta ? el("span", { class: "delta" }, ` ${diff}`) : null);
}

function sharesTable(id, me, other, kinds) {
  // a kind this arm does not have (a drive its file gives none) is named under its table, as the ranking
  // does, not listed at 0 % — also beside an arm that has it (a pinned card stays as it was taken)
  const absent = (k) => (me.absent || []).includes(k.id);
  const theirs = (k) => other && !(other.absent || []).includes(k.id);
  const missing = (kinds || []).filter(absent);
  return el("table", { class: "data compare-shares", id: `${id}-shares` },
    el("caption", { title: "Σ_i RMS of the kind at joint i / Σ_i Σ_kinds RMS" }, "kind shares (joints weighted by load)"),
    el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "kind"), el("th", { scope: "col", class: "num" }, "share"))),
    missing.length ? el("tfoot", {}, el("tr", {}, el("td", { colspan: 2, class: "hint", "data-absent": missing.map((k) => k.id).join(" ") },
      `not in this arm: ${missing.map((k) => k.label).join(", ")}`))) : null,
    el("tbody", {}, (kinds || []).filter((k) => !absent(k)).map((k) => el("tr", { "data-kind": k.id },
      el("th", { scope: "row", title: k.formula || "" }, el("i", { class: "swatch", style: `background:${k.colour}` }), ` ${k.label}`),
      cell(pct(me.shares[k.id]), theirs(k) ? delta(me.shares[k.id], other.shares[k.id], "pp") : null, me.shares[k.id])))));
}

function opsBlock(id, me, other, pending) {
  const rows = [["exact", exactLabel(me.ops)], ["simplified", rowLabel("simplified", me.ops)]].map(([key, label]) => el("tr", { "data-ops": key },
    el("th", { scope: "row" }, label),
    ...KINDS.map(([k]) => {
      const value = me.ops?.[key]?.[k] ?? null;
      const theirs = other?.ops?.[key]?.[k];
      return cell(value ?? "–", other ? delta(value, theirs, "count") : null, value, { "data-op": k });
    })));
  return el("div", { class: pending ? "pending" : "" },
    el("table", { class: "data ops compare-ops", id: `${id}-ops` },
      el("caption", {}, `operation counts (${FORMS.code?.label ?? "code"})`),
      el("thead", {}, el("tr", {}, el("th", {}, el("span", { class: "visually-hidden" }, "model")),
        ...KINDS.map(([k, words]) => el("th", { scope: "col", class: "num", title: words }, k)))),
      el("tbody", {}, rows)),
    el("p", { class: "hint" }, `${FORMS.code?.label ?? "code"}: ${FORMS.code?.explain ?? ""}.`,
      pending ? ` Counts at ε = ${epsilon(me.servedAt)} until the server answers for the new ε.` : ""));
}

function rankingTable(id, me, other, kinds) {
  const theirs = new Map((other?.all || []).map((r, i) => [termKey(r), i + 1]));
  const rows = me.ranking.map((r) => {
    const there = other ? theirs.get(termKey(r)) : undefined;
    const moved = other && there !== r.rank;
    const where = !other ? "" : there === undefined ? "absent" : there === r.rank ? "same" : `#${there}`;
    const kind = kindOf(kinds, r.kind);
    return el("tr", { "data-term": termKey(r) },
      el("td", { class: "num" }, String(r.rank)), el("td", { class: "term", "data-label": r.label }, `F${r.joint}: ${termLabel(r.label)}`),
      el("td", { class: "kind" }, el("i", { class: "swatch", style: `background:${kind.colour}` }), ` ${kind.label}`),
      el("td", { class: "num", "data-value": r.share, title: `peak |term| ${fmt(r.peak, 4)} ${r.unit}` }, pct(r.share)),
      other ? el("td", { class: `where${moved ? " differs" : ""}`, title: there === undefined ? "not ranked in the other result" : "its rank in the other result" }, where) : null);
  });
  return el("div", { class: "scroll" }, el("table", { class: "data compare-ranking", id: `${id}-ranking` },
    el("caption", {}, `ranking, top ${TOP}: share = peak |term| over the joint's reference R_i (hover: the peak, with its unit)`),
    el("thead", {}, el("tr", {}, ...["#", "term", "kind", "share"].map((h) => el("th", { scope: "col" }, h)),
      other ? el("th", { scope: "col", title: "its rank in the other result" }, "other") : null)),
    el("tbody", {}, rows)));
}

// One card. `role`: "pinned" or "live"; `words` from conditions(); `me`/`other` from summarise().
export function renderCard(root, { role, words, me, other, eps, kinds, note, pending }) {
  clear(root);
  const id = `compare-${role}`;
  sayDelta = role === "live";
  const title = role === "pinned" ? "Pinned — a snapshot" : "Live — the result on screen";
  root.append(el("h4", { id: `${id}-h` }, title),
    el("ul", { class: "conditions", id: `${id}-conditions` },
      ...[words.arm, words.mode, words.along, words.threshold].filter(Boolean).map((w) => el("li", {}, w))),
    note ? el("p", { class: "hint" }, note) : null);
  if (!me) return;
  const keptDiff = other ? delta(me.kept, other.kept, "count") : null;
  root.append(sharesTable(id, me, other, kinds),
    el("p", { class: `kept${keptDiff ? " differs" : ""}`, id: `${id}-kept`, "data-value": me.kept },
      `at ε = ${epsilon(eps)}: keeps ${me.kept} of ${me.total} terms`, keptDiff && sayDelta ? el("span", { class: "delta" }, ` (${keptDiff})`) : null,
      me.worst && !pending ? `; worst error ${pct(me.worst.value)} of max |F${me.worst.joint}|` : ""),
    opsBlock(id, me, other, pending),
    rankingTable(id, me, other, kinds));
}

// The kind shares of both results in one grouped bar chart (pinned hatched), with a CSV of its series.
const plain = (text) => String(text).replace(/[<>&]/g, " "); // plotly reads tags in titles

export function renderSharesPlot(root, pinned, live, kinds, labels) {
  clear(root);
  if (!plotlyReady() || !pinned) return;
  const div = el("div", { class: "plot", id: "plot-compare-shares" });
  const csv = el("button", { type: "button", class: "csv", id: "csv-compare-shares", title: "the kind shares of both results as CSV",
    onclick: () => download(div) }, "CSV");
  root.append(el("div", { class: "plotbox" }, div, csv));
  const css = getComputedStyle(document.documentElement);
  const fg = css.getPropertyValue("--fg").trim() || "#1d232b";
  const line = css.getPropertyValue("--line").trim() || "#d7dbe0";
  const x = (kinds || []).map((k) => k.label);
  const colours = (kinds || []).map((k) => k.colour);
  const trace = (me, name, hatched) => ({
    type: "bar", x, y: (kinds || []).map((k) => me.shares[k.id] ?? 0), name, meta: "share of the load",
    marker: { color: colours, line: { color: fg, width: 1 }, pattern: hatched ? { shape: "/", fgcolor: fg, size: 6, solidity: 0.25 } : undefined },
    hovertemplate: `%{x}: %{y:.1%}<extra>${plain(name)}</extra>`,
  });
  const traces = [trace(pinned, `pinned: ${labels.pinned}`, true)];
  if (live) traces.push(trace(live, `live: ${labels.live}`, false));
  window.Plotly.newPlot(div, traces, {
    paper_bgcolor: "rgba(0,0,0,0)", plot_bgcolor: "rgba(0,0,0,0)", font: { color: fg }, barmode: "group", height: 260,
    title: { text: `kind shares (joints weighted by load)<br><span style="font-size:10px">hatched, left: pinned — ${plain(labels.pinned)}`
      + `${live ? ` · solid, right: live — ${plain(labels.live)}` : ""}</span>`, font: { size: 12 } },
    margin: { l: 50, r: 10, t: 44, b: 30 }, showlegend: false,
    xaxis: { gridcolor: line }, yaxis: { title: { text: "share" }, tickformat: ".0%", gridcolor: line, zerolinecolor: line, rangemode: "tozero" },
  }, PLOT_CONFIG);
}

function download(div) {
  const data = div.data || [];
  const quote = (s) => `"${String(s).replaceAll('"', '""')}"`;
  const header = ["kind", ...data.map((d) => `${d.name} (${d.meta})`)].map(quote).join(",");
  const rows = (data[0]?.x || []).map((kind, i) => [quote(kind), ...data.map((d) => d.y[i])].join(","));
  const url = URL.createObjectURL(new Blob([[header, ...rows].join("\n") + "\n"], { type: "text/csv" }));
  const a = el("a", { href: url, download: "kind-shares-compared.csv" });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
