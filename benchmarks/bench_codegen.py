"""Exact code generation benchmarks: ``termscope codegen ARM`` for real and dense 6–8-joint arms.

Exact codegen goes through the recursive Newton–Euler program for every arm form
(``app/analysis/rnea.py``); the closed form (Eq. 1) is built beside it only where it may be
cheaper (``codegen._closed_form_may_win``), never by expanding a dense arm. Goal: ≤ 10 s for
7–8 joints, as a whole process. The arms: the UR5 and the Panda (URDF, tests/data/urdf), the
iiwa7 (arms/), and random arms with generic twists (factored representation) of 6, 7 and 8
joints (seeded). Each command runs as a fresh process, best of ``RUNS``, beside a reference
measured in the same run: ``termscope zeros ARM`` (the same derivation and zero classification,
no code), so the ratio says what code generation adds whatever the machine's load. For the
arms where it can be built, the closed form's own generation time (in process, what exact
codegen used to do first) is printed too.

    .venv/bin/python -m benchmarks.run codegen
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from benchmarks.bench_counts import _best
from benchmarks.timing import verdict

ROOT = Path(__file__).resolve().parents[1]
RUNS = 2
GOAL = 10.0  # seconds, for 7–8 joints
URDF = ROOT / "tests" / "data" / "urdf"


def _dense_arm(n: int, folder: Path) -> str:
    """A random arm of ``n`` revolute joints with generic twists, as an arm file."""
    sys.path.insert(0, str(ROOT / "tests"))
    from random_arms import random_arm

    from app.arm_files import arm_document

    document = arm_document(random_arm(np.random.default_rng(77 + n), n,
                                       prismatic_probability=0.0))
    document["name"] = f"dense {n}"
    path = folder / f"dense{n}.yaml"
    path.write_text(yaml.safe_dump(document))
    return str(path)


def _closed_form_seconds(arm_arguments: list[str]) -> float | None:
    """Seconds to generate the exact closed form in process (None for a dense arm)."""
    from app.analysis.codegen import build_program, force_polynomials
    from app.arm_files import load_arm
    from app.dynamics.model import derive

    tip = arm_arguments[2] if len(arm_arguments) > 2 else None
    model = derive(load_arm(arm_arguments[0], tip=tip), "numeric")
    if model.representation != "expanded":
        return None
    start = time.perf_counter()
    build_program(model, force_polynomials(model), [f"F{i}" for i in range(1, model.n + 1)])
    return time.perf_counter() - start


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"termscope codegen ARM --lang c, whole process, best of {RUNS} (python "
          f"{sys.version.split()[0]}, {os.cpu_count()} cores, load average {load}); goal "
          f"≤ {GOAL:g} s for 7–8 joints")
    ok = True
    with tempfile.TemporaryDirectory() as folder:
        arms = {"UR5": [str(URDF / "ur5.urdf")],
                "Panda": [str(URDF / "panda.urdf"), "--tip", "panda_hand"],
                "iiwa7": ["iiwa7"]}
        arms.update({f"dense {n}": [_dense_arm(n, Path(folder))] for n in (6, 7, 8)})
        for name, arguments in arms.items():
            wall, cpu = _best(["codegen", *arguments, "--lang", "c"])
            reference, _ = _best(["zeros", *arguments])
            from app.arm_files import load_arm

            n = load_arm(arguments[0], tip=arguments[2] if len(arguments) > 2 else None).n
            closed = _closed_form_seconds(arguments)
            closed_text = (f"closed form alone {closed:5.2f} s" if closed is not None
                           else "closed form not built (dense)")
            passed = wall <= GOAL or n < 7
            ok &= passed
            print(f"  {name:8s} {n} joints: codegen {wall:5.2f} s wall, {cpu:5.2f} s cpu | "
                  f"reference zeros {reference:5.2f} s | ratio {wall / reference:4.2f} | "
                  f"{closed_text} | {verdict(passed) if n >= 7 else 'no goal'}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
