"""The job pool itself (app/web/jobs.py), with tiny fake tasks in real worker processes:
progress in order and followers woken when it is sent, the time limit, cancellation, a full
queue, a worker killed from outside, and an event stream whose client goes away."""

from __future__ import annotations

import asyncio
import contextlib
import functools
import os
import re
import signal
import statistics
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi import APIRouter, FastAPI

from app.web import jobs
from app.web.jobs import Job, JobFailedError, JobPool
from app.web.routes.following import add_job_routes
from app.web.schemas import FollowedJob


# -- the fake tasks: they run in the worker processes -----------------------------------------
def fake_tasks() -> None:
    """Worker setup (JobPool(worker_setup=...)): add the fake tasks to the worker's table.
    The workers are forked from a forkserver, so monkeypatching TASKS here would not reach
    them; this function is pickled by name and runs in each worker."""
    from app.analysis.tasks import TASKS

    TASKS.update({"echo": _echo, "gated": _gated, "spin": _spin})


def _echo(payload: Any, progress: Callable[[float, str], None]) -> Any:
    progress(0.5, "half")
    return payload


def _gated(payload: dict[str, Any], progress: Callable[[float, str], None]) -> str:
    """Per step: progress stamped with the (system-wide) monotonic clock when sent, then block
    until the test opens that step's gate (a FIFO each: opening one for reading waits for a
    writer, and a writer left open on one cannot let the next step through)."""
    gates = payload["gates"]
    for step, path in enumerate(gates):
        progress((step + 1) / (len(gates) + 1), f"step {step} at {time.monotonic()!r}")
        with open(path, "rb") as gate:
            gate.read(1)
    return "opened"


def _spin(payload: Any, progress: Callable[[float, str], None]) -> None:
    progress(0.1, "spinning")
    while True:  # a long loop that never looks at a pipe: only killing stops it
        pass


# -- helpers ------------------------------------------------------------------------------------
@pytest.fixture
def make_pool() -> Iterator[Callable[..., JobPool]]:
    """JobPool(workers=1, the fake tasks, **options); each is stopped after the test."""
    pools: list[JobPool] = []

    def make(**options: Any) -> JobPool:
        pool = JobPool(**{"workers": 1, "worker_setup": fake_tasks, **options})
        pools.append(pool)
        return pool

    yield make
    for pool in pools:
        pool.stop()


def _until(job: Job, predicate: Callable[[dict[str, Any]], bool],
           timeout: float = 60.0) -> dict[str, Any]:
    """The first event of ``job`` that satisfies ``predicate`` (following, not polling)."""
    async def watch() -> dict[str, Any]:
        async with contextlib.aclosing(job.follow()) as events:
            async for event in events:
                if predicate(event):
                    return event
        raise AssertionError(f"the job ended without it: {job.events}")

    return asyncio.run(asyncio.wait_for(watch(), timeout))


def _running(job: Job, stage: str) -> None:
    _until(job, lambda event: event["stage"] == stage)


def _failure(job: Job, timeout: float) -> JobFailedError:
    failure = job.future.exception(timeout=timeout)
    assert isinstance(failure, JobFailedError), job.events
    return failure


# -- the tests ----------------------------------------------------------------------------------
def test_progress_arrives_in_order_when_it_is_sent(make_pool, tmp_path: Path):
    steps = 6
    gates = [tmp_path / f"gate{step}" for step in range(steps)]
    for gate in gates:
        os.mkfifo(gate)
    pool = make_pool(time_limit=60)
    job = pool.submit("gated", {"gates": [str(gate) for gate in gates]})

    def open_gate(step: int) -> None:
        deadline = time.monotonic() + 30
        while True:  # until the worker has it open for reading (a failure, not a hang, if not)
            try:
                writer = os.open(gates[step], os.O_WRONLY | os.O_NONBLOCK)
                break
            except OSError:  # ENXIO: no reader yet
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.001)
        os.write(writer, b"x")
        os.close(writer)

    async def follow() -> tuple[list[dict[str, Any]], list[float]]:
        seen, latencies = [], []
        async for event in job.follow():
            seen.append(event)
            if event["stage"].startswith("step "):
                # woken while the worker is blocked on the gate: nothing else can have sent it
                latencies.append(time.monotonic() - float(event["stage"].split(" at ")[1]))
                await asyncio.to_thread(open_gate, len(latencies) - 1)
        return seen, latencies

    seen, latencies = asyncio.run(asyncio.wait_for(follow(), 60))
    assert [event["status"] for event in seen] == \
        ["queued"] + ["running"] * (steps + 1) + ["done"]
    assert seen[1]["stage"] == "starting"
    assert [event["stage"].split(" at ")[0] for event in seen[2:-1]] == \
        [f"step {step}" for step in range(steps)]
    progress = [event["progress"] for event in seen]
    assert progress == sorted(progress) and progress[-1] == 1.0
    assert job.result == "opened" and job.followers == 0
    # the follower had each event promptly (the old poll took up to 50 ms, 25 on average)
    assert statistics.median(latencies) < 0.025, latencies


def test_a_late_follower_replays_every_event(make_pool):
    pool = make_pool()
    job = pool.submit("echo", {"x": 1})
    assert job.future.result(timeout=60).result == {"x": 1}
    replay = _until(job, lambda event: event["status"] == "done")
    assert replay == job.events[-1] and job.followers == 0
    assert [event["stage"] for event in job.events] == ["queued", "starting", "half", "done"]




def test_job_ids_carry_the_node_name_when_there_is_one(make_pool):
    """TERMSCOPE_NODE: "<node>.<token>", by which a proxy routes /api/derivations/<id> to the
    process holding the job; without it the token alone, as before."""
    named, plain = make_pool(node="m1"), make_pool()
    for pool, pattern in ((named, r"m1\.[A-Za-z0-9_-]{16}"), (plain, r"[A-Za-z0-9_-]{16}")):
        job = pool.submit("echo", 3)
        assert re.fullmatch(pattern, job.id) and pool.get(job.id) is job
        assert job.future.result(timeout=60).result == 3
        cached = pool.finished_job(3)
        assert re.fullmatch(pattern, cached.id) and pool.get(cached.id) is cached



def test_a_worker_killed_from_outside_fails_its_job_and_the_pool_recovers(make_pool):
    pool = make_pool(time_limit=600)
    job = pool.submit("spin", None)
    _running(job, "spinning")
    pid = job.worker_pid
    os.kill(pid, signal.SIGKILL)
    failure = _failure(job, timeout=10)  # pebble sees the death now, not at the deadline
    assert job.status == "failed" and job.error_kind == "unavailable"  # 503, not 422
    assert str(failure) == "the worker process died (killed, or out of memory)"
    after = pool.submit("echo", "again")
    assert after.future.result(timeout=60).result == "again"
    assert after.worker_pid is not None and after.worker_pid != pid


def _die_once(flag: str) -> None:
    """Worker setup: the first worker to start exits at once (a worker that cannot start:
    pebble's pool breaks when every worker has died); the next ones run."""
    fake_tasks()
    if not os.path.exists(flag):
        open(flag, "w").close()
        os._exit(3)


def test_workers_that_die_as_they_start_fail_the_job_as_unavailable_and_a_new_pool_runs(
        make_pool, tmp_path: Path):
    pool = make_pool(worker_setup=functools.partial(_die_once, str(tmp_path / "died")))
    first = pool.submit("echo", "lost")
    failure = _failure(first, timeout=60)
    assert first.status == "failed" and first.error_kind == "unavailable", str(failure)
    again = pool.submit("echo", "again")
    assert again.future.result(timeout=60).result == "again"
    assert pool.health() == "ok"


def test_an_event_stream_ends_when_its_client_goes_away(make_pool):
    pool = make_pool(time_limit=600)
    job = pool.submit("spin", None)
    _running(job, "spinning")
    app, router = FastAPI(), APIRouter(prefix="/api/spins")
    add_job_routes(router, "", task="spin", what="spin", status_model=FollowedJob)
    app.include_router(router)
    app.state.pool = pool
    path = f"/api/spins/{job.id}/events"
    scope = {"type": "http", "asgi": {"version": "3.0", "spec_version": "2.3"},
             "http_version": "1.1", "method": "GET", "scheme": "http", "path": path,
             "raw_path": path.encode(), "query_string": b"", "root_path": "",
             "headers": [(b"host", b"test")], "server": ("test", 80),
             "client": ("127.0.0.1", 50000)}

    async def call() -> list[dict[str, Any]]:
        gone = asyncio.Event()
        sent: list[dict[str, Any]] = []
        requested = False

        async def receive() -> dict[str, Any]:
            nonlocal requested
            if not requested:
                requested = True
                return {"type": "http.request", "body": b"", "more_body": False}
            await gone.wait()
            return {"type": "http.disconnect"}

        async def send(message: dict[str, Any]) -> None:
            sent.append(message)
            if b"spinning" in message.get("body", b""):
                assert job.followers == 1
                gone.set()  # the client closes the page while the job still runs

        await asyncio.wait_for(app(scope, receive, send), 10)
        return sent

    sent = asyncio.run(call())
    assert sent[0]["status"] == 200
    body = b"".join(message.get("body", b"") for message in sent[1:])
    assert body.startswith(b'data: {"status": "queued", "progress": 0.0, "stage": "queued"}\n\n')
    assert job.followers == 0 and job.status == "running"  # the stream ended, not the job
    pool.cancel(job.id)
    _failure(job, timeout=10)


# -- under load: per-client limit, waiting for another job, abandoned jobs ---------------------
def test_one_client_has_at_most_per_client_live_jobs(make_pool):
    pool = make_pool(time_limit=600, per_client=2)
    first = pool.submit("spin", None, client="a")
    second = pool.submit("echo", 1, client="a")
    with pytest.raises(jobs.TooManyJobsError, match="at most 2 derivations"):
        pool.submit("echo", 2, client="a")
    assert pool.live_jobs("a") == 2
    assert pool.submit("echo", 3, client="b").future  # another client is not limited by a's
    token = jobs.CURRENT_CLIENT.set("a")  # a request's client (set by the middleware)
    try:
        with pytest.raises(jobs.TooManyJobsError):
            pool.submit("echo", 4)
    finally:
        jobs.CURRENT_CLIENT.reset(token)
    pool.cancel(first.id)
    assert second.future.result(timeout=60).result == 1
    assert pool.live_jobs("a") == 0
    assert pool.submit("echo", 5, client="a").future.result(timeout=60).result == 5


def test_a_job_after_another_is_queued_when_that_one_is_done_and_fails_with_it(make_pool):
    pool = make_pool(time_limit=600, queue_size=2)
    first = pool.submit("spin", None)
    _running(first, "spinning")
    later = pool.submit("echo", {"made": None}, after=first,
                        prepare=lambda job: job.payload.update(made="by the first"))
    assert later.status == "queued" and "same structure" in later.stage
    assert first.followers == 1  # a job waiting for it follows it: it is not abandoned
    pool.cancel(first.id)  # cancelled: the waiting one runs by itself, without prepare
    assert later.future.result(timeout=60).result == {"made": None}
    done = pool.submit("echo", 1)
    done.future.result(timeout=60)
    never = pool.submit("echo", 2, after=done)  # already final: queued at once
    assert never.after is None and never.future.result(timeout=60).result == 2
    pool.time_limit = 0.5
    failing = pool.submit("spin", None)
    failing_after = pool.submit("echo", 3, after=failing)
    assert "time limit" in str(_failure(failing_after, timeout=30))  # failed as that one did


def test_a_job_nobody_follows_is_cancelled_after_the_grace_period(make_pool):
    pool = make_pool(time_limit=600, abandon_after=0.3)
    job = pool.submit("spin", None)

    async def follow_for(seconds: float) -> None:
        async def read() -> None:
            async for _ in job.follow():
                pass
        with contextlib.suppress(asyncio.TimeoutError):
            await asyncio.wait_for(read(), seconds)

    asyncio.run(follow_for(1.5))  # followed for five grace periods: still running
    assert job.status == "running" and job.followers == 0
    failure = _failure(job, timeout=10)  # then nobody: cancelled, its worker killed
    assert job.status == "cancelled" and "abandoned" in str(failure)
