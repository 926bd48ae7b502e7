"""``termscope serve --http-processes N`` (app/web/processes.py, app/web/forward.py): every
process answers on the port; a job or view session lives in the process that made it, and a
request for it through any other process is forwarded there; a derived model is shared through
the data folder; a killed process is started again while the others serve."""

from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from .helpers import free_port, start_server

ARM = "planar_2r"
MOTION = {"type": "sinusoid", "centre": 0, "amplitude": 0.5, "frequency": 0.5, "duration": 2.0,
          "samples": 50}


def _processes(data_dir: Path, deadline: float = 60.0) -> dict[str, dict[str, int]]:
    """processes.json once every process it lists answers on its own port."""
    end = time.monotonic() + deadline
    while time.monotonic() < end:
        try:
            listed = json.loads((data_dir / "processes.json").read_text())
            if all(httpx.get(f"http://127.0.0.1:{p['port']}/api/health", timeout=2)
                   .status_code == 200 for p in listed.values()):
                return listed
        except (OSError, ValueError, httpx.HTTPError):
            pass
        time.sleep(0.2)
    raise AssertionError("the processes did not all answer")


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[tuple[str, Path, dict[str, dict[str, int]]]]:
    data_dir = tmp_path_factory.mktemp("processes")
    port = free_port()
    process = start_server(data_dir, port, TERMSCOPE_HTTP_PROCESSES="2", TERMSCOPE_VIEW="1",
                           TERMSCOPE_COMPUTE_WORKERS="2", TERMSCOPE_DERIVATION_WORKERS="2")
    try:
        yield f"http://127.0.0.1:{port}", data_dir, _processes(data_dir)
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(30)
        except Exception:
            os.killpg(process.pid, signal.SIGKILL)


def _url(listed: dict, node: str) -> str:
    return f"http://127.0.0.1:{listed[node]['port']}"


def test_two_processes_each_with_its_node_name(server) -> None:
    _, _, listed = server
    assert sorted(listed) == ["p0", "p1"]
    assert len({p["pid"] for p in listed.values()}) == 2
    for node in listed:
        created = httpx.post(f"{_url(listed, node)}/api/derivations",
                             json={"arm": ARM, "mode": "numeric"})
        assert created.status_code == 202
        assert created.json()["id"].startswith(f"{node}.")


def test_a_derivation_is_followed_and_cancelled_through_the_other_process(server) -> None:
    _, _, listed = server
    job = httpx.post(f"{_url(listed, 'p0')}/api/derivations",
                     json={"arm": "stanford", "mode": "symbolic"}).json()["id"]
    other = _url(listed, "p1")
    status = httpx.get(f"{other}/api/derivations/{job}")
    assert status.status_code == 200 and status.json()["id"] == job
    with httpx.stream("GET", f"{other}/api/derivations/{job}/events", timeout=60) as events:
        assert events.status_code == 200
        assert events.headers["content-type"].startswith("text/event-stream")
        last = [line for line in events.iter_lines() if line.startswith("data:")][-1]
    assert json.loads(last[5:])["status"] == "done"
    # a job of p1's, cancelled through p0 while it may still run
    job = httpx.post(f"{other}/api/derivations", json={"arm": "puma560", "mode": "symbolic",
                                                     }).json()["id"]
    cancelled = httpx.delete(f"{_url(listed, 'p0')}/api/derivations/{job}", timeout=30)
    assert cancelled.status_code == 200 and cancelled.json()["id"] == job
    assert cancelled.json()["status"] in {"cancelled", "done"}
    # an id of p1's that p1 does not hold: its 404, through p0
    missing = httpx.get(f"{_url(listed, 'p0')}/api/derivations/p1.AAAAAAAAAAAAAAAA")
    assert missing.status_code == 404 and missing.json()["detail"] == "no such derivation"


def test_a_model_derived_by_one_process_is_not_derived_by_the_other(server) -> None:
    _, data_dir, listed = server
    arm = {**json.loads(httpx.get(f"{_url(listed, 'p0')}/api/arms/{ARM}").text)}
    arm["gravity"] = [0.0, 1.5, -9.81]  # a structure neither process has seen
    first = httpx.post(f"{_url(listed, 'p0')}/api/derivations",
                       json={"arm": arm, "mode": "symbolic"}).json()
    assert first["cached"] is False
    with httpx.stream("GET", f"{_url(listed, 'p0')}/api/derivations/{first['id']}/events",
                      timeout=60) as events:
        assert '"done"' in [line for line in events.iter_lines() if line][-1]
    deadline = time.monotonic() + 20  # the store is written in the background
    while True:
        second = httpx.post(f"{_url(listed, 'p1')}/api/derivations",
                            json={"arm": arm, "mode": "symbolic"}).json()
        if second["cached"] or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    assert second["cached"] is True and second["id"].startswith("p1.")
    assert (data_dir / "models.sqlite").stat().st_size > 0


def test_every_process_answers_analyses_alike(server) -> None:
    _, _, listed = server
    answers = [httpx.post(f"{_url(listed, node)}/api/significance",
                          json={"arm": ARM, "motion": MOTION}, timeout=60) for node in listed]
    assert [a.status_code for a in answers] == [200, 200]
    # each process derived the arm itself: its symbolic sums may be ordered otherwise, so the
    # float64 numbers may differ in their last bits (within one process: byte for byte)
    _assert_close(answers[0].json(), answers[1].json(), [])


def _assert_close(first, second, where: list) -> None:
    if isinstance(first, dict):
        assert isinstance(second, dict) and list(first) == list(second), where
        for key in first:
            _assert_close(first[key], second[key], [*where, key])
    elif isinstance(first, list):
        assert isinstance(second, list) and len(first) == len(second), where
        for index, (a, b) in enumerate(zip(first, second)):
            _assert_close(a, b, [*where, index])
    elif isinstance(first, float) and isinstance(second, float):
        assert first == pytest.approx(second, rel=1e-9, abs=1e-12), where
    else:
        assert first == second, where


def test_a_view_session_is_driven_and_relayed_through_the_other_process(server) -> None:
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    _, _, listed = server
    created = httpx.post(f"{_url(listed, 'p1')}/api/view/sessions", json={})
    assert created.status_code == 201
    sid = created.json()["id"]
    assert sid.startswith("p1.")
    other = _url(listed, "p0")
    put = httpx.put(f"{other}/api/view/sessions/{sid}", json={"arm": ARM})
    assert put.status_code == 200 and put.json()["id"] == sid
    ws_url = f"ws://127.0.0.1:{listed['p0']['port']}/viser/ws/{sid}"
    with connect(ws_url, subprotocols=["viser-v1.1.1"], additional_headers={"Origin": "null"},
                 open_timeout=20) as websocket:
        assert websocket.subprotocol == "viser-v1.1.1"
        assert isinstance(websocket.recv(timeout=20), bytes)  # viser's first messages, relayed
    with pytest.raises(InvalidStatus):  # another site's page: refused before the relay
        connect(ws_url, subprotocols=["viser-v1.1.1"],
                additional_headers={"Origin": "https://evil.example"}, open_timeout=20)
    with pytest.raises(InvalidStatus):  # an id of p1's it does not hold
        connect(f"ws://127.0.0.1:{listed['p0']['port']}/viser/ws/p1.AAAAAAAAAAAAAAAA",
                subprotocols=["viser-v1.1.1"], open_timeout=20)
    assert httpx.delete(f"{other}/api/view/sessions/{sid}").status_code == 204
    assert httpx.get(f"{_url(listed, 'p1')}/api/view/sessions/{sid}").status_code == 404


def test_a_killed_process_is_started_again_while_the_other_serves(server) -> None:
    base, data_dir, listed = server
    os.kill(listed["p1"]["pid"], signal.SIGKILL)
    for _ in range(20):  # the port keeps answering: p0 takes every connection meanwhile
        assert httpx.get(f"{base}/api/health", timeout=10).status_code == 200
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        again = _processes(data_dir)
        if again["p1"]["pid"] != listed["p1"]["pid"]:
            break
        time.sleep(0.5)
    assert again["p1"]["pid"] != listed["p1"]["pid"] and again["p1"]["port"] == listed["p1"]["port"]
    job = httpx.post(f"{_url(again, 'p1')}/api/derivations",
                     json={"arm": ARM, "mode": "numeric"}).json()["id"]
    assert httpx.get(f"{_url(again, 'p0')}/api/derivations/{job}").status_code == 200


def test_a_port_in_use_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch) -> None:
    import socket

    from app.cli import main as cli_main

    monkeypatch.setenv("TERMSCOPE_DATA_DIR", str(tmp_path))
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    port = taken.getsockname()[1]
    try:
        code = cli_main(["serve", "--port", str(port), "--http-processes", "2"])
    finally:
        taken.close()
    assert code == 2
    assert capsys.readouterr().err.strip() == (
        f"termscope serve: 127.0.0.1:{port} (TERMSCOPE_HOST, TERMSCOPE_PORT): cannot listen: "
        "Address already in use")


def test_http_processes_must_be_at_least_one(capsys) -> None:
    from app.cli import main as cli_main

    with pytest.raises(SystemExit) as exited:
        cli_main(["serve", "--http-processes", "0"])
    assert exited.value.code == 2
    assert "0: must be from 1 (at least one process answers) to 64" in capsys.readouterr().err


def test_the_processes_stop_when_their_supervisor_is_killed(tmp_path) -> None:
    """kill -9 of `termscope serve` must not leave its app processes serving on the port."""
    port = free_port()
    process = start_server(tmp_path, port, TERMSCOPE_HTTP_PROCESSES="2",
                           TERMSCOPE_COMPUTE_WORKERS="2")
    try:
        pids = [p["pid"] for p in _processes(tmp_path).values()]
        os.kill(process.pid, signal.SIGKILL)  # the supervisor alone
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(_running(pid) for pid in pids):
            time.sleep(0.2)
        assert not any(_running(pid) for pid in pids)
        with pytest.raises(httpx.ConnectError):
            httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=2)
    finally:
        os.killpg(process.pid, signal.SIGKILL)


def _running(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_workers_are_shared_out_and_none_stays_none() -> None:
    from app.web.processes import share
    from app.web.settings import cores

    assert share(0, 2) == 0  # --workers 0: each process computes in its threads
    assert share(4, 2) == 2 and share(3, 2) == 1 and share(1, 4) == 1
    assert share(None, 2) == max(1, cores() // 2)


def test_forwarding_uses_no_proxy_of_the_environment(tmp_path) -> None:
    """With HTTP_PROXY and ALL_PROXY naming a port nothing listens on, a request forwarded to
    the other process still reaches it (a proxy would be a 503, or a leak of the request)."""
    port = free_port()
    dead = f"http://127.0.0.1:{free_port()}"
    process = start_server(tmp_path, port, TERMSCOPE_HTTP_PROCESSES="2",
                           TERMSCOPE_COMPUTE_WORKERS="2", HTTP_PROXY=dead, HTTPS_PROXY=dead,
                           ALL_PROXY=dead, http_proxy=dead, all_proxy=dead, NO_PROXY="")
    try:
        listed = _processes(tmp_path)
        job = httpx.post(f"{_url(listed, 'p0')}/api/derivations",
                         json={"arm": ARM, "mode": "numeric"}).json()["id"]
        forwarded = httpx.get(f"{_url(listed, 'p1')}/api/derivations/{job}", timeout=30)
        assert forwarded.status_code == 200 and forwarded.json()["id"] == job
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(30)
