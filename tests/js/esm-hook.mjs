// A module load hook (registered by page.mjs): the page's files are ES modules.
// static/js has no package.json saying "type": "module" (the server serves that directory as
// it is); node ≥ 20.19 tells them by their syntax, older ones (Debian 12's nodejs, 18.19)
// would parse them as CommonJS and fail at the first `export`.
const STATIC = new URL("../../static/js/", import.meta.url).href;

export async function load(url, context, nextLoad) {
  if (url.startsWith(STATIC) && url.endsWith(".js")) return nextLoad(url, { ...context, format: "module" });
  return nextLoad(url, context);
}
