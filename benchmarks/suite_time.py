"""The test suite's two tiers against their goals: `make check` ≤ 2 min, `make test` ≤ 8 min.

    .venv/bin/python -m benchmarks.suite_time [check|test] [pytest arguments]

Runs the pytest part of each tier as the Makefile does (``pytest -n 2 --dist loadgroup -q``;
the check tier with ``-m "not (slow or browser or services or deploy)"``), the check tier
first, with a JUnit XML file in a temporary folder, plus the JS unit tests (``node --test
tests/js/``) timed on their own, and prints each tier's wall time (PASS/FAIL against its
goal), the load average at the start and the end, the time the workers spent by test folder
and module, and the slowest tests. Naming a tier runs only that one. Worker time is each
test's setup + call + teardown as pytest reports it: it adds up the two workers' time, so with
both busy the wall time is about half of it. Not a ``bench_*`` module: `make bench` does not
run it (it takes as long as the suite). Lint and the venv's set-up are not timed.
"""

from __future__ import annotations

import collections
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TIERS = {"check": (2 * 60, ["-m", "not (slow or browser or services or deploy)"]),
         "test": (8 * 60, [])}
"""Each tier: its goal in seconds and the pytest arguments that select it."""


def _load() -> str:
    return ", ".join(f"{value:.1f}" for value in os.getloadavg())


def _js_seconds() -> float | None:
    node = shutil.which("node")
    if node is None:
        return None
    began = time.monotonic()
    subprocess.run([node, "--test", "tests/js/"], cwd=ROOT, check=False,
                   stdout=subprocess.DEVNULL)
    return time.monotonic() - began


def run_tier(name: str, argv: list[str]) -> int:
    goal, selection = TIERS[name]
    with tempfile.TemporaryDirectory() as folder:
        junit = Path(folder) / "junit.xml"
        command = [sys.executable, "-m", "pytest", "-n", "2", "--dist", "loadgroup", "-q",
                   "-p", "no:cacheprovider", f"--junitxml={junit}", *selection, *argv]
        began_load = _load()
        js = _js_seconds()
        began = time.monotonic()
        result = subprocess.run(command, cwd=ROOT, check=False)
        wall = time.monotonic() - began + (js or 0.0)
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
    print(f"\nmake {name}: {len(cases)} tests, pytest exit status {result.returncode}, "
          f"load average {began_load} at the start, {_load()} at the end (1, 5, 15 min; "
          f"{os.cpu_count()} cores)")
    verdict = "PASS" if wall <= goal else "FAIL"
    js_text = f"{js:.1f} s" if js is not None else "not run (no node)"
    print(f"  wall time {wall / 60:.1f} min (goal <= {goal / 60:.0f} min) {verdict}; JS tests "
          f"{js_text}; worker time {total / 60:.1f} min")
    print("  worker time by folder:")
    for folder_name, seconds in by_folder.most_common():
        print(f"    {seconds:7.1f} s  {100 * seconds / max(total, 1e-9):4.1f} %  {folder_name}")
    print("  the 12 modules that took longest:")
    for module_name, seconds in by_module.most_common(12):
        print(f"    {seconds:7.1f} s  {module_name}")
    print("  the 12 slowest tests:")
    for seconds, test_name in sorted(slowest, reverse=True)[:12]:
        print(f"    {seconds:7.1f} s  {test_name}")
    return result.returncode


def main(argv: list[str]) -> int:
    tiers = [argv.pop(0)] if argv and argv[0] in TIERS else list(TIERS)
    return max(run_tier(name, argv) for name in tiers)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
