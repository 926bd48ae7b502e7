"""Dense arms: generic twists, the factored path against the expanded one.

Arms with every twist generic (uniform in 0.2–1.3 rad) and random offsets,
lengths and full inertias (tests/random_arms.py), 3–8 joints, in the three joint forms
(standard DH, modified DH, URDF-style origin + axis with generic rpy and axes). Each run is a
fresh process doing what ``termscope zeros ARM --json`` does — ``derive`` then
``classify_zeros`` — and reporting its wall time and peak RSS (the worker's memory):

* the chosen representation (``factored`` for these arms, ``representation.py``);
* the expanded path (``representation="expanded"``) on the same arms in the same run, with a time
  limit (``TODAY_TIMEOUT``) so that the benchmark ends; once it times out at n joints it is
  not run for more (it only grows).

Goals (PASS/FAIL): every 6-joint arm, numeric mode, derivation + zeros ≤ 3 s; every 8-joint
arm ≤ 10 s; symbolic mode of every such arm ≤ 30 s; peak RSS ≤ 400 MB. Evaluation of every
function and F over 1000 samples is timed for the 6- and 8-joint arms too (compile included).

    .venv/bin/python -m benchmarks.run dense
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from benchmarks.timing import verdict

ROOT = Path(__file__).resolve().parents[1]
JOINTS = (3, 4, 5, 6, 7, 8)
FORMS = ("standard", "modified", "transform")
SEEDS = 2
"""Arms per joint count and form (different random draws)."""
TODAY_TIMEOUT = 40.0
GOALS = {6: 3.0, 8: 10.0}
SYMBOLIC_GOAL = 30.0
RSS_GOAL_MB = 400.0

_CHILD = """
import json, resource, sys, time
start = time.perf_counter()
from app.dynamics.arm import Arm
from app.dynamics.model import derive
from app.dynamics.zeros import classify_zeros
request = json.loads(sys.stdin.read())
arm = Arm.model_validate(request["arm"])
imported = time.perf_counter()
model = derive(arm, request["mode"], representation=request["representation"])
derived = time.perf_counter()
zeros = classify_zeros(model)
done = time.perf_counter()
out = {"derive": derived - imported, "zeros": done - derived, "total": done - imported,
       "representation": model.representation,
       "zero": sorted(n for n, z in zeros.items() if z.zero),
       "bound": max((z.bound for z in zeros.values()), default=0.0)}
if request.get("evaluate"):
    import numpy as np
    from app.dynamics.evaluate import evaluate
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.normal(size=(1000, arm.n)) for _ in range(3))
    begin = time.perf_counter()
    evaluate(model, q, qd, qdd)
    out["evaluate"] = time.perf_counter() - begin
out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""


def dense_arm(n: int, form: str, seed: int) -> dict:
    """A random arm of ``form`` with every fixed angle generic (twists in 0.2–1.3 rad)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from random_arms import random_arm

    rng = np.random.default_rng([13, n, FORMS.index(form), seed])
    arm = random_arm(rng, n, prismatic_probability=0.0, form=form).model_dump(mode="json")
    for joint in arm["joints"]:
        if form != "transform":
            joint["alpha"] = float(rng.uniform(0.2, 1.3))
    arm["name"] = f"dense {n} {form} #{seed}"
    arm.pop("poses", None)
    return arm


def run(arm: dict, mode: str, representation: str | None, *, timeout: float = 600.0,
        evaluate: bool = False) -> dict | None:
    """One fresh process (see the module docstring); None when it passed ``timeout``."""
    request = json.dumps({"arm": arm, "mode": mode, "representation": representation,
                          "evaluate": evaluate})
    start = time.perf_counter()
    try:
        result = subprocess.run([sys.executable, "-c", _CHILD], input=request, cwd=ROOT,
                                capture_output=True, text=True, check=True, timeout=timeout,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})
    except subprocess.TimeoutExpired:
        return None
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    figures["process"] = time.perf_counter() - start
    return figures


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"== dense arms: derive + classify_zeros, fresh process each "
          f"(python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {load}) ==")
    print(f"{'arm':28s} {'mode':8s} {'path':9s} {'derive':>7s} {'zeros':>7s} {'total':>7s} "
          f"{'RSS MB':>7s}  expanded                  ratio")
    ok = True
    worst: dict[tuple[int, str], float] = {}
    worst_rss = 0.0
    today_gave_up: dict[str, int] = {}
    for n in JOINTS:
        for form in FORMS:
            for seed in range(SEEDS):
                arm = dense_arm(n, form, seed)
                for mode in ("numeric", "symbolic"):
                    new = run(arm, mode, None, evaluate=mode == "numeric" and n in GOALS)
                    assert new is not None
                    worst[(n, mode)] = max(worst.get((n, mode), 0.0), new["total"])
                    worst_rss = max(worst_rss, new["rss_mb"])
                    today_text, ratio = "not run", ""
                    if mode == "numeric" and seed == 0:
                        key = f"{form}"
                        if n > today_gave_up.get(key, 99):
                            today_text = f"not run (timed out at {today_gave_up[key]} joints)"
                        else:
                            today = run(arm, mode, "expanded", timeout=TODAY_TIMEOUT)
                            if today is None:
                                today_gave_up[key] = n
                                today_text = f"> {TODAY_TIMEOUT:.0f} s (timed out)"
                                ratio = f"> {TODAY_TIMEOUT / new['total']:.0f}x"
                            else:
                                same = today["zero"] == new["zero"]
                                today_text = (f"{today['total']:6.2f} s, {today['rss_mb']:4.0f}"
                                              f" MB, zeros {'same' if same else 'DIFFER'}")
                                ratio = f"{today['total'] / new['total']:.1f}x"
                                ok &= same
                    extra = (f"; evaluate 1000 samples {new['evaluate'] * 1e3:.0f} ms"
                             if "evaluate" in new else "")
                    print(f"{arm['name']:28s} {mode:8s} {new['representation']:9s} "
                          f"{new['derive']:6.2f}s {new['zeros']:6.2f}s {new['total']:6.2f}s "
                          f"{new['rss_mb']:7.0f}  {today_text:25s} {ratio}{extra}", flush=True)
    print("goals (worst arm of each joint count, derive + zeros in the process):")
    for n, goal in GOALS.items():
        seconds = worst[(n, "numeric")]
        ok &= seconds <= goal
        print(f"  {n} joints, generic twists, numeric: {seconds:.2f} s ≤ {goal:g} s "
              f"{verdict(seconds <= goal)}")
    symbolic = max(worst[(n, "symbolic")] for n in JOINTS)
    ok &= symbolic <= SYMBOLIC_GOAL
    print(f"  symbolic mode, 3–8 joints: {symbolic:.2f} s ≤ {SYMBOLIC_GOAL:g} s "
          f"{verdict(symbolic <= SYMBOLIC_GOAL)}")
    ok &= worst_rss <= RSS_GOAL_MB
    print(f"  peak RSS of any run: {worst_rss:.0f} MB ≤ {RSS_GOAL_MB:g} MB "
          f"{verdict(worst_rss <= RSS_GOAL_MB)}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
