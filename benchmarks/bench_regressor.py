"""Base-parameter benchmarks: ``termscope regressor ARM --json`` as a whole process.

The command computes the regressor Y (Newton–Euler linear in the standard parameters,
vectorised over the states) at 400 random states, the rank test (QR with column pivoting,
then QR in column order), K and the classification of every standard parameter, and prints
them. Goal: ≤ 5 s each for the PUMA 560 (with its drives: 78 standard parameters, 52 base),
the iiwa7 and a dense 7-joint arm (generic twists, as ``bench_codegen.py`` builds it). Each
command runs as a fresh process, best of ``RUNS``, beside a reference measured in the same run:
``termscope convert ARM`` (start-up and reading the arm, nothing computed), so the difference
is what the regressor costs whatever the machine's load. The base-parameter count of each
arm is printed with its time; the counts of the PUMA 560 (36 links only, 40 with rotors, 52
with rotors and friction) and of the Stanford arm (33) are checked in the same run, and the
operations of the PUMA 560's F with the base parameters as constants (``codegen
--regrouped``, drives included) against ≤ 275 mul / 190 add.

    .venv/bin/python -m benchmarks.run regressor
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.bench_codegen import _dense_arm
from benchmarks.timing import verdict

ROOT = Path(__file__).resolve().parents[1]
RUNS = 2
GOAL = 5.0  # seconds, each arm
OPS_GOAL = (275, 190)  # PUMA 560 with drives, F with the base parameters as constants
COUNTS = {("puma560", "none"): 36, ("puma560", "arm"): 52, ("stanford", "arm"): 33}


def _process(arguments: list[str]) -> tuple[float, float, str]:
    """(wall, cpu, stdout) of one ``termscope`` process (cpu: the child's user + system)."""
    before = os.times()
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "app.cli", *arguments], cwd=ROOT, check=True,
                          capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = os.times()
    cpu = (after.children_user - before.children_user
           + after.children_system - before.children_system)
    return wall, cpu, done.stdout


def _best(arguments: list[str]) -> tuple[float, float, str]:
    runs = [_process(arguments) for _ in range(RUNS)]
    return min(r[0] for r in runs), min(r[1] for r in runs), runs[0][2]


def _rotors_only() -> str:
    """The PUMA 560 with its friction removed (rotors kept), as an arm file."""
    import yaml

    from app.arm_files import arm_document, load_arm

    arm = load_arm("puma560")
    arm = arm.model_copy(update={"joints": tuple(j.model_copy(update={"friction": None})
                                                 for j in arm.joints)})
    path = Path(tempfile.gettempdir()) / "termscope-bench-puma-rotors.yaml"
    path.write_text(yaml.safe_dump(arm_document(arm)))
    return str(path)


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"termscope regressor ARM --json, whole process, best of {RUNS} (python "
          f"{sys.version.split()[0]}, {os.cpu_count()} cores, load average {load}); goal "
          f"≤ {GOAL:g} s each")
    ok = True
    with tempfile.TemporaryDirectory() as folder:
        arms = {"PUMA 560": ["puma560"], "iiwa7": ["iiwa7"],
                "dense 7": [_dense_arm(7, Path(folder))]}
        for name, arguments in arms.items():
            wall, cpu, out = _best(["regressor", *arguments, "--json"])
            reference, _, _ = _best(["convert", *arguments])
            answer = json.loads(out)
            passed = wall <= GOAL
            ok &= passed
            print(f"  {name:8s} {len(answer['standard'])} standard, {answer['count']} base: "
                  f"{wall:5.2f} s wall, {cpu:5.2f} s cpu | reference convert {reference:5.2f} s"
                  f" | regressor adds {wall - reference:5.2f} s | {verdict(passed)}")
    print("counts (rank test, 400 random states):")
    cases = [(arm, drives, expected) for (arm, drives), expected in COUNTS.items()]
    cases.insert(1, (_rotors_only(), "arm", 40))
    for arm, drives, expected in cases:
        _, _, out = _process(["regressor", arm, "--drives", drives, "--json"])
        count = json.loads(out)["count"]
        passed = count == expected
        ok &= passed
        label = "puma560 rotors only" if arm.endswith(".yaml") else arm
        print(f"  {label:20s} --drives {drives:4s}: {count} base parameters (expected "
              f"{expected}) | {verdict(passed)}")
    wall, _, out = _best(["codegen", "puma560", "--regrouped", "--ops"])
    ops = json.loads(out)
    passed = ops["mul"] <= OPS_GOAL[0] and ops["add"] <= OPS_GOAL[1]
    ok &= passed
    print(f"termscope codegen puma560 --regrouped (F with the base parameters as constants, "
          f"drives included): {ops['mul']} mul, {ops['add']} add, {ops['trig']} trig in "
          f"{wall:.2f} s | goal ≤ {OPS_GOAL[0]} mul / {OPS_GOAL[1]} add: {verdict(passed)}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
