// Small DOM and timing helpers. User text always goes through textContent, never innerHTML.

import { epsilon, fmt, pct } from "./format.js"; // numbers: shared with the report's plots (plots.js)

export { epsilon, fmt, pct };

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key === "class") node.className = value;
    else if (key === "dataset") Object.assign(node.dataset, value);
    else if (key.startsWith("on") && typeof value === "function") node.addEventListener(key.slice(2), value);
    else if (key === "value") node.value = value;
    else if (key === "checked") node.checked = Boolean(value);
    else node.setAttribute(key, value === true ? "" : String(value));
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

export function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
  return node;
}

export function $(selector, root = document) {
  return root.querySelector(selector);
}

// Replace what `box` (a selector or node) shows with one message line; none for empty text.
export function message(box, text, kind = "error") {
  const node = typeof box === "string" ? $(box) : box;
  clear(node);
  if (text) node.append(el("p", { class: kind, role: kind === "error" ? "alert" : undefined }, text));
}

export function debounce(fn, ms) {
  let timer = null;
  const wrapped = (...args) => {
    clearTimeout(timer);
    timer = setTimeout(() => fn(...args), ms);
  };
  wrapped.flush = (...args) => {
    clearTimeout(timer);
    fn(...args);
  };
  wrapped.cancel = () => clearTimeout(timer);
  return wrapped;
}

// Run `fn` with the latest arguments, at most one call in flight (for scrubbing).
export function latestOnly(fn) {
  let running = false;
  let pending = null;
  return async function call(...args) {
    if (running) {
      pending = args;
      return;
    }
    running = true;
    try {
      await fn(...args);
    } finally {
      running = false;
      if (pending) {
        const next = pending;
        pending = null;
        call(...next);
      }
    }
  };
}

export const DEG = 180 / Math.PI;

export function downloadText(filename, text, type = "text/plain") {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = el("a", { href: url, download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export async function copyText(text) {
  try {
    await navigator.clipboard.writeText(text);
    return true;
  } catch {
    const area = el("textarea", { style: "position:fixed;left:-1000px" });
    area.value = text;
    document.body.append(area);
    area.select();
    const ok = document.execCommand("copy");
    area.remove();
    return ok;
  }
}

// MathML from the API, kept to MathML elements and plain attributes.
const MATHML = new Set(["math", "mrow", "mi", "mn", "mo", "msup", "msub", "msubsup", "mfrac",
  "msqrt", "mroot", "mfenced", "mtext", "mspace", "mstyle", "mtable", "mtr", "mtd", "mover",
  "munder", "munderover", "mpadded", "mphantom", "semantics", "annotation", "menclose"]);

export function mathNode(markup) {
  const doc = new DOMParser().parseFromString(
    markup.trim().startsWith("<math") ? markup : `<math>${markup}</math>`, "text/html");
  const source = doc.body.querySelector("math");
  if (!source) return document.createTextNode("");
  const copy = (node) => {
    if (node.nodeType === Node.TEXT_NODE) return document.createTextNode(node.textContent);
    if (node.nodeType !== Node.ELEMENT_NODE) return null;
    const name = node.localName;
    if (!MATHML.has(name)) return document.createTextNode(node.textContent);
    const out = document.createElementNS("http://www.w3.org/1998/Math/MathML", name);
    for (const attr of node.attributes) {
      if (!attr.name.startsWith("on") && !/href|src/i.test(attr.name)) out.setAttribute(attr.name, attr.value);
    }
    for (const child of node.childNodes) {
      const c = copy(child);
      if (c) out.append(c);
    }
    return out;
  };
  const math = copy(source);
  math.setAttribute("display", "block");
  return math;
}

// Results belong to the arm on screen: a view whose result was computed for another arm, mode,
// motion or threshold is marked (dimmed, with a line saying what it was computed for) until the
// new result replaces it. `shownFor` is what the view was drawn for ({arm, mode, motion,
// threshold}, only the keys it depends on), `now` the store's state; null: nothing drawn.
export function staleReason(shownFor, now) {
  if (!shownFor) return "";
  if ("arm" in shownFor && shownFor.arm !== now.arm) {
    const before = shownFor.arm?.name;
    return before && before !== now.arm?.name
      ? `computed for ${before}, not the arm on screen`
      : "computed for the arm before your edit";
  }
  if ("mode" in shownFor && shownFor.mode !== now.mode) return `computed in ${shownFor.mode} mode`;
  if ("motion" in shownFor && shownFor.motion !== now.motion) return "computed for the previous motion";
  if ("threshold" in shownFor && shownFor.threshold !== now.threshold) return `computed at ε = ${epsilon(shownFor.threshold)}`;
  return "";
}

// Mark `node` stale (reason text) or current (""); a marked view says so in words, not colour only.
export function markStale(node, reason) {
  if (!node) return;
  node.classList.toggle("stale", Boolean(reason));
  if (reason) {
    node.dataset.stale = `${reason}: updated when the new result is in`;
    node.setAttribute("aria-busy", "true");
  } else {
    delete node.dataset.stale;
    node.removeAttribute("aria-busy");
  }
}
