// termscope page: one store (store.js), the server's vocabulary loaded into it, and one
// controller per part of the page (controllers/), each with mount(store) and refresh().
// The JSON API is docs/api-contract.md. No build step: plain ES modules.

import * as analysis from "./controllers/analysis.js";
import * as arm from "./controllers/arm.js";
import * as compare from "./controllers/compare.js";
import * as control from "./controllers/control.js";
import * as derivation from "./controllers/derivation.js";
import * as equations from "./controllers/equations.js";
import * as glossary from "./controllers/glossary.js";
import * as identification from "./controllers/identification.js";
import * as ops from "./controllers/ops.js";
import * as paper from "./controllers/paper.js";
import * as precision from "./controllers/precision.js";
import * as report from "./controllers/report.js";
import * as status from "./controllers/status.js";
import { mountTabs } from "./controllers/tabs.js";
import * as view3d from "./controllers/view3d.js";
import * as zeros from "./controllers/zeros.js";
import { useCountWords } from "./opcounts.js";
import { createPageStore } from "./store.js";
import { EMPTY, applyPalette, loadVocabulary } from "./vocabulary.js";

// status first, so that it shows what the others say while they start
const CONTROLLERS = [precision, status, arm, derivation, zeros, identification, equations, analysis, compare, ops, control, glossary, paper, view3d, report];

const store = createPageStore();
window.termscope = store; // for the browser tests and the curious

async function boot() {
  store.restore();
  let vocabulary = EMPTY;
  try {
    vocabulary = await loadVocabulary();
  } catch (error) {
    store.set({ status: { text: `cannot load the vocabulary: ${error.message}`, progress: null } });
  }
  applyPalette(vocabulary);
  useCountWords(vocabulary);
  store.set({ vocabulary });
  // every controller subscribes before its first await, so none misses another's first change
  const started = CONTROLLERS.map((c) => c.mount(store));
  mountTabs(store, CONTROLLERS);
  await Promise.all(started);
  document.body.dataset.ready = "1";
}

boot();
