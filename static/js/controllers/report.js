// "save report" in the header: the arm, motion, threshold and the results shown, stored by
// POST /api/reports; the answer's permalink appears beside the button. The owner token
// (needed to delete the report or list one's reports) is kept in localStorage.

import { post } from "../api.js";
import { motionSpec } from "../analysis.js";
import { shortestFloat32 } from "../format.js";
import { $ } from "../util.js";
import { say } from "./status.js";

export const tab = null;

let store = null;

export function mount(s) {
  store = s;
  $("#save-report").addEventListener("click", save);
}

export function refresh() {}

async function save() {
  const { arm, motion, threshold, significance, zeros, model, sweep } = store.state;
  if (!arm) return;
  const report = significance ? listed({ ...significance.report, q: undefined }) : null;
  const overBox = significance?.sampling === "workspace";
  const results = { significance: report, zeros, ops: model?.F_ops || null, speeds: sweep, control: controlResult() };
  try {
    const token = ownerToken();
    const saved = await post("/api/reports", {
      title: `${arm.name}${!report ? "" : overBox ? ` over the workspace box (${significance.spec.samples} samples)` : ` along a ${motion.type} motion`}`,
      // a result over the box was computed along no motion: none is sent with it
      arm, mode: store.state.mode, motion: overBox ? null : motionSpec(motion), thresholds: { significance: threshold }, results,
    }, { headers: token ? { "X-Owner-Token": token } : {} });
    keepOwnerToken(saved.owner_token);
    const link = $("#permalink");
    link.href = saved.url;
    link.textContent = `report ${saved.id}`;
    link.hidden = false;
    say(store, "report saved");
  } catch (error) {
    say(store, `save failed: ${error.message}`);
  }
}

// The Control tab's sweep, if it is for the arm and motion on screen: its rows and the chosen
// model's tracking error (app/reports/control.py reads them), not every run's series.
function controlResult() {
  const { control, arm, motion } = store.state;
  if (!control || control.arm !== arm || control.motion !== motion) return null;
  const { result, chosen, options } = control;
  return { rows: result.rows, chosen, t: result.t, error: result.runs[chosen].error,
    controller: { law: options.controller, omega: options.omega, zeta: options.zeta }, keep_inertia: options.keep_inertia };
}

// The report's force series with the list form's numbers (format.js shortestFloat32): the
// page holds a packed series' float32 values exactly, whose JSON would be about twice as long
// (the report is sent whole, within the server's body limit).
function listed(report) {
  const numbers = (series) => (Array.isArray(series) ? series.map(shortestFloat32) : series);
  const byKind = (kinds) => (kinds ? Object.fromEntries(Object.entries(kinds).map(([k, v]) => [k, numbers(v)])) : kinds);
  return {
    ...report,
    forces: report.forces?.map((force) => ({ ...force, F: numbers(force.F), by_kind: byKind(force.by_kind) })),
    simplified: report.simplified && { ...report.simplified, F: report.simplified.F?.map(numbers) },
  };
}

const OWNER_TOKEN = "termscope.ownerToken";

// This browser's owner token: sent with each save so that its reports share one owner
// (GET /api/reports with it lists them, DELETE needs it); the server keeps only its hash.
export function ownerToken() {
  try {
    return localStorage.getItem(OWNER_TOKEN);
  } catch {
    return null; // storage disabled: each save gets a token of its own
  }
}

function keepOwnerToken(token) {
  if (!token) return;
  try {
    localStorage.setItem(OWNER_TOKEN, token);
  } catch {
    // storage full or disabled: the report is saved, only deleting it needs the token
  }
}
