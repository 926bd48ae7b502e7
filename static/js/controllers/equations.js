// The Equations tab: the selected function exact (POST /api/expressions) and simplified along
// the motion (POST /api/simplify). Another function, arm, mode, motion or accuracy aborts the
// request in flight; the equation is fetched again once the derivation is in.

import { Latest, isAbort } from "../api.js";
import { motionSpec } from "../analysis.js";
import { fetchExact, fetchSimplified, renderEquation } from "../equations.js";
import { $, clear, el, markStale, staleReason } from "../util.js";
import { entry } from "../vocabulary.js";
import { distinctNames } from "../zeromap.js";

export const tab = "equations";

let store = null;
const request = new Latest();
let shownFor = null; // {arm, mode, motion} of the equation on screen (null: none or a hint)

export function mount(s) {
  store = s;
  $("#function-select").addEventListener("change", (e) => store.set({ selected: e.target.value }));
  $("#accuracy").addEventListener("change", show);
  wireTooltip();
  store.subscribe(["arm", "zeros"], fillFunctions);
  store.subscribe(["arm", "mode"], () => request.abort()); // shown again when its derivation is in
  store.subscribe(["arm", "mode", "motion"], mark);
  store.subscribe(["selected", "motion"], show);
  store.subscribe(["model"], () => { if (store.state.model) show(); });
  fillFunctions();
  show();
}

export function refresh() {
  fillFunctions();
}

// A symbol's meaning on hover (or focus of the key's row): a tooltip by the pointer, and its row
// of the key highlighted. (MathML elements' own titles are not shown by every browser.)
function wireTooltip() {
  const root = $("#equation");
  const tip = el("div", { id: "symbol-tip", class: "tip", role: "tooltip", hidden: true });
  document.body.append(tip);
  root.addEventListener("mouseover", (e) => {
    const node = e.target.closest?.("[data-symbol]");
    for (const row of root.querySelectorAll("#symbol-key tr.hover")) row.classList.remove("hover");
    if (!node || node.tagName === "TR") {
      tip.hidden = true;
      return;
    }
    tip.textContent = node.getAttribute("title") || node.dataset.symbol;
    const box = node.getBoundingClientRect();
    tip.style.left = `${box.left + window.scrollX}px`;
    tip.style.top = `${box.bottom + window.scrollY + 4}px`;
    tip.hidden = false;
    root.querySelector(`#symbol-key tr[data-symbol="${CSS.escape(node.dataset.symbol)}"]`)?.classList.add("hover");
  });
  root.addEventListener("mouseleave", () => { tip.hidden = true; });
}

function mark() {
  markStale($("#equation"), staleReason(shownFor, store.state));
}

function fillFunctions() {
  const { arm, zeros, selected } = store.state;
  const select = $("#function-select");
  clear(select);
  const names = arm ? distinctNames(arm.joints.length) : [];
  // none picked: the list says so (showing D11 picked, it offered no change to pick D11 by)
  select.append(el("option", { value: "", disabled: true }, "pick one…"));
  for (const fn of names) select.append(el("option", { value: fn }, zeros?.[fn]?.zero ? `${fn} (0)` : fn));
  if (selected && !names.includes(selected)) store.set({ selected: null }); // not a function of this arm
  select.value = store.state.selected || "";
}

async function show() {
  const { selected: fn, arm, mode, motion, vocabulary, model, checked } = store.state;
  const root = $("#equation");
  const classLabel = (id) => entry(vocabulary, "zero_classes", id).label;
  // the key's meanings need the arm, its values the model (when it is this arm's)
  const context = { arm, mode, parameters: model && checked?.arm === arm ? model.parameters : null };
  const draw = (exact, simple, error) => renderEquation(root, fn, exact, simple, error, classLabel, context);
  if (!fn || !arm) {
    $("#function-select").value = "";
    request.abort();
    draw(null, null);
    shownFor = null;
    mark();
    return;
  }
  $("#function-select").value = fn;
  const signal = request.start();
  draw(null, null);
  shownFor = { arm, mode, motion };
  mark();
  let exact = null;
  try {
    exact = await fetchExact(arm, mode, fn, { signal });
    if (signal.aborted) return;
    if (exact?.zero) {
      draw(exact, null, "identically zero: nothing to simplify");
      return;
    }
    draw(exact, null);
    const accuracy = Number($("#accuracy").value) || 0.95;
    const simple = await fetchSimplified(arm, motionSpec(motion), fn, accuracy, { signal });
    if (signal.aborted) return;
    draw(exact, simple);
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    draw(exact, null, exact ? `simplified: ${error.message}` : error.message);
  } finally {
    request.finish(signal);
  }
}
