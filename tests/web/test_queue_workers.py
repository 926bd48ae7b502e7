"""Derivations on RQ (app/web/queue.py): a real redis-server (tests/services.py) and a real
``termscope worker`` process; progress events, cancellation, the time limit (both kill the
work horse, stopping C-level symengine work) and 503 + Retry-After behave as with the
in-process pool (tests/web/test_derivations.py)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import redis
from fastapi.testclient import TestClient
from rq import Worker
from rq.job import Job as RQJob
from rq.job import JobStatus
from rq.serializers import JSONSerializer

from app.arm_files import load_arm
from app.dynamics.model import derive
from app.dynamics.summary import describe_model
from app.web.main import create_app
from app.web.queue import QueuePool, rq_job_id

from .helpers import ROOT, assert_a_full_queue_answers_503, make_settings, wait_for_job


@pytest.fixture
def worker(redis_url: str) -> Iterator[subprocess.Popen]:
    """One ``termscope worker`` on the session's Redis, registered with RQ before we go on."""
    env = {**os.environ, "TERMSCOPE_REDIS_URL": redis_url,
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    process = subprocess.Popen([sys.executable, "-m", "app.cli", "worker"], cwd=ROOT, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               start_new_session=True)
    connection = redis.Redis.from_url(redis_url)
    deadline = time.monotonic() + 60
    while not Worker.all(connection=connection):
        if process.poll() is not None:
            pytest.fail(f"termscope worker exited: {process.stderr.read().decode()}")
        if time.monotonic() > deadline:
            pytest.fail("termscope worker did not register with RQ in 60 s")
        time.sleep(0.05)
    yield process
    os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    connection.close()


def _app(tmp_path: Path, redis_url: str, **overrides) -> TestClient:
    return TestClient(create_app(make_settings(tmp_path, redis_url=redis_url, job_queue="rq",
                                               **overrides)))


def _remote(redis_url: str, job_id: str) -> RQJob:
    return RQJob.fetch(rq_job_id(job_id), connection=redis.Redis.from_url(redis_url),
                       serializer=JSONSerializer)




def _running(client: TestClient, job_id: str) -> None:
    """Until the worker reports progress (a stage of the derivation itself)."""
    deadline = time.monotonic() + 60
    while client.get(f"/api/derivations/{job_id}").json()["stage"] in {"queued", "starting"}:
        assert time.monotonic() < deadline, "the worker never reported progress"
        time.sleep(0.02)


def _horse_gone(redis_url: str, worker: subprocess.Popen) -> bool:
    """Whether the worker is idle again (its work horse for the job is gone)."""
    deadline = time.monotonic() + 30
    connection = redis.Redis.from_url(redis_url)
    while time.monotonic() < deadline:
        workers = Worker.all(connection=connection)
        if workers and all(w.get_state() != "busy" for w in workers):
            return True
        time.sleep(0.05)
    return False


def test_a_derivation_runs_on_the_worker_with_its_progress(tmp_path, redis_url, worker):
    with _app(tmp_path, redis_url) as client:
        assert isinstance(client.app.state.pool, QueuePool)
        job = client.post("/api/derivations", json={"arm": "stanford", "mode": "symbolic"})
        assert job.status_code == 202
        job_id = job.json()["id"]
        with client.stream("GET", f"/api/derivations/{job_id}/events") as stream:
            events = [json.loads(line[6:]) for line in stream.iter_lines()
                      if line.startswith("data: ")]
        assert events[-1]["status"] == "done"
        stages = [event["stage"] for event in events]
        assert "inertia D_ij (Eq. 2)" in stages  # the worker's progress, relayed
        progress = [event["progress"] for event in events]
        assert progress == sorted(progress) and progress[-1] == 1.0
        remote = _remote(redis_url, job_id)
        assert remote.get_status() == JobStatus.FINISHED  # it ran on the RQ worker
        result = client.get(f"/api/derivations/{job_id}").json()["result"]
        expected = describe_model(derive(load_arm("stanford"), "symbolic"))
        assert {k: v["class"] for k, v in result["functions"].items()} == \
            {k: v["class"] for k, v in expected["functions"].items()}
        # the models came back as node tables: the server evaluates with them
        assert client.app.state.engine.derivations == 1
        zeros = client.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"})
        assert zeros.status_code == 200
        assert client.app.state.engine.derivations == 1  # nothing derived again


def test_cancelling_kills_the_work_horse(tmp_path, redis_url, worker):
    with _app(tmp_path, redis_url) as client:
        job_id = client.post("/api/derivations", json={"arm": "iiwa7",
                                                        "mode": "symbolic"}).json()["id"]
        _running(client, job_id)
        cancelled = client.delete(f"/api/derivations/{job_id}").json()
        assert cancelled["status"] == "cancelled"
        assert _horse_gone(redis_url, worker)
        assert _remote(redis_url, job_id).get_status() == JobStatus.STOPPED
        assert worker.poll() is None  # the worker itself lives on, and takes the next job
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        assert wait_for_job(client, job_id)["status"] == "done"


def test_the_time_limit_stops_the_work_horse(tmp_path, redis_url, worker):
    with _app(tmp_path, redis_url, job_time_limit=1.0) as client:
        begin = time.monotonic()
        job_id = client.post("/api/derivations", json={"arm": "iiwa7",
                                                        "mode": "symbolic"}).json()["id"]
        status = wait_for_job(client, job_id)
        assert status["status"] == "failed" and "time limit of 1 s" in status["error"]
        assert time.monotonic() - begin < 10  # not the whole derivation (15 s here)
        assert _horse_gone(redis_url, worker)
        assert _remote(redis_url, job_id).get_status() == JobStatus.STOPPED


def test_a_full_queue_answers_503_with_retry_after(tmp_path, redis_url, worker):
    with _app(tmp_path, redis_url, queue_size=1, retry_after=7, workers=1) as client:
        assert_a_full_queue_answers_503(client, retry_after="7")


def test_no_worker_fails_the_job_with_the_reason(tmp_path, redis_url):
    with _app(tmp_path, redis_url, job_time_limit=1.0) as client:
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, job_id)
        assert status["status"] == "failed" and "termscope worker" in status["error"]


def test_bad_input_from_the_worker_keeps_its_field(tmp_path, redis_url, worker,
                                                   monkeypatch) -> None:
    """The worker answers a FieldError as data; the API answers it as the local pool does."""
    from app.web.queue import QueuePool as Pool

    answer = {"input_error": {"loc": ["arm", "joints", 0, "mass"], "message": "too heavy",
                              "text": "arm.joints[1].mass: too heavy"}}
    monkeypatch.setattr(Pool, "_follow", lambda self, slot, job, remote:
                        self._finished(job, answer))
    with _app(tmp_path, redis_url) as client:
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, job_id)
        assert status["status"] == "failed" and status["error"] == "arm.joints[1].mass: too heavy"
        job = client.app.state.pool.get(job_id)
        assert job.error_kind == "input" and job.input_error.loc == ("arm", "joints", 0, "mass")


@pytest.mark.parametrize(("value", "message"), [
    (None, "TERMSCOPE_REDIS_URL is not set"),
    ("http://127.0.0.1:6379", "setting TERMSCOPE_REDIS_URL: String should match pattern")])
def test_termscope_worker_without_a_redis_exits_2_naming_the_setting(value, message):
    env = {k: v for k, v in os.environ.items() if k != "TERMSCOPE_REDIS_URL"}
    if value is not None:
        env["TERMSCOPE_REDIS_URL"] = value
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-m", "app.cli", "worker"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith("termscope worker: ") and message in done.stderr


def test_the_rq_queue_needs_a_redis_url(tmp_path):
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="job_queue rq needs TERMSCOPE_REDIS_URL"):
        make_settings(tmp_path, job_queue="rq")


def test_a_queue_that_cannot_run_the_job_answers_503(tmp_path, redis_server, redis_url):
    """No worker, or Redis gone: the request that needed the derivation answers 503 with
    Retry-After (as a full queue does), not 422 (the arm is fine) or 500."""
    with _app(tmp_path, redis_url, job_time_limit=1.0, retry_after=4) as client:
        answer = client.post("/api/zeros", json={"arm": "planar_2r"})
        assert answer.status_code == 503 and answer.headers["retry-after"] == "4"
        assert "termscope worker" in answer.json()["detail"]
        redis_server.kill()
        answer = client.post("/api/zeros", json={"arm": "planar_3r"})
        assert answer.status_code == 503 and "job queue" in answer.json()["detail"]
        assert client.get("/api/health").status_code == 200  # the server serves on
