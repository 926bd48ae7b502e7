"""The viser server, the per-session scenes and the animation loop.

A *view session* belongs to one browser tab: the page creates it (POST /api/view/sessions),
sends it an arm and a motion (PUT), and embeds viser's client with a websocket URL that names
it (/viser/ws/<session>). Each viser client of that session gets its own scene in
``client.scene``; the loop thread moves every scene to the sample its session's playback
clock is at, at up to ``fps`` frames per second, sleeping between frames.

Limits: at most ``max_sessions`` sessions in all and ``per_client`` per client
(app.web.clients: the peer host), ``viewers`` relayed websockets per session; a session is
released ``release_seconds`` after its tab closed (the page's pagehide beacon, or its last
websocket closing), unless the page comes back (a reload asks for it again) and expires after
``idle_seconds`` without a request or a viewer. The loop thread sweeps them each second.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
import warnings
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import parse_qs, urlsplit

import numpy as np

from app.dynamics.arm import Arm
from app.view.geometry import Glyphs, build_glyphs, magnitudes_from_forces
from app.view.scene import ArmScene
from app.web.ids import new_id

log = logging.getLogger(__name__)

MAX_SESSIONS = 100
SESSIONS_PER_CLIENT = 6
VIEWERS_PER_SESSION = 4
SESSION_IDLE_SECONDS = 600.0
RELEASE_SECONDS = 30.0
MAX_VIEW_SAMPLES = 1000
"""Samples kept for drawing: a longer motion is shown at evenly spaced samples (the plots keep
every sample; 1000 frames are more than a 30 s motion needs at 30 fps)."""


FILL_LIGHT = ((235, 240, 255), (120, 110, 100), 1.6)
"""The hemisphere light (sky colour, ground colour, intensity) that stands in for viser's
environment map: the sides of the bars turned from the default lights stay readable."""


def configure_lighting(scene: Any) -> None:
    """Light every scene without viser's environment map and without shadows.

    Both cost seconds on software WebGL (SwiftShader, a machine without a GPU): the map's
    prefiltering (PMREM, 256 GGX samples per texel) and the cascaded shadow maps run in the
    GPU process, which draws the page too, so the page's own frames wait for them: a CDP
    trace on a busy 2-core machine showed the page's frame swap waiting 24–27 s on the GPU's
    finish while viser prefiltered its map, the threshold slider's first step after an
    analysis with it. A glyph diagram needs neither: the default lights without
    shadows and a hemisphere fill.
    ``scene`` is the server's (broadcast to every client, first on connect)."""
    scene.configure_environment_map(hdri=None)
    scene.configure_default_lights(enabled=True, cast_shadow=False)
    sky, ground, intensity = FILL_LIGHT
    scene.add_light_hemisphere("/fill", sky_color=sky, ground_color=ground, intensity=intensity)


@dataclass
class Playback:
    """A clock: time ``t`` at wall time ``wall``, advancing at ``rate`` while playing."""

    playing: bool = False
    t: float = 0.0
    rate: float = 1.0
    wall: float = field(default_factory=time.monotonic)

    def time(self, start: float, end: float, now: float | None = None) -> float:
        """Motion time now, looping over [start, end]."""
        if not self.playing or end <= start:
            return min(max(self.t, start), end)
        now = time.monotonic() if now is None else now
        elapsed = self.t - start + (now - self.wall) * self.rate
        return start + elapsed % (end - start)


@dataclass
class _Client:
    handle: Any
    scene: ArmScene | None = None
    version: int = -1
    presenting: bool = False  # the session's presenting its scene was drawn for


class SessionLimitError(OverflowError):
    """No more view sessions: for everyone (``per_client`` False, 503) or this client (429)."""

    def __init__(self, message: str, per_client: bool) -> None:
        super().__init__(message)
        self.per_client = per_client


@dataclass
class ViewSession:
    """One browser tab's arm, motion and playback clock, and its viser clients."""

    id: str
    client: str = ""  # who created it (per_client)
    viewers: int = 0  # websockets relayed to it now
    orphaned: float | None = None  # when its last viewer left (monotonic), None while one is on
    glyphs: Glyphs | None = None
    ghost: Glyphs | None = None  # a second motion at the same samples, drawn translucent
    presenting: bool = False  # the page presents (large labels, the camera framed again)
    title: str = ""
    joint_types: str = ""
    version: int = 0
    playback: Playback = field(default_factory=Playback)
    clients: dict[int, _Client] = field(default_factory=dict)
    touched: float = field(default_factory=time.monotonic)
    frames: int = 0  # scene updates sent to this session's clients

    def bounds(self) -> tuple[float, float]:
        if self.glyphs is None:
            return 0.0, 0.0
        return float(self.glyphs.t[0]), float(self.glyphs.t[-1])

    def state(self) -> dict[str, Any]:
        start, end = self.bounds()
        now = self.playback.time(start, end)
        return {"id": self.id, "title": self.title, "n": len(self.joint_types),
                "samples": 0 if self.glyphs is None else self.glyphs.count,
                "start": start, "end": end, "t": now, "playing": self.playback.playing,
                "rate": self.playback.rate, "clients": len(self.clients),
                "drawn": sum(1 for c in self.clients.values()
                             if c.scene is not None and c.version == self.version
                             and c.scene.shown >= 0),
                "index": None if self.glyphs is None else self.glyphs.index_at(now),
                "ghost": self.ghost is not None, "presenting": self.presenting,
                "version": self.version, "frames": self.frames}


def session_of_client(server: Any, client: Any) -> str | None:
    """The ``session`` query parameter of the websocket URL a viser client connected with.

    viser 1.1 has no public API for a client's URL (viser.md); this reads the websocket
    request through the server's private connection table and is the only private access.
    """
    try:
        connection = server._websock_server._live_connections[client.client_id]
        path = connection.request.path
    except (AttributeError, KeyError):  # pragma: no cover - a viser without that table
        return None
    values = parse_qs(urlsplit(path).query).get("session")
    return values[0] if values else None


class ViewService:
    """Owns the ViserServer (127.0.0.1), the sessions and the animation loop thread."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, fps: float = 60.0, *,
                 max_sessions: int = MAX_SESSIONS, per_client: int = SESSIONS_PER_CLIENT,
                 viewers: int = VIEWERS_PER_SESSION, idle_seconds: float = SESSION_IDLE_SECONDS,
                 release_seconds: float = RELEASE_SECONDS, node: str = "") -> None:
        """``node``: the prefix of the session ids (``<node>.<token>``, app/web/ids.py), by
        which a proxy routes a session's requests and websocket to this process."""
        self.host, self.requested_port, self.fps = host, port, fps
        self.node = node
        self.max_sessions, self.per_client, self.max_viewers = max_sessions, per_client, viewers
        self.idle_seconds, self.release_seconds = idle_seconds, release_seconds
        self.server: Any = None
        self.sessions: dict[str, ViewSession] = {}
        self.lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.frames = 0            # scene updates sent (one per client per new sample)
        self.update_seconds = 0.0  # Python time spent in those updates
        self.ticks = 0

    # --- lifecycle -------------------------------------------------------------------------
    def start(self) -> None:
        import viser

        # A browser that closes mid-frame: viser warns for each update it can no longer deliver.
        warnings.filterwarnings("ignore", message="Queued a SceneNodeUpdateMessage on a closed")

        self.server = viser.ViserServer(host=self.host, port=self.requested_port, verbose=False)
        self.server.scene.world_axes.visible = False
        configure_lighting(self.server.scene)
        self.server.gui.configure_theme(control_width="small", show_logo=False,
                                        show_share_button=False)
        # A browser may ask viser for a public share tunnel (ShareUrlRequest); never open one.
        self.server.request_share_url = lambda *args, **kwargs: None
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(self._on_disconnect)
        self._stop.clear()
        self._thread = threading.Thread(target=self._loop, name="termscope-view", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self.server is not None:
            self.server.stop()
            self.server = None

    @property
    def port(self) -> int:
        return int(self.server.get_port())

    # --- sessions --------------------------------------------------------------------------
    def create_session(self, client: str = "") -> ViewSession:
        """A new session of ``client``; SessionLimitError past a cap."""
        with self.lock:
            self.expire()
            mine = sum(1 for s in self.sessions.values() if s.client == client)
            if mine >= self.per_client:
                raise SessionLimitError(
                    f"at most {self.per_client} view sessions per client "
                    "(TERMSCOPE_VIEW_SESSIONS_PER_CLIENT); close a tab of this page",
                    per_client=True)
            if len(self.sessions) >= self.max_sessions:
                raise SessionLimitError(f"too many view sessions (at most {self.max_sessions}, "
                                        "TERMSCOPE_VIEW_SESSIONS)", per_client=False)
            session = ViewSession(id=new_id(self.node), client=client)
            self.sessions[session.id] = session
            return session

    def attach_viewer(self, session_id: str) -> str | None:
        """Count a websocket on the session; the reason it is refused, or None."""
        with self.lock:
            session = self.sessions.get(session_id)
            if session is None:
                return "unknown view session"
            if session.viewers >= self.max_viewers:
                return (f"at most {self.max_viewers} viewers per view session "
                        "(TERMSCOPE_VIEW_VIEWERS_PER_SESSION)")
            session.viewers += 1
            session.orphaned = None
            session.touched = time.monotonic()
            return None

    def detach_viewer(self, session_id: str) -> None:
        """A websocket of the session closed: the last one starts the release clock."""
        with self.lock:
            session = self.sessions.get(session_id)
            if session is None:
                return
            session.viewers = max(0, session.viewers - 1)
            session.touched = time.monotonic()
            if session.viewers == 0:
                session.orphaned = session.touched

    def get(self, session_id: str) -> ViewSession | None:
        """The session, touched; a request for it (only its tab knows the id) cancels a
        pending release: a reloaded page asks for its session again."""
        with self.lock:
            session = self.sessions.get(session_id)
            if session is not None:
                session.touched = time.monotonic()
                session.orphaned = None
            return session

    def release(self, session_id: str) -> bool:
        """The tab went (pagehide): the session goes ``release_seconds`` from now unless the
        page comes back (a reload asks for it, or connects a viewer)."""
        with self.lock:
            session = self.sessions.get(session_id)
            if session is None:
                return False
            session.orphaned = time.monotonic()
            return True

    def delete(self, session_id: str) -> bool:
        with self.lock:
            return self.sessions.pop(session_id, None) is not None

    def set_motion(self, session_id: str, arm: Arm, t: np.ndarray, q: np.ndarray,
                   forces: list[dict] | None = None, ghost_q: np.ndarray | None = None
                   ) -> ViewSession:
        """Give a session an arm, its samples and (optionally) the term series per joint,
        and a second motion ``ghost_q`` at the same instants, drawn as a translucent arm
        (the Control tab: the simulated q solid, the desired q as the ghost)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        q = np.atleast_2d(np.asarray(q, dtype=float))
        magnitudes = magnitudes_from_forces(forces, arm.n, t.shape[0])
        if ghost_q is not None:
            ghost_q = np.atleast_2d(np.asarray(ghost_q, dtype=float))
            if ghost_q.shape != q.shape:
                raise ValueError(f"ghost_q: {ghost_q.shape[0]} x {ghost_q.shape[1]} values for "
                                 f"{q.shape[0]} samples of {q.shape[1]} joints")
        if t.shape[0] > MAX_VIEW_SAMPLES:
            keep = np.unique(np.linspace(0, t.shape[0] - 1, MAX_VIEW_SAMPLES).round().astype(int))
            t, q, magnitudes = t[keep], q[keep], magnitudes[keep]
            ghost_q = None if ghost_q is None else ghost_q[keep]
        glyphs = build_glyphs(arm, t, q, magnitudes)
        ghost = None if ghost_q is None else build_glyphs(arm, t, ghost_q)
        if ghost is not None:  # the camera frames both arms at every sample
            bounds = np.stack([np.minimum(glyphs.bounds[0], ghost.bounds[0]),
                               np.maximum(glyphs.bounds[1], ghost.bounds[1])])
            glyphs = dataclasses.replace(glyphs, bounds=bounds)
        with self.lock:
            session = self.sessions.get(session_id)
            if session is None:
                raise KeyError(session_id)
            session.glyphs, session.title, session.joint_types = glyphs, arm.name, arm.joint_types
            session.ghost = ghost
            session.version += 1
            session.playback = Playback(playing=session.playback.playing, t=float(t[0]),
                                        rate=session.playback.rate)
            session.touched = time.monotonic()
            return session

    def set_playback(self, session_id: str, *, playing: bool | None = None,
                     t: float | None = None, rate: float | None = None,
                     presenting: bool | None = None) -> ViewSession:
        """Play, pause, seek or change speed; the clock restarts from the current time.
        ``presenting`` redraws the scene with large labels (or the page's) and frames it
        again: the page's view has just grown to most of the screen, or shrunk back."""
        with self.lock:
            session = self.sessions.get(session_id)
            if session is None:
                raise KeyError(session_id)
            if presenting is not None and presenting != session.presenting:
                session.presenting = presenting
                session.version += 1
            start, end = session.bounds()
            now = time.monotonic()
            current = session.playback.time(start, end, now)
            session.playback = Playback(
                playing=session.playback.playing if playing is None else playing,
                t=current if t is None else min(max(float(t), start), end),
                rate=session.playback.rate if rate is None else float(rate), wall=now)
            session.touched = now
            return session

    def expire(self, now: float | None = None) -> int:
        """Drop the sessions idle too long, or released or left by their last viewer
        ``release_seconds`` ago (none came back); how many."""
        now = time.monotonic() if now is None else now
        with self.lock:
            gone = [key for key, s in self.sessions.items() if s.viewers == 0 and (
                s.touched < now - self.idle_seconds or
                (s.orphaned is not None and s.orphaned < now - self.release_seconds))]
            for key in gone:
                del self.sessions[key]
            return len(gone)

    # --- viser clients ---------------------------------------------------------------------
    def _on_connect(self, client: Any) -> None:
        session_id = session_of_client(self.server, client)
        with self.lock:
            session = self.sessions.get(session_id or "")
            if session is None:
                client.scene.add_label("/nosession", "no view session", position=(0, 0, 0))
                return
            session.clients[client.client_id] = _Client(client)

    def _on_disconnect(self, client: Any) -> None:
        with self.lock:
            for session in self.sessions.values():
                session.clients.pop(client.client_id, None)

    # --- animation -------------------------------------------------------------------------
    def tick(self) -> int:
        """Bring every client's scene to its session's current sample; return updates made."""
        updates = 0
        with self.lock:
            # a session's glyphs, ghost and version read together (set_motion sets them so)
            work = [(s, s.glyphs, s.ghost, s.version, list(s.clients.values()))
                    for s in self.sessions.values() if s.clients]
        for session, glyphs, ghost, version, clients in work:
            if glyphs is None:
                continue
            start, end = session.bounds()
            k = glyphs.index_at(session.playback.time(start, end))
            for entry in clients:
                began = time.perf_counter()
                try:
                    if entry.scene is None or entry.version != version:
                        # framed again for a client's first scene and when presenting changed
                        first = entry.scene is None or entry.presenting != session.presenting
                        entry.presenting = session.presenting
                        if entry.scene is not None:
                            entry.scene.remove()
                        entry.scene = ArmScene(entry.handle, glyphs, session.joint_types,
                                               session.title, aim_camera=first, ghost=ghost,
                                               large=session.presenting)
                        entry.version = version
                        entry.scene.shown = -1
                    if entry.scene.shown != k:
                        began = time.perf_counter()
                        entry.scene.show(k)
                        updates += 1
                        self.frames += 1
                        session.frames += 1
                        self.update_seconds += time.perf_counter() - began
                except Exception:  # a client that went away mid-update
                    log.debug("view update failed", exc_info=True)
        return updates

    def _loop(self) -> None:
        period = 1.0 / self.fps
        swept = time.monotonic()
        while not self._stop.is_set():
            began = time.perf_counter()
            self.tick()
            self.ticks += 1
            if time.monotonic() - swept >= 1.0:
                swept = time.monotonic()
                self.expire(swept)
            self._stop.wait(max(period - (time.perf_counter() - began), 0.002))
