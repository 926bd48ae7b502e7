// The 3D view: a viser client in an iframe on this origin (/viser/), its websocket relayed by
// the app to this tab's own view session (/viser/ws/<session>). The page and the server run
// the same playback clock (t + elapsed × rate, looping), so the plots' time cursor and the arm
// move together without streaming; every play, pause or seek resets both.
// The tab gives its session back when it goes (pagehide: a beacon to .../release), and asks
// for it again if the browser brings the page back from its cache (pageshow, persisted).

import { api, get, post, put } from "./api.js";
import { $, el, latestOnly } from "./util.js";

const KEY = "termscope.view.v1";
// A session id is "<node>.<token>" when the server has a node name (TERMSCOPE_NODE): a proxy
// routes it to the view process that holds it. Encoded in every URL all the same.
const sessionPath = (id) => `/api/view/sessions/${encodeURIComponent(id)}`;

export class View3D {
  constructor(root, { onTime } = {}) {
    this.root = root;
    this.onTime = onTime;
    this.session = null;
    this.clock = { t: 0, playing: false, rate: 1, start: 0, end: 0, at: performance.now() };
    this.seek = latestOnly((t) => this.send({ t, playing: false }));
  }

  // `connect: false` builds the frame empty; connect() loads viser's client into it later.
  async start({ connect = true } = {}) {
    this.connectNow = connect;
    const saved = sessionStorage.getItem(KEY);
    if (saved) {
      try {
        this.session = await get(sessionPath(saved));
      } catch {
        this.session = null;
      }
    }
    if (!this.session) {
      this.session = await post("/api/view/sessions", {});
      sessionStorage.setItem(KEY, this.session.id);
    }
    this.build();
    this.sync(this.session);
    requestAnimationFrame(() => this.frame());
    addEventListener("pagehide", () => this.release());
    addEventListener("pageshow", (event) => { if (event.persisted) this.renew(); });
    return this.session.id;
  }

  // No body: a beacon with JSON would need a CORS-unsafe Content-Type. The server keeps the
  // session for a grace period: a reload asks for it again (start) and keeps it.
  release() {
    if (!this.session) return;
    this.released = true;
    navigator.sendBeacon(`${sessionPath(this.session.id)}/release`);
  }

  // Back from the back-forward cache: the session if it is still there, else a new one.
  async renew() {
    if (!this.released) return;
    this.released = false;
    try {
      this.sync(await get(sessionPath(this.session.id)));
    } catch {
      await this.replace();
    }
  }

  // The session is gone (expired, or the view process that held it restarted: a 404): a new
  // one, the frame pointed at it, and the arm and motion sent to it again. Once at a time.
  async replace() {
    if (this.replacing) return;
    this.replacing = true;
    try {
      this.session = await post("/api/view/sessions", {});
      sessionStorage.setItem(KEY, this.session.id);
      if (this.connected) this.iframe.src = this.frameSource();
      this.iframe.dataset.session = this.session.id;
      this.sync(this.session);
      if (this.lastShow) await this.show(...this.lastShow);
    } catch (error) {
      console.warn("3D view:", error.message);
    } finally {
      this.replacing = false;
    }
  }

  frameSource() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    const socket = `${scheme}//${location.host}/viser/ws/${encodeURIComponent(this.session.id)}`;
    // viser's own dark theme when the page is dark (its canvas stayed white in dark mode)
    const dark = matchMedia?.("(prefers-color-scheme: dark)").matches ? "&darkMode" : "";
    return `/viser/?websocket=${socket}&hideViserLogo${dark}`;
  }

  // viser's client (an 0.8 MB page, React and three.js) runs on this page's main thread (a
  // same-origin frame): the page's controller connects it once the first results are drawn.
  connect() {
    if (this.connected || !this.session) return;
    this.connected = true;
    this.iframe.src = this.frameSource();
  }

  // sandbox="allow-scripts" (no allow-same-origin): an opaque origin, which Chrome runs in a
  // process of its own, so that viser's rendering (software WebGL: seconds of script) never
  // holds up this page; its websocket says Origin: null (app/view/relay.py).
  build() {
    this.iframe = el("iframe", { id: "viser-frame", title: "3D view of the arm (viser)", sandbox: "allow-scripts",
      "data-session": this.session.id });
    if (this.connectNow) this.connect();
    this.play = el("button", { id: "play", class: "small", onclick: () => this.toggle() }, "▶ play");
    this.slider = el("input", { id: "scrub", type: "range", min: 0, max: 1000, value: 0, "aria-label": "time",
      oninput: (e) => this.scrubTo(Number(e.target.value)) });
    this.readout = el("span", { id: "time-readout", class: "mono" }, "t = 0.000 s");
    this.rate = el("select", { id: "rate", "aria-label": "playback rate", onchange: (e) => this.send({ rate: Number(e.target.value) }) },
      ...[0.25, 0.5, 1, 2].map((r) => el("option", { value: r, selected: r === 1 }, `${r}×`)));
    // viser's own panel is hidden in the frame (app/view/relay.py): its title is shown here
    this.caption = el("div", { id: "view-title", class: "hint", "aria-live": "polite" });
    this.root.append(this.caption, this.iframe, el("div", { class: "row controls" }, this.play, this.slider, this.rate, this.readout));
  }

  // Show `arm` along samples (t, q) with term series `forces`, or at one pose; `ghost`: a
  // second motion at the same instants, drawn as a translucent arm (app/view/ghost.py).
  async show(arm, { t, q, forces, pose, ghost } = {}) {
    if (!this.session) return;
    this.lastShow = [arm, { t, q, forces, pose, ghost }];
    const body = { arm };
    if (q) Object.assign(body, { t, q, forces });
    if (q && ghost) body.ghost_q = ghost;
    else if (pose) body.pose = pose;
    try {
      this.sync(await put(sessionPath(this.session.id), body));
    } catch (error) {
      if (error.status === 404 && !this.replacing) await this.replace();
      else console.warn("3D view:", error.message);
    }
  }

  async send(patch) {
    try {
      this.sync(await api("POST", `${sessionPath(this.session.id)}/playback`, patch));
    } catch (error) {
      if (error.status === 404 && !this.replacing) await this.replace();
      else console.warn("3D view:", error.message);
    }
  }

  sync(state) {
    this.clock = { t: state.t, playing: state.playing, rate: state.rate, start: state.start, end: state.end, at: performance.now() };
    this.play.textContent = state.playing ? "❚❚ pause" : "▶ play";
    this.root.dataset.samples = state.samples;
    this.root.dataset.title = state.title;
    this.root.dataset.ghost = state.ghost ? "1" : "";
    this.caption.textContent = !state.title ? "" : state.ghost
      ? `${state.title}: the simulated arm (solid) and the desired motion (translucent blue), ${state.samples} samples`
      : state.samples > 1 ? `${state.title}: the motion, ${state.samples} samples` : `${state.title}: one pose`;
  }

  now() {
    const c = this.clock;
    if (!c.playing || c.end <= c.start) return Math.min(Math.max(c.t, c.start), c.end);
    const elapsed = c.t - c.start + ((performance.now() - c.at) / 1000) * c.rate;
    return c.start + (elapsed % (c.end - c.start));
  }

  // Presentation mode (present.js): large labels, the arm framed again for the grown frame,
  // once the page's layout has settled (the camera reads the frame's new aspect).
  present(on) {
    if (!this.session) return;
    clearTimeout(this.presentTimer);
    this.presentTimer = setTimeout(() => this.send({ presenting: Boolean(on) }), 400);
  }

  toggle() {
    this.send({ playing: !this.clock.playing, t: this.now() });
  }

  scrubTo(value) {
    const c = this.clock;
    const t = c.start + ((c.end - c.start) * value) / 1000;
    this.clock = { ...c, t, playing: false, at: performance.now() };
    this.seek(t);
  }

  seekTime(t) {
    this.clock = { ...this.clock, t, playing: false, at: performance.now() };
    this.seek(t);
  }

  frame() {
    const t = this.now();
    const c = this.clock;
    if (c.end > c.start && document.activeElement !== this.slider) {
      this.slider.value = String(Math.round((1000 * (t - c.start)) / (c.end - c.start)));
    }
    if (t !== this.lastShown) {
      this.lastShown = t;
      this.readout.textContent = `t = ${t.toFixed(3)} s`;
      this.onTime?.(t);
    }
    requestAnimationFrame(() => this.frame());
  }
}

// kinds: the vocabulary's term_kinds, the colours of the bars the server draws; absent: the
// ids of those the arm has no term of (no bar of theirs ever grows), named apart.
export function legend(root, kinds, absent = []) {
  const missing = kinds.filter((k) => absent.includes(k.id));
  root.append(el("div", { class: "legend", id: "view-legend" }, ...kinds.filter((k) => !absent.includes(k.id)).map((k) =>
    el("span", { class: "key", "data-kind": k.id, title: k.formula || "" },
      el("i", { class: "swatch", style: `background:${k.colour}` }), k.label)),
  ...(missing.length ? [el("span", { class: "hint", id: "view-legend-absent", "data-kinds": missing.map((k) => k.id).join(" ") },
    `not in this arm: ${missing.map((k) => k.label).join(", ")}`)] : []),
  el("span", { class: "hint" }, "bars along each joint axis: term / largest |term| of that joint")));
  return $("#view-legend", root);
}
