"""Engine benchmarks: derivation and evaluation next to Pinocchio, on this machine.

* Derivation of the Stanford arm and the PUMA 560 in both parameter modes, *cold*: each run in
  a fresh interpreter, so neither imports nor any in-process cache help. The import of the
  engine is timed separately from the derivation. Goal: PUMA 560 fully symbolic ≤ 1 s.
* Evaluation of every function (D_ij, D_ijk, D_i) and F (Eq. 1) over 1000 samples, after the
  one-off compilation (timed too), next to a Python loop of Pinocchio computing M (crba),
  C(q, q̇) q̇ (computeCoriolisMatrix) and g (computeGeneralizedGravity) for the same samples,
  in the same run. Goal: faster than the Pinocchio loop.

    .venv/bin/python -m benchmarks.run engine
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from benchmarks.timing import timed, verdict

ROOT = Path(__file__).resolve().parents[1]
ARMS = ("stanford", "puma560")
MODES = ("numeric", "symbolic")
COLD_RUNS = 3
SAMPLES = 1000

_COLD = """
import json, time
start = time.perf_counter()
from app.arm_files import load_arm
from app.dynamics.model import derive
imported = time.perf_counter()
arm = load_arm({name!r})
loaded = time.perf_counter()
model = derive(arm, {mode!r})
derived = time.perf_counter()
nonzero = sum(1 for _, expr in model.functions() if expr != 0)
print(json.dumps({{"import": imported - start, "load": loaded - imported,
                  "derive": derived - loaded, "nonzero": nonzero,
                  "parameters": len(model.params.values)}}))
"""


def cold_derivation(name: str, mode: str) -> dict[str, float]:
    """One derivation in a fresh interpreter: import, load and derive times, process wall."""
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-c", _COLD.format(name=name, mode=mode)],
                            cwd=ROOT, capture_output=True, text=True, check=True, timeout=600)
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    figures["process"] = time.perf_counter() - start
    return figures


def bench_derivation() -> dict[tuple[str, str], float]:
    print(f"-- derivation, cold (fresh interpreter each, median of {COLD_RUNS}) --")
    medians = {}
    for name in ARMS:
        for mode in MODES:
            runs = [cold_derivation(name, mode) for _ in range(COLD_RUNS)]
            derive_s = statistics.median(r["derive"] for r in runs)
            import_s = statistics.median(r["import"] for r in runs)
            process_s = statistics.median(r["process"] for r in runs)
            medians[(name, mode)] = derive_s
            worst = max(r["derive"] for r in runs)
            print(f"{name:9s} {mode:8s}: derive {derive_s:6.3f} s (max {worst:.3f}),"
                  f" import {import_s:.3f} s, whole process {process_s:.2f} s; "
                  f"{runs[0]['nonzero']} nonzero functions, {runs[0]['parameters']} parameter "
                  "symbols")
    puma = medians[("puma560", "symbolic")]
    print(f"goal: PUMA 560 fully symbolic derivation <= 1 s cold: {puma:.3f} s "
          f"{verdict(puma <= 1.0)}")
    return medians


def pinocchio_loop(arm, q: np.ndarray, qd: np.ndarray) -> Callable[[], None]:
    """A Python loop of Pinocchio's M, C q̇ and g over the samples."""
    import pinocchio as pin

    from tests.oracle import pinocchio_model

    model = pinocchio_model(arm)
    data = model.createData()

    def loop() -> None:
        for qi, vi in zip(q, qd):
            pin.crba(model, data, qi)
            pin.computeCoriolisMatrix(model, data, qi, vi) @ vi
            pin.computeGeneralizedGravity(model, data, qi)

    return loop


def bench_evaluation() -> list[bool]:
    from app.arm_files import load_arm
    from app.dynamics.evaluate import evaluate, evaluator
    from app.dynamics.model import derive

    print(f"-- evaluation of all functions and F over {SAMPLES} samples (after compilation) --")
    goals = []
    for name in ARMS:
        arm = load_arm(name)
        rng = np.random.default_rng(0)
        q = rng.uniform(-np.pi, np.pi, (SAMPLES, arm.n))
        if "P" in arm.joint_types:  # keep prismatic joints inside their limits
            for index, joint in enumerate(arm.joints):
                if joint.type == "P" and joint.limits:
                    q[:, index] = rng.uniform(*joint.limits, SAMPLES)
        qd, qdd = rng.normal(size=(SAMPLES, arm.n)), rng.normal(size=(SAMPLES, arm.n))
        try:
            reference = pinocchio_loop(arm, q, qd)
            _, pin_median = timed(reference, 10)
        except ImportError:  # pin is a test dependency
            pin_median = float("nan")
        for mode in MODES:
            model = derive(arm, mode)
            start = time.perf_counter()
            evaluator(model)
            compile_s = time.perf_counter() - start
            evaluate(model, q[:10], qd[:10], qdd[:10])  # warm-up
            best, median = timed(
                lambda model=model, q=q, qd=qd, qdd=qdd: evaluate(model, q, qd, qdd), 20)
            n = arm.n
            count = n * n + n**3 + n + n
            ratio = pin_median / median
            ok = median < pin_median
            if mode == "numeric":
                goals.append(ok)
            print(f"{name:9s} {mode:8s}: compile {compile_s:5.2f} s; evaluate {count} values x "
                  f"{SAMPLES}: best {best * 1e3:.2f} ms, median {median * 1e3:.2f} ms; Pinocchio "
                  f"loop (M, C qd, g) {pin_median * 1e3:.2f} ms; ratio {ratio:.1f}x "
                  f"{verdict(ok)}")
    print(f"goal: evaluation over {SAMPLES} samples faster than the Pinocchio loop "
          f"(numeric mode, both arms): {verdict(all(goals))}")
    return goals


def main() -> None:
    print("== engine ==")
    bench_derivation()
    bench_evaluation()


if __name__ == "__main__":
    main()
