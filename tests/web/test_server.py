"""A real server: `termscope serve` under uvicorn on a free port, spoken to over HTTP; a report
whose save was answered survives kill -9."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _start(data_dir: Path, port: int) -> subprocess.Popen:
    env = {**os.environ, "TERMSCOPE_DATA_DIR": str(data_dir), "TERMSCOPE_VIEW": "0",
           "TERMSCOPE_WORKERS": "1"}
    env.pop("DATABASE_URL", None)
    process = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1",
                                "--port", str(port)], env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return process
        except httpx.HTTPError:
            time.sleep(0.1)
        if process.poll() is not None:
            raise AssertionError(process.stderr.read().decode())
    process.kill()
    raise AssertionError("the server did not start")


def _kill(process: subprocess.Popen, sig: int) -> None:
    os.killpg(process.pid, sig)  # the server and its worker processes, nothing else
    process.wait(timeout=30)


@pytest.mark.slow
def test_real_server_over_http(tmp_path):
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    server = _start(tmp_path, port)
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
        server = _start(tmp_path, port)
        with httpx.Client(base_url=base, timeout=30) as client:
            titles = [client.get(f"/api/reports/{i}").json()["title"] for i in ids]
        assert titles == [f"r{i}" for i in range(5)]
    finally:
        if server.poll() is None:
            _kill(server, signal.SIGTERM)
