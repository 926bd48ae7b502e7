"""The 3D view across processes (docs/deployment.md, "The full deployment").

Node-prefixed ids (TERMSCOPE_NODE), the view-only app of ``termscope view``, and a real
``termscope view`` beside a real ``termscope serve`` with TERMSCOPE_VIEW=0: the view's
sessions are served by the view process alone, stay isolated from each other, and outlive
the API process (kill -9).
"""

from __future__ import annotations

import asyncio
import os
import re
import signal
import subprocess
import sys
import time
import types
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
import websockets
import websockets.asyncio.client
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from app.cli import main
from app.server import create_app
from app.view.service import ViewService
from app.view.standalone import create_view_app
from app.web.ids import new_id
from app.web.queue import rq_job_id
from app.web.settings import Settings
from tests.web.helpers import ROOT, free_port, make_settings

SUBPROTOCOL = ["viser-v1.1.1"]
TOKEN = r"[A-Za-z0-9_-]{16}"  # secrets.token_urlsafe(12): never a "."


# -- ids ----------------------------------------------------------------------------------------
def test_ids_are_node_dot_token_with_a_node_and_as_before_without() -> None:
    assert re.fullmatch(rf"m1\.{TOKEN}", new_id("m1"))
    assert re.fullmatch(TOKEN, new_id(""))
    assert re.fullmatch(rf"m1\.{TOKEN}", ViewService(node="m1").create_session().id)
    assert re.fullmatch(TOKEN, ViewService().create_session().id)


def test_an_rq_job_id_takes_a_node_prefixed_id() -> None:
    from rq.job import validate_job_id

    validate_job_id(rq_job_id("m1.aB_-x"))  # RQ refuses a "." in its ids
    assert rq_job_id("m1.aB_-x") == "termscope-m1_aB_-x"
    assert rq_job_id("aB_-x") == "termscope-aB_-x"  # without a node: as before


@pytest.mark.parametrize("command", ["serve", "view"])
@pytest.mark.parametrize("value", ["M1", "m.1", "m-1", "m_1", "a" * 17, " m1"])
def test_a_bad_node_name_exits_2_naming_the_setting(command, value, monkeypatch, capsys,
                                                    tmp_path: Path) -> None:
    monkeypatch.setenv("TERMSCOPE_NODE", value)
    monkeypatch.setenv("TERMSCOPE_DATA_DIR", str(tmp_path))
    assert main([command, "--port", "0"]) == 2
    error = capsys.readouterr().err
    assert error.startswith(f"termscope {command}: setting TERMSCOPE_NODE: ")
    assert "1 to 16 characters of a-z and 0-9" in error and error.count("\n") == 1


def test_a_good_node_name_is_read(monkeypatch) -> None:
    monkeypatch.setenv("TERMSCOPE_NODE", "web07")
    assert Settings().node == "web07"
    monkeypatch.delenv("TERMSCOPE_NODE")
    assert Settings().node == ""


# -- the view-only app, in process -------------------------------------------------------------
@pytest.fixture(scope="module")
def view_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    settings = Settings(node="m1", data_dir=tmp_path_factory.mktemp("view"),
                        allowed_hosts="testserver,termscope.example")
    with TestClient(create_view_app(settings)) as client:
        yield client


def test_the_view_app_serves_the_view_routes_with_node_ids(view_client: TestClient) -> None:
    created = view_client.post("/api/view/sessions", json={})
    assert created.status_code == 201
    sid = created.json()["id"]
    assert re.fullmatch(rf"m1\.{TOKEN}", sid)
    assert created.json()["websocket_path"] == f"/viser/ws/{sid}"
    assert view_client.get(f"/api/view/sessions/{sid}").json()["id"] == sid
    assert view_client.put(f"/api/view/sessions/{sid}", json={"arm": "stanford"}).json()[
        "title"] == "Stanford arm"
    assert view_client.post(f"/api/view/sessions/{sid}/playback",
                            json={"playing": True}).json()["playing"] is True
    with view_client.websocket_connect(f"/viser/ws/{sid}", subprotocols=SUBPROTOCOL,
                                       headers={"Origin": "http://testserver"}) as ws:
        assert ws.receive_bytes()
    assert view_client.post(f"/api/view/sessions/{sid}/release").status_code == 204
    assert view_client.delete(f"/api/view/sessions/{sid}").status_code == 204
    assert view_client.get(f"/api/view/sessions/{sid}").status_code == 404
    assert view_client.get("/viser/").status_code == 200


def test_the_view_app_answers_health_and_nothing_but_the_view(view_client: TestClient) -> None:
    health = view_client.get("/api/view/health")
    assert health.status_code == 200
    assert health.json() == {"status": "ok", "node": "m1",
                             "sessions": len(view_client.app.state.view.sessions)}
    for path in ("/api/arms", "/api/health", "/", "/index.html", "/docs", "/openapi.json"):
        answer = view_client.get(path)
        assert answer.status_code == 404 and answer.json() == {"detail": "Not Found"}, path


def test_the_view_app_answers_errors_as_the_api_does(view_client: TestClient) -> None:
    sid = view_client.post("/api/view/sessions", json={}).json()["id"]
    bad = view_client.put(f"/api/view/sessions/{sid}", json={"arm": "no-such-arm"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"][:2] == ["body", "arm"]
    assert view_client.post("/api/view/sessions", content="{}",
                            headers={"Content-Type": "text/plain"}).status_code == 415
    refused = view_client.post("/api/view/sessions", json={},
                               headers={"Origin": "https://evil.example"})
    assert refused.status_code == 403 and "cross-origin" in refused.json()["detail"]
    assert view_client.get("/api/view/health").headers["x-content-type-options"] == "nosniff"


@pytest.mark.parametrize(("host", "origin", "accepted"), [
    ("termscope.example", "https://termscope.example", True),  # TLS ended by the proxy
    ("termscope.example:8443", "https://termscope.example:8443", True),  # Host $http_host
    ("termscope.example", "https://termscope.example:8443", False),  # port dropped: $host
    ("termscope.example", "https://evil.example", False),
])
def test_the_relay_checks_origin_against_the_host_a_proxy_passes(
        view_client: TestClient, host: str, origin: str, accepted: bool) -> None:
    """The relay's Origin check is the app's (app.web.guard.same_origin): the Host the proxy
    passes on must be the one the browser sent, port included unless it is the default."""
    sid = view_client.post("/api/view/sessions", json={}).json()["id"]
    url = f"/viser/ws/{sid}"
    headers = {"Host": host, "Origin": origin}
    if accepted:
        with view_client.websocket_connect(url, subprotocols=SUBPROTOCOL, headers=headers) as ws:
            assert ws.receive_bytes()
    else:
        with pytest.raises(WebSocketDisconnect) as closed, view_client.websocket_connect(
                url, subprotocols=SUBPROTOCOL, headers=headers) as ws:
            ws.receive_bytes()
        assert closed.value.code == 4403


# -- serve without the view --------------------------------------------------------------------
def test_serve_without_the_view_answers_404_json_for_every_view_route(tmp_path: Path) -> None:
    # without its lifespan (the routes need no worker): nothing to start or stop
    client = TestClient(create_app(make_settings(tmp_path, view=False)))
    for method, path in [("POST", "/api/view/sessions"), ("GET", "/api/view/health"),
                         ("GET", "/api/view/sessions/m1.abc"),
                         ("PUT", "/api/view/sessions/m1.abc"),
                         ("POST", "/api/view/sessions/m1.abc/release")]:
        answer = client.request(method, path, json={})
        assert answer.status_code == 404, (method, path)
        assert answer.json() == {"detail": "no 3D view in this process (TERMSCOPE_VIEW=0)"}
    assert client.get("/viser/").status_code == 404


def test_the_embedded_view_takes_the_node_too() -> None:
    from fastapi import FastAPI

    from app.view import install

    app = FastAPI()
    install(app, types.SimpleNamespace(view_port=0, node="m2"))
    assert app.state.view.node == "m2"
    assert app.state.view.create_session().id.startswith("m2.")


# -- real processes ----------------------------------------------------------------------------
def _environment(data_dir: Path, **values: str) -> dict[str, str]:
    env = {**os.environ, "TERMSCOPE_DATA_DIR": str(data_dir), "TERMSCOPE_WARM_LIBRARY": "0",
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           **values}
    env.pop("DATABASE_URL", None)
    return env


def _start(arguments: list[str], env: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "app.cli", *arguments], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)


def _until_up(process: subprocess.Popen, url: str, timeout: float = 90) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if httpx.get(url, timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            time.sleep(0.1)
        if process.poll() is not None:
            raise RuntimeError(f"{url}: {process.stderr.read().decode()}")
    raise RuntimeError(f"{url} did not answer")


def _kill(process: subprocess.Popen) -> None:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)


@pytest.fixture
def processes(tmp_path: Path) -> Iterator[tuple[str, str, subprocess.Popen]]:
    """A ``termscope view`` and a ``termscope serve`` (TERMSCOPE_VIEW=0) on one machine, node
    m1, each on a free loopback port, started side by side; (view URL, API URL, serve)."""
    view_port, api_port = free_port(), free_port()
    view = _start(["view", "--host", "127.0.0.1", "--port", str(view_port)],
                  _environment(tmp_path / "view", TERMSCOPE_NODE="m1"))
    serve = _start(["serve", "--host", "127.0.0.1", "--port", str(api_port)],
                   _environment(tmp_path / "api", TERMSCOPE_NODE="m1", TERMSCOPE_VIEW="0",
                                TERMSCOPE_DERIVATION_WORKERS="1"))
    try:
        view_url, api_url = f"http://127.0.0.1:{view_port}", f"http://127.0.0.1:{api_port}"
        _until_up(view, f"{view_url}/api/view/health")
        _until_up(serve, f"{api_url}/api/health")
        yield view_url, api_url, serve
    finally:
        _kill(serve)
        _kill(view)


def _camera() -> bytes:
    """A viser client's camera message, as the browser sends it once it has drawn its view:
    viser counts a client (and its session gets a scene for it) from the first one."""
    import msgspec.msgpack
    from viser._messages import ViewerCameraMessage

    message = ViewerCameraMessage(wxyz=(1.0, 0.0, 0.0, 0.0), position=(2.0, 0.0, 1.0), fov=1.0,
                                  near=0.01, far=100.0, image_height=300, image_width=500,
                                  look_at=(0.0, 0.0, 0.0), up_direction=(0.0, 0.0, 1.0))
    return msgspec.msgpack.encode(message.as_serializable_dict())


async def _connect(view_url: str, sid: str) -> websockets.asyncio.client.ClientConnection:
    """A viser client of the session through the relay, as the page's frame opens it (the
    page's Origin, viser's subprotocol): once viser's first message arrived, it sends its
    camera."""
    socket = await websockets.asyncio.client.connect(
        f"{view_url.replace('http', 'ws', 1)}/viser/ws/{sid}", subprotocols=SUBPROTOCOL,
        origin=view_url, max_size=None, open_timeout=20)
    assert socket.subprotocol == SUBPROTOCOL[0]
    assert await asyncio.wait_for(socket.recv(), 20)
    await socket.send(_camera())
    return socket


async def _clients(view: httpx.AsyncClient, sid: str, count: int, timeout: float = 20) -> int:
    """The session's viser clients, once they are ``count`` (or after ``timeout``): viser
    registers a client on its own loop, after its camera message."""
    deadline = time.monotonic() + timeout
    while True:
        clients = (await view.get(f"/api/view/sessions/{sid}")).json()["clients"]
        if clients == count or time.monotonic() > deadline:
            return clients
        await asyncio.sleep(0.05)


@pytest.mark.slow
def test_a_view_process_keeps_its_sessions_isolated_and_past_the_api_process(processes):
    view_url, api_url, serve = processes
    view, api = httpx.Client(base_url=view_url, timeout=20), httpx.Client(base_url=api_url,
                                                                         timeout=20)
    page = {"Origin": view_url}  # a browser's write: Origin is the page, the Host it sent
    # the API process has no view, and mints job ids with its node too
    assert api.post("/api/view/sessions", json={}).status_code == 404
    job = api.post("/api/derivations", json={"arm": "planar_2r"})
    assert job.status_code in {200, 202} and re.fullmatch(rf"m1\.{TOKEN}", job.json()["id"])
    assert api.get(f"/api/derivations/{job.json()['id']}").json()["id"] == job.json()["id"]

    first, second = (view.post("/api/view/sessions", json={}, headers=page).json()["id"]
                     for _ in range(2))
    assert re.fullmatch(rf"m1\.{TOKEN}", first) and re.fullmatch(rf"m1\.{TOKEN}", second)
    for sid, arm in ((first, "stanford"), (second, "puma560")):
        moved = view.put(f"/api/view/sessions/{sid}", headers=page,
                         json={"arm": arm, "t": [0, 0.5, 1], "q": [[0.1 * k] * 6
                                                                   for k in range(3)]})
        assert moved.status_code == 200 and moved.json()["samples"] == 3
    assert view.get(f"/api/view/sessions/{first}").json()["title"] == "Stanford arm"
    assert view.get(f"/api/view/sessions/{second}").json()["title"] == "PUMA 560"

    async def scenario() -> None:
        async with httpx.AsyncClient(base_url=view_url, timeout=20) as view:
            socket = await _connect(view_url, first)
            # a websocket for one session is counted on that session only
            assert await _clients(view, first, 1) == 1
            assert await _clients(view, second, 0, timeout=0) == 0
            _kill(serve)  # kill -9 of the API process and its workers: the view is elsewhere
            with pytest.raises(httpx.ConnectError):
                await view.get(f"{api_url}/api/health")
            await asyncio.wait_for(await socket.ping(), 20)  # the open websocket still relays
            state = (await view.get(f"/api/view/sessions/{first}")).json()
            assert state["title"] == "Stanford arm" and state["samples"] == 3
            again = await _connect(view_url, first)  # and a new one connects
            assert await _clients(view, first, 2) == 2
            other = await _connect(view_url, second)
            assert await _clients(view, second, 1) == 1
            assert await _clients(view, first, 2, timeout=0) == 2
            for each in (socket, again, other):
                await each.close()
            assert await _clients(view, first, 0) == 0

    asyncio.run(scenario())
    health = view.get("/api/view/health").json()
    assert health == {"status": "ok", "node": "m1", "sessions": 2}
