// The 3D view beside the tabs: the checked arm at its home pose, or moving along the motion
// once it has been analysed; its playback time goes to state.time (the plots' cursor).
// viser's client is loaded into the frame once the first zero map is drawn (or after
// CONNECT_LATEST_MS): it shares the page's main thread, and the zero map comes first.

import { $, el } from "../util.js";
import { float32Digits } from "../format.js";
import { View3D, legend } from "../view3d.js";

export const tab = null;

let store = null;
let view = null;
let shown = null; // {arm, motion} sent to the view last: a new ε or mode sends nothing
const CONNECT_LATEST_MS = 4000;

export async function mount(s) {
  store = s;
  store.subscribe(["checked", "significance", "control", "tab"], refresh);
  store.subscribe(["vocabulary", "checked", "significance"], drawLegend);
  try {
    view = new View3D($("#view3d"), { onTime: (t) => store.set({ time: t }) });
    await view.start({ connect: false });
    const connect = () => view?.connect();
    store.subscribe(["zeros", "model"], () => { if (store.state.zeros || store.state.model) connect(); });
    setTimeout(connect, CONNECT_LATEST_MS);
    store.set({ view });
    drawLegend();
    refresh();
  } catch (error) {
    // 404: this server runs without the view (TERMSCOPE_VIEW=0, no view process behind it)
    const text = error.status === 404 ? "No 3D view on this server." : `3D view unavailable: ${error.message}`;
    $("#view3d").append(el("p", { class: "error", id: "view-unavailable" }, text));
    view = null;
  }
}

export function refresh() {
  const { checked, significance: s } = store.state;
  if (!view || !checked) return;
  const arm = checked.arm;
  const simulated = simulatedRun(arm);
  const motion = simulated || (s && s.arm === arm ? s.motion : null);
  if (shown && shown.arm === arm && shown.motion === motion) return;
  const wanted = { arm, motion };
  shown = wanted;
  if (simulated) {
    view.show(arm, { t: simulated.t, q: simulated.q, ghost: simulated.ghost });
    return;
  }
  if (!motion) {
    view.show(arm, { pose: arm.poses?.home ? "home" : undefined });
    return;
  }
  // A new motion rebuilds the view's scene: the server's work and the frame's redraw come
  // after the plots of the analysis are painted, not in the frames that paint them.
  const report = s.report;
  requestAnimationFrame(() => setTimeout(() => {
    if (shown === wanted) view.show(arm, { t: report.t, q: report.q, forces: viewForces(report.forces) });
  }, 0));
}

// On the Control tab, the chosen model's simulated arm (its states at the sweep's instants) with
// the desired motion at the same instants as its ghost, when the sweep shown is for this arm and
// motion and the run did not diverge; else null (the other tabs show the analysed motion alone).
function simulatedRun(arm) {
  const { tab, control, motion } = store.state;
  if (tab !== "control" || !control || control.arm !== arm || control.motion !== motion) return null;
  const run = control.result.runs[control.chosen];
  if (!run || run.q.some((row) => row.some((v) => v === null))) return null;
  if (!played.has(run)) played.set(run, { t: control.result.t, q: run.q, ghost: control.result.q_desired }); // one per run: sent once
  return played.get(run);
}
const played = new WeakMap();

// What the 3D view reads of the forces (app/web/schemas.py ViewForce: the joint and its kinds'
// series), each float32 in 9 digits (format.js float32Digits): the view is sent no more than
// it draws, and no float32 as its longer exact value.
function viewForces(forces) {
  return forces?.map((force) => ({
    joint: force.joint,
    by_kind: Object.fromEntries(Object.entries(force.by_kind || {}).map(([kind, series]) => [kind, series.map(float32Digits)])),
  }));
}

function drawLegend() {
  const box = $("#view-legend-box");
  box.replaceChildren();
  if (view) legend(box, store.state.vocabulary?.term_kinds || [], absentKinds());
}

// The kinds the shown arm has no term of: the analysis's (absent_kinds) once there is one for
// this arm, else the drive's kinds its file gives no rotor or friction for.
export function absentKinds() {
  const { checked, significance: s } = store.state;
  const arm = checked?.arm;
  if (!arm) return [];
  if (s && s.arm === arm && s.report?.absent_kinds) return s.report.absent_kinds;
  const joints = arm.joints || [];
  const has = (test) => joints.some((joint) => test(joint));
  return [
    ["actuator_inertia", (j) => j.rotor && j.rotor.inertia > 0 && (j.rotor.gear_ratio ?? 1) !== 0],
    ["viscous_friction", (j) => j.friction?.viscous > 0],
    ["coulomb_friction", (j) => j.friction?.coulomb > 0],
  ].filter(([, test]) => !has(test)).map(([kind]) => kind);
}
