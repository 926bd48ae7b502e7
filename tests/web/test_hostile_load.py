"""Hostile requests under load, and what stays bounded: one client cannot lock the 3D view
for everyone (forged cross-origin posts refused, sessions capped per client and expiring),
viewers per session are capped, one client cannot fill the derivation queue (many names of
one arm are one job), a hopeless derivation is refused at once by its estimate instead of
holding a worker for the whole time limit, a client that gives up leaves no job running,
and ``termscope serve`` caps glibc's malloc arenas. Single hostile requests are in
test_hostile.py."""

from __future__ import annotations

import asyncio
import copy
import json
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from app.arm_files import library_arms, load_arm
from app.dynamics.arm import Arm
from app.dynamics.estimate import estimate
from app.server import create_app, limit_malloc_arenas
from app.view import install
from app.view.service import ViewService
from app.web.errors import install_error_handlers
from app.web.settings import Settings
from tests.random_arms import random_arm

from .helpers import make_settings

SUBPROTOCOL = ["viser-v1.1.1"]


def _puma8() -> dict:
    """An 8-joint arm: the PUMA 560 with its wrist joints 4 and 5 repeated (about 10 s to
    derive on the 2-core machine: it stays live while the requests come)."""
    arm = load_arm("puma560").model_dump(mode="json")
    arm["joints"] = arm["joints"] + copy.deepcopy(arm["joints"][3:5])
    arm.pop("poses")
    return arm


def _generic(n: int, seed: int = 7) -> dict:
    """A random arm whose every twist is generic (not a multiple of 90°)."""
    rng = np.random.default_rng(seed)
    arm = random_arm(rng, n, prismatic_probability=0.0).model_dump(mode="json")
    for joint in arm["joints"]:
        joint["alpha"] = float(rng.uniform(0.2, 1.3))
    arm["name"] = f"generic {n}"
    return arm


def _dense_urdf(n: int = 8, seed: int = 7) -> dict:
    """A random URDF-style arm with every origin's rpy and axis generic: the densest arms,
    estimated at about 16 s in the factored representation."""
    arm = random_arm(np.random.default_rng(seed), n, prismatic_probability=0.0,
                     form="transform").model_dump(mode="json")
    arm["name"] = f"dense urdf {n}"
    return arm


def _derivations(client: TestClient) -> list:
    return [job for job in client.app.state.pool._jobs.values() if job.task == "derivation"]


# -- the 3D view locked for everyone ----------------------------------------------------------
@pytest.fixture
def view_app() -> FastAPI:
    app = FastAPI()
    install_error_handlers(app)
    install(app, Settings(view_sessions_per_client=3, view_viewers_per_session=2,
                          view_release_seconds=0.0))
    return app


def test_one_client_cannot_lock_the_3d_view_for_everyone(view_app: FastAPI) -> None:
    with TestClient(view_app, client=("203.0.113.9", 4000)) as hostile, \
            TestClient(view_app, client=("198.51.100.2", 4000)) as other:
        # a forged cross-origin POST: Origin another site, text/plain body
        forged = hostile.post("/api/view/sessions", content="{}",
                              headers={"Origin": "https://evil.example",
                                       "Content-Type": "text/plain"})
        assert forged.status_code in {403, 415}, forged.text  # 403: the global Origin check
        bare = hostile.post("/api/view/sessions")  # no Content-Type: a "simple" request too
        assert bare.status_code == 415 and "application/json" in bare.json()["detail"]
        service: ViewService = view_app.state.view
        assert not service.sessions
        # a per-client cap; everyone else still gets a view
        made = [hostile.post("/api/view/sessions", json={}) for _ in range(3)]
        assert [answer.status_code for answer in made] == [201, 201, 201]
        over = hostile.post("/api/view/sessions", json={})
        assert over.status_code == 429 and over.headers["retry-after"]
        assert "at most 3 view sessions per client" in over.json()["detail"]
        assert other.post("/api/view/sessions", json={}).status_code == 201
        # a tab that closes gives its session back (the page's pagehide beacon: no body),
        # after the grace period (0 s here) in which a reload would ask for it again
        sid = made[0].json()["id"]
        assert hostile.post(f"/api/view/sessions/{sid}/release").status_code == 204
        _until_gone(service, sid)
        assert hostile.post("/api/view/sessions", json={}).status_code == 201
        # a websocket from another origin is refused before it is relayed
        sid = made[1].json()["id"]
        with pytest.raises(WebSocketDisconnect) as closed, hostile.websocket_connect(
                f"/viser/ws/{sid}", subprotocols=SUBPROTOCOL,
                headers={"Origin": "https://evil.example"}) as socket:
            socket.receive_bytes()
        assert closed.value.code == 4403
        assert service.sessions[sid].viewers == 0


def _until_gone(service: ViewService, sid: str) -> None:
    """Until the view's loop (it sweeps each second) has dropped the session."""
    deadline = time.monotonic() + 10
    while sid in service.sessions and time.monotonic() < deadline:
        time.sleep(0.05)
    assert sid not in service.sessions


def test_sessions_expire_in_minutes_and_when_their_last_viewer_left() -> None:
    assert Settings().view_idle_minutes == 10
    service = ViewService(idle_seconds=600, release_seconds=30)
    idle, watched, left = (service.create_session("a") for _ in range(3))
    assert service.attach_viewer(watched.id) is None
    assert service.attach_viewer(left.id) is None
    service.detach_viewer(left.id)
    now = time.monotonic()
    assert service.expire(now + 29) == 0  # a reload reconnects within the grace period
    assert service.expire(now + 31) == 1 and left.id not in service.sessions
    assert service.expire(now + 601) == 1 and idle.id not in service.sessions
    assert watched.id in service.sessions  # a session someone watches never expires
    released = service.create_session("a")
    assert service.release(released.id)
    assert service.get(released.id) is released  # the page reloaded: it asks for it again
    assert service.expire(time.monotonic() + 31) == 0 and released.id in service.sessions


# -- no cap on viewers per session ------------------------------------------------------------
def test_viewers_per_session_are_capped(view_app: FastAPI) -> None:
    with TestClient(view_app) as client:
        sid = client.post("/api/view/sessions", json={}).json()["id"]
        service: ViewService = view_app.state.view
        url = f"/viser/ws/{sid}"
        with client.websocket_connect(url, subprotocols=SUBPROTOCOL) as first, \
                client.websocket_connect(url, subprotocols=SUBPROTOCOL) as second:
            assert first and second and service.sessions[sid].viewers == 2
            with pytest.raises(WebSocketDisconnect) as closed, \
                    client.websocket_connect(url, subprotocols=SUBPROTOCOL) as third:
                third.receive_bytes()
            assert closed.value.code == 4429
            assert "at most 2 viewers per view session" in closed.value.reason
            assert service.sessions[sid].viewers == 2
        _until_gone(service, sid)  # the last viewer left: released (release_seconds = 0)


# -- one client fills the derivation queue ----------------------------------------------------
@pytest.fixture
def api(tmp_path: Path) -> Iterator[FastAPI]:
    yield create_app(make_settings(tmp_path, jobs_per_client=3, queue_size=32, workers=2))


def test_forty_names_of_one_arm_are_one_job_and_others_still_derive(api: FastAPI) -> None:
    arm = _puma8()
    with TestClient(api, client=("203.0.113.9", 4000)) as hostile, \
            TestClient(api, client=("198.51.100.2", 4000)) as other:
        answers = []
        for index in range(40):
            answers.append(hostile.post("/api/derivations",
                                        json={"arm": {**arm, "name": f"arm {index}"}}))
        assert {answer.status_code for answer in answers} == {202}
        assert len({answer.json()["id"] for answer in answers}) == 1
        assert len(_derivations(hostile)) == 1
        # the same structure with other values waits for that derivation, not a worker
        heavier = copy.deepcopy(arm)
        heavier["joints"][7]["mass"] = 9.0
        waiting = hostile.post("/api/derivations", json={"arm": heavier}).json()
        job = hostile.app.state.pool.get(waiting["id"])
        assert job.after is not None and job.after.id == answers[0].json()["id"]
        # everyone else: a library arm, zeros of another one
        assert other.post("/api/derivations", json={"arm": "stanford"}).status_code == 202
        assert other.post("/api/zeros", json={"arm": "planar_2r"}).status_code == 200
        # the hostile client has its 3 live jobs (two kinds, one shared by 40 names): no more
        third = hostile.post("/api/derivations", json={"arm": "scara"})
        assert third.status_code == 202
        over = hostile.post("/api/derivations", json={"arm": "cylindrical"})
        assert over.status_code == 429 and over.headers["retry-after"] == "5"
        assert "at most 3 derivations at once per client" in over.json()["detail"]
        # the shared job's result holds for every name; the waiting one re-based the model
        status = _follow(hostile, waiting["id"])
        assert status["status"] == "done" and status["result"]["n"] == 8
        named = hostile.post("/api/derivations", json={"arm": {**arm, "name": "arm 39"}})
        assert named.json()["cached"] is True
        described = hostile.get(f"/api/derivations/{named.json()['id']}").json()
        assert described["result"]["arm"] == "arm 39"


def _follow(client: TestClient, job_id: str) -> dict:
    """Follow a job's event stream to its end (a follower), then its status."""
    with client.stream("GET", f"/api/derivations/{job_id}/events") as stream:
        for line in stream.iter_lines():
            if line.startswith("data: ") and json.loads(line[6:])["status"] in {
                    "done", "failed", "cancelled"}:
                break
    return client.get(f"/api/derivations/{job_id}").json()


# -- hopeless derivations hold a worker for the full time limit -------------------------------
def test_the_default_time_limit_fits_a_page() -> None:
    settings = Settings()
    assert 10 <= settings.job_time_limit <= 60
    assert settings.jobs_per_client == 3 and settings.job_abandon_seconds <= 30


@pytest.mark.parametrize("path", ["/api/derivations", "/api/zeros"])
def test_a_hopeless_derivation_is_refused_at_once_with_an_estimate(tmp_path: Path,
                                                                        path: str) -> None:
    """Past the time limit by the estimate: refused before a worker is spent. In the factored
    representation no arm is near the default 60 s, so the limit here is 10 s
    and the arm the densest kind, URDF-style with every angle generic (estimated ~16 s)."""
    with TestClient(create_app(make_settings(tmp_path, job_time_limit=10.0))) as client:
        arm = _dense_urdf()
        answer = client.post(path, json={"arm": arm, "mode": "numeric"})
        assert answer.status_code == 422, answer.text
        detail = answer.json()["detail"][0]
        assert detail["loc"] == ["body", "arm"]
        assert "'dense urdf 8'" in detail["msg"] and "time limit of 10 s" in detail["msg"]
        assert "would take about" in detail["msg"]
        assert not _derivations(client)  # no worker was spent on it
        assert client.post(path, json={"arm": "puma560"}).status_code in {200, 202}


def test_a_generic_six_joint_arm_is_derived_now(tmp_path: Path) -> None:
    """An arm with 6 generic twists, which the expanded estimate would refuse, is derived,
    factored."""
    with TestClient(create_app(make_settings(tmp_path))) as client:
        answer = client.post("/api/derivations", json={"arm": _generic(6), "mode": "numeric"})
        assert answer.status_code == 202, answer.text
        status = _follow(client, answer.json()["id"])
        assert status["status"] == "done", status
        assert status["result"]["representation"] == "factored"
        zeros = client.post("/api/zeros", json={"arm": _generic(6), "mode": "numeric"})
        assert zeros.status_code == 200 and "D111" in zeros.json()["zero"]


def test_a_client_that_gives_up_leaves_no_job_running(tmp_path: Path) -> None:
    app = create_app(make_settings(tmp_path, job_abandon_seconds=0.5))
    arm = _puma8()  # about 10 s, far longer than the grace period
    with TestClient(app) as client:
        pool = client.app.state.pool
        left = client.post("/api/derivations", json={"arm": arm}).json()  # and never followed
        deadline = time.monotonic() + 30
        while not pool.get(left["id"]).final and time.monotonic() < deadline:
            time.sleep(0.05)  # pool.get, not GET: a status poll counts as interest
        job = pool.get(left["id"])
        assert job.status == "cancelled" and "abandoned" in job.error
        # a client that stays (follows the event stream) keeps its job to the end
        kept = client.post("/api/derivations", json={"arm": {**arm, "name": "again"}}).json()
        assert kept["id"] != left["id"]
        assert _follow(client, kept["id"])["status"] == "done"


# -- the benchmark's memory goal: malloc arenas capped in `termscope serve` -------------------
def test_serve_caps_malloc_arenas_unless_the_environment_does(monkeypatch) -> None:
    monkeypatch.setenv("MALLOC_ARENA_MAX", "4")
    assert limit_malloc_arenas() is False  # the operator's choice stands
    monkeypatch.delenv("MALLOC_ARENA_MAX")
    assert limit_malloc_arenas() is True  # glibc (Debian): mallopt accepted


def test_a_request_whose_client_left_stops_following_its_job(tmp_path: Path) -> None:
    """A client that gives up on ``POST /api/zeros`` (the connection closes while the
    derivation runs): the request stops following the job, which is then cancelled."""
    app = create_app(make_settings(tmp_path, job_abandon_seconds=0.5))
    body = json.dumps({"arm": _puma8(), "mode": "numeric"}).encode()
    scope = {"type": "http", "asgi": {"version": "3.0", "spec_version": "2.3"},
             "http_version": "1.1", "method": "POST", "scheme": "http", "path": "/api/zeros",
             "raw_path": b"/api/zeros", "query_string": b"", "root_path": "",
             "headers": [(b"host", b"test"), (b"content-type", b"application/json"),
                         (b"content-length", str(len(body)).encode())],
             "server": ("test", 80), "client": ("203.0.113.9", 50000)}

    async def call() -> list[dict]:
        sent: list[dict] = []
        messages = [{"type": "http.request", "body": body, "more_body": False}]

        async def receive() -> dict:
            if messages:
                return messages.pop(0)
            while not app.state.pool._jobs:  # until the derivation started
                await asyncio.sleep(0.05)
            await asyncio.sleep(0.3)
            return {"type": "http.disconnect"}  # the client closes the connection

        async def send(message: dict) -> None:
            sent.append(message)

        await asyncio.wait_for(app(scope, receive, send), 30)
        return sent

    try:
        sent = asyncio.run(call())
        assert sent[0]["status"] == 499  # nobody to answer
        (job,) = _derivations_of(app)
        deadline = time.monotonic() + 20
        while not job.final and time.monotonic() < deadline:
            time.sleep(0.05)
        assert job.status == "cancelled" and "abandoned" in job.error
    finally:
        app.state.pool.stop()
        app.state.store.close()


def _derivations_of(app: FastAPI) -> list:
    return [job for job in app.state.pool._jobs.values() if job.task == "derivation"]


def test_the_estimate_passes_every_library_arm_and_grows_with_generic_twists() -> None:
    limit = Settings().job_time_limit
    assert not any(estimate(load_arm(name)).hopeless(limit) for name in library_arms())
    arm = load_arm("puma560").model_dump(mode="json")
    arm.pop("poses")
    seconds = []
    for joint in range(4):  # one more generic twist each time: a larger factored graph
        arm["joints"][joint]["alpha"] = 0.7
        seconds.append(estimate(Arm.model_validate(arm)).seconds)
    assert seconds == sorted(seconds) and seconds[-1] > seconds[0]
    generic = estimate(Arm.model_validate(_generic(6)))  # factored: seconds
    assert generic.representation == "factored" and not generic.hopeless(limit)
    assert estimate(Arm.model_validate(_dense_urdf())).hopeless(10.0)
