"""/api/view/...: view sessions (arm, motion, term series) and their playback clock.

State-changing requests with a body must say ``Content-Type: application/json`` (else 415):
a form or ``text/plain`` POST is what another site can send without a CORS preflight. The
release endpoint takes no body (the page's ``navigator.sendBeacon`` on pagehide); the
session id, unguessable, is what it needs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi import APIRouter, Depends, HTTPException, Request
from pydantic import BaseModel, Field

from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.view.service import SessionLimitError
from app.web.clients import client_of, is_json
from app.web.deps import resolve_arm
from app.web.schemas import ArmRef, FiniteFloat, ViewForce

MAX_SAMPLES = 20_000


class MotionBody(BaseModel):
    """What the 3D view shows: an arm, and either samples (t, q) or one pose; with samples,
    optionally a second motion ``ghost_q`` at the same instants, drawn as a translucent arm
    (the Control tab's desired motion beside the simulated one)."""

    arm: ArmRef
    t: list[FiniteFloat] | None = Field(default=None, max_length=MAX_SAMPLES)
    q: list[list[FiniteFloat]] | None = Field(default=None, max_length=MAX_SAMPLES)
    ghost_q: list[list[FiniteFloat]] | None = Field(default=None, max_length=MAX_SAMPLES)
    pose: list[FiniteFloat] | str | None = None
    forces: list[ViewForce] | None = Field(default=None, max_length=16)


class PlaybackBody(BaseModel):
    playing: bool | None = Field(default=None, strict=True)
    t: FiniteFloat | None = None
    rate: FiniteFloat | None = Field(default=None, gt=0, le=100)
    presenting: bool | None = Field(default=None, strict=True, description=(
        "the page presents the Paper walk: large labels, the camera framed again"))


def _error(loc: list[Any], msg: str) -> FieldError:
    """422 at ``loc`` (from "body"), answered as every FieldError is."""
    return FieldError(tuple(loc[1:]), msg)


def json_body(request: Request) -> None:
    """415 unless the request says its body is JSON."""
    if not is_json(request.headers):
        given = request.headers.get("content-type") or "none"
        raise HTTPException(status_code=415,
                            detail=f"send the body as application/json (Content-Type: "
                                   f"{given[:60]})")


JSON_ONLY = [Depends(json_body)]


def samples_of(body: MotionBody, arm: Arm) -> tuple[np.ndarray, np.ndarray]:
    """(t, q) from the body: given samples, a pose (name or values), the home pose or zeros."""
    if body.q is not None:
        q = np.asarray(body.q, dtype=float)
        if q.ndim != 2 or q.shape[1] != arm.n:
            raise _error(["body", "q"], f"give {arm.n} values per sample")
        t = np.asarray(body.t if body.t is not None else np.arange(q.shape[0]), dtype=float)
        if t.shape != (q.shape[0],):
            raise _error(["body", "t"], f"{t.shape[0]} times for {q.shape[0]} samples")
        if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
            raise _error(["body", "t"], "times must increase")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(t))):
            raise _error(["body", "q"], "values must be finite")
        return t, q
    pose = body.pose
    if isinstance(pose, str):
        if pose not in arm.poses:
            raise _error(["body", "pose"], f"the arm has no pose {pose!r}")
        pose = list(arm.poses[pose])
    if pose is None:
        pose = list(arm.poses.get("home", [0.0] * arm.n))
    if len(pose) != arm.n:
        raise _error(["body", "pose"], f"give {arm.n} values")
    return np.zeros(1), np.asarray([pose], dtype=float)


def ghost_of(body: MotionBody, arm: Arm, count: int) -> np.ndarray | None:
    """The ghost's joint values (``count`` rows of n, as ``q``), or a 422 at ghost_q."""
    if body.ghost_q is None:
        return None
    if body.q is None:
        raise _error(["body", "ghost_q"], "give it with the samples q it is drawn beside")
    ghost = np.asarray(body.ghost_q, dtype=float)
    if ghost.ndim != 2 or ghost.shape != (count, arm.n):
        raise _error(["body", "ghost_q"], f"give {count} samples of {arm.n} values, as q")
    return ghost


def forces_of(body: MotionBody, arm: Arm, count: int) -> list[dict[str, Any]] | None:
    """The forces (schema-checked: joint an integer, series finite numbers) checked against
    the arm and the samples, as plain data for the scene; 422 naming the entry."""
    if body.forces is None:
        return None
    out = []
    for index, force in enumerate(body.forces):
        if force.joint > arm.n:
            raise _error(["body", "forces", index, "joint"],
                         f"joint {force.joint}: the arm has joints 1..{arm.n}")
        for kind, series in force.by_kind.items():
            if len(series) != count:
                raise _error(["body", "forces", index, "by_kind", kind],
                             f"{len(series)} values for {count} samples")
        out.append({"joint": force.joint, "by_kind": dict(force.by_kind)})
    return out


def view_router(get_service: Any) -> APIRouter:
    router = APIRouter(prefix="/api/view", tags=["view"])

    def session_or_404(session_id: str) -> Any:
        session = get_service().get(session_id)
        if session is None:
            raise HTTPException(status_code=404, detail="unknown view session")
        return session

    @router.post("/sessions", status_code=201, dependencies=JSON_ONLY)
    def create_session(request: Request) -> dict[str, Any]:
        """A session for one tab; 429 past this client's cap, 503 past the global one."""
        try:
            session = get_service().create_session(client_of(request))
        except SessionLimitError as error:
            raise HTTPException(status_code=429 if error.per_client else 503,
                                detail=str(error), headers={"Retry-After": "60"}) from None
        return {**session.state(), "websocket_path": f"/viser/ws/{session.id}"}

    @router.post("/sessions/{session_id}/release", status_code=204)
    def release_session(session_id: str) -> None:
        """The tab closed (sendBeacon on pagehide, no body): the session goes after the
        release grace period, unless the page is back (a reload) by then."""
        if not get_service().release(session_id):
            raise HTTPException(status_code=404, detail="unknown view session")

    @router.get("/sessions/{session_id}")
    def get_session(session_id: str) -> dict[str, Any]:
        return session_or_404(session_id).state()

    @router.put("/sessions/{session_id}", dependencies=JSON_ONLY)
    def put_motion(session_id: str, body: MotionBody) -> dict[str, Any]:
        session_or_404(session_id)
        arm = resolve_arm(body.arm)  # the API's one rule: 422 at body.arm naming the library
        t, q = samples_of(body, arm)
        forces = forces_of(body, arm, t.shape[0])
        ghost = ghost_of(body, arm, t.shape[0])
        try:
            session = get_service().set_motion(session_id, arm, t, q, forces, ghost)
        except (ValueError, TypeError, KeyError) as error:
            raise _error(["body", "forces"], str(error)) from None
        return session.state()

    @router.post("/sessions/{session_id}/playback", dependencies=JSON_ONLY)
    def playback(session_id: str, body: PlaybackBody) -> dict[str, Any]:
        session_or_404(session_id)
        return get_service().set_playback(session_id, playing=body.playing, t=body.t,
                                          rate=body.rate, presenting=body.presenting).state()

    @router.delete("/sessions/{session_id}", status_code=204)
    def delete_session(session_id: str) -> None:
        if not get_service().delete(session_id):
            raise HTTPException(status_code=404, detail="unknown view session")

    @router.get("/health")
    def health() -> dict[str, Any]:
        """This process's view: its node name (TERMSCOPE_NODE, "" when unset) and sessions;
        a proxy's health check (it starts the viser server if it was not yet)."""
        service = get_service()
        with service.lock:
            count = len(service.sessions)
        return {"status": "ok", "node": service.node, "sessions": count}

    @router.get("/stats")
    def stats() -> dict[str, Any]:
        """Scene updates sent and their mean Python cost (for measuring frame rates)."""
        service = get_service()
        frames = service.frames
        return {"frames": frames, "ticks": service.ticks, "sessions": len(service.sessions),
                "mean_update_ms": 1000 * service.update_seconds / frames if frames else None}

    return router


def absent_router() -> APIRouter:
    """/api/view/... of a server without the view (TERMSCOPE_VIEW=0): a JSON 404 that says
    so, for every method (else a POST would reach the static files' 405); the page shows "no
    3D view" in its panel. Behind a proxy these paths go to a ``termscope view`` process."""
    router = APIRouter()

    @router.api_route("/api/view/{rest:path}", include_in_schema=False,
                      methods=["GET", "HEAD", "POST", "PUT", "PATCH", "DELETE"])
    def no_view(rest: str) -> None:
        raise HTTPException(status_code=404, detail="no 3D view in this process "
                                                    "(TERMSCOPE_VIEW=0)")

    return router
