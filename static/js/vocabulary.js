// The server's vocabulary (GET /api/vocabulary): parameter modes, term kinds (report order),
// zero classes, the significance overlay, the operation counts' forms and rows, each {id, label, …}. The page keeps no
// copy of its own; it is loaded once at start-up into the store.

import { get } from "./api.js";

export const EMPTY = { modes: [], term_kinds: [], zero_classes: [], overlay: [], count_forms: [], count_rows: [] };

export async function loadVocabulary() {
  return { ...EMPTY, ...(await get("/api/vocabulary")) };
}

// The entry `id` of one list (`kind` is "term_kinds", "zero_classes", …); an id the vocabulary
// does not know is shown by its id, in grey.
export function entry(vocabulary, kind, id) {
  return vocabulary?.[kind]?.find((e) => e.id === id) || { id, label: id, colour: "#888888" };
}

// The zero map's cells and swatches take their colours from CSS custom properties set here,
// --zero-<id> and --zero-<id>-ink (a text colour readable on it), for zero classes and overlay.
export function applyPalette(vocabulary, root = document.documentElement) {
  for (const e of [...(vocabulary?.zero_classes || []), ...(vocabulary?.overlay || [])]) {
    root.style.setProperty(`--zero-${e.id}`, e.colour);
    root.style.setProperty(`--zero-${e.id}-ink`, ink(e.colour));
  }
}

// The inline style that paints a cell or swatch in class `id`'s colours.
export function paint(id) {
  return `--fill: var(--zero-${id}); --ink: var(--zero-${id}-ink)`;
}

// Black or white text, whichever contrasts more with the colour (WCAG contrast ratio: a
// mid-grey such as #6b7a8f reaches 4.5:1 only with black).
function ink(colour) {
  const m = /^#?([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(colour || "");
  if (!m) return "inherit";
  const [r, g, b] = m.slice(1).map((h) => {
    const c = parseInt(h, 16) / 255;
    return c <= 0.03928 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
  });
  const luminance = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  return (luminance + 0.05) / 0.05 >= 1.05 / (luminance + 0.05) ? "#000" : "#fff";
}
