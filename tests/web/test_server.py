"""A real server: `termscope serve` under uvicorn on a free port, spoken to over HTTP; a report
whose save was answered survives kill -9."""

from __future__ import annotations

import json
import os
import signal
import subprocess

import httpx
import pytest

from .helpers import free_port, start_server


def _kill(process: subprocess.Popen, sig: int) -> None:
    os.killpg(process.pid, sig)  # the server and its worker processes, nothing else
    process.wait(timeout=30)


@pytest.mark.slow
def test_real_server_over_http(tmp_path):
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    server = start_server(tmp_path, port, TERMSCOPE_WORKERS="1")
    try:
        with httpx.Client(base_url=base, timeout=60) as client:
            assert client.get("/").status_code == 200
            assert client.get("/docs").status_code == 200
            assert "/api/derivations" in client.get("/openapi.json").json()["paths"]
            job = client.post("/api/derivations", json={"arm": "stanford"}).json()
            with client.stream("GET", f"/api/derivations/{job['id']}/events") as stream:
                events = [json.loads(line[6:]) for line in stream.iter_lines()
                          if line.startswith("data: ")]
            assert events[-1]["status"] == "done"
            ids = [client.post("/api/reports", json={"title": f"r{i}", "arm": "stanford"})
                   .json()["id"] for i in range(5)]
        _kill(server, signal.SIGKILL)  # no shutdown, no flush
        server = start_server(tmp_path, port, TERMSCOPE_WORKERS="1")
        with httpx.Client(base_url=base, timeout=30) as client:
            titles = [client.get(f"/api/reports/{i}").json()["title"] for i in ids]
        assert titles == [f"r{i}" for i in range(5)]
    finally:
        if server.poll() is None:
            _kill(server, signal.SIGTERM)
