"""Counting benchmarks: ``termscope derive ARM --symbolic`` as a whole process.

``derive`` prints every function with its operation counts (expanded and after CSE) and F's
counts; counting can cost far more than the derivation itself (the reference below is the
derivation without it). Each command runs as a fresh process, ``RUNS`` times; the best
wall time is compared with the goal (PUMA 560 ≤ 1.2 s, iiwa7 ≤ 3 s), and set beside a
reference measured in the same run: ``termscope zeros ARM --symbolic``, the same derivation
and zero classification without the counts, so the ratio says what the counting adds on this
machine whatever its load. CPU time (user + system) is printed too, with its own verdict
against the same goal, and the load average: on a shared machine under load the wall time
is the CPU time plus the wait for a core.

    .venv/bin/python -m benchmarks.run counts
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.timing import verdict

ROOT = Path(__file__).resolve().parents[1]
RUNS = 3
GOALS = {"puma560": 1.2, "iiwa7": 3.0}


def _process(arguments: list[str]) -> tuple[float, float]:
    """(wall, cpu) seconds of one ``termscope`` process (cpu: the child's user + system)."""
    before = os.times()
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "app.cli", *arguments], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = os.times()
    cpu = (after.children_user - before.children_user
           + after.children_system - before.children_system)
    return wall, cpu


def _best(arguments: list[str]) -> tuple[float, float]:
    runs = [_process(arguments) for _ in range(RUNS)]
    return min(w for w, _ in runs), min(c for _, c in runs)


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"termscope derive ARM --symbolic, whole process, best of {RUNS} "
          f"(python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {load})")
    ok = True
    for arm, goal in GOALS.items():
        wall, cpu = _best(["derive", arm, "--symbolic"])
        ref_wall, ref_cpu = _best(["zeros", arm, "--symbolic"])
        passed = wall <= goal
        ok &= passed
        print(f"  {arm:8s} derive {wall:5.2f} s wall, {cpu:5.2f} s cpu | reference zeros "
              f"{ref_wall:5.2f} s wall, {ref_cpu:5.2f} s cpu | ratio {wall / ref_wall:4.2f} | "
              f"goal ≤ {goal} s: wall {verdict(passed)}, cpu {verdict(cpu <= goal)}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
