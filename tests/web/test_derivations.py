"""Derivation jobs through the API: progress events, results cached by structure, limits."""

from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.dynamics.model import derive
from app.dynamics.summary import describe_model
from app.server import create_app

from .helpers import make_settings, wait_for_job


def test_derivation_progress_and_result(client):
    started = client.post("/api/derivations", json={"arm": "stanford", "mode": "symbolic"})
    assert started.status_code == 202
    job = started.json()
    assert set(job) == {"id", "status", "cached"} and job["status"] in {"queued", "running"}
    with client.stream("GET", f"/api/derivations/{job['id']}/events") as stream:
        assert stream.headers["content-type"].startswith("text/event-stream")
        lines = list(stream.iter_lines())
    # unnamed events (the page listens to "message"), one JSON line each
    assert not any(line.startswith(("event:", "id:")) for line in lines)
    events = [json.loads(line[len("data: "):]) for line in lines if line.startswith("data: ")]
    progress = [event["progress"] for event in events]
    assert progress == sorted(progress) and events[-1]["status"] == "done"
    assert any("Eq. 2" in event["stage"] for event in events)  # derive()'s own stages
    status = client.get(f"/api/derivations/{job['id']}").json()
    expected = describe_model(derive(load_arm("stanford"), "symbolic"))
    assert status["result"]["functions"].keys() == expected["functions"].keys()
    assert {k: v["expression"] for k, v in status["result"]["functions"].items()} == \
        {k: v["expression"] for k, v in expected["functions"].items()}


def test_repeat_and_numeric_edit_cost_no_derivation(client, stanford):
    first = client.post("/api/derivations", json={"arm": stanford, "mode": "numeric"}).json()
    wait_for_job(client, first["id"])
    engine = client.app.state.engine
    repeat = client.post("/api/derivations", json={"arm": stanford, "mode": "numeric"}).json()
    assert repeat["cached"] and repeat["status"] == "done"  # finished at once
    assert repeat["id"] != first["id"]
    stanford["joints"][1]["mass"] = 7.5  # numbers only: the same structure
    edited = client.post("/api/derivations", json={"arm": stanford, "mode": "numeric"}).json()
    assert edited["cached"]
    pool = client.app.state.pool
    result = wait_for_job(client, edited["id"])
    assert result["status"] == "done"
    assert pool.get(edited["id"]).cached
    stages = [event["stage"] for event in pool.get(edited["id"]).events]
    assert "numeric values substituted" in stages
    assert not any("Eq. 2" in stage for stage in stages)  # derive() did not run again
    expected = describe_model(derive(load_arm("stanford").model_validate(stanford), "numeric"))
    got = {k: v["class"] for k, v in result["result"]["functions"].items()}
    assert got == {k: v["class"] for k, v in expected["functions"].items()}
    assert engine.cached(load_arm("stanford").model_validate(stanford), "numeric") is not None
    stanford["joints"][1]["com"] = [0, 0, 0]  # a zero now: a new structure
    changed = client.post("/api/derivations", json={"arm": stanford, "mode": "symbolic"}).json()
    assert not changed["cached"]
    assert wait_for_job(client, changed["id"])["status"] == "done"


def test_other_requests_are_answered_while_a_derivation_runs(client):
    """A slow derivation runs in a worker process: health and the arm list answer meanwhile.
    (Cancel, the time limit and a full queue: test_pools_parity.py, both pools.)"""
    job = client.post("/api/derivations", json={"arm": "iiwa7", "mode": "symbolic"}).json()
    deadline = time.monotonic() + 60
    while client.get(f"/api/derivations/{job['id']}").json()["stage"] in {"queued", "starting"}:
        assert time.monotonic() < deadline, "the job never reported progress"
        time.sleep(0.02)
    assert client.get("/api/health").status_code == 200
    assert client.get("/api/arms").status_code == 200
    assert client.get(f"/api/derivations/{job['id']}").json()["status"] == "running"
    assert client.delete(f"/api/derivations/{job['id']}").json()["status"] == "cancelled"



@pytest.mark.parametrize("path", ["/api/derivations/x", "/api/derivations/x/events"])
def test_unknown_job(client, path):
    assert client.get(path).status_code == 404


def test_pool_restarts_with_a_new_lifespan(tmp_path):
    app = create_app(make_settings(tmp_path))
    for _ in range(2):  # e.g. a test client per request: lifespan up, down, up again
        with TestClient(app) as client:
            job = client.post("/api/derivations", json={"arm": "stanford"}).json()
            assert wait_for_job(client, job["id"])["status"] == "done"
        assert not app.state.pool._threads
