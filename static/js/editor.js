// Arm editor: the DH table (standard or modified convention) with link inertias, gravity and
// limits, the base placement and the tool. Angles are shown in degrees and kept in radians;
// prismatic limits are metres. Joints given by origin + axis (URDF) keep those fields as imported.

import { DEG, clear, el } from "./util.js";

const ANGLE_TEXT = /^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(deg|rad)?\s*$/;

// A number (radians) or text such as "-90deg" (parsed with a regular expression, not evaluated).
export function angle(value) {
  if (typeof value === "number") return value;
  const m = typeof value === "string" ? value.match(ANGLE_TEXT) : null;
  if (!m) return value;
  const number = Number(m[1]);
  return m[2] === "deg" ? number / DEG : number;
}

// Angles given as text in an imported file become radians, as the API returns them.
export function normaliseArm(arm) {
  const copy = JSON.parse(JSON.stringify(arm));
  if (copy.base?.rpy) copy.base.rpy = copy.base.rpy.map(angle);
  for (const joint of copy.joints || []) {
    if (joint.origin?.rpy) joint.origin.rpy = joint.origin.rpy.map(angle);
    joint.theta = angle(joint.theta ?? 0);
    joint.alpha = angle(joint.alpha ?? 0);
    if (Array.isArray(joint.limits) && joint.type !== "P") joint.limits = joint.limits.map(angle);
  }
  for (const [name, values] of Object.entries(copy.poses || {})) {
    if (Array.isArray(values)) {
      copy.poses[name] = values.map((v, i) => ((copy.joints?.[i]?.type === "P") ? v : angle(v)));
    }
  }
  return copy;
}

export function newJoint(type = "R") {
  return {
    type, theta: 0, d: 0, a: 0.2, alpha: 0, limits: type === "P" ? [0, 0.5] : [-Math.PI, Math.PI],
    mass: 1, com: [0, 0, 0], inertia: { xx: 0.01, yy: 0.01, zz: 0.01, xy: 0, xz: 0, yz: 0 },
    symmetry: [],
  };
}

// A blank arm to start from ("new arm"): one revolute joint of newJoint's values, gravity
// along −z; joints are added with "+ R joint" / "+ P joint".
export function blankArm() {
  return { name: "new arm", gravity: [0, 0, -9.81], joints: [newJoint("R")] };
}

// An input as wide as its value (the editor's fields are narrow, 64 px, and cut 0.041666667):
// at least the column's width, about one character more than the text.
export function fitWidth(input) {
  const chars = String(input.value ?? "").length;
  input.style.width = chars > 7 ? `calc(${chars + 1}ch + 8px)` : "";
}

function fitting(input) {
  fitWidth(input);
  input.addEventListener("input", () => fitWidth(input));
  return input;
}

const COLUMNS = [
  { key: "theta", label: "θ", unit: "°", angle: true, title: "theta: DH joint angle (offset for R)" },
  { key: "d", label: "d", unit: "m", title: "d: DH offset along z (offset for P)" },
  { key: "a", label: "a", unit: "m", title: "a: DH length along x" },
  { key: "alpha", label: "α", unit: "°", angle: true, title: "alpha: DH twist about x" },
  { key: "limits.0", label: "min", unit: "° or m", limit: true, title: "lower limit (° for R, m for P)" },
  { key: "limits.1", label: "max", unit: "° or m", limit: true, title: "upper limit (° for R, m for P)" },
  { key: "mass", label: "m", unit: "kg", title: "link mass" },
  { key: "com.0", label: "x̄", unit: "m", title: "centre of mass x, in the link's DH frame" },
  { key: "com.1", label: "ȳ", unit: "m", title: "centre of mass y" },
  { key: "com.2", label: "z̄", unit: "m", title: "centre of mass z" },
  { key: "inertia.xx", label: "Ixx", unit: "kg m²", title: "inertia about the COM, DH-frame axes" },
  { key: "inertia.yy", label: "Iyy", unit: "kg m²" },
  { key: "inertia.zz", label: "Izz", unit: "kg m²" },
  { key: "inertia.xy", label: "Ixy", unit: "kg m²" },
  { key: "inertia.xz", label: "Ixz", unit: "kg m²" },
  { key: "inertia.yz", label: "Iyz", unit: "kg m²" },
  // the joint's drive: terms of their own, J_a q̈ with J_a = G² J_m, b q̇, f sign(q̇)
  // optional: an emptied field is the value it shows for an arm without it (none: 0, G: 1)
  { key: "rotor.inertia", label: "Jm", unit: "kg m²", optional: true, title: "motor rotor inertia J_m (0 or empty: none); J_a = G² J_m" },
  { key: "rotor.gear_ratio", label: "G", unit: "", empty: 1, optional: true, title: "gear ratio G, motor turns per joint turn (empty: 1)" },
  { key: "friction.viscous", label: "b", unit: "N·m·s", optional: true, title: "viscous friction at the joint, N·m·s/rad (N·s/m for P; empty: 0)" },
  { key: "friction.coulomb", label: "fc", unit: "N·m", optional: true, title: "Coulomb friction at the joint, N·m (N for P; empty: 0); sign(0) = 0" },
];

const SYMMETRY_HELP = "declared symmetries of the link, comma-separated: com_on_z, Ixx=Iyy, " +
  "Iyy=Izz, Ixx=Izz, principal (the values must satisfy them)";

// A number as typed: 8 significant digits, no exponent for ordinary magnitudes (0.0004); text
// the API refused ("x") stays as typed, so that its field shows it beside the error.
function plain(value) {
  if (typeof value !== "number") return String(value);
  return String(Number(value.toPrecision(8)));
}

function getPath(object, path) {
  return path.split(".").reduce((o, k) => (o == null ? undefined : o[k]), object);
}

function setPath(object, path, value) {
  const keys = path.split(".");
  let o = object;
  for (const k of keys.slice(0, -1)) {
    if (o[k] == null) o[k] = /^\d+$/.test(k) ? [] : {};
    o = o[k];
  }
  o[keys.at(-1)] = value;
}

function shown(joint, column) {
  let value = getPath(joint, column.key);
  if (column.limit && !Array.isArray(joint.limits)) return "";
  if (value === undefined || value === null) value = column.empty ?? 0;
  if (typeof value !== "number") return String(value);
  const inDegrees = column.angle || (column.limit && joint.type === "R");
  return plain(inDegrees ? value * DEG : value);
}

// Render the editor into `root`; `commit(newArm)` is called with an edited copy; `onNew()`, when
// given, starts a blank arm (the "new arm" button).
export function renderEditor(root, arm, commit, { onNew = null } = {}) {
  clear(root);
  if (!arm) return;
  const edit = (mutate) => {
    const copy = JSON.parse(JSON.stringify(arm));
    mutate(copy);
    commit(copy);
  };
  // the field typed into last: a server error naming a group (joints[2].inertia) lands on it
  root.onchange = (e) => { if (e.target.dataset?.path) lastEdited = e.target.dataset.path; };

  const name = el("input", { class: "wide", value: arm.name, "data-path": "name", "aria-label": "arm name",
    onchange: (e) => edit((a) => { a.name = e.target.value; }) });
  const gravity = (arm.gravity || [0, 0, -9.81]).map((g, k) => fitting(el("input", {
    type: "text", inputmode: "decimal", value: plain(g), "data-path": `gravity.${k}`, class: "num",
    "aria-label": `gravity ${"xyz"[k]}`,
    onchange: (e) => edit((a) => { a.gravity = a.gravity || [0, 0, -9.81]; a.gravity[k] = parseNumber(e.target.value); }),
  })));
  root.append(el("div", { class: "row" }, el("label", {}, "name ", name),
    el("label", { title: arm.base ? "gravity vector in world axes, m/s²" : "gravity vector in the base frame, m/s²" },
      "g ", ...gravity)));
  root.append(placementRow(arm, edit), toolRow(arm, edit));

  const head = el("tr", {}, el("th", {}, "#"), el("th", { title: "R revolute, P prismatic" }, "type"),
    ...COLUMNS.map((c) => el("th", { title: c.title || c.label }, c.label, el("small", {}, c.unit))),
    el("th", { title: SYMMETRY_HELP }, "symmetry"), el("th", {}, ""));
  const rows = arm.joints.map((joint, i) => {
    const type = el("select", { "data-path": `joints.${i}.type`, "aria-label": `joint ${i + 1} type`,
      onchange: (e) => edit((a) => {
        const j = a.joints[i];
        j.type = e.target.value;
        if (Array.isArray(j.limits)) j.limits = j.type === "P" ? [0, 0.5] : [-Math.PI, Math.PI];
        for (const pose of Object.values(a.poses || {})) if (Array.isArray(pose)) pose[i] = j.type === "P" ? 0.1 : 0;
      }) },
    el("option", { value: "R", selected: joint.type === "R" }, "R"),
    el("option", { value: "P", selected: joint.type === "P" }, "P"));
    const cells = COLUMNS.map((column) => {
      const path = `joints.${i}.${column.key}`;
      const input = el("input", {
        type: "text", inputmode: "decimal", class: "num", value: shown(joint, column), "data-path": path,
        "aria-label": `joint ${i + 1} ${column.key}`,
        onchange: (e) => edit((a) => {
          const j = a.joints[i];
          const text = e.target.value.trim();
          if (column.optional && text === "") { setPath(j, column.key, column.empty ?? 0); return; }
          if (column.limit) {
            if (text === "") { j.limits = null; return; }
            if (!Array.isArray(j.limits)) j.limits = j.type === "P" ? [0, 0.5] : [-Math.PI, Math.PI];
          }
          const isAngle = column.angle || (column.limit && j.type === "R");
          // a bare number is degrees (what the field shows); "1.5708rad" / "90deg" say their unit
          let value = isAngle && /(deg|rad)\s*$/.test(text) ? angle(text) : parseNumber(text);
          if (typeof value === "number" && isAngle && !/(deg|rad)\s*$/.test(text)) value /= DEG;
          setPath(j, column.key, value);
        }),
      });
      return el("td", {}, fitting(input));
    });
    const remove = el("button", { class: "icon", "aria-label": `remove joint ${i + 1}`,
      title: arm.joints.length <= 1 ? "an arm needs at least one joint" : `remove joint ${i + 1}`,
      disabled: arm.joints.length <= 1,
      onclick: () => edit((a) => {
        a.joints.splice(i, 1);
        for (const [k, pose] of Object.entries(a.poses || {})) if (Array.isArray(pose)) a.poses[k] = pose.filter((_, p) => p !== i);
      }) }, "✕");
    // declared parameter symmetries (they make equal quantities one symbol in symbolic mode)
    const symmetry = el("input", {
      type: "text", class: "wide", value: (joint.symmetry || []).join(", "),
      "data-path": `joints.${i}.symmetry`, "aria-label": `joint ${i + 1} symmetry`, title: SYMMETRY_HELP,
      onchange: (e) => edit((a) => {
        a.joints[i].symmetry = e.target.value.split(/[\s,]+/).filter(Boolean);
      }),
    });
    return el("tr", { "data-joint": i + 1 }, el("td", {}, String(i + 1)), el("td", {}, type), ...cells,
      el("td", {}, symmetry), el("td", {}, remove));
  });
  const table = el("table", { class: "dh" }, el("thead", {}, head), el("tbody", {}, rows));

  const add = (type) => el("button", {
    onclick: () => edit((a) => {
      a.joints.push(newJoint(type));
      for (const pose of Object.values(a.poses || {})) if (Array.isArray(pose)) pose.push(type === "P" ? 0.1 : 0);
    }),
    disabled: arm.joints.length >= 8,
    title: arm.joints.length >= 8 ? "at most 8 joints" : `add a ${type === "R" ? "revolute" : "prismatic"} joint at the end`,
  }, `+ ${type} joint`);
  const unknown = unknownKeys(arm);
  if (unknown.length) root.append(unknownPanel(unknown, edit));
  const convention = el("select", { "data-path": "convention", "aria-label": "DH convention",
    title: "how a row is read: standard (Paul, the paper's) or modified (Craig)",
    onchange: (e) => edit((a) => { a.convention = e.target.value; }) },
  el("option", { value: "standard", selected: (arm.convention || "standard") === "standard" }, "standard DH"),
  el("option", { value: "modified", selected: arm.convention === "modified" }, "modified DH"));
  const formula = arm.convention === "modified"
    ? "Modified (Craig) DH: A_i = Rx(α) Tx(a) Rz(θ) Tz(d), α and a of the row being α_{i−1}, a_{i−1}"
    : "Standard (Paul) DH: A_i = Rz(θ) Tz(d) Tx(a) Rx(α)";
  const urdf = arm.joints.some((j) => j.origin || j.axis)
    ? " Joints with an origin and axis (URDF) keep them as imported; their DH cells stay 0." : "";
  const snapped = (arm.snapped || []).length ? ` Snapped to multiples of 90°: ${arm.snapped.join(", ")}.` : "";
  const fresh = onNew ? [el("button", { id: "new-arm", title: "start from a blank arm of one revolute joint (undo returns to this one)", onclick: onNew }, "new arm")] : [];
  root.append(el("div", { class: "scroll" }, table), el("div", { class: "row editor-actions" }, add("R"), add("P"), ...fresh, convention,
    el("span", { class: "hint" }, `${formula}; inertias about the COM in frame i.${urdf}${snapped}`)));
  for (const note of angleNotices(arm)) {
    const input = table.querySelector(`[data-path="${note.path}"]`);
    const id = `note-${note.path.replace(/\W/g, "-")}`;
    placeNote(input, el("div", { class: "field-note", id, role: "note", "data-for": note.path }, note.text, " ",
      el("button", { class: "small", "data-fix": note.path, onclick: () => edit((a) => setPath(a, note.path, note.exact)) },
        `make it ${note.degrees}°`)));
    input?.setAttribute("aria-describedby", id);
  }
}

function numberInput(value, path, label, onchange) {
  return fitting(el("input", { type: "text", inputmode: "decimal", class: "num", value: plain(value ?? 0),
    "data-path": path, "aria-label": label, onchange: (e) => onchange(parseNumber(e.target.value)) }));
}

// base: {xyz (m), rpy (° shown, rad kept)}; all zero removes it.
function placementRow(arm, edit) {
  const base = arm.base || { xyz: [0, 0, 0], rpy: [0, 0, 0] };
  const set = (key, k, value) => edit((a) => {
    a.base = a.base || { xyz: [0, 0, 0], rpy: [0, 0, 0] };
    a.base[key] = a.base[key] || [0, 0, 0];
    a.base[key][k] = key === "rpy" && typeof value === "number" ? value / DEG : value;
    if ([...a.base.xyz, ...a.base.rpy].every((v) => v === 0)) delete a.base;
  });
  const xyz = (base.xyz || [0, 0, 0]).map((v, k) => numberInput(v, `base.xyz.${k}`, `base ${"xyz"[k]}`, (x) => set("xyz", k, x)));
  const rpy = (base.rpy || [0, 0, 0]).map((v, k) => numberInput(typeof v === "number" ? v * DEG : v, `base.rpy.${k}`, `base ${["roll", "pitch", "yaw"][k]}`,
    (x) => set("rpy", k, x)));
  return el("div", { class: "row" }, el("label", { title: "where frame 0 sits in the world: T(xyz) Rz(yaw) Ry(pitch) Rx(roll)" },
    "base xyz (m) ", ...xyz), el("label", {}, "rpy (°) ", ...rpy));
}

// tool: {mass, com, inertia} on the last link, in its frame; mass 0 removes it.
function toolRow(arm, edit) {
  const tool = arm.tool || { mass: 0, com: [0, 0, 0], inertia: { xx: 0, yy: 0, zz: 0 } };
  const set = (mutate) => edit((a) => {
    a.tool = a.tool || { mass: 0, com: [0, 0, 0], inertia: { xx: 0, yy: 0, zz: 0, xy: 0, xz: 0, yz: 0 } };
    mutate(a.tool);
    if (a.tool.mass === 0) delete a.tool;
  });
  const mass = numberInput(tool.mass, "tool.mass", "tool mass", (x) => set((t) => { t.mass = x; }));
  const com = (tool.com || [0, 0, 0]).map((v, k) => numberInput(v, `tool.com.${k}`, `tool com ${"xyz"[k]}`,
    (x) => set((t) => { t.com = t.com || [0, 0, 0]; t.com[k] = x; })));
  const inertia = ["xx", "yy", "zz"].map((k) => numberInput(tool.inertia?.[k], `tool.inertia.${k}`, `tool I${k}`,
    (x) => set((t) => { t.inertia = t.inertia || {}; t.inertia[k] = x; })));
  return el("div", { class: "row" }, el("label", { title: "a tool or payload fixed to the last link (0 kg: none)" },
    "tool m (kg) ", mass), el("label", {}, "COM (m) ", ...com), el("label", {}, "Ixx Iyy Izz (kg m²) ", ...inertia));
}

// A message beside its field: for a field of the joint table, in a row under the field's row,
// starting under the field's column (a note inside a narrow cell would be a column of words);
// for an unknown key, in its row of the list; elsewhere right after the field.
function placeNote(target, note) {
  const row = target?.closest("tr[data-joint]");
  if (row) {
    let holder = row.nextElementSibling;
    if (!holder?.classList.contains("field-msgs")) {
      holder = el("tr", { class: "field-msgs" }, el("td", { colspan: row.children.length }));
      row.after(holder);
    }
    note.style.marginLeft = `${target.closest("td").offsetLeft}px`;
    holder.firstChild.append(note);
  } else if (target?.tagName === "LI") {
    target.append(note);
  } else {
    target?.after(note);
  }
}

// A field's number; text, and a field emptied (it read as 0: gravity g_z = 0 without a word),
// are left as typed for the API to name the field ("expected a number").
function parseNumber(text) {
  const t = String(text).trim();
  if (t === "") return t;
  const n = Number(t);
  return Number.isFinite(n) ? n : t; // left as text: the API names the bad field
}

// The inputs an error path names: the field itself; a group ("joints.2.inertia", "joints.2.limits")
// is all of its inputs; a whole joint with a message "limits: …" is that key ("limits[0]: …" its field); a pose's joint
// value outside the limits is that joint's limits.
function fieldsFor(root, path, msg) {
  const exact = root.querySelector(`[data-path="${CSS.escape(path)}"]`);
  if (exact) return [exact];
  const joint = /^joints\.(\d+)$/.exec(path);
  const key = joint && /^(\w+)(?:\[(\d+)\])?:/.exec(msg); // "limits: …", "limits[0]: …"
  if (key) return fieldsFor(root, [path, key[1], key[2]].filter((k) => k !== undefined).join("."), "");
  const pose = /^poses\.[^.]+\.(\d+)$/.exec(path);
  if (pose) return fieldsFor(root, `joints.${pose[1]}.limits`, "");
  return [...root.querySelectorAll(`[data-path^="${CSS.escape(`${path}.`)}"]`)];
}

let lastEdited = null;

const AXES = "xyz";
const RPY = ["roll", "pitch", "yaw"];
const TOP_LABELS = { "": "arm", name: "name", convention: "DH convention", gravity: "g", base: "base",
  "base.xyz": "base xyz", "base.rpy": "base rpy", tool: "tool", "tool.mass": "tool m", "tool.com": "tool COM",
  "tool.inertia": "tool inertia", joints: "joints", poses: "poses" };
const JOINT_LABELS = { type: "type", symmetry: "symmetry", limits: "limits", com: "COM", inertia: "inertia",
  rotor: "rotor", friction: "friction", origin: "origin", axis: "axis", torque_limit: "torque limit" };

// An arm file path ("gravity.2", "base.rpy.0", "joints.3.mass") as the editor labels its field
// on screen ("g z", "base rpy roll", "joint 4 m"): the column heads of the joint table, the row
// labels above it. Joints are numbered from 1, as in the paper (the API's loc counts from 0).
// A path the editor has no field for keeps its own words.
export function fieldLabel(path) {
  const keys = path === "" ? [] : path.split(".");
  const [head, ...rest] = keys;
  if (head === "gravity" && rest.length === 1 && /^[012]$/.test(rest[0])) return `g ${AXES[rest[0]]}`;
  if (head === "base" && rest.length === 2 && /^[012]$/.test(rest[1])) {
    if (rest[0] === "xyz") return `base ${AXES[rest[1]]}`;
    if (rest[0] === "rpy") return `base rpy ${RPY[rest[1]]}`;
  }
  if (head === "tool" && rest.length === 2 && rest[0] === "com" && /^[012]$/.test(rest[1])) return `tool COM ${AXES[rest[1]]}`;
  if (head === "tool" && rest.length === 2 && rest[0] === "inertia") return `tool I${rest[1]}`;
  if (head === "joints" && /^\d+$/.test(rest[0] ?? "")) {
    const joint = `joint ${Number(rest[0]) + 1}`;
    const key = rest.slice(1).join(".");
    if (key === "") return joint;
    const column = COLUMNS.find((c) => c.key === key);
    if (column) return `${joint} ${column.label}`;
    return `${joint} ${JOINT_LABELS[key] ?? key}`;
  }
  if (head === "poses" && rest.length === 2 && /^\d+$/.test(rest[1])) return `pose ${rest[0]} joint ${Number(rest[1]) + 1}`;
  return TOP_LABELS[path] ?? path;
}

// The message beside the field it names (and on the right one: of a group, the one last typed
// into), the field marked aria-invalid and described by it; the list under the table repeats
// them, each a button that focuses its field.
export function showErrors(root, messageBox, fields) {
  for (const node of root.querySelectorAll(".invalid")) {
    node.classList.remove("invalid");
    node.removeAttribute("aria-invalid");
    if (node.dataset.describedby !== undefined) node.setAttribute("aria-describedby", node.dataset.describedby);
  }
  for (const node of root.querySelectorAll(".field-error")) node.remove();
  for (const row of root.querySelectorAll("tr.field-msgs")) if (!row.querySelector(".field-note")) row.remove();
  clear(messageBox);
  fields.forEach(({ path, msg }, index) => {
    const local = path.replace(/^arm\.?/, "");
    const nodes = fieldsFor(root, local, msg);
    const target = nodes.find((n) => n.dataset.path === lastEdited) || nodes[0];
    const named = fieldLabel(local);
    const id = `field-error-${index}`;
    for (const node of nodes) {
      node.classList.add("invalid");
      node.setAttribute("aria-invalid", "true");
      if (node.dataset.describedby === undefined) node.dataset.describedby = node.getAttribute("aria-describedby") || "";
      node.setAttribute("aria-describedby", `${node.dataset.describedby} ${id}`.trim());
    }
    placeNote(target, el("div", { class: "field-error", id, role: "alert", "data-for": target?.dataset.path }, msg));
    // the field by its label on screen; its path in the arm file as the entry's title
    messageBox.append(el("div", { class: "error", "data-path": local, title: `in the arm file: ${local || "the arm"}` }, target
      ? el("button", { class: "link", onclick: () => target.focus() }, `${named}: ${msg}`)
      : `${named}: ${msg}`));
  });
}

// ---------------------------------------------------------------- keys an arm file does not have

// The arm schema's keys (app/dynamics/arm.py: Arm, Joint, Inertia); keep in step with it.
const KNOWN = {
  arm: ["name", "source", "convention", "gravity", "base", "tool", "joints", "poses", "snapped"],
  joint: ["type", "theta", "d", "a", "alpha", "limits", "mass", "com", "inertia", "symmetry",
    "origin", "axis", "rotor", "friction", "torque_limit"],
  inertia: ["xx", "yy", "zz", "xy", "xz", "yz"],
};

// Edit distance with transpositions (alpah → alpha is 1).
function distance(a, b) {
  const d = Array.from({ length: a.length + 1 }, (_, i) => [i, ...Array(b.length).fill(0)]);
  for (let j = 1; j <= b.length; j++) d[0][j] = j;
  for (let i = 1; i <= a.length; i++) {
    for (let j = 1; j <= b.length; j++) {
      const cost = a[i - 1].toLowerCase() === b[j - 1].toLowerCase() ? 0 : 1;
      d[i][j] = Math.min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost);
      if (i > 1 && j > 1 && a[i - 1] === b[j - 2] && a[i - 2] === b[j - 1]) d[i][j] = Math.min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.length][b.length];
}

export function didYouMean(key, known) {
  let best = null;
  for (const k of known) {
    const dist = distance(key, k);
    if (dist <= Math.max(1, Math.floor(k.length / 3)) && (!best || dist < best.dist)) best = { key: k, dist };
  }
  return best?.key || null;
}

// [{path, key, value, where, suggestion}] for every key the arm file format does not have.
export function unknownKeys(arm) {
  const found = [];
  const scan = (object, known, prefix, where) => {
    if (!object || typeof object !== "object" || Array.isArray(object)) return;
    for (const key of Object.keys(object)) {
      if (!known.includes(key)) {
        found.push({ path: `${prefix}${key}`, key, value: object[key], where, suggestion: didYouMean(key, known) });
      }
    }
  };
  scan(arm, KNOWN.arm, "", "the arm");
  (arm.joints || []).forEach((joint, i) => {
    scan(joint, KNOWN.joint, `joints.${i}.`, `joint ${i + 1}`);
    scan(joint?.inertia, KNOWN.inertia, `joints.${i}.inertia.`, `joint ${i + 1} inertia`);
  });
  return found;
}

function deletePath(object, path) {
  const keys = path.split(".");
  const parent = getPath(object, keys.slice(0, -1).join(".")) ?? object;
  delete (keys.length === 1 ? object : parent)[keys.at(-1)];
}

function unknownPanel(unknown, edit) {
  const rows = unknown.map((u) => {
    const parent = u.path.split(".").slice(0, -1).join(".");
    const target = u.suggestion ? (parent ? `${parent}.${u.suggestion}` : u.suggestion) : null;
    const value = typeof u.value === "object" ? JSON.stringify(u.value) : String(u.value);
    return el("li", { "data-path": u.path },
      `${u.where}: `, el("code", {}, u.key), ` = ${value} is not a field of an arm file`,
      u.suggestion ? [" — did you mean ", el("code", {}, u.suggestion), "? ",
        el("button", { class: "small", "data-use": u.path, onclick: () => edit((a) => {
          const moved = getPath(a, u.path);
          deletePath(a, u.path);
          const isAngle = /(^|\.)(theta|alpha)$/.test(target);
          setPath(a, target, isAngle ? angle(moved) : moved);
        }) }, `use it as ${u.suggestion}`)] : ". ",
      " ", el("button", { class: "small", "data-remove": u.path, onclick: () => edit((a) => deletePath(a, u.path)) }, "remove it"));
  });
  return el("div", { class: "unknown-keys", id: "unknown-keys", role: "group", "aria-label": "unknown keys" },
    el("p", {}, `This arm has ${unknown.length === 1 ? "a key" : "keys"} the arm format does not know (docs/arm-files.md); fix or remove ${unknown.length === 1 ? "it" : "them"} to use the arm:`),
    el("ul", {}, rows));
}

// ---------------------------------------------------------------- angles close to 90° multiples

const QUARTER = Math.PI / 2;

// A twist (or a prismatic joint's fixed θ) within a milliradian of a multiple of 90° but not on
// one: the server treats only an exact multiple as structure (cos/sin 0, ±1), so "1.5708rad"
// silently makes the function symbols cos/sin and changes the zero set.
export function angleNotices(arm) {
  const notes = [];
  (arm.joints || []).forEach((joint, i) => {
    for (const key of ["alpha", "theta"]) {
      if (key === "theta" && joint.type !== "P") continue; // a revolute θ is q_i's offset
      const value = angle(joint[key] ?? 0);
      if (typeof value !== "number") continue;
      const quarters = Math.round(value / QUARTER);
      const off = Math.abs(value - quarters * QUARTER);
      if (off <= 1e-12 * Math.max(1, Math.abs(quarters)) || off > 1e-3) continue;
      const degrees = quarters * 90;
      const what = key === "alpha" ? "the twist" : "the joint angle";
      notes.push({ path: `joints.${i}.${key}`, exact: quarters * QUARTER, degrees,
        text: `${plain(value)}rad is not exactly ${degrees}°; ${what} gets cos/sin symbols — write ${degrees}deg for the exact structure` });
    }
  });
  return notes;
}
