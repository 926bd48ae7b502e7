"""Simulated identification benchmarks: what the page's "simulated identification" panel runs
(``POST /api/identify/simulate``, the job ``identification``), on every library arm with the
page's defaults.

    .venv/bin/python -m benchmarks.run identification

Conditions: each arm of ``arms/*.yaml``, its symbolic model derived outside the timing (the
server's cache has it when the page asks); then ``simulated_identification`` as the worker
runs it: the exciting trajectory's search (40 random starts, then 1000 candidates of batched
coordinate line searches, cond(W_B) on 100 states a period), Eq. 1's torques along 300 samples
(the model compiled, its caches cold as in a fresh worker), noise σ = 0.05 seeded 0, least
squares. Goal: ≤ 5 s wall per arm. Printed beside each time: this process's CPU time (on a
shared machine the wall time is the CPU time plus the wait for a core), the load average,
the trajectory's cond(W_B) (and the best random start's), how many errors lie within 1σ and
2σ, and the largest error relative to the largest |β| — what the speed must not cost.
"""

from __future__ import annotations

import os
import time

from app.arm_files import library_arms, load_arm
from app.dynamics.model import derive
from app.dynamics.simulated import simulated_identification
from benchmarks.timing import verdict

GOAL = 5.0  # seconds of wall time, each library arm
PAGE = {"noise": 0.05, "samples": 300, "seed": 0}  # static/js/identification.js defaults


def _load() -> str:
    return " / ".join(f"{x:.1f}" for x in os.getloadavg())


class _Stages:
    """Wall seconds per stage of the job's progress (the search, the torques, least squares)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.kind, self.since = "", time.perf_counter()

    def __call__(self, fraction: float, stage: str) -> None:
        now = time.perf_counter()
        self.seconds[self.kind] = self.seconds.get(self.kind, 0.0) + now - self.since
        self.kind, self.since = stage.split(":")[0].split(",")[0], now


def main() -> None:
    print(f"simulated identification, the page's defaults {PAGE}; load average {_load()}")
    worst = 0.0
    for name in library_arms():
        model = derive(load_arm(name), "symbolic")
        stages = _Stages()
        cpu, start = time.process_time(), time.perf_counter()
        answer = simulated_identification(model, progress=stages, **PAGE)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        worst = max(worst, wall)
        excitation = answer["excitation"]
        split = ", ".join(f"{k} {v:.2f}" for k, v in stages.seconds.items() if k)
        print(f"  {name:12s} {wall:5.2f} s wall ({cpu:5.2f} cpu) {verdict(wall <= GOAL)}: "
              f"cond {excitation['condition_number']:.1f} (best start "
              f"{excitation['initial_condition_number']:.1f}), within 1σ "
              f"{answer['within_one_std']}/{answer['count']}, 2σ {answer['within_two_std']}, "
              f"max error {answer['max_error_relative']:.2e} of max |β|  [{split}]", flush=True)
    print(f"  worst {worst:.2f} s against ≤ {GOAL:g} s: {verdict(worst <= GOAL)}; "
          f"load average {_load()}")


if __name__ == "__main__":
    main()
