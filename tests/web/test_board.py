"""The job board (app/web/board.py): with Redis, any HTTP process answers for a job another
took — its status, its events, its cancel — the owner's reaper leaves a job followed
elsewhere, a job whose owner died reads as failed, a client's job limit holds across the
processes, and ``termscope serve --processes 2``
(uvicorn's workers on one port) answers every poll of a job whichever process takes it.
A real redis-server (tests/services.py); the apps are real apps with real worker
processes."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
import redis
from fastapi.testclient import TestClient

from app.server import create_app
from app.web import board
from app.web.board import JobBoard
from app.web.jobs import JobPool, TooManyJobsError

from .helpers import free_port, make_settings, process_gone, start_server, wait_for_job
from .test_pools_parity import _long_arm


@pytest.fixture
def two(tmp_path: Path, redis_url: str) -> Iterator[tuple[TestClient, TestClient]]:
    """Two HTTP processes' apps on one Redis (two pools, two boards; one database)."""
    apps = [create_app(make_settings(tmp_path, redis_url=redis_url, job_abandon_seconds=2.0))
            for _ in range(2)]
    with TestClient(apps[0]) as first, TestClient(apps[1]) as second:
        yield first, second


def _running(client: TestClient, job_id: str) -> dict:
    deadline = time.monotonic() + 60
    while (status := client.get(f"/api/derivations/{job_id}").json())["stage"] in {
            "queued", "starting"}:
        assert time.monotonic() < deadline, "the job never reported progress"
        time.sleep(0.05)
    return status


def _events(client: TestClient, path: str) -> list[dict]:
    with client.stream("GET", path) as stream:
        return [json.loads(line[5:]) for line in stream.iter_lines()
                if line.startswith("data:")]


def test_another_process_answers_status_events_and_result(two):
    owner, other = two
    job = owner.post("/api/derivations", json={"arm": "stanford", "mode": "symbolic"}).json()
    seen = other.get(f"/api/derivations/{job['id']}")  # at once: on the board before its 202
    assert seen.status_code == 200 and seen.json()["id"] == job["id"]
    assert wait_for_job(other, job["id"])["status"] == "done"
    events = _events(other, f"/api/derivations/{job['id']}/events")
    assert events == _events(owner, f"/api/derivations/{job['id']}/events")
    assert events[-1]["status"] == "done" and len(events) > 3
    assert other.get(f"/api/derivations/{job['id']}").json() == \
        owner.get(f"/api/derivations/{job['id']}").json()  # the result too, as JSON
    assert other.get("/api/derivations/nope").status_code == 404
    assert other.get(f"/api/simulate/jobs/{job['id']}").status_code == 404  # another task's


def spinning_derivations() -> None:
    """Worker setup of the owner's pool: its "derivation" spins until killed (a job that
    stays running as long as a test needs)."""
    from app.analysis.tasks import TASKS

    from .test_jobs import _spin

    TASKS["derivation"] = _spin


@pytest.fixture
def owner_pool(redis_url: str) -> Iterator[JobPool]:
    """An owner: a pool with a board, whose derivations spin; the reaper at 2 s."""
    pool = JobPool(workers=1, worker_setup=spinning_derivations, abandon_after=2.0,
                   board=JobBoard(redis_url))
    pool.start()
    yield pool
    pool.stop()


def test_a_cancel_asked_elsewhere_stops_the_owners_job(owner_pool, two):
    _, other = two
    job = owner_pool.submit("derivation", None)
    _running(other, job.id)
    pid = job.worker_pid
    assert other.delete(f"/api/derivations/{job.id}").json()["status"] == "cancelled"
    assert job.status == "cancelled" and job.error == "cancelled"
    assert pid is not None and process_gone(pid)  # pebble killed the spinning process


def test_a_job_followed_elsewhere_is_not_abandoned(owner_pool, two):
    """Abandoned after 2 s unfollowed: polled only through the other process for 5 s, it
    runs on; its events followed there for 3 s more, too; left alone, it is cancelled."""
    _, other = two
    job = owner_pool.submit("derivation", None)
    _running(other, job.id)
    until = time.monotonic() + 5
    while time.monotonic() < until:
        assert other.get(f"/api/derivations/{job.id}").json()["status"] == "running"
        time.sleep(0.3)
    with other.stream("GET", f"/api/derivations/{job.id}/events") as stream:
        until = time.monotonic() + 3
        for _ in stream.iter_lines():
            if time.monotonic() > until:
                break
    assert job.status == "running"
    deadline = time.monotonic() + 20
    while job.status == "running":
        assert time.monotonic() < deadline, "the unfollowed job was never cancelled"
        time.sleep(0.2)
    assert job.status == "cancelled" and "abandoned" in job.error


def test_a_job_whose_owner_died_reads_as_failed(tmp_path, redis_url, two):
    port = free_port()
    server = start_server(tmp_path / "dead", port, TERMSCOPE_REDIS_URL=redis_url)
    try:
        job = httpx.post(f"http://127.0.0.1:{port}/api/derivations",
                         json={"arm": _long_arm(), "mode": "symbolic"}).json()
        _, other = two
        _running(other, job["id"])
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(server.pid, signal.SIGKILL)
        server.wait(timeout=30)
    status = wait_for_job(other, job["id"], timeout=30)  # its heartbeat expires in ≤ 6 s
    assert status["status"] == "failed"
    assert "server process that took the job stopped" in status["error"]
    assert _events(other, f"/api/derivations/{job['id']}/events")[-1]["status"] == "failed"


def test_two_uvicorn_processes_on_one_port_answer_every_poll(tmp_path, redis_url):
    """``serve --processes 2``: each poll on a new connection, whichever process takes it,
    finds the job (without the board about half would answer 404); the process that did not
    take it answered some of them (it marked the job seen on the board)."""
    port = free_port()
    server = start_server(tmp_path, port, "--processes", "2", TERMSCOPE_REDIS_URL=redis_url)
    try:
        base = f"http://127.0.0.1:{port}"
        job = httpx.post(f"{base}/api/derivations", json={"arm": "stanford"}).json()
        seen_key = f"termscope:job:{job['id']}:seen"
        codes = []
        with redis.Redis.from_url(redis_url) as connection:
            while len(codes) < 200 and not (len(codes) >= 20 and connection.exists(seen_key)):
                with httpx.Client() as fresh:  # a new connection each time
                    codes.append(fresh.get(f"{base}/api/derivations/{job['id']}").status_code)
            assert connection.exists(seen_key), "every poll went to the process that owns it"
        assert set(codes) == {200}
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=30)


def test_more_processes_need_redis_and_a_count(tmp_path):
    with pytest.raises(RuntimeError, match="TERMSCOPE_REDIS_URL"):
        start_server(tmp_path, free_port(), "--processes", "2")
    with pytest.raises(RuntimeError, match="--processes 0: give 1 to 64"):
        start_server(tmp_path, free_port(), "--processes", "0")


def test_the_board_outlives_a_redis_restart(owner_pool, two, redis_server):
    """Redis killed: /api/health names the board's Redis, the jobs run on; restarted (empty:
    no persistence), the board is written again — the job started meanwhile too, within a
    few seconds — and a new job is followed and cancelled elsewhere."""
    _, other = two
    redis_server.kill()
    job = owner_pool.submit("derivation", None)  # its copy fails: it runs on, unseen
    deadline = time.monotonic() + 10
    while "job board's Redis" not in owner_pool.health():
        assert time.monotonic() < deadline, owner_pool.health()
        time.sleep(0.1)
    assert job.status in {"queued", "running"}
    redis_server.start()
    later = owner_pool.submit("derivation", None)
    assert _running(other, later.id)["status"] == "running"
    deadline = time.monotonic() + 10
    while owner_pool.health() != "ok":
        assert time.monotonic() < deadline, owner_pool.health()
        time.sleep(0.1)
    copied = other.get(f"/api/derivations/{job.id}")  # (the reaper may have taken it since:
    assert copied.status_code == 200  # nobody followed it)
    assert copied.json()["status"] in {"running", "cancelled"}
    assert other.delete(f"/api/derivations/{later.id}").json()["status"] == "cancelled"


@pytest.fixture
def limited_pools(redis_url: str) -> Iterator[tuple[JobPool, JobPool]]:
    """Two processes' pools on one board, one live job per client, derivations that spin."""
    pools = [JobPool(workers=1, worker_setup=spinning_derivations, per_client=1,
                     board=JobBoard(redis_url)) for _ in range(2)]
    for pool in pools:
        pool.start()
    yield pools[0], pools[1]
    for pool in pools:
        pool.stop()


@pytest.fixture
def short_leases(monkeypatch: pytest.MonkeyPatch) -> None:
    """Beats every 0.5 s, leases of 1.5 s (read by the board's threads as they run)."""
    monkeypatch.setattr(board, "BEAT", 0.5)
    monkeypatch.setattr(board, "LEASE", 1.5)


def test_a_clients_job_limit_holds_across_processes(short_leases, limited_pools):
    """One job of a client in one process: the other refuses the client's next (429), also
    after the claim's lease has been renewed twice; the job ended, the other admits the
    client's next at once; another client is admitted meanwhile."""
    first, second = limited_pools
    job = first.submit("derivation", None, client="203.0.113.7")
    with pytest.raises(TooManyJobsError):
        second.submit("derivation", None, client="203.0.113.7")
    assert second.submit("derivation", None, client="198.51.100.1").status == "queued"
    time.sleep(2 * board.LEASE)  # renewed by the owner every BEAT s
    with pytest.raises(TooManyJobsError):
        second.submit("derivation", None, client="203.0.113.7")
    with first.board._lock:  # no copy is written meanwhile: the final one waits
        first.cancel(job.id)
        deadline = time.monotonic() + 5
        while not job.final:
            assert time.monotonic() < deadline, "the job was never cancelled"
            time.sleep(0.01)
        # freed as the job ended, not once its final copy is written: admitted at once
        assert second.submit("derivation", None, client="203.0.113.7").status == "queued"


def test_a_claim_nobody_renews_expires(redis_url, monkeypatch):
    """A process that died renews nothing: its clients' places are free after the lease."""
    monkeypatch.setattr(board, "LEASE", 1.0)
    dead, alive = JobBoard(redis_url), JobBoard(redis_url)  # neither listening: no renewals
    job = JobPool(board=dead).finished_job(None)  # any job object with an id
    job.status = "running"
    assert dead.claim("203.0.113.7", job, 1)
    assert not alive.claim("203.0.113.7", job, 1)
    time.sleep(1.2)
    assert alive.claim("203.0.113.7", job, 1)
