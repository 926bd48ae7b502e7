"""Derivation jobs through the API: progress events, results cached by structure, limits."""

from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.dynamics.model import derive
from app.dynamics.summary import describe_model
from app.web.main import create_app

from .helpers import assert_a_full_queue_answers_503, make_settings, wait_for_job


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


def test_worker_stops_at_the_time_limit_and_on_cancel(tmp_path):
    app = create_app(make_settings(tmp_path, job_time_limit=0.4))
    with TestClient(app) as client:
        pool = client.app.state.pool
        deadline = time.monotonic() + 60
        # the one slot's process, started with the pool, before the job: at a 0.4 s limit the
        # job may be killed (and the slot given a new process) before a look after it started
        while (not pool._workers or pool._workers[0] is None) and time.monotonic() < deadline:
            time.sleep(0.005)
        process = pool._workers[0].process
        job = client.post("/api/derivations", json={"arm": "puma560", "mode": "symbolic"}).json()
        status = wait_for_job(client, job["id"])
        assert status["status"] == "failed" and "time limit" in status["error"]
        process.join(5)
        assert not process.is_alive()  # really stopped, not left running
        pool.time_limit = 60
        job = client.post("/api/derivations", json={"arm": "puma560", "mode": "symbolic"}).json()
        while pool.get(job["id"]).stage in {"queued", "starting"} and \
                time.monotonic() < deadline:  # until the worker reports progress
            time.sleep(0.01)
        process = pool._workers[0].process
        # a slow derivation does not block other requests: they are answered while it runs
        assert client.get("/api/health").status_code == 200
        assert client.get("/api/arms").status_code == 200
        assert pool.get(job["id"]).status == "running"
        cancelled = client.delete(f"/api/derivations/{job['id']}").json()
        assert cancelled["status"] == "cancelled"
        process.join(5)
        assert not process.is_alive()
        # the slot has a fresh process: the next job runs
        job = client.post("/api/derivations", json={"arm": "stanford", "mode": "numeric"}).json()
        assert wait_for_job(client, job["id"])["status"] == "done"


def test_full_queue_answers_503_with_retry_after(tmp_path):
    app = create_app(make_settings(tmp_path, queue_size=1, retry_after=7))
    with TestClient(app) as client:
        assert_a_full_queue_answers_503(client, retry_after="7")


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
