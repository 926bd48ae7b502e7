"""CPU per computed significance answer, by stage: where its milliseconds go.

PUMA 560, 500 samples, distinct motions (``bench_web.fresh_motion``), derivation done first.
Every figure is CPU time (``time.process_time``: all threads of this process), not wall time,
so it hardly depends on what else the machine runs; the load average is printed with it.

* in the analysis thread (``app.web.answers``): sampling the motion, ``term_values`` (the
  compiled evaluation), ``significance_summary`` (ranking, shares, series), ``encode``
  (orjson + the finiteness check). Three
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
What is left of the HTTP process's CPU per answer (``bench_web``'s figure) is uvicorn's
HTTP parsing and response, the middleware and FastAPI's routing.

    .venv/bin/python -m benchmarks.run answer
"""

from __future__ import annotations

import json
import os
import pickle
import time
from collections.abc import Callable
from typing import Any

from benchmarks import answer_before
from benchmarks.bench_web import fresh_motion

ARM = "puma560"
ANSWERS = 100
REQUESTS = 1200
STAGES = ("sample motion", "term_values", "summary", "encode")
_sizes: dict[str, int] = {}  # the answers' sizes measured by compute_stages, by way


def _load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def compute_stages() -> None:
    from app.analysis.motion import sample_motion
    from app.analysis.significance import significance_summary, term_values
    from app.analysis.tasks import DerivationTask, derivation
    from app.arm_files import load_arm
    from app.web.answers import encode, plot_series, written

    arm = load_arm(ARM)
    model = pickle.loads(pickle.dumps(derivation(  # as the job pool's worker answers it
        DerivationTask(arm, "symbolic"), lambda f, s: None).symbolic))
    Way = tuple[Callable[..., Any], Callable[..., dict[str, Any]], Callable[..., bytes]]

    def lists(report: dict[str, Any]) -> bytes:  # as significance_task writes it
        return encode(written(report, compact=False), "motion", 10**9)

    def packed(report: dict[str, Any]) -> bytes:
        return encode(written(report, compact=True), "motion", 10**9)

    ways: dict[str, Way] = {
        "before": (answer_before.term_values, lambda tv: answer_before.significance_summary(
            tv, None, arm, plot_series), lambda report: encode(report, "motion", 10**9)),
        "now, lists": (term_values, lambda tv: significance_summary(tv, None, arm), lists),
        "now, base64": (term_values, lambda tv: significance_summary(tv, None, arm), packed),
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
            for stage, seconds in zip(STAGES, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
                spent[way][stage] += seconds
            answers[way] = content
        if answers["now, lists"] != answers["before"]:
            raise AssertionError(f"motion {index}: the list form's bytes are not as before")
        _sizes.update((way, len(content)) for way, content in answers.items())
    print(f"analysis thread, CPU per answer ({ARM}, 500 samples, {ANSWERS} distinct motions, "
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
    from app.web.limits import check_predicted, checked_motion, significance_numbers
    from app.web.routes.analysis import _arm
    from app.web.schemas import SignificanceRequest
    from app.web.settings import Settings

    settings = Settings(view=False)
    bodies = [json.dumps({"arm": ARM, "motion": fresh_motion(i)}).encode()
              for i in range(REQUESTS)]
    began = _load()
    t0 = time.process_time()
    parsed = [SignificanceRequest.model_validate_json(body) for body in bodies]
    t1 = time.process_time()
    cache = LRU(4)
    for body in parsed:
        arm = _arm(body.arm, body.lock)
        _, count = checked_motion(body.motion, settings)
        check_predicted(significance_numbers(count, arm.n), ("motion", "samples"), settings)
        cache.get(("significance", arm_key(arm), body.model_dump_json(exclude={"arm", "lock"})))
    t2 = time.process_time()
    print(f"HTTP process, CPU per request ({REQUESTS} requests; {began} -> {_load()}):")
    print(f"  {'parse + validate':22s} {1000 * (t1 - t0) / REQUESTS:6.3f} ms")
    print(f"  {'route work':22s} {1000 * (t2 - t1) / REQUESTS:6.3f} ms")


def main() -> None:
    compute_stages()
    http_stages()


if __name__ == "__main__":
    main()
