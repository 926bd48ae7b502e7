"""Derivations on RQ (app/web/queue.py): a real redis-server (tests/services.py) and a real
``termscope worker`` process; progress events, cancellation, the time limit (both kill the
work horse, stopping C-level symengine work) and 503 + Retry-After behave as with the
in-process pool (tests/web/test_derivations.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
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
from app.server import create_app
from app.web.queue import DEAD_AFTER, QueuePool, rq_job_id

from .helpers import (
    ROOT,
    kill_rq_worker,
    make_settings,
    start_rq_worker,
    wait_for_job,
)


@pytest.fixture
def start_worker(redis_url: str) -> Iterator[Callable[[], subprocess.Popen]]:
    """Start ``termscope worker`` processes on the session's Redis (each registered with RQ
    before it is returned); all are killed after the test."""
    started: list[subprocess.Popen] = []

    def start() -> subprocess.Popen:
        try:
            started.append(start_rq_worker(redis_url))
        except RuntimeError as error:
            pytest.fail(str(error))
        return started[-1]

    yield start
    for process in started:
        if process.poll() is None:
            kill_rq_worker(process)


@pytest.fixture
def worker(start_worker) -> subprocess.Popen:
    """One ``termscope worker`` on the session's Redis."""
    return start_worker()


def _app(tmp_path: Path, redis_url: str, **overrides) -> TestClient:
    return TestClient(create_app(make_settings(tmp_path, redis_url=redis_url, job_queue="rq",
                                               **overrides)))


def _remote(redis_url: str, job_id: str, attempt: int = 0) -> RQJob:
    return RQJob.fetch(rq_job_id(job_id, attempt), connection=redis.Redis.from_url(redis_url),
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





def test_no_worker_fails_the_job_with_the_reason(tmp_path, redis_url):
    with _app(tmp_path, redis_url, job_time_limit=1.0) as client:
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, job_id)
        assert status["status"] == "failed" and "termscope worker" in status["error"]


def test_bad_input_from_the_worker_keeps_its_field(tmp_path, redis_url, worker,
                                                   monkeypatch) -> None:
    """The worker answers a FieldError as data; the API answers it as the local pool does
    (422 at the field), and a task that raised as a bug (500)."""
    from app.web.queue import QueuePool as Pool

    answers = [{"input_error": {"loc": ["arm", "joints", 0, "mass"], "message": "too heavy",
                                "text": "arm.joints[1].mass: too heavy"}},
               {"error": "ZeroDivisionError: division by zero"}]
    monkeypatch.setattr(Pool, "_follow", lambda self, slot, job, remote, task:
                        self._finished(job, task, answers.pop(0)))
    with _app(tmp_path, redis_url) as client:
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, job_id)
        assert status["status"] == "failed" and status["error"] == "arm.joints[1].mass: too heavy"
        job = client.app.state.pool.get(job_id)
        assert job.error_kind == "input" and job.input_error.loc == ("arm", "joints", 0, "mass")
        answer = client.post("/api/zeros", json={"arm": "planar_3r"})
        assert answer.status_code == 500 and "error_id" in answer.json()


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
        health = client.get("/api/health")  # the server serves on, and says what is wrong
        assert health.status_code == 200 and health.json()["status"] == "degraded"
        assert "Redis does not answer" in health.json()["jobs"]
        assert client.get("/api/arms").status_code == 200


# -- code generation on the workers; a worker killed mid-job -----------------------------------
def test_code_generation_runs_on_the_worker(tmp_path, redis_url, worker):
    """POST /api/codegen is an RQ job (JSON payload: the numeric model as a node table, the
    workspace samples and box as lists) and answers what the in-process task answers."""
    from app.analysis.codegen import generate
    from app.dynamics.model import numeric_model

    with _app(tmp_path, redis_url) as client:
        answer = client.post("/api/codegen", json={"arm": "planar_2r", "lang": "python"})
        assert answer.status_code == 200, answer.text
        pool = client.app.state.pool
        job = next(job for job in pool._jobs.values() if job.task == "codegen")
        assert _remote(redis_url, job.id).get_status() == JobStatus.FINISHED
        arm = load_arm("planar_2r")
        expected = generate(numeric_model(derive(arm, "symbolic"), arm), lang="python")
        assert answer.json()["code"] == expected.code and answer.json()["ops"] == expected.ops
        simplified = client.post("/api/codegen", json={
            "arm": "planar_2r", "lang": "c", "threshold": 0.05,
            "workspace": {"samples": 40, "seed": 3}})
        assert simplified.status_code == 200, simplified.text
        assert simplified.json()["error"]["box"]["along"] == "box"  # the box crossed as JSON
        jobs = [job for job in pool._jobs.values() if job.task == "codegen"]
        assert len(jobs) == 2
        assert _remote(redis_url, jobs[1].id).get_status() == JobStatus.FINISHED


def _running_job(client: TestClient, timeout: float = 60) -> str:
    """The id of the pool's job once its worker reports a stage of the work itself."""
    pool = client.app.state.pool
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for job in list(pool._jobs.values()):
            if job.status == "running" and job.stage not in {"queued", "starting"}:
                return job.id
        time.sleep(0.02)
    raise AssertionError("no job reported progress")


def test_a_worker_killed_mid_job_fails_it_as_unavailable(tmp_path, redis_url, worker):
    """kill -9 of the only worker and its work horse: within seconds (not the time limit of
    60 s) the request waiting for the derivation answers 503 with Retry-After."""
    import threading

    with _app(tmp_path, redis_url, retry_after=9) as client:
        answers: list = []
        request = threading.Thread(target=lambda: answers.append(
            client.post("/api/zeros", json={"arm": "puma560", "mode": "symbolic"})))
        request.start()
        job_id = _running_job(client)
        kill_rq_worker(worker)
        killed = time.monotonic()
        request.join(60)
        assert time.monotonic() - killed < DEAD_AFTER + 10
        answer = answers[0]
        assert answer.status_code == 503 and answer.headers["retry-after"] == "9"
        assert "stopped answering" in answer.json()["detail"]
        job = client.app.state.pool.get(job_id)
        assert job.error_kind == "unavailable" and "no other worker" in job.error
        # the RQ job is ended too, not left "started" for RQ's cleanup minutes later
        assert _remote(redis_url, job_id).get_status() == JobStatus.FAILED


def test_a_worker_killed_mid_job_has_it_retried_on_the_other(tmp_path, redis_url,
                                                              start_worker):
    processes = [start_worker(), start_worker()]
    with _app(tmp_path, redis_url) as client:
        job_id = client.post("/api/derivations", json={"arm": "puma560",
                                                        "mode": "symbolic"}).json()["id"]
        _running(client, job_id)
        connection = redis.Redis.from_url(redis_url)
        name = _remote(redis_url, job_id).worker_name
        pid = Worker.find_by_key(Worker.redis_worker_namespace_prefix + name,
                                 connection=connection).pid
        victim = next(process for process in processes if process.pid == pid)
        kill_rq_worker(victim)
        status = wait_for_job(client, job_id)
        assert status["status"] == "done", status
        first, retry = _remote(redis_url, job_id), _remote(redis_url, job_id, attempt=1)
        assert first.get_status() == JobStatus.FAILED
        assert retry.get_status() == JobStatus.FINISHED and retry.worker_name != name
        stages = [event["stage"] for event in client.app.state.pool.get(job_id).events]
        assert f"its worker {name} stopped: retrying on another" in stages
        expected = describe_model(derive(load_arm("puma560"), "symbolic"))
        assert {k: v["class"] for k, v in status["result"]["functions"].items()} == \
            {k: v["class"] for k, v in expected["functions"].items()}


def test_what_the_worker_runs_answers_failures_as_data():
    """app/web/queue_tasks.py on its own (no RQ): bad input comes back with its field, a
    failure as its text, both JSON; neither raises in the work horse; a task that is not
    registered is a failure too."""
    import json as json_module

    from app.analysis.tasks import CodegenTask
    from app.dynamics.model import numeric_model
    from app.web.queue_tasks import run_task, to_json

    arm = load_arm("planar_2r")
    payload = to_json(CodegenTask(numeric_model(derive(arm, "symbolic"), arm), "cobol"))
    answer = run_task("codegen", json_module.loads(json_module.dumps(payload)))
    assert answer["input_error"]["loc"] == ["lang"]
    broken = run_task("derivation", {"arm": {"joints": "none"}, "mode": "symbolic",
                                     "describe": False})
    assert set(broken) == {"input_error"}  # the arm's schema names what is wrong
    failed = run_task("derivation", {"arm": arm.model_dump(mode="json"), "mode": "symbolic",
                                     "describe": False, "symbolic": {"format": "x"}})
    assert set(failed) == {"error"} and failed["error"].startswith("ValueError: not a ")
    assert run_task("os.system", {"command": "true"}) == {"error": "KeyError: 'os.system'"}


def test_a_live_worker_busy_longer_than_dead_after_is_not_taken_for_dead(redis_url,
                                                                         monkeypatch):
    """Its heartbeat goes on while the work horse works: a job of DEAD_AFTER + 3 s (the
    worker runs ``time.sleep``, allowed on this test's own worker: the same length on any
    machine) runs to its end on its worker, neither retried nor failed as unavailable."""
    from app.web import queue_tasks
    from app.web.queue_tasks import RemoteTask

    worker = start_rq_worker(redis_url, functions=["time.sleep"])

    monkeypatch.setitem(queue_tasks.REMOTE, "sleep", RemoteTask(
        "time.sleep", lambda seconds: (seconds,), lambda answer: answer))
    pool = QueuePool(redis_url=redis_url, workers=1, time_limit=DEAD_AFTER + 20)
    try:
        job = pool.submit("sleep", DEAD_AFTER + 3)
        job.future.exception(timeout=60)
        # time.sleep answers None, which no task does: the RQ job ran to its end
        assert (job.status, job.error) == ("failed", "the worker answered nothing"), job.events
        assert job.finished - job.started >= DEAD_AFTER + 3
        assert job.error_kind is None and not any("retrying" in e["stage"] for e in job.events)
        assert _remote(redis_url, job.id).get_status() == JobStatus.FINISHED
    finally:
        pool.stop()
        kill_rq_worker(worker)


def test_every_task_runs_on_the_worker(tmp_path, redis_url, worker):
    """Not only derivations: the Control tab's sweep and the simulated identification are
    jobs of the worker too (their RQ jobs finished there), with the local pool's answers."""
    with _app(tmp_path, redis_url) as client:
        motion = {"type": "quintic", "from": "stretched", "to": "elbow", "duration": 1}
        sweep = client.post("/api/simulate/sweep", json={
            "arm": "planar_2r", "motion": motion, "thresholds": [0.05], "points": 20,
            "controller": "pd-gravity"})
        identification = client.post("/api/identify/simulate", json={
            "arm": "planar_2r", "noise": 0.01, "samples": 60})
        for started, path in ((sweep, "/api/simulate/jobs"),
                              (identification, "/api/identify/simulate/jobs")):
            assert started.status_code == 202, started.text
            job_id = started.json()["id"]
            deadline = time.monotonic() + 120
            while (status := client.get(f"{path}/{job_id}").json())["status"] not in {
                    "done", "failed", "cancelled"}:
                assert time.monotonic() < deadline
                time.sleep(0.1)
            assert status["status"] == "done", status
            assert _remote(redis_url, job_id).get_status() == JobStatus.FINISHED
        assert [row["threshold"] for row in status_of(client, sweep)["rows"]] == [None, 0.05]
        assert status_of(client, identification, "/api/identify/simulate/jobs")["count"] == 6


def status_of(client: TestClient, started, path: str = "/api/simulate/jobs") -> dict:
    return client.get(f"{path}/{started.json()['id']}").json()["result"]
