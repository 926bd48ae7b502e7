// Shared by the JS unit tests: the page's modules (static/js/*.js) imported in node, and what
// the Python side says about the same things (fixtures/python_side.json, made by
// fixtures/make_python_side.py from app/).

import { readFileSync } from "node:fs";
import * as nodeModule from "node:module";

// static/js/*.js are ES modules with no package.json saying so: node 20.19+ (22.7+) tells by
// their syntax; an older one (Debian 12's nodejs is 18.19) gets a load hook saying so
// (esm-hook.mjs), registered before any page module is imported (`await page(...)`)
const [major, minor] = process.versions.node.split(".").map(Number);
const detects = (major === 20 && minor >= 19) || (major === 22 && minor >= 7) || major > 22;
if (!detects || process.execArgv.includes("--no-experimental-detect-module")) {
  nodeModule.register("./esm-hook.mjs", import.meta.url);
}

const STATIC_JS = new URL("../../static/js/", import.meta.url);

export const page = (name) => import(new URL(name, STATIC_JS).href);

const FIXTURE = new URL("./fixtures/python_side.json", import.meta.url);

export const pythonSide = JSON.parse(readFileSync(FIXTURE, "utf8"));
