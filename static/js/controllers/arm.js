// The arm: the header's library list, parameter mode, undo, import and export, and the arm
// editor with its validation. Writes arm (through store.setArm / store.undo), mode and
// checked = {arm, mode} once the server accepts the arm: the other controllers start from it.

import { ApiError, Latest, get, isAbort, post } from "../api.js";
import { blankArm, normaliseArm, renderEditor, showErrors } from "../editor.js";
import { $, debounce, downloadText, el, message } from "../util.js";
import yaml from "../../vendor/js-yaml.js";
import { armClock } from "../stopwatch.js";
import { say } from "./status.js";

export const tab = null; // the header and the editor panel, beside the tabs

let store = null;
const loading = new Latest();  // GET /api/arms/{name}: a newer pick supersedes it
const checking = new Latest(); // POST /api/arms/validate: a newer arm supersedes it
let accepted = null;           // the last arm the server accepted (a mode switch or undo needs no new check)

export async function mount(s) {
  store = s;
  wire();
  store.subscribe(["vocabulary"], fillModes);
  store.subscribe(["arm", "armName", "modified", "undo", "mode"], refresh);
  store.subscribe(["arm", "mode"], () => {
    checking.abort();
    store.set({ checked: null });
    validate();
  });
  fillModes();
  refresh();
  await start();
}

export function refresh() {
  const { arm, armName, modified, undo, mode } = store.state;
  renderEditor($("#editor"), arm, (edited) => store.setArm(edited), { onNew: () => setNewArm(blankArm(), { name: null }) });
  $("#arm-badge").textContent = arm ? `${arm.joints.map((j) => j.type).join("")}${modified ? " · edited" : ""}` : "";
  $("header.top h1").dataset.arm = arm ? `${arm.name} (${arm.joints.map((j) => j.type).join("")})${modified ? ", edited" : ""}` : ""; // a printout's title (print.css)
  $("#arm-select").value = modified || !armName ? "" : armName;
  $("#mode-select").value = mode;
  $("#undo").disabled = undo.length === 0;
  $("#undo").title = undo.length ? `undo the last edit (Ctrl+Z); ${undo.length} to undo` : "nothing to undo yet";
}

function fillModes() {
  const select = $("#mode-select");
  const modes = store.state.vocabulary?.modes || [];
  select.replaceChildren(...modes.map((m) => el("option", { value: m.id }, m.label)));
  if (!modes.some((m) => m.id === store.state.mode)) select.append(el("option", { value: store.state.mode }, store.state.mode));
  select.value = store.state.mode;
}

// The library list, then the arm: the one named in the URL, the restored one, or the PUMA 560.
async function start() {
  const { state } = store;
  let arms = [];
  try {
    arms = await get("/api/arms");
  } catch (error) {
    say(store, `cannot list arms: ${error.message}`);
  }
  store.set({ arms });
  $("#arm-select").replaceChildren(el("option", { value: "" }, "(edited)"),
    ...arms.map((a) => el("option", { value: a.name }, armLabel(a.title || a.name, a.joint_types))));
  const wanted = new URL(location.href).searchParams.get("arm");
  if (!state.arm || (wanted && wanted !== state.armName)) {
    const name = wanted || (arms.find((a) => a.name === "puma560") || arms[0])?.name;
    if (name) await loadLibraryArm(name, { record: Boolean(state.arm) });
  } else {
    refresh();
    validate(); // the restored arm: its results are this page's to compute
  }
}

// A library arm's label in the picker: its title and joint types once ("SCARA (RRPR)", not
// "SCARA (R R P R) (RRPR)": a title that ends in its joint types loses them there).
export function armLabel(title, types) {
  const letters = (text) => text.replace(/[\s,]/g, "").toUpperCase();
  const bare = String(title).replace(/\s*\(([^()]*)\)\s*$/, (whole, inside) => (letters(inside) === letters(types) ? "" : whole));
  return `${bare} (${types})`;
}

async function loadLibraryArm(name, { record = true } = {}) {
  armClock.begin(`loading ${name}`, { handoff: true }); // the wait starts at the click
  const signal = loading.start();
  try {
    const arm = await get(`/api/arms/${encodeURIComponent(name)}`, { signal });
    if (signal.aborted) return;
    setNewArm(normaliseArm(arm), { name, fromLibrary: true, record });
  } catch (error) {
    if (!isAbort(error)) message("#validation", `arm ${name}: ${error.message}`);
  } finally {
    loading.finish(signal);
  }
}

// Another arm (not an edit of this one): the previous arm's analysis results go with it.
function setNewArm(arm, options) {
  store.set({ significance: null, sweep: null });
  store.setArm(arm, options);
}

// The server checks the arm (debounced while typing); 422 marks the named fields.
const validate = debounce(async () => {
  const { arm, mode } = store.state;
  if (!arm) return;
  const signal = checking.start();
  try {
    if (arm !== accepted) await post("/api/arms/validate", { arm }, { signal });
    if (signal.aborted) return;
    accepted = arm;
    showErrors($("#editor"), $("#validation"), []);
    store.set({ checked: { arm, mode }, armProblem: "" });
  } catch (error) {
    if (isAbort(error) || signal.aborted) return;
    if (error instanceof ApiError && error.status === 422) {
      const fields = error.fields().map(armField);
      showErrors($("#editor"), $("#validation"), fields);
      say(store, "the arm is not valid");
      store.set({ armProblem: `the arm is not valid (${fields.length === 1 ? "one field" : `${fields.length} fields`} marked in the editor)` });
    } else {
      message("#validation", error.message);
      store.set({ armProblem: `the arm could not be checked: ${error.message}` });
    }
  } finally {
    checking.finish(signal);
  }
}, 250);

// The API's angle message is the arm file's (a bare number there is radians); the editor's
// angle fields take degrees, so a bare number typed there is degrees.
const FILE_ANGLE = "use a number (radians) or e.g. '90deg'";
const FIELD_ANGLE = "type degrees (90) or a number with its unit (1.5708rad, 90deg)";

function armField({ path, msg }) {
  const parts = path.split(".");
  const at = parts.indexOf("joints");
  const tail = at >= 0 ? parts.slice(at) : parts.filter((p) => p !== "arm" && !/^(Arm|str)$/.test(p));
  // the editor's fields take degrees; a pose's value comes from a file, in radians
  const inField = /^(joints\.|base\.rpy)/.test(tail.join("."));
  return { path: tail.join("."), msg: inField ? msg.replace(FILE_ANGLE, FIELD_ANGLE) : msg };
}

function exportName(ext) {
  return `${(store.state.arm?.name || "arm").replace(/[^A-Za-z0-9_-]+/g, "_")}.${ext}`;
}

// A URDF is converted by the server (POST /api/arms/import); where movable joints branch
// (a gripper's fingers) the server lists the links the chain can end at (ctx.tips), and the
// page offers them as buttons, each importing the chain to that link.
async function importUrdf(file, text, tip = null) {
  try {
    const arm = await post("/api/arms/import", tip ? { urdf: text, tip } : { urdf: text });
    setNewArm(normaliseArm(arm), { name: null });
    message("#validation", "");
  } catch (error) {
    const tips = error instanceof ApiError && Array.isArray(error.detail) ? error.detail.find((d) => d.ctx?.tips)?.ctx.tips : null;
    if (!tip && tips?.length) {
      chooseTip(file, text, error.detail.find((d) => d.ctx?.tips).msg, tips);
      return;
    }
    message("#validation", `import ${file.name}: ${error.message}`);
  }
}

// "Where does the chain end?": the branch in the server's words up to its command-line advice,
// then one button per candidate link.
function chooseTip(file, text, msg, tips) {
  const where = String(msg).replace(/^urdf:\s*/, "").replace(/:\s*name the chain's last link.*$/s, "");
  const box = $("#validation");
  box.replaceChildren(el("div", { class: "tip-choice", id: "tip-choice", role: "group", "aria-labelledby": "tip-choice-text" },
    el("p", { id: "tip-choice-text" }, `${file.name}: ${where}. Where should the arm end? Import the chain up to the link:`),
    el("div", { class: "row" }, ...tips.map((link) => el("button", { "data-tip": link,
      title: `the chain from the root to ${link}; the joints off it held at 0, their links merged`,
      onclick: () => importUrdf(file, text, link) }, link)))));
  box.querySelector("button")?.focus();
}

async function importFile(file) {
  armClock.begin(`reading ${file.name}`, { handoff: true });
  const text = await file.text();
  if (/\.urdf$/i.test(file.name)) return importUrdf(file, text);
  try {
    const data = /\.json$/i.test(file.name) ? JSON.parse(text) : yaml.load(text);
    if (!data || typeof data !== "object" || !Array.isArray(data.joints)) throw new Error("expected an arm with joints");
    setNewArm(normaliseArm(data), { name: null });
  } catch (error) {
    message("#validation", `import ${file.name}: ${error.message}`);
  }
}

function wire() {
  $("#arm-select").addEventListener("change", (e) => { if (e.target.value) loadLibraryArm(e.target.value); });
  $("#mode-select").addEventListener("change", (e) => store.set({ mode: e.target.value }));
  $("#undo").addEventListener("click", () => store.undo());
  document.addEventListener("keydown", (e) => {
    if ((e.ctrlKey || e.metaKey) && e.key === "z" && !/INPUT|SELECT|TEXTAREA/.test(document.activeElement?.tagName)) {
      e.preventDefault();
      store.undo();
    }
  });
  $("#import").addEventListener("change", (e) => { if (e.target.files[0]) importFile(e.target.files[0]); e.target.value = ""; });
  $("#export-json").addEventListener("click", () =>
    downloadText(exportName("json"), JSON.stringify(store.state.arm, null, 2), "application/json"));
  $("#export-yaml").addEventListener("click", () =>
    downloadText(exportName("yaml"), yaml.dump(store.state.arm, { flowLevel: 3, lineWidth: 100 }), "text/yaml"));
}
