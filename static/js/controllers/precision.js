// The precision control in the header: how many significant digits the page prints numbers to
// (format.js setPrecision; 3 by default), kept in localStorage. A change redraws what reads the
// vocabulary (zero map, ranking, plots' titles, comparison, Paper tab, Glossary), the identified
// parameters and the operation counts; an equation takes it when it is next shown.

import { getPrecision, setPrecision } from "../format.js";
import { $, el } from "../util.js";
import * as identification from "./identification.js";
import * as ops from "./ops.js";

const KEY = "termscope.precision";
const CHOICES = [2, 3, 4, 5, 6];

export function mount(store) {
  try { setPrecision(Number(localStorage.getItem(KEY)) || 3); } catch { setPrecision(3); }
  const select = el("select", { id: "precision", "aria-label": "significant digits",
    onchange: () => {
      setPrecision(Number(select.value));
      try { localStorage.setItem(KEY, String(getPrecision())); } catch { /* private mode: this page only */ }
      store.set({ vocabulary: { ...store.state.vocabulary } }); // every view that reads it redraws
      identification.refresh();
      ops.refresh();
    } }, CHOICES.map((d) => el("option", { value: String(d), selected: d === getPrecision() }, String(d))));
  select.value = String(getPrecision());
  const label = el("label", { title: "significant digits of the numbers the page prints (3 by default; CSV, JSON and copied LaTeX keep every digit)" }, "digits ", select);
  $("header.top .spacer")?.before(label);
}

export function refresh() {}
