"""Reports in a real PostgreSQL server (tests/services.py) through a real ``termscope serve``:
every save that was answered survives kill -9 of the server, and kill -9 of PostgreSQL itself
(its WAL replayed on restart); while PostgreSQL is down the API answers 503, never 500, and
serves again once it is back, without a restart."""

from __future__ import annotations

import os
import signal
import subprocess

import httpx
import pytest
from services import PostgresServer

from .helpers import free_port, start_server

ADMIN = "admin-token-for-the-durability-test"


def _kill(process: subprocess.Popen) -> None:
    os.killpg(process.pid, signal.SIGKILL)  # the server and its worker processes
    process.wait(timeout=30)


def _save(client: httpx.Client, title: str) -> str:
    answer = client.post("/api/reports", json={"title": title, "arm": "planar_2r"})
    assert answer.status_code == 201, answer.text
    return answer.json()["id"]


def _listed(client: httpx.Client) -> dict[str, str]:
    answer = client.get("/api/reports", headers={"Authorization": f"Bearer {ADMIN}"})
    assert answer.status_code == 200, answer.text
    return {row["id"]: row["title"] for row in answer.json()}


def _all_there(client: httpx.Client, saved: dict[str, str]) -> None:
    assert _listed(client) == saved
    for report_id, title in saved.items():
        answer = client.get(f"/api/reports/{report_id}")
        assert answer.status_code == 200 and answer.json()["title"] == title


@pytest.mark.slow
def test_reports_survive_kill_9_of_the_server_and_of_postgresql(
        tmp_path, postgres_server: PostgresServer, postgres_url: str) -> None:
    port = free_port()
    environment = {"TERMSCOPE_DATABASE_URL": postgres_url, "TERMSCOPE_WORKERS": "1",
                   "TERMSCOPE_ADMIN_TOKEN": ADMIN}
    server = start_server(tmp_path, port, **environment)
    saved: dict[str, str] = {}
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as client:
            for k in range(5):
                saved[_save(client, f"before the server's kill {k}")] = \
                    f"before the server's kill {k}"
        _kill(server)  # SIGKILL: no shutdown, no flush
        server = start_server(tmp_path, port, **environment)
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as client:
            _all_there(client, saved)
            for k in range(3):
                saved[_save(client, f"before PostgreSQL's kill {k}")] = \
                    f"before PostgreSQL's kill {k}"
            postgres_server.kill()  # right after the last answer: no checkpoint, no shutdown
            down = client.get("/api/reports", headers={"Authorization": f"Bearer {ADMIN}"})
            assert down.status_code == 503, down.text
            assert client.get("/api/health").status_code == 503
            postgres_server.start()  # crash recovery from the WAL
            _all_there(client, saved)  # the same server process, reconnected
            assert client.get("/api/health").status_code == 200
            saved[_save(client, "after PostgreSQL's restart")] = "after PostgreSQL's restart"
        _kill(server)
        server = start_server(tmp_path, port, **environment)
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as client:
            _all_there(client, saved)
        assert "database system was interrupted" in postgres_server.log_tail(200) or \
            "not properly shut down" in postgres_server.log_tail(200)  # it really crashed
    finally:
        if server.poll() is None:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)
