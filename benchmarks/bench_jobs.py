"""The job pool's cost (app/web/jobs.py, pebble's process pool): a job's hand-over and the
stop of a running one.

* Hand-over: ``ROUNDS`` jobs of a task that only answers its payload (a tiny dict, then a
  PUMA 560 symbolic model, as a derivation job answers it), one at a time on a warm pool of
  one worker: wall time per job, and the same task called in this process (the reference);
  next to a derivation of the PUMA 560 (what a job usually is).
* Stop: a job spinning in C-free Python cancelled while running, and one past its time
  limit: seconds from the cancel (or the limit) to the job's end, and to the next job
  answering on the replaced process.
* The job board (app/web/board.py, with a Redis of the run's own): the tiny job's hand-over
  on a pool that copies its jobs to Redis, beside the same pool without (paired, in turns),
  and the time until another process's reader finds a new job's final state.

    .venv/bin/python -m benchmarks.run jobs
"""

from __future__ import annotations

import os
import pickle
import statistics
import time
from typing import Any

from app.web.jobs import JobPool

ROUNDS = 200


def _echo(payload: Any, progress: Any) -> Any:
    progress(0.5, "half")
    return payload


def _spin(payload: Any, progress: Any) -> None:
    progress(0.1, "spinning")
    while True:
        pass


def bench_tasks() -> None:
    """Worker setup: the benchmark's tasks in the worker's table (pickled by name)."""
    from app.analysis.tasks import TASKS

    TASKS.update({"bench_echo": _echo, "bench_spin": _spin})


def _per_job(pool: JobPool, payload: Any, rounds: int) -> float:
    times = []
    for _ in range(rounds):
        begin = time.perf_counter()
        pool.submit("bench_echo", payload).future.result(timeout=60)
        times.append(time.perf_counter() - begin)
    return statistics.median(times)


def _running(job: Any, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while job.stage != "spinning":
        if time.monotonic() > deadline:
            raise RuntimeError(f"the job did not start: {job.events}")
        time.sleep(0.001)


def main() -> None:
    from app.analysis.tasks import DerivationTask, derivation
    from app.arm_files import load_arm

    model = derivation(DerivationTask(load_arm("puma560"), "symbolic"),
                       lambda fraction, stage: None).symbolic
    pool = JobPool(workers=1, time_limit=1.0, worker_setup=bench_tasks, per_client=None)
    try:
        pool.submit("bench_echo", 0).future.result(timeout=120)  # the process started
        print(f"job hand-over, one worker, warm, median of {ROUNDS} jobs (load "
              f"{os.getloadavg()[0]:.2f}):")
        for label, payload, rounds in (("tiny payload", {"x": 1}, ROUNDS),
                                       ("PUMA 560 model in and out", model, ROUNDS // 10)):
            job = _per_job(pool, payload, rounds)
            begin = time.perf_counter()
            for _ in range(rounds):
                _echo(pickle.loads(pickle.dumps(payload)), lambda f, s: None)
            here = (time.perf_counter() - begin) / rounds
            print(f"  {label:28s} {1000 * job:7.2f} ms a job; in this process (pickled once) "
                  f"{1000 * here:7.3f} ms")
        begin = time.perf_counter()
        derivation(DerivationTask(load_arm("puma560"), "symbolic", describe=True),
                   lambda fraction, stage: None)
        print(f"  a PUMA 560 derivation + zeros + description here: "
              f"{time.perf_counter() - begin:.2f} s")
        job = pool.submit("bench_spin", None)
        _running(job)
        begin = time.perf_counter()
        pool.cancel(job.id)
        job.future.exception(timeout=30)
        stopped = time.perf_counter() - begin
        pool.submit("bench_echo", 1).future.result(timeout=60)
        print(f"  cancel of a running job: ended {1000 * stopped:.0f} ms after the cancel, the "
              f"next job answered {1000 * (time.perf_counter() - begin):.0f} ms after it "
              "(a new process)")
        job = pool.submit("bench_spin", None)
        _running(job)
        started = time.perf_counter()
        job.future.exception(timeout=30)
        print(f"  time limit {pool.time_limit:g} s: the job ended "
              f"{time.perf_counter() - started:.2f} s after it started spinning ({job.error})")
    finally:
        pool.stop()
    _board()


def _board() -> None:
    import asyncio

    from app.web.board import JobBoard
    from tests.services import RedisServer

    redis = RedisServer.create()
    pools = {"without the board": JobPool(workers=1, worker_setup=bench_tasks),
             "with the board": JobPool(workers=1, worker_setup=bench_tasks,
                                       board=JobBoard(redis.url))}
    reader = JobBoard(redis.url)
    try:
        times: dict[str, list[float]] = {name: [] for name in pools}
        for pool in pools.values():
            _per_job(pool, {"x": 1}, 20)  # warm
        for _ in range(5):  # in turns: neither gets the machine's quieter minute alone
            for name, pool in pools.items():
                times[name].append(_per_job(pool, {"x": 1}, ROUNDS // 5))
        plain, boarded = (statistics.median(times[name]) for name in pools)
        print(f"job board (load {os.getloadavg()[0]:.2f}): the tiny job's hand-over "
              f"{1000 * boarded:.2f} ms with it, {1000 * plain:.2f} ms without: "
              f"{boarded / plain:.2f} x (medians of 5 turns of {ROUNDS // 5} jobs)")

        async def seen_final() -> float:
            job = pools["with the board"].submit("bench_echo", {"x": 2})
            job.future.result(timeout=60)
            begin = time.perf_counter()
            while (found := await reader.job(job.id)) is None or found.status != "done":
                await asyncio.sleep(0.0005)
            return time.perf_counter() - begin

        lags = [asyncio.run(seen_final()) for _ in range(50)]
        print(f"  a reader of the board (its own Redis connection, as another process has) "
              f"finds a job's end {1000 * statistics.median(lags):.2f} ms "
              f"after its owner recorded it (median of 50; max {1000 * max(lags):.2f} ms)")
    finally:
        for pool in pools.values():
            pool.stop()
        redis.remove()


if __name__ == "__main__":
    main()
