"""The same scenarios through both job pools: the in-process
:class:`~app.web.jobs.JobPool` and the RQ queue (:class:`~app.web.queue.QueuePool`, a real
redis-server and a real ``termscope worker``). Progress events arrive in the same order with
the same stages, cancellation and the time limit kill the process doing the work and end the
job alike, a full queue answers 503 with Retry-After, and derivations and generated code are
the same.

One app per pool for the module (each test sets what it changes on the pool and puts it
back), so the worker processes start once."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator

import numpy as np
import pytest
import redis
from fastapi.testclient import TestClient
from rq import Worker
from rq.job import Job as RQJob
from rq.job import JobStatus
from rq.serializers import JSONSerializer

from app.arm_files import arm_document, load_arm
from app.dynamics.model import derive
from app.dynamics.summary import describe_model
from app.server import create_app
from app.web.jobs import JobPool
from app.web.queue import QueuePool, rq_job_id
from tests.random_arms import random_arm

from .helpers import (
    assert_a_full_queue_answers_503,
    children,
    kill_rq_worker,
    make_settings,
    process_gone,
    start_rq_worker,
    wait_for_job,
)

RETRY_AFTER = 7

STANFORD_EVENTS = [  # Stanford declares symmetries: derived twice, with and without them
    ("queued", "queued", 0.0), ("running", "starting", 0.0),
    ("running", "inertia D_ij (Eq. 2)", 0.0), ("running", "coriolis D_ijk (Eq. 3)", 0.27),
    ("running", "gravity D_i (Eq. 4)", 0.54), ("running", "done", 0.6),
    ("running", "inertia D_ij (Eq. 2)", 0.6), ("running", "coriolis D_ijk (Eq. 3)", 0.6675),
    ("running", "gravity D_i (Eq. 4)", 0.735), ("running", "done", 0.75),
    ("running", "numeric values substituted", 0.75),
    ("running", "zeros and operation counts", 0.8), ("running", "done", 1.0),
    ("done", "done", 1.0)]
"""The event stream of a Stanford derivation (POST /api/derivations, symbolic)."""


@pytest.fixture(scope="module")
def queue_redis(redis_server) -> str:
    """The session's Redis, running and emptied once for this module."""
    if redis_server.process is None or redis_server.process.poll() is not None:
        redis_server.start()  # a test before this module killed it
    redis_server.flush()
    return redis_server.url


@pytest.fixture(scope="module")
def rq_worker(queue_redis: str) -> Iterator:
    process = start_rq_worker(queue_redis)
    yield process
    kill_rq_worker(process)


@pytest.fixture(scope="module")
def local_client(tmp_path_factory) -> Iterator[TestClient]:
    settings = make_settings(tmp_path_factory.mktemp("local"), retry_after=RETRY_AFTER)
    with TestClient(create_app(settings)) as client:
        assert type(client.app.state.pool) is JobPool
        yield client


@pytest.fixture(scope="module")
def rq_client(tmp_path_factory, queue_redis, rq_worker) -> Iterator[TestClient]:
    settings = make_settings(tmp_path_factory.mktemp("rq"), retry_after=RETRY_AFTER,
                             redis_url=queue_redis, job_queue="rq")
    with TestClient(create_app(settings)) as client:
        assert isinstance(client.app.state.pool, QueuePool)
        yield client


@pytest.fixture(scope="module")
def stanford_classes() -> dict[str, str]:
    """The zero class of each function of Stanford's symbolic model, derived here."""
    expected = describe_model(derive(load_arm("stanford"), "symbolic"))
    return {k: v["class"] for k, v in expected["functions"].items()}


@pytest.fixture(params=["local", "rq"])
def client(request) -> TestClient:
    return request.getfixturevalue(f"{request.param}_client")


def _remote(client: TestClient, job_id: str) -> RQJob:
    return RQJob.fetch(rq_job_id(job_id), connection=redis.Redis.from_url(
        client.app.state.settings.redis_url), serializer=JSONSerializer)


def _work_process(client: TestClient) -> int:
    """The pid of the process doing the pool's running job: the local worker process, or the
    RQ worker's work horse."""
    pool = client.app.state.pool
    if not isinstance(pool, QueuePool):
        running = [job for job in pool._jobs.values() if job.status == "running"]
        deadline = time.monotonic() + 30
        while running[0].worker_pid is None:  # its "started" message is on its way
            assert time.monotonic() < deadline, "the running job has no worker pid"
            time.sleep(0.02)
        return running[0].worker_pid
    with redis.Redis.from_url(pool.redis_url) as connection:
        (worker,) = Worker.all(connection=connection)
    deadline = time.monotonic() + 30
    while not (horses := children(worker.pid)):
        assert time.monotonic() < deadline, "the worker forked no work horse"
        time.sleep(0.02)
    return horses[0]


def _running(client: TestClient, job_id: str) -> None:
    """Until the job reports a stage of the derivation itself (it is in the work process)."""
    deadline = time.monotonic() + 60
    while client.get(f"/api/derivations/{job_id}").json()["stage"] in {"queued", "starting"}:
        assert time.monotonic() < deadline, "the job never reported progress"
        time.sleep(0.02)


def _ended_remotely(client: TestClient, job_id: str) -> None:
    """With RQ: the RQ job ends as stopped (its horse killed), not left running; the worker
    records it once it has reaped the horse, a moment after the kill."""
    if isinstance(client.app.state.pool, QueuePool):
        deadline = time.monotonic() + 10
        while (status := _remote(client, job_id).get_status()) != JobStatus.STOPPED:
            assert time.monotonic() < deadline, status
            time.sleep(0.05)


def test_progress_events_and_result_are_the_same(client, stanford_classes):
    job_id = client.post("/api/derivations", json={"arm": "stanford",
                                                    "mode": "symbolic"}).json()["id"]
    with client.stream("GET", f"/api/derivations/{job_id}/events") as stream:
        events = [json.loads(line[6:]) for line in stream.iter_lines()
                  if line.startswith("data: ")]
    assert [(e["status"], e["stage"], e["progress"]) for e in events] == STANFORD_EVENTS
    result = client.get(f"/api/derivations/{job_id}").json()["result"]
    assert {k: v["class"] for k, v in result["functions"].items()} == stanford_classes
    if isinstance(client.app.state.pool, QueuePool):
        assert _remote(client, job_id).get_status() == JobStatus.FINISHED  # ran on RQ


def _long_arm() -> dict:
    """The iiwa7 with every centre of mass off its axes and every product of inertia nonzero:
    its symbolic derivation and description take ~2.7 s in one process on this machine, idle
    (the library's iiwa7 ~1.5 s, short enough to finish inside a 1.5 s limit on a good
    day), and it is estimated at 4.7 s, so it is not refused before it starts."""
    document = arm_document(load_arm("iiwa7"))
    for joint in document["joints"]:
        joint["com"] = [0.01, 0.02, 0.03]
        joint["inertia"] = {**joint["inertia"], "xy": 0.001, "xz": 0.002, "yz": 0.003}
    return {**document, "name": "iiwa7, every parameter nonzero"}


LIMIT = 0.5
"""The time limit of the time-limit test: a fifth of the long arm's derivation."""


def test_cancel_kills_the_work_process(client):
    job_id = client.post("/api/derivations", json={"arm": _long_arm(),
                                                    "mode": "symbolic"}).json()["id"]
    _running(client, job_id)
    process = _work_process(client)
    cancelled = client.delete(f"/api/derivations/{job_id}").json()
    assert cancelled["status"] == "cancelled"
    status = wait_for_job(client, job_id, timeout=10)
    assert (status["status"], status.get("error")) == ("cancelled", "cancelled")
    assert process_gone(process)
    _ended_remotely(client, job_id)


def test_the_time_limit_stops_a_long_job(client):
    pool = client.app.state.pool
    pool.time_limit = LIMIT
    try:
        begin = time.monotonic()
        job_id = client.post("/api/derivations", json={"arm": _long_arm(),
                                                        "mode": "symbolic"}).json()["id"]
        _running(client, job_id)
        process = _work_process(client)
        status = wait_for_job(client, job_id, timeout=30)
    finally:
        pool.time_limit = 60.0
    assert (status["status"], status["error"]) == \
        ("failed", f"stopped: the time limit of {LIMIT:g} s was reached")
    assert time.monotonic() - begin < 15  # the limit, not a wait for anything else
    assert process_gone(process)
    _ended_remotely(client, job_id)
    answer = client.post("/api/derivations", json={"arm": "planar_2r"}).json()  # served on
    assert wait_for_job(client, answer["id"])["status"] == "done"


def test_a_full_queue_answers_503_with_retry_after(client):
    pool = client.app.state.pool
    pool.queue_size = 1
    try:
        assert_a_full_queue_answers_503(client, retry_after=str(RETRY_AFTER))
    finally:
        pool.queue_size = 32


def _events(client: TestClient, body: dict) -> tuple[list[tuple], dict]:
    """The (status, stage, progress) of each event of a derivation job, and its end."""
    job_id = client.post("/api/derivations", json=body).json()["id"]
    with client.stream("GET", f"/api/derivations/{job_id}/events") as stream:
        events = [json.loads(line[6:]) for line in stream.iter_lines()
                  if line.startswith("data: ")]
    return ([(e["status"], e["stage"], e["progress"]) for e in events],
            client.get(f"/api/derivations/{job_id}").json())


def test_a_factored_derivation_is_the_same(local_client, rq_client):
    """A 4-joint arm with generic twists is derived as a factored graph: it crosses
    Redis as its arm and the graph is rebuilt, as the local pool's pickle does (a node table
    would expand every function: minutes, past the time limit)."""
    rng = np.random.default_rng(7)
    arm = random_arm(rng, 4, prismatic_probability=0.0).model_dump(mode="json")
    for joint in arm["joints"]:
        joint["alpha"] = float(rng.uniform(0.2, 1.3))
    body = {"arm": arm, "mode": "numeric"}
    local_events, local = _events(local_client, body)
    remote_events, remote = _events(rq_client, body)
    assert remote_events == local_events and local_events[-1][0] == "done"
    assert local["result"]["representation"] == remote["result"]["representation"] == \
        "factored"
    assert {k: v["class"] for k, v in remote["result"]["functions"].items()} == \
        {k: v["class"] for k, v in local["result"]["functions"].items()}


def _close(got: object, expected: object, path: str = "error") -> None:
    """``got`` is ``expected``, numbers to 1e-9 relative: the worker computes on a model
    decoded from its node table, whose sums symengine orders otherwise, so the last bits of
    its numbers differ, and the box search's local optima move by ~1e-10 (the code and its
    operation counts are compared exactly, by the caller)."""
    if isinstance(expected, dict):
        assert isinstance(got, dict) and got.keys() == expected.keys(), path
        for key in expected:
            _close(got[key], expected[key], f"{path}.{key}")
    elif isinstance(expected, list):
        assert isinstance(got, list) and len(got) == len(expected), path
        for i, (a, b) in enumerate(zip(got, expected)):
            _close(a, b, f"{path}[{i}]")
    elif isinstance(expected, float):
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-12), path
    else:
        assert got == expected, path


def test_generated_code_is_the_same(local_client, rq_client):
    """Simplified code with its error over a workspace box: the numeric model, the samples
    and the box cross as JSON (exact code: tests/web/test_queue_workers.py)."""
    body = {"arm": "planar_2r", "lang": "c", "threshold": 0.05,
            "workspace": {"samples": 40, "seed": 3}}
    local = local_client.post("/api/codegen", json=body)
    remote = rq_client.post("/api/codegen", json=body)
    assert local.status_code == remote.status_code == 200, (local.text, remote.text)
    local, remote = local.json(), remote.json()
    assert {k: v for k, v in remote.items() if k != "error"} == \
        {k: v for k, v in local.items() if k != "error"}  # the code itself, ops, form
    _close(remote["error"], local["error"])
    (job,) = [job for job in rq_client.app.state.pool._jobs.values() if job.task == "codegen"]
    assert _remote(rq_client, job.id).get_status() == JobStatus.FINISHED
