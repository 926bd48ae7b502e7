// Presentation mode of the Paper tab's walk: one step a screen for a lecture room. The page's
// header, editor and tabs go; the step on screen and the 3D view fill 1920 × 1080, text at
// ≥ 24 px (static/css/present.css), and the 3D view's labels grow (the view session's
// `presenting`, app/view/scene.py). A button named "present" and the key P enter it; → / ←
// (and Page Down / Page Up) page the steps; Esc, P or the "leave" button leave it.
// State: store.presenting; the page's classes follow it (body.presenting).

import { $, el } from "./util.js";

const TYPING = new Set(["INPUT", "SELECT", "TEXTAREA"]);

// `go(by)`: the walk's own paging (controllers/paper.js), so both modes page the same steps.
export function mountPresentation(store, { go }) {
  const nav = $("#paper .paper-nav");
  const button = el("button", { id: "paper-present", "aria-pressed": "false", "aria-keyshortcuts": "P",
    title: "present the walk to a room: one step a screen (key P; → ← page the steps, Esc leaves)",
    onclick: () => toggle(store) }, "present");
  const leave = el("button", { id: "paper-leave", class: "present-only", onclick: () => store.set({ presenting: false }) }, "leave (Esc)");
  nav.append(button, leave);
  document.addEventListener("keydown", (event) => onKey(event, store, go));
  store.subscribe(["presenting"], () => apply(store));
  store.subscribe(["paperStep"], () => { if (store.state.presenting) focusStep(store); });
}

function toggle(store) {
  const on = !store.state.presenting;
  store.set(on ? { presenting: true, tab: "paper" } : { presenting: false });
}

function onKey(event, store, go) {
  if (event.ctrlKey || event.metaKey || event.altKey || event.defaultPrevented) return;
  const target = event.target;
  if (TYPING.has(target?.tagName) || target?.isContentEditable) return;
  const { presenting } = store.state;
  if (event.key === "p" || event.key === "P") {
    event.preventDefault();
    toggle(store);
  } else if (presenting && (event.key === "ArrowRight" || event.key === "PageDown")) {
    event.preventDefault();
    go(1);
  } else if (presenting && (event.key === "ArrowLeft" || event.key === "PageUp")) {
    event.preventDefault();
    go(-1);
  } else if (presenting && event.key === "Escape") {
    event.preventDefault();
    store.set({ presenting: false });
  }
}

function apply(store) {
  const on = Boolean(store.state.presenting);
  document.body.classList.toggle("presenting", on);
  $("#paper-present")?.setAttribute("aria-pressed", String(on));
  store.state.view?.present(on);
  if (on) {
    scrollTo(0, 0);
    focusStep(store);
  } else {
    $("#paper-present")?.focus({ preventScroll: true });
  }
}

// The step's heading takes the focus (a screen reader follows the page), the step its top.
function focusStep(store) {
  const step = $(`#paper-step-${store.state.paperStep || 1}`);
  const title = step?.querySelector("h3");
  if (!title) return;
  title.tabIndex = -1;
  title.focus({ preventScroll: true });
  step.scrollTop = 0;
}
