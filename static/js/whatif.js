// What if…? One row of buttons under a Paper step's result: each applies a change to the arm or
// the motion on screen (through the store, so every view follows it, undoable), the step
// recomputes on it, and "back" puts the arm or motion from before on screen again.
//   step 2: the symmetry declared or not (the wrist zeros that rest on it: D455, D644, …)
//   step 3: the 5.4 mm wrist offset of the source arm (§4: 42 → 53 mult; docs/paper-reproduction.md)
//   step 5: the motion on screen at speed ×0.1 / ×1 / ×3 (the Motion & significance tab analyses it)

import { el, fmt } from "./util.js";

export const WRIST_OFFSET_COM = [0, 0.0092, -0.0054]; // link 4's centre of mass in the source (m)
export const SPEEDS = [0.1, 1, 3];

const hasSymmetry = (arm) => (arm?.joints || []).some((j) => (j.symmetry || []).length);

export function withoutSymmetry(arm) {
  return { ...arm, joints: arm.joints.map((j) => { const { symmetry, ...rest } = j; return rest; }) };
}

// link 4 with the source's offset centre of mass, its symmetry without com_on_z (no longer true)
export function withWristOffset(arm) {
  return { ...arm, joints: arm.joints.map((j, i) => (i !== 3 ? j : {
    ...j, com: [...WRIST_OFFSET_COM], ...(j.symmetry ? { symmetry: j.symmetry.filter((s) => s !== "com_on_z") } : {}) })) };
}

const stanfordShaped = (arm) => (arm?.joints || []).map((j) => j.type).join("") === "RRPRRR";

let active = null; // {step, what, before: {arm, armName, modified} | {motion}} of the change on screen

// The state a "back" restores, and whether the change is still the one on screen.
function apply(store, step, what, change) {
  const { arm, armName, modified, motion } = store.state;
  if (change.arm) {
    const before = active?.before?.arm ? active.before : { arm, armName, modified };
    store.set({ significance: null, sweep: null });
    store.setArm(change.arm, { name: null });
    active = { step, what, before, after: store.state.arm };
  } else if (change.motion) {
    const before = active?.before?.motion ? active.before : { motion };
    store.set({ motion: change.motion });
    active = { step, what, before, after: change.motion };
  }
}

function back(store) {
  if (!active) return;
  const { before } = active;
  active = null;
  if (before.arm) {
    store.set({ significance: null, sweep: null });
    store.setArm(before.arm, { name: before.armName, fromLibrary: Boolean(before.armName) && !before.modified });
  } else if (before.motion) {
    store.set({ motion: before.motion });
  }
}

// the change is on screen while its arm (motion) is; another edit ends it
function current(store) {
  if (!active) return null;
  if (active.before.arm && store.state.arm !== active.after) active = null;
  else if (active.before.motion && store.state.motion !== active.after) active = null;
  return active;
}

const button = (id, text, title, onclick, pressed) => el("button", { class: "small whatif", id, title, onclick,
  ...(pressed === undefined ? {} : { "aria-pressed": String(pressed) }) }, text);

// The row for `step` (null: no what-if for it). onRun(): show the result (step 5: analyse).
export function whatIfBar(step, store, { onRun } = {}) {
  const on = current(store);
  const { arm, motion } = store.state;
  const row = (...children) => el("div", { class: "row wrap whatif-bar", id: `whatif-${step}`, "data-step": String(step) },
    el("span", { class: "whatif-title" }, "What if…"), ...children,
    on?.step === step ? el("span", { class: "whatif-state", role: "status" }, `on screen: ${on.what}. `) : "",
    on?.step === step ? button(`whatif-back-${step}`, "← back", "put the arm and motion from before on screen again", () => back(store)) : "");
  if (!arm) return null;
  if (step === 2) {
    const declared = hasSymmetry(arm);
    if (!declared && !(on?.step === 2)) {
      return row(el("span", { class: "hint" }, "no symmetry is declared on this arm: every zero rests on its geometry or its values."));
    }
    return row(button("whatif-symmetry", declared ? "…the symmetry were not declared?" : "…declared again?",
      "the arm on screen with every link's declared symmetry removed: the zeros that rest on it come back nonzero",
      () => (declared ? apply(store, 2, "the arm without its declared symmetries", { arm: withoutSymmetry(arm) }) : back(store)), !declared));
  }
  if (step === 3) {
    if (!stanfordShaped(on?.step === 3 ? on.before.arm : arm)) {
      return row(el("span", { class: "hint" }, "the 5.4 mm wrist offset is the Stanford-Scheinman arm's (RRPRRR)."));
    }
    const offset = on?.step === 3;
    return row(button("whatif-wrist-offset", offset ? "…on the boom axis again?" : "…link 4's centre of mass kept 5.4 mm off the boom axis?",
      "the source's link 4 centre of mass (0, 9.2, −5.4) mm, its com_on_z symmetry dropped: 53 mult instead of 42 (docs/paper-reproduction.md)",
      () => (offset ? back(store) : apply(store, 3, "link 4's centre of mass at (0, 9.2, −5.4) mm", { arm: withWristOffset(arm) })), offset));
  }
  if (step === 5) {
    if (!motion || motion.type === "samples") return row(el("span", { class: "hint" }, "the motion on screen is given by samples: it has no speed factor."));
    const speed = motion.speed ?? 1;
    return row(el("span", {}, "the motion on screen at speed"),
      ...SPEEDS.map((s) => button(`whatif-speed-${String(s).replace(".", "_")}`, `×${s}`,
        `the motion on screen at speed ×${s} (${fmt(motion.duration / s)} s), analysed on the Motion & significance tab`,
        () => { if (s !== speed) apply(store, 5, `the motion at speed ×${s}`, { motion: { ...motion, speed: s } }); onRun?.(); }, s === speed)));
  }
  return null;
}
