"""The test suite's time against issue 12's goal (the whole suite within 15 minutes on 2 cores).

    .venv/bin/python -m benchmarks.suite_time [pytest arguments]

Runs the suite as `make test` does (``pytest -n 2 --dist loadgroup -q``, plus any arguments
given, e.g. a folder), with a JUnit XML file in a temporary folder, and prints the wall time
(PASS/FAIL against 15 minutes), the load average at the start and the end, the time the
workers spent by test folder and module, and the slowest tests. Worker time is each test's
setup + call + teardown as pytest reports it: it adds up the two workers' time, so with both
busy the wall time is about half of it. Not a ``bench_*`` module: `make bench` does not run it
(it takes as long as the suite).
"""

from __future__ import annotations

import collections
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_SECONDS = 15 * 60


def _load() -> str:
    return ", ".join(f"{value:.1f}" for value in os.getloadavg())


def main(argv: list[str]) -> int:
    with tempfile.TemporaryDirectory() as folder:
        junit = Path(folder) / "junit.xml"
        command = [sys.executable, "-m", "pytest", "-n", "2", "--dist", "loadgroup", "-q",
                   "-p", "no:cacheprovider", f"--junitxml={junit}", *argv]
        began_load, began = _load(), time.monotonic()
        result = subprocess.run(command, cwd=ROOT, check=False)
        wall = time.monotonic() - began
        cases = list(ET.parse(junit).getroot().iter("testcase")) if junit.exists() else []
    by_folder: collections.Counter[str] = collections.Counter()
    by_module: collections.Counter[str] = collections.Counter()
    slowest = []
    for case in cases:
        seconds = float(case.get("time") or 0)
        module = case.get("classname", "")
        by_folder[".".join(module.split(".")[:2])] += seconds
        by_module[module] += seconds
        slowest.append((seconds, f"{module}::{case.get('name')}"))
    total = sum(by_folder.values())
    print(f"\nthe suite: {len(cases)} tests, pytest exit status {result.returncode}, "
          f"load average {began_load} at the start, {_load()} at the end (1, 5, 15 min; "
          f"{os.cpu_count()} cores)")
    verdict = "PASS" if wall <= GOAL_SECONDS else "FAIL"
    print(f"  wall time {wall / 60:.1f} min (goal <= {GOAL_SECONDS / 60:.0f} min) {verdict}; "
          f"worker time {total / 60:.1f} min")
    print("  worker time by folder:")
    for name, seconds in by_folder.most_common():
        print(f"    {seconds:7.1f} s  {100 * seconds / max(total, 1e-9):4.1f} %  {name}")
    print("  the 12 modules that took longest:")
    for name, seconds in by_module.most_common(12):
        print(f"    {seconds:7.1f} s  {name}")
    print("  the 12 slowest tests:")
    for seconds, name in sorted(slowest, reverse=True)[:12]:
        print(f"    {seconds:7.1f} s  {name}")
    return result.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
