// Page state: the arm being edited (with undo), the parameter mode, the motion and the
// threshold. Kept in sessionStorage (per tab) so a reload restores it; the URL carries the
// library arm's name (?arm=stanford) so a link opens the same arm.

const KEY = "termscope.state.v1";
const UNDO_LIMIT = 100;

export const DEFAULT_MOTION = {
  type: "quintic", from: "home", to: "reach", duration: 2.0, samples: 300, speed: 1.0,
};

const listeners = new Set();

export const state = {
  armName: null,     // library name the arm came from (null once imported)
  arm: null,         // the arm object (radians)
  modified: false,   // edited since loaded from the library
  mode: "symbolic",
  motion: { ...DEFAULT_MOTION },
  threshold: 0.01,
  speeds: "0.25, 0.5, 1, 2, 4",
  undo: [],
};

export function restore() {
  try {
    const saved = JSON.parse(sessionStorage.getItem(KEY) || "null");
    if (saved && saved.arm) Object.assign(state, saved);
  } catch {
    /* a corrupt entry: start afresh */
  }
  return state;
}

export function save() {
  const { undo, ...rest } = state;
  try {
    sessionStorage.setItem(KEY, JSON.stringify({ ...rest, undo: undo.slice(-20) }));
  } catch {
    /* storage full: keep going */
  }
  const url = new URL(window.location.href);
  if (state.armName && !state.modified) url.searchParams.set("arm", state.armName);
  else url.searchParams.delete("arm");
  history.replaceState(null, "", url);
}

export function onChange(fn) {
  listeners.add(fn);
}

function emit(what) {
  save();
  for (const fn of listeners) fn(what);
}

// Replace the arm with an edited copy; the previous one goes on the undo stack.
export function setArm(arm, { name = state.armName, fromLibrary = false, record = true } = {}) {
  if (record && state.arm) {
    state.undo.push({ arm: state.arm, armName: state.armName, modified: state.modified });
    if (state.undo.length > UNDO_LIMIT) state.undo.shift();
  }
  state.arm = arm;
  state.armName = name;
  state.modified = !fromLibrary;
  emit("arm");
}

export function undo() {
  const previous = state.undo.pop();
  if (!previous) return false;
  state.arm = previous.arm;
  state.armName = previous.armName;
  state.modified = previous.modified;
  emit("arm");
  return true;
}

export function set(key, value) {
  state[key] = value;
  emit(key);
}

export function clone(value) {
  return JSON.parse(JSON.stringify(value));
}
