// The Control tab's requests: the sweep of ε (POST /api/simulate/sweep, a job of the server's
// pool) followed by its progress events until it ends, then its result (GET
// /api/simulate/jobs/{id}). Shared by the Control tab and the Paper tab's step 6, which ask
// the same question of the arm and motion on screen.

import { ApiError, followJob, post } from "./api.js";

// The laws and the default gains (app/analysis/simulate.py OMEGA, ZETA; docs/simulation.md).
export const LAWS = [
  { id: "computed-torque", label: "computed torque: τ = F̂(q, q̇, q̈_d + K_d ė + K_p e)" },
  { id: "pd-gravity", label: "PD + gravity: τ = K_p' e + K_d' ė + F̂(q, 0, 0)" },
  { id: "pd", label: "PD: τ = K_p' e + K_d' ė" },
];
export const DEFAULTS = { controller: "computed-torque", omega: 20, zeta: 1, keep_inertia: null };
// The Control tab's inertia menu starts at M̂'s diagonal kept whole (the API's and the Paper
// tab's sweep keep none): as simplified, a joint the default motion holds still has its q̈ terms
// dropped at every ε, so computed torque gives it no feedback and the curve says nothing about
// ε (the iiwa 7's zero → ready: 4 joints unfed, 0.7–16 rad of error from ε = 0.0005 on; with
// the diagonal kept 9e-5 … 0.025 rad). "as simplified" stays in the menu (docs/simulation.md).
export const TAB_KEEP_INERTIA = "diagonal";
// docs/paper-reproduction.md's sweep (the server's default)
export const THRESHOLDS = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2];

// The request body of a sweep: the arm, the motion spec and the options (defaults filled).
export function sweepBody(arm, motion, options = {}) {
  const o = { ...DEFAULTS, ...options };
  const body = { arm, motion, controller: o.controller, omega: o.omega, zeta: o.zeta, thresholds: o.thresholds || THRESHOLDS };
  if (o.keep_inertia) body.keep_inertia = o.keep_inertia;
  return body;
}

// Start a sweep, follow its events (onProgress({status, progress, stage})) and resolve with
// its result. Aborting `signal` stops following (the server's job ends, unfollowed, by its
// reaper or when done).
export async function runSweep(body, onProgress, { signal } = {}) {
  const job = await post("/api/simulate/sweep", body, { signal });
  const path = `/api/simulate/jobs/${encodeURIComponent(job.id)}`;
  const final = await followJob(path, onProgress, { signal });
  if (final.status !== "done") throw new ApiError(final.status === "failed" ? 422 : 500, final.error || `simulation ${final.status}`);
  return final.result;
}

// The model the trade-off shows by default: the 1 % model (ε = 0.01, the criterion of the
// paper's peers), else the one of ε nearest it; the exact model when there is none.
export function defaultChoice(rows) {
  let best = 0;
  rows.forEach((r, i) => {
    if (r.threshold === null) return;
    const distance = Math.abs(Math.log(Math.max(r.threshold, 1e-9) / 0.01));
    if (best === 0 || distance < Math.abs(Math.log(Math.max(rows[best].threshold, 1e-9) / 0.01))) best = i;
  });
  return best;
}

// What the trade-off says: the exact model's row, the cheapest simplified model within 1 mrad
// (or mm), the smallest ε at which a joint has no feedback at the start (its inertia dropped),
// and the smallest ε at which the arm is lost (error over 0.1 rad, or diverged).
export function tradeoffWords(rows) {
  const exact = rows.find((r) => r.threshold === null);
  const simplified = rows.filter((r) => r.threshold !== null).sort((a, b) => a.threshold - b.threshold);
  const good = simplified.filter((r) => typeof r.max === "number" && r.max <= 1e-3);
  const cheapest = [...good].sort((a, b) => (a.mul + a.add) - (b.mul + b.add))[0];
  const unfed = simplified.find((r) => r.no_feedback);
  const lost = simplified.find((r) => typeof r.max !== "number" || r.max > 0.1);
  return { exact, cheapest, unfed, lost };
}
