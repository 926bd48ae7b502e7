"""CPU per computed significance answer, by stage: where its milliseconds go.

PUMA 560, 500 samples, distinct motions (``bench_web.fresh_motion``), derivation done first.
Every figure is CPU time (``time.process_time``: all threads of this process), not wall time,
so it hardly depends on what else the machine runs; the load average is printed with it.

* in a compute process (``app.web.compute``): sampling the motion, ``term_values`` (the
  compiled evaluation), ``significance_summary`` (ranking, shares, series), ``encode``
  (orjson + the finiteness check), and pickling the task's arguments and its answer. Three
  ways, each motion through all three in turn (so they share the machine's conditions):
  *before* (``answer_before``: the earlier code, the list form), *now, lists* (the
  default answer: the same bytes as before, checked) and *now, base64* (``series: "base64"``,
  what the page asks for: each series packed), both as ``significance_task`` runs them
  without a threshold (the summary's numbers checked where they are made, the answer not
  scanned for nulls). Sampling the motion is the same code in all three (its columns differ
  by the measurement's noise alone: a scale for the others); then the packing of an answer's
  series by the standard library's base64 and by pybase64;
* in the HTTP process: parsing and validating the body (pydantic) and the route's own work
  (arm, limits, cache keys);
* the hand-over to a compute process and back, three ways in alternating rounds (the
  machine's speed changes from minute to minute), each a task that only answers the page's
  answer's size, 20 in flight, 2 processes: ``ProcessPoolExecutor`` as the pool was, the
  executor with its pipes widened to 1 MB, and ``ComputePool`` (its own pipes, read by the
  event loop); CPU of this process and of the compute processes (/proc) per task, and the
  ratios.

What is left of the HTTP process's CPU per answer (``bench_web``'s figure) is uvicorn's
HTTP parsing and response, the middleware and FastAPI's routing.

    .venv/bin/python -m benchmarks.run answer
    .venv/bin/python -m benchmarks.bench_answer handover   # the hand-over stage alone
"""

from __future__ import annotations

import asyncio
import json
import os
import pickle
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from benchmarks import answer_before
from benchmarks.bench_web import fresh_motion

ARM = "puma560"
ANSWERS = 100
HANDOVERS = 1200
ROUNDS = 6  # the hand-over's ways in turn, this many times
IN_FLIGHT = 20
ANSWER_BYTES = 412_674  # a PUMA 560 answer of 500 samples before (and in the list form now)
PAGE_ANSWER_BYTES = 256_200  # the same in the page's form (series: "base64"), measured
STAGES = ("sample motion", "term_values", "summary", "encode", "pickle args + answer")
_sizes: dict[str, int] = {}  # the answers' sizes measured by compute_stages, by way


def echo(model: object, args: dict) -> bytes:
    """A task that costs nothing (module level: pickled by name to the compute process)."""
    return b"x" * args.get("bytes", ANSWER_BYTES)


def _load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def compute_stages() -> None:
    from app.analysis.motion import sample_motion
    from app.analysis.significance import significance_summary, term_values
    from app.arm_files import load_arm
    from app.web.compute import (
        encode,
        finite_numbers,
        list_positions,
        packed_positions,
        packed_series,
        plot_series,
    )
    from app.web.engine import arm_key
    from app.web.tasks import derivation

    arm = load_arm(ARM)
    model = pickle.loads(pickle.dumps(derivation(  # as a compute process gets it
        {"arm": arm, "mode": "symbolic", "describe": False}, lambda f, s: None)["symbolic"]))
    Way = tuple[Callable[..., Any], Callable[..., dict[str, Any]], Callable[..., bytes]]

    def checked(report: dict[str, Any]) -> bytes:  # as significance_task without a threshold
        return encode(report, "motion", 10**9, checked=True)

    ways: dict[str, Way] = {
        "before": (answer_before.term_values, lambda tv: answer_before.significance_summary(
            tv, None, arm, plot_series), lambda report: encode(report, "motion", 10**9)),
        "now, lists": (term_values, lambda tv: significance_summary(
            tv, None, arm, plot_series, list_positions, finite_numbers), checked),
        "now, base64": (term_values, lambda tv: significance_summary(
            tv, None, arm, packed_series, packed_positions, finite_numbers), checked),
    }
    for evaluate, summarise, encoded in ways.values():  # compiled once
        encoded(summarise(evaluate(model, sample_motion(arm, fresh_motion(0)))))
    spent = {way: dict.fromkeys(STAGES, 0.0) for way in ways}
    began = _load()
    for index in range(ANSWERS):
        spec = fresh_motion(20_000 + index)
        answers = {}
        for way, (evaluate, summarise, encoded) in ways.items():
            t0 = time.process_time()
            samples = sample_motion(arm, spec)
            t1 = time.process_time()
            values = evaluate(model, samples)
            t2 = time.process_time()
            report = summarise(values)
            t3 = time.process_time()
            content = encoded(report)
            t4 = time.process_time()
            pickle.loads(pickle.dumps(("significance", 1.0, ("symbolic", "key"), arm_key(arm),
                                       None, {"motion": spec, "threshold": None})))
            pickle.loads(pickle.dumps(("ok", content)))
            t5 = time.process_time()
            for stage, seconds in zip(STAGES, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
                spent[way][stage] += seconds
            answers[way] = content
        if answers["now, lists"] != answers["before"]:
            raise AssertionError(f"motion {index}: the list form's bytes are not as before")
        _sizes.update((way, len(content)) for way, content in answers.items())
    print(f"compute process, CPU per answer ({ARM}, 500 samples, {ANSWERS} distinct motions, "
          f"each through the three ways in turn; {began} -> {_load()}); the list form's bytes "
          f"checked equal to before's:")
    print(f"  {'':22s} " + "".join(f"{way:>13s}" for way in ways))
    for stage in (*STAGES, "in all"):
        figures = [sum(spent[way].values()) if stage == "in all" else spent[way][stage]
                   for way in ways]
        print(f"  {stage:22s} " + "".join(f"{1000 * f / ANSWERS:10.2f} ms" for f in figures))
    print(f"  {'answer':22s} " + "".join(f"{_sizes[way] / 1000:10.1f} kB" for way in ways))
    _packing(model.n)


def _packing(n: int) -> None:
    """The base64 of an answer's series (F_i and each kind's, float32, one string each), by
    the standard library and by pybase64 (the dependency's reason, README)."""
    import binascii

    import numpy as np
    import pybase64

    from app.analysis.terms import KINDS

    rows = np.random.default_rng(0).normal(size=(n * (1 + len(KINDS)), 500)).astype("<f4")
    data, step = memoryview(rows.tobytes()), 4 * rows.shape[1]
    ways = {"binascii": lambda b: binascii.b2a_base64(b, newline=False).decode("ascii"),
            "pybase64": pybase64.b64encode_as_string}
    spent = dict.fromkeys(ways, 0.0)
    for _ in range(200):
        for name, way in ways.items():
            t0 = time.process_time()
            strings = [way(data[at: at + step]) for at in range(0, len(data), step)]
            spent[name] += time.process_time() - t0
        assert len(set(strings)) == len(rows)
    print(f"  packing the {len(rows)} series of an answer: " + ", ".join(
        f"{name} {1000 * seconds / 200:.3f} ms" for name, seconds in spent.items()))


def http_stages() -> None:
    from app.web.engine import LRU, arm_key
    from app.web.limits import check_motion, check_predicted, significance_numbers
    from app.web.routes.analysis import _arm
    from app.web.schemas import SignificanceRequest
    from app.web.settings import Settings

    settings = Settings(view=False)
    bodies = [json.dumps({"arm": ARM, "motion": fresh_motion(i)}).encode()
              for i in range(HANDOVERS)]
    began = _load()
    t0 = time.process_time()
    parsed = [SignificanceRequest.model_validate_json(body) for body in bodies]
    t1 = time.process_time()
    cache = LRU(4)
    for body in parsed:
        arm = _arm(body.arm, body.lock)
        count = check_motion(body.motion, settings)
        check_predicted(significance_numbers(count, arm.n), ("motion", "samples"), settings)
        cache.get(("significance", arm_key(arm), body.model_dump_json(exclude={"arm", "lock"})))
    t2 = time.process_time()
    print(f"HTTP process, CPU per request ({HANDOVERS} requests; {began} -> {_load()}):")
    print(f"  {'parse + validate':22s} {1000 * (t1 - t0) / HANDOVERS:6.3f} ms")
    print(f"  {'route work':22s} {1000 * (t2 - t1) / HANDOVERS:6.3f} ms")
    handover_stage()


def _child_seconds(pids: list[int]) -> float:
    """CPU seconds (user + system) the processes ``pids`` used so far (/proc)."""
    ticks, total = os.sysconf("SC_CLK_TCK"), 0.0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / ticks
    return total


class _Executor:
    """The hand-over as it was: ``ProcessPoolExecutor`` (forkserver), its pipes as they are
    or widened to 1 MB (``F_SETPIPE_SZ``, the brief's cheapest candidate)."""

    def __init__(self, widened: bool) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        from app.web import compute

        self.executor = ProcessPoolExecutor(2, mp_context=multiprocessing.get_context(
            "forkserver"))
        if widened:  # the result queue (shared by the processes) and the call queue
            for queue in (self.executor._result_queue, self.executor._call_queue):
                compute._widen(queue._reader.fileno())
        for future in [self.executor.submit(os.getpid) for _ in range(8)]:
            future.result()

    def pids(self) -> list[int]:
        return sorted(self.executor._processes)

    async def one(self, size: int) -> bytes:
        return await asyncio.wrap_future(self.executor.submit(echo, None, {"bytes": size}))

    def stop(self) -> None:
        self.executor.shutdown()


class _Pool:
    """The hand-over now: ``ComputePool`` (its own pipes, read by the event loop), a real
    task's path (the model by key: sent once, then named) with a task that only answers."""

    def __init__(self, model: object) -> None:
        from app.web import compute

        compute.TASKS["echo"] = echo  # pickled by name: the process finds it by import
        self.pool = compute.ComputePool(2)
        self.pool.start()
        self.model = model
        self.arm_json = model.arm.model_dump_json()  # type: ignore[attr-defined]

    def pids(self) -> list[int]:
        return self.pool.pids()

    async def _model(self) -> object:
        return self.model

    async def one(self, size: int) -> bytes:
        return await self.pool.run("echo", ("bench", "echo"), self.arm_json, {"bytes": size},
                                   self._model)  # type: ignore[arg-type]

    def stop(self) -> None:
        self.pool.stop()


def handover_stage() -> None:
    """The hand-over to a compute process and back, three ways in alternating rounds (the
    machine's speed changes from minute to minute): CPU of this process (the event loop and
    the executor's threads) and of the 2 compute processes, per task."""
    from app.arm_files import load_arm
    from app.web.tasks import derivation

    model = derivation({"arm": load_arm("planar_2r"), "mode": "symbolic", "describe": False},
                       lambda f, s: None)["symbolic"]
    size = _sizes.get("now, base64", PAGE_ANSWER_BYTES)
    ways = {"executor": lambda: _Executor(False),
            "executor, pipes 1 MB": lambda: _Executor(True),
            "ComputePool": lambda: _Pool(model)}

    async def handovers(way: Any, count: int) -> None:
        gate = asyncio.Semaphore(IN_FLIGHT)

        async def one() -> None:
            async with gate:
                if len(await way.one(size)) != size:
                    raise AssertionError("an answer came back cut")
        await asyncio.gather(*(one() for _ in range(count)))

    spent = {name: [0.0, 0.0] for name in ways}
    loads = []
    for _ in range(ROUNDS):
        loads.append(os.getloadavg()[0])
        for name, make in ways.items():
            way = make()
            try:
                asyncio.run(handovers(way, 40))  # warm: the model sent, the processes busy
                pids = way.pids()
                here, there = time.process_time(), _child_seconds(pids)
                asyncio.run(handovers(way, HANDOVERS // ROUNDS))
                spent[name][0] += time.process_time() - here
                spent[name][1] += _child_seconds(pids) - there
            finally:
                way.stop()
    print(f"hand-over to a compute process and back, CPU per task ({size / 1000:.0f} kB answer, "
          f"{IN_FLIGHT} in flight, 2 processes, {HANDOVERS} tasks per way in {ROUNDS} "
          f"alternating rounds; load {min(loads):.2f}-{max(loads):.2f}):")
    print(f"  {'':22s} {'HTTP process':>14s} {'processes':>12s} {'in all':>10s}")
    totals = {}
    for name, (here, there) in spent.items():
        totals[name] = here + there
        print(f"  {name:22s} {1000 * here / HANDOVERS:11.3f} ms {1000 * there / HANDOVERS:9.3f} ms "
              f"{1000 * (here + there) / HANDOVERS:7.3f} ms")
    for name in ("executor, pipes 1 MB", "ComputePool"):
        print(f"  {name} / executor: HTTP process "
              f"{spent[name][0] / spent['executor'][0]:.2f}, in all "
              f"{totals[name] / totals['executor']:.2f}")


def main() -> None:
    compute_stages()
    http_stages()


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_answer",
                                     description="CPU per computed significance answer, by "
                                                 "stage (all stages when none is named).")
    parser.add_argument("stage", nargs="?", choices=["handover"],
                        help="the hand-over to a compute process and back, alone")
    handover_stage() if parser.parse_args().stage == "handover" else main()
