"""Faults of the RQ queue as an operator meets them, with a real redis-server and real
``termscope worker`` processes: a job record that does not decode, a job naming a function
that is not a termscope task, Redis restarted under a busy worker, no worker at all. Each
time the job fails (or runs) within its time limit, the workers come back, nothing hangs,
and /api/health says what is wrong."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import redis
from fastapi.testclient import TestClient
from rq import Queue, Worker
from rq.job import Job as RQJob
from rq.job import JobStatus
from rq.serializers import JSONSerializer

from app.server import create_app
from app.web.jobs import JobPool
from app.web.queue import NO_WORKER_AFTER, QUEUE, registered_job_class, rq_job_id

from .helpers import kill_rq_worker, make_settings, start_rq_worker, wait_for_job


@pytest.fixture
def workers(redis_url: str, tmp_path: Path) -> Iterator[Callable[[], subprocess.Popen]]:
    """Start ``termscope worker``s on the session's Redis, each logging to
    ``tmp_path/worker-N.log``; all killed after the test."""
    started: list[subprocess.Popen] = []

    def start() -> subprocess.Popen:
        started.append(start_rq_worker(redis_url, tmp_path / f"worker-{len(started)}.log"))
        return started[-1]

    yield start
    for process in started:
        if process.poll() is None:
            kill_rq_worker(process)


def _app(tmp_path: Path, redis_url: str, **overrides) -> TestClient:
    return TestClient(create_app(make_settings(tmp_path, redis_url=redis_url, job_queue="rq",
                                               **overrides)))


def _remote(redis_url: str, job_id: str) -> RQJob:
    """The RQ job of the pool's job, once the server has enqueued it."""
    connection = redis.Redis.from_url(redis_url)
    deadline = time.monotonic() + 10
    while True:
        try:
            return RQJob.fetch(rq_job_id(job_id), connection=connection,
                               serializer=JSONSerializer)
        except Exception:
            assert time.monotonic() < deadline, "the server never enqueued the job"
            time.sleep(0.02)


@pytest.mark.parametrize("meta", [{"events": "not a list"}, {"events": [["half", "stage"]]},
                                  {"events": [[0.5]]}, ["not", "a", "mapping"]])
def test_a_malformed_progress_fails_its_job_and_no_dispatcher(tmp_path, redis_url, meta):
    """A job whose RQ meta is malformed (written by anyone who can write to the Redis) fails
    with the reason; the dispatcher thread lives on: three such jobs, more than the two
    dispatchers, and the pool's health is still its own (no dispatcher stopped)."""
    with _app(tmp_path, redis_url, workers=2) as client:
        for arm in ("planar_2r", "planar_3r", "scara"):
            job_id = client.post("/api/derivations", json={"arm": arm}).json()["id"]
            remote = _remote(redis_url, job_id)
            remote.meta = meta
            remote.save_meta()
            remote.set_status(JobStatus.STARTED)  # as a worker taking it would
            status = wait_for_job(client, job_id, timeout=20)
            assert status["status"] == "failed"
            assert "does not decode" in status["error"], status["error"]
        pool = client.app.state.pool
        assert all(thread.is_alive() for thread in pool._threads)
        assert "dispatchers stopped" not in client.get("/api/health").json()["jobs"]


def test_a_dispatch_that_raises_fails_its_job_only(tmp_path, monkeypatch):
    """The in-process pool too: an exception while a job is dispatched (a bug) fails that job
    as internal; the next job on the same dispatcher runs."""
    calls = {"n": 0}
    run = JobPool._run

    def faulty(self, slot, job):
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("a bug in the dispatch")
        return run(self, slot, job)

    monkeypatch.setattr(JobPool, "_run", faulty)
    with TestClient(create_app(make_settings(tmp_path))) as client:
        first = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, first)
        assert status["status"] == "failed" and "a bug in the dispatch" in status["error"]
        second = client.post("/api/derivations", json={"arm": "planar_3r"}).json()["id"]
        assert wait_for_job(client, second)["status"] == "done"
        assert client.get("/api/health").json()["jobs"] == "ok"


def test_a_worker_runs_only_termscope_tasks(tmp_path, redis_url, workers):
    """A job naming any other function (here ``os.mkdir``), written straight into the
    documented queue, fails on the worker before anything of it is imported or run."""
    workers()
    target = tmp_path / "made-by-a-foreign-job"
    queue = Queue(QUEUE, connection=redis.Redis.from_url(redis_url), serializer=JSONSerializer)
    foreign = queue.enqueue_call("os.mkdir", args=(str(target),))
    deadline = time.monotonic() + 30
    while foreign.get_status(refresh=True) not in (JobStatus.FAILED, JobStatus.FINISHED):
        assert time.monotonic() < deadline, "the worker never took the foreign job"
        time.sleep(0.05)
    assert foreign.get_status() == JobStatus.FAILED
    assert not target.exists()
    assert "is not a termscope task" in foreign.latest_result().exc_string


def test_the_registered_job_class_refuses_names_instances_and_callbacks():
    """The refusal, without a worker: the tasks' one function passes; any other name, a job
    with an instance, and callbacks (functions a job names, imported as its function is) do
    not."""
    job_class = registered_job_class()
    connection = redis.Redis()  # never connected to: nothing here reads Redis
    ok = job_class.create("app.web.queue_tasks.run_task", args=("derivation", {}),
                          connection=connection, serializer=JSONSerializer)
    assert ok.func.__name__ == "run_task"
    for name in ("os.system", "app.web.queue_tasks.model_json", "builtins.eval"):
        job = job_class.create(name, connection=connection, serializer=JSONSerializer)
        with pytest.raises(PermissionError, match="is not a termscope task"):
            job.func  # noqa: B018 (the property is the check)
    assert ok.success_callback is None and ok.failure_callback is None
    assert ok.stopped_callback is None


def test_redis_restarted_under_a_busy_worker(tmp_path, redis_server, redis_url, workers):
    """Redis killed while the worker derives and started again: the job in flight fails as
    unavailable (503 for a request that needed it), the worker does not exit but connects
    again and registers, and the next derivation runs on it; meanwhile /api/health names
    the Redis."""
    worker = workers()
    with _app(tmp_path, redis_url, job_time_limit=60) as client:
        job_id = client.post("/api/derivations",
                             json={"arm": "iiwa7", "mode": "symbolic"}).json()["id"]
        deadline = time.monotonic() + 60
        while _remote(redis_url, job_id).get_status(refresh=True) != JobStatus.STARTED:
            assert time.monotonic() < deadline, "the worker never took the job"
            time.sleep(0.02)
        redis_server.kill()
        health = client.get("/api/health").json()
        assert health["status"] == "degraded" and "Redis" in health["jobs"]
        status = wait_for_job(client, job_id, timeout=30)
        assert status["status"] == "failed" and "queue" in status["error"], status
        redis_server.start()
        connection = redis.Redis.from_url(redis_url)
        deadline = time.monotonic() + 30
        while not any(w.pid == worker.pid for w in Worker.all(connection=connection)):
            said = (tmp_path / "worker-0.log").read_text()[-3000:]
            assert worker.poll() is None, f"termscope worker exited when Redis went away: {said}"
            assert time.monotonic() < deadline, f"the worker never registered again: {said}"
            time.sleep(0.1)
        again = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        assert wait_for_job(client, again, timeout=60)["status"] == "done"
        time.sleep(1.1)  # health's last look at Redis is a second old at most
        assert client.get("/api/health").json()["jobs"] == "ok"


def test_no_worker_fails_within_seconds_not_the_time_limit(tmp_path, redis_url):
    """With no worker registered a derivation fails as unavailable after NO_WORKER_AFTER s,
    not after the whole time limit (60 s here), and /api/health says there is no worker."""
    with _app(tmp_path, redis_url, job_time_limit=60) as client:
        began = time.monotonic()
        job_id = client.post("/api/derivations", json={"arm": "planar_2r"}).json()["id"]
        status = wait_for_job(client, job_id, timeout=30)
        waited = time.monotonic() - began
        assert status["status"] == "failed" and "no `termscope worker`" in status["error"]
        assert waited < NO_WORKER_AFTER + 5, waited
        assert "no `termscope worker` is registered" in client.get("/api/health").json()["jobs"]


def test_a_worker_starts_again_when_redis_goes_away_under_its_horse(monkeypatch):
    """RQ's ``work`` ends when Redis goes away while a horse runs, quietly (it logs the error
    and returns) or with ConnectionError from its teardown: the worker kills the horse left,
    waits and starts again (the waits double), instead of exiting; it stops when told to (a
    signal sets ``_stop_requested``); a burst worker (nothing to wait for) raises."""
    from app.web import queue as queue_module

    runs: list[bool] = []
    killed: list[int] = []

    class LosesRedisTwice:
        def __init__(self, *args, **options) -> None:
            self.horse_pid = 4321 if not runs else 0

        def kill_horse(self) -> None:
            killed.append(self.horse_pid)

        def work(self, burst: bool, with_scheduler: bool) -> None:
            runs.append(burst)
            if len(runs) == 2:
                raise redis.ConnectionError("Error 111 connecting: Connection refused")
            self._stop_requested = len(runs) == 3  # the first ends quietly, as RQ's does

    monkeypatch.setattr(queue_module, "registered_worker_class", lambda: LosesRedisTwice)
    waits: list[float] = []
    queue_module.run_worker("redis://127.0.0.1:1/0", sleep=waits.append)
    assert len(runs) == 3 and killed == [4321]
    assert waits == [queue_module.RECONNECT[0], 2 * queue_module.RECONNECT[0]]
    runs.clear()
    runs.append(False)  # the next run is the second: it raises
    with pytest.raises(redis.ConnectionError):
        queue_module.run_worker("redis://127.0.0.1:1/0", burst=True, sleep=waits.append)
