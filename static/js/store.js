// The page's one store: every key is declared up front (with its initial value); modules read
// `store.state` and write with `store.set({key: value})`, which tells the subscribers of the
// keys that changed. The arm, mode, motion, threshold and speeds are kept in sessionStorage
// (per tab) so a reload restores them; the URL carries the library arm's name (?arm=stanford)
// so a link opens the same arm.

import { fitMotion } from "./motion.js";
import { DEFAULT_WORKSPACE } from "./workspace.js";

const KEY = "termscope.state.v1";
const UNDO_LIMIT = 100;
const SAVE_MS = 250; // sessionStorage and the URL follow the store this long after a change

// A placeholder until the first arm arrives: every arm change fits the motion to the arm's own
// poses (motion.js fitMotion), in the same set() as the arm, so no subscriber sees a mismatch.
export const DEFAULT_MOTION = {
  type: "quintic", from: "home", to: "reach", duration: 2.0, samples: 300, speed: 1.0,
};

// A store over `initial`'s keys. Subscribers run synchronously after each set(); a set() made
// by a subscriber is dispatched once the current round has run, so every subscriber sees the
// changes in order and none re-enters another.
export function createStore(initial) {
  const values = { ...initial };
  const listeners = new Set();
  let pending = null; // keys changed while subscribers run
  const state = new Proxy(values, {
    set(_, key) {
      throw new TypeError(`store.state.${String(key)} is read-only: use store.set({${String(key)}: …})`);
    },
    deleteProperty(_, key) {
      throw new TypeError(`store.state.${String(key)} cannot be deleted`);
    },
  });

  function set(patch) {
    const changed = [];
    for (const [key, value] of Object.entries(patch)) {
      if (!Object.hasOwn(values, key)) throw new Error(`store: undeclared key "${key}"`);
      if (Object.is(values[key], value)) continue;
      values[key] = value;
      changed.push(key);
    }
    if (changed.length) dispatch(changed);
    return changed.length > 0;
  }

  function dispatch(keys) {
    if (pending) {
      for (const key of keys) pending.add(key);
      return;
    }
    pending = new Set(keys);
    try {
      while (pending.size) {
        const round = pending;
        pending = new Set();
        for (const listener of [...listeners]) {
          if (listener.keys && !listener.keys.some((k) => round.has(k))) continue;
          try {
            listener.fn(state, round);
          } catch (error) {
            // one broken subscriber must not silence the others; the error is still reported
            queueMicrotask(() => { throw error; });
          }
        }
      }
    } finally {
      pending = null;
    }
  }

  // fn(state, changedKeys) when any of `keys` changes (every change when keys is null);
  // returns the unsubscribe function.
  function subscribe(keys, fn) {
    const list = keys === null ? null : [].concat(keys);
    for (const key of list || []) if (!Object.hasOwn(values, key)) throw new Error(`store: undeclared key "${key}"`);
    const listener = { keys: list, fn };
    listeners.add(listener);
    return () => listeners.delete(listener);
  }

  return { state, set, subscribe, keys: () => Object.keys(values) };
}

// ------------------------------------------------------------------ the termscope page

const PERSISTED = ["armName", "arm", "modified", "mode", "motion", "threshold", "speeds", "undo", "lock"];
// the analysis's samples: along the motion or over the workspace box, and that box
PERSISTED.push("sampling", "workspace");

export function initialState() {
  return {
    // kept in sessionStorage
    armName: null,       // library name the arm came from (null once imported)
    arm: null,           // the arm object (radians)
    modified: false,     // edited since loaded from the library
    mode: "symbolic",    // parameter mode: an id of vocabulary.modes
    motion: { ...DEFAULT_MOTION },
    sampling: "motion",  // significance along the motion, or over the workspace box ("workspace")
    workspace: { ...DEFAULT_WORKSPACE }, // the box (workspace.js): N, seed, per-joint bounds in SI
    threshold: 0.01,     // significance threshold ε
    speeds: "0.25, 0.5, 1, 2, 4",
    undo: [],            // earlier {arm, armName, modified}
    lock: null,          // joints held fixed (controllers/paper.js): {base, baseName, joints, arm} while the arm on screen is base locked
    // this page only
    vocabulary: null,    // GET /api/vocabulary: modes, term_kinds, zero_classes, overlay
    arms: [],            // the library (GET /api/arms)
    tab: "zeros",        // the tab shown
    status: { text: "", progress: null },
    checked: null,       // {arm, mode} once that arm passed validation (null: not yet, or invalid)
    armProblem: "",      // why the arm on screen cannot be used (the server refused it), "" otherwise
    zeros: null,         // {name: {zero, class, reason}} for the checked arm
    base: null,          // {arm, answer}: POST /api/regressor of the checked arm (controllers/identification.js)
    identified: null,    // {arm, body, answer}: the simulated identification shown (POST /api/identify/simulate)
    model: null,         // the finished derivation's result (describe_model)
    done: null,          // "arm name|mode|n" once a derivation is shown (for the tests)
    analysed: false,     // significance was asked for: re-run it for a new arm or motion
    significance: null,  // {arm, motion, threshold, report, sampling, workspace} the report shown (motion null over the box)
    pinned: null,        // the result pinned for comparison (controllers/compare.js): a frozen snapshot, or null
    sweep: null,         // shares against speed (POST /api/significance/speeds)
    control: null,       // the Control tab's sweep of ε (controllers/control.js): {arm, motion, options, result, chosen}
    selected: null,      // the function shown in the Equations tab
    view: null,          // the 3D view (View3D) once started
    time: 0,             // the playback time the 3D view shows
    paperStep: 1,        // the step of the Paper tab's walk shown (1–7)
    paperFocus: false,   // the Paper tab highlights the paper's §4 zeros on the zero map
    presenting: false,   // the Paper walk in presentation mode (present.js): one step a screen
    workedFunction: null, // the function the Paper tab's step 7 works out term by term (null: D12)
  };
}

export function createPageStore() {
  const store = createStore(initialState());
  const { state, set } = store;

  function save() {
    const saved = Object.fromEntries(PERSISTED.map((k) => [k, state[k]]));
    saved.undo = state.undo.slice(-20);
    try {
      sessionStorage.setItem(KEY, JSON.stringify(saved));
    } catch {
      /* storage full: keep going */
    }
    const url = new URL(window.location.href);
    if (state.armName && !state.modified) url.searchParams.set("arm", state.armName);
    else url.searchParams.delete("arm");
    history.replaceState(null, "", url);
  }

  function restore() {
    try {
      const saved = JSON.parse(sessionStorage.getItem(KEY) || "null");
      if (saved && saved.arm) {
        const restored = Object.fromEntries(PERSISTED.filter((k) => k in saved).map((k) => [k, saved[k]]));
        set({ ...restored, motion: fitMotion(saved.arm, restored.motion ?? state.motion) });
      }
    } catch {
      /* a corrupt entry: start afresh */
    }
  }

  // Replace the arm with an edited copy; the previous one goes on the undo stack.
  function setArm(arm, { name = state.armName, fromLibrary = false, record = true } = {}) {
    let undo = state.undo;
    if (record && state.arm) {
      undo = [...undo, { arm: state.arm, armName: state.armName, modified: state.modified }].slice(-UNDO_LIMIT);
    }
    set({ arm, armName: name, modified: !fromLibrary, undo, motion: fitMotion(arm, state.motion) });
  }

  function undo() {
    const previous = state.undo.at(-1);
    if (!previous) return false;
    set({ ...previous, undo: state.undo.slice(0, -1), motion: fitMotion(previous.arm, state.motion) });
    return true;
  }

  // saved once the changes of a moment are in (a slider dragged is saved once, not per step,
  // and off the step's path), and at once when the page is left
  let saveTimer = null;
  const saveNow = () => {
    if (saveTimer === null) return;
    clearTimeout(saveTimer);
    saveTimer = null;
    save();
  };
  store.subscribe(PERSISTED, () => { if (saveTimer === null) saveTimer = setTimeout(saveNow, SAVE_MS); });
  window.addEventListener("pagehide", saveNow);
  document.addEventListener("visibilitychange", () => { if (document.visibilityState === "hidden") saveNow(); });
  return { ...store, restore, setArm, undo };
}
