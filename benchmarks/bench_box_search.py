"""The box search checked by an independent one (issue 20, item 6): for the PUMA 560, the
Stanford arm and a dense 6R arm, at ε = 0.05, 0.01 and 0.001, the worst error over the
workspace box that ``termscope codegen ARM --threshold ε`` reports, beside what a search
sharing nothing with it finds.

    .venv/bin/python -m benchmarks.run box_search

The reported figures come from the product's own path: ``simplify_at_threshold`` on the
command's 500 workspace samples, then ``simplify.simplified_error`` over ``workspace_box``
(q within the joint limits, |q̇| ≤ 1 rad/s, |q̈| ≤ 1 rad/s²), which searches max |F_i| and
max |F_i − F̂_i| (app/analysis/error_bound.py). The independent search, per joint and per
maximum: L-BFGS-B (scipy's routine, its default tolerances, at most 200 iterations) from
2,000 points drawn uniformly from the box, its gradient by forward differences, the exact F
from Pinocchio's recursive Newton–Euler (tests/oracle.py, written from the published
conventions, plus the drives' friction written out there), not termscope's Eq. 1. The 2,000
runs of one maximum go in lockstep, so that each round's requests are evaluated in one batch:
that drives scipy's private ``scipy.optimize._lbfgsb.setulb`` (the reverse-communication
interface ``minimize`` calls in scipy 1.17; private, so it may change in any release).
:func:`check_lockstep` runs first in every run: the driver beside the public
``scipy.optimize.minimize(method="L-BFGS-B")`` on the same objective from the same starts. If
they differ or the private call fails, the benchmark says so and searches with ``minimize``
start by start (the same search, several times slower).

Printed per arm and ε, per joint: the reported relative error max |F_i − F̂_i| / max |F_i|,
the independent max |F_i − F̂_i| over the same reported max |F_i| (so that the excess is the
numerators'), the excess, and what the search before issue 20 reported (its own maxima:
``git show BEFORE:app/analysis/error_bound.py``, loaded as a module, on the same model in the
same run); per arm the excess of the independent max |F_i|. Goal (PASS/FAIL): every
independent maximum ≤ 1.01 × the reported one (+ 1e-9 × max |F_i| for round-off: errors of
~1e-16 N·m where an ε keeps every term of a joint). Also the seconds of the product's search
per case (its peaks and errors, as the command runs them) beside the search before, and the
independent search's. The dense 6R arm is tests/random_arms.py's (seeded): every offset,
length, centre of mass and inertia product nonzero, right-angle twists so that it is expanded
(:func:`dense_arm`). Pinocchio's forces are checked against termscope's at 1,000 random
states of each box first (the relative difference printed).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from app.analysis.error_bound import Box, model_forces, workspace_box
from app.analysis.motion import workspace_samples
from app.analysis.simplify import simplified_error, simplified_forces, simplify_at_threshold
from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.model import derive
from benchmarks.timing import verdict

ROOT = Path(__file__).resolve().parents[1]

THRESHOLDS = (0.05, 0.01, 0.001)
INDEPENDENT_STARTS = 2000
"""Uniform random starts of the independent search, per joint and per maximum."""
GOAL = 1.01
"""An independent maximum may exceed the reported one by at most 1 %."""
ROUND_OFF = 1e-9
"""Slack relative to max |F_i| for errors at round-off level."""
BEFORE = "037e5a7"
"""The last commit with the box search before issue 20 (its error_bound.py is timed)."""

_MEMORY = 10  # L-BFGS-B's corrections (scipy's default maxcor)
_FTOL = 2.2204460492503131e-09  # scipy's default ftol
_FACTR = _FTOL / np.finfo(float).eps
_PGTOL = 1e-5  # scipy's default gtol
_MAXLS = 20  # scipy's default line-search steps
_MAXITER = 200


class _Run:
    """The state of one L-BFGS-B minimisation driven by reverse communication (the arrays
    ``scipy.optimize._minimize_lbfgsb`` allocates for ``_lbfgsb.setulb`` in scipy 1.17)."""

    def __init__(self, x0: np.ndarray, low: np.ndarray, high: np.ndarray) -> None:
        m = len(x0)
        self.x = np.clip(np.array(x0, float), low, high)
        self.f = 0.0
        self.g = np.zeros(m)
        self.wa = np.zeros(2 * _MEMORY * m + 5 * m + 11 * _MEMORY ** 2 + 8 * _MEMORY)
        self.iwa = np.zeros(3 * m, np.int32)
        self.task = np.zeros(2, np.int32)
        self.ln_task = np.zeros(2, np.int32)
        self.lsave = np.zeros(4, np.int32)
        self.isave = np.zeros(44, np.int32)
        self.dsave = np.zeros(29)
        self.iterations = 0
        self.best = 0.0
        self.best_x = self.x.copy()

    def step(self, low: np.ndarray, high: np.ndarray, kinds: np.ndarray) -> bool:
        """Advance to the next request for f and g at ``x`` (True) or to the end (False):
        scipy's loop, at most ``_MAXITER`` iterations."""
        from scipy.optimize import _lbfgsb

        while True:
            _lbfgsb.setulb(_MEMORY, self.x, low, high, kinds, self.f, self.g, _FACTR, _PGTOL,
                           self.wa, self.iwa, self.task, self.lsave, self.isave, self.dsave,
                           _MAXLS, self.ln_task)
            if self.task[0] == 3:  # FG: evaluate at x
                return True
            if self.task[0] == 1:  # NEW_X: an iteration done
                self.iterations += 1
                if self.iterations >= _MAXITER:
                    return False
                continue
            return False  # converged, or stopped


def _objective(g: Callable[[np.ndarray], np.ndarray], x: np.ndarray, low: np.ndarray,
               high: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At each row of ``x`` (k, m): g / scale, then −(g/scale)² and its gradient by forward
    differences stepping into the box (1e-7 of each coordinate's width), in one call of g."""
    k, m = x.shape
    width = high - low
    step = 1e-7 * np.where(width > 0, width, 1.0)
    h = np.where(x + step <= high, step, -step)
    points = np.repeat(x[:, None, :], m + 1, axis=1)
    points[:, np.arange(m) + 1, np.arange(m)] += h
    values = g(points.reshape(-1, m)).reshape(k, m + 1) / scale[:, None]
    value = values[:, 0]
    slope = (values[:, 1:] - value[:, None]) / h
    return value, -value ** 2, -2 * value[:, None] * slope


def lockstep_maxima(g: Callable[[np.ndarray], np.ndarray], starts: np.ndarray, low: np.ndarray,
                    high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """max |g(x)| from each start (K, m) within [low, high]: one L-BFGS-B minimisation of
    −(g/g(start))² per start (:func:`_objective`), all in lockstep so that every round's
    requests are evaluated in one call of ``g`` (points (k, m) → values (k,)). Returns the
    largest |g| met at an iterate of each run and its point."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    kinds = np.full(starts.shape[1], 2, np.int32)  # both bounds
    scale = np.maximum(np.abs(g(np.clip(starts, low, high))), 1e-300)
    runs = [_Run(x, low, high) for x in starts]
    waiting = [r for r in range(len(runs)) if runs[r].step(low, high, kinds)]
    while waiting:
        x = np.clip(np.array([runs[r].x for r in waiting]), low, high)
        value, f, gradient = _objective(g, x, low, high, scale[waiting])
        for j, r in enumerate(waiting):
            run = runs[r]
            run.f, run.g = float(f[j]), gradient[j]
            if abs(value[j]) > run.best:
                run.best, run.best_x = float(abs(value[j])), x[j].copy()
        waiting = [r for r in waiting if runs[r].step(low, high, kinds)]
    return np.array([run.best for run in runs]) * scale, np.array([run.best_x for run in runs])


def minimize_maxima(g: Callable[[np.ndarray], np.ndarray], starts: np.ndarray, low: np.ndarray,
                    high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lockstep_maxima` through the public ``scipy.optimize.minimize``, start by start
    (the same objective, tolerances and iteration limit): its reference, and its fallback."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    found, where = [], []
    for x0 in np.clip(starts, low, high):
        scale = np.maximum(np.abs(g(x0[None])), 1e-300)
        best: list = [0.0, x0]

        def objective(x: np.ndarray, scale: np.ndarray = scale, best: list = best
                      ) -> tuple[float, np.ndarray]:
            x = np.clip(x, low, high)
            value, f, gradient = _objective(g, x[None], low, high, scale)
            if abs(value[0]) > best[0]:
                best[:] = [float(abs(value[0])), x.copy()]
            return float(f[0]), gradient[0]

        minimize(objective, x0, jac=True, method="L-BFGS-B", bounds=list(zip(low, high)),
                 options={"maxiter": _MAXITER, "maxcor": _MEMORY, "ftol": _FTOL,
                          "gtol": _PGTOL, "maxls": _MAXLS})
        found.append(best[0] * scale[0])
        where.append(best[1])
    return np.array(found), np.array(where)


def check_lockstep() -> str | None:
    """The lockstep driver beside :func:`minimize_maxima` on a bounded test function (sines of
    mixed coordinates and a square) from 20 starts: None when every maximum agrees to 1e-9
    (the driver runs scipy's routine as ``minimize`` does), else why not."""
    rng = np.random.default_rng(3)
    low, high = -np.ones(6), np.ones(6)
    weights = rng.normal(size=(6, 6))

    def g(x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)  # row by row (a matrix product rounds by the batch's shape)
        return np.sin((x[:, :, None] * weights).sum(axis=1)).sum(axis=1) + x[:, 0] ** 2

    starts = rng.uniform(low, high, (20, 6))
    try:
        found, _ = lockstep_maxima(g, starts, low, high)
    except Exception as error:  # the private interface changed
        return f"scipy.optimize._lbfgsb.setulb failed ({type(error).__name__}: {error})"
    reference, _ = minimize_maxima(g, starts, low, high)
    difference = float(np.max(np.abs(found - reference) / reference))
    if difference > 1e-9:
        return f"the lockstep driver and minimize differ by {difference:.1e} (relative)"
    return None


def _tests_importable() -> None:
    """tests/oracle.py and tests/random_arms.py importable (tests/ is not a package)."""
    if str(ROOT / "tests") not in sys.path:
        sys.path.insert(0, str(ROOT / "tests"))


def pinocchio_forces(arm: Arm) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """The exact F from Pinocchio's RNEA (tests/oracle.py, written from the published
    conventions), plus the drives' friction written out there: not termscope's Eq. 1."""
    _tests_importable()
    import pinocchio as pin
    from oracle import friction_torques, pinocchio_model

    model = pinocchio_model(arm)
    data = model.createData()

    def forces(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        rigid = np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(q, qd, qdd)])
        return rigid.reshape(len(q), -1) + friction_torques(arm, qd)

    return forces


def independent_maxima(g: Callable[[np.ndarray], np.ndarray], box: Box, outputs: int, *,
                       lockstep: bool = True, starts: int = INDEPENDENT_STARTS, seed: int = 0
                       ) -> np.ndarray:
    """Per output i, max |g(x)_i| over the box: L-BFGS-B from ``starts`` uniform random
    points of the box (the same points for every output), run in lockstep (or start by start
    through ``minimize`` when ``lockstep`` is False)."""
    n = box.n
    low = np.concatenate([box.low, -box.velocity, -box.acceleration])
    high = np.concatenate([box.high, box.velocity, box.acceleration])
    points = np.random.default_rng(seed).uniform(low, high, (starts, 3 * n))
    search = lockstep_maxima if lockstep else minimize_maxima
    maxima = []
    with threadpool_limits(limits=1):
        for i in range(outputs):
            found, _ = search(lambda x, i=i: g(x)[:, i], points, low, high)
            maxima.append(float(found.max()))
    return np.array(maxima)


def dense_arm() -> Arm:
    """A 6R arm whose every offset, length, centre of mass and inertia product is nonzero
    (tests/random_arms.py, seeded), its twists right angles so that its functions are
    expanded and can be simplified (generic twists get the factored representation, which
    ``codegen --threshold`` answers with the exact model, no error to search)."""
    _tests_importable()
    from random_arms import random_arm

    arm = random_arm(np.random.default_rng([20, 6, 0]), 6, nice_angles=True,
                     prismatic_probability=0.0)
    return arm.model_copy(update={"name": "dense 6R"})


def _before() -> ModuleType | None:
    """error_bound.py as of :data:`BEFORE`, as a module (None without git or that commit)."""
    try:
        source = subprocess.run(["git", "show", f"{BEFORE}:app/analysis/error_bound.py"],
                                cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    module = ModuleType("error_bound_before")
    sys.modules[module.__name__] = module  # dataclasses look their module up
    exec(compile(source, f"{BEFORE}:app/analysis/error_bound.py", "exec"), module.__dict__)
    return module


@dataclass
class Case:
    """One arm at one ε: what the product reports, what the independent search finds."""

    threshold: float
    worst: float  # reported
    joint: int  # reported, 1-based
    errors: np.ndarray  # per joint, reported max |F_i − F̂_i|
    peaks: np.ndarray  # per joint, reported max |F_i|
    independent: np.ndarray  # per joint, the independent max |F_i − F̂_i|
    seconds: float  # the product's search
    independent_seconds: float
    before: Any = None  # the search before issue 20's ErrorBound, if measured
    before_seconds: float = 0.0

    def exceeds(self) -> np.ndarray:
        return _exceeds(self.independent, self.errors, self.peaks)


def _exceeds(found: np.ndarray, reported: np.ndarray, peaks: np.ndarray) -> np.ndarray:
    """Per joint: the independent maximum beyond the goal (1 % over the reported one, plus
    round-off)."""
    return found > GOAL * reported + ROUND_OFF * peaks


def _percent(x: float) -> str:
    return f"{x:.4%}" if x >= 1e-6 else f"{x:.1e}"


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"== box search against an independent one (issue 20 item 6; python "
          f"{sys.version.split()[0]}, {os.cpu_count()} cores, load average {load}) ==")
    problem = check_lockstep()
    lockstep = problem is None
    print(f"independent search: L-BFGS-B from {INDEPENDENT_STARTS:,} uniform random starts per "
          f"joint and maximum, exact F from Pinocchio; " + (
              "driven in lockstep through scipy's private _lbfgsb.setulb, checked in this run "
              "against scipy.optimize.minimize (20 starts of a test function: the same maxima)"
              if lockstep else f"{problem}: minimize start by start (slower)"))
    before = _before()
    print(f"goal: every independent maximum <= {GOAL:g} x the reported one (+ {ROUND_OFF:g} x "
          f"max |F_i|); relative errors below are max |F_i - F^_i| over the reported max |F_i|; "
          f"'before': the search of {BEFORE} (before issue 20), its own maxima"
          + ("" if before is not None else " (not measured: no git or no such commit)"))
    ok, start = True, time.perf_counter()
    seconds, before_seconds = [], []
    for arm in (load_arm("puma560"), load_arm("stanford"), dense_arm()):
        cases, arm_ok = _arm_cases(arm, before, lockstep)
        ok &= arm_ok
        seconds += [c.seconds for c in cases]
        before_seconds += [c.before_seconds for c in cases]
    print(f"\nproduct search (peaks and errors, as `codegen --threshold` runs it): "
          f"{sum(seconds):.1f} s for the 9 cases, largest {max(seconds):.1f} s"
          + (f"; before issue 20 {sum(before_seconds):.1f} s, largest {max(before_seconds):.1f} s"
             if before is not None else ""))
    print(f"box search: every independent maximum <= {GOAL:g} x the reported one "
          f"{verdict(ok)} ({time.perf_counter() - start:.0f} s in all)")
    return ok


def _arm_cases(arm: Arm, before: ModuleType | None, lockstep: bool) -> tuple[list[Case], bool]:
    """The three cases of one arm, printed; and whether the peaks and every case pass."""
    n = arm.n
    model = derive(arm, "numeric")
    samples, box = workspace_samples(arm), workspace_box(arm)
    exact = pinocchio_forces(arm)

    def call(forces: Callable, x: np.ndarray) -> np.ndarray:
        return np.asarray(forces(x[:, :n], x[:, n:2 * n], x[:, 2 * n:]))

    check = box.sample(1000, np.random.default_rng(1))
    ours = call(model_forces(model), check)
    agreement = float(np.max(np.abs(call(exact, check) - ours)) / np.max(np.abs(ours)))
    start = time.perf_counter()
    peaks = independent_maxima(lambda x: call(exact, x), box, n, lockstep=lockstep)
    peak_seconds = time.perf_counter() - start
    print(f"\n{arm.name}: box q within the joint limits, |qd| <= {box.velocity.max():g}, "
          f"|qdd| <= {box.acceleration.max():g}, {len(samples)} workspace samples; Pinocchio "
          f"vs termscope's F at 1,000 states: {agreement:.1e} of max |F|")
    cases = []
    for threshold in THRESHOLDS:
        reduced = simplify_at_threshold(model, samples, threshold)
        start = time.perf_counter()
        error = simplified_error(model, reduced, samples, box)
        seconds = time.perf_counter() - start
        approximate = simplified_forces(model, reduced)
        old, old_seconds = None, 0.0
        if before is not None:
            start = time.perf_counter()
            old = before.error_over_box(model_forces(model), approximate, box, samples)
            old_seconds = time.perf_counter() - start
        start = time.perf_counter()
        found = independent_maxima(
            lambda x, approximate=approximate: call(exact, x) - call(approximate, x), box, n,
            lockstep=lockstep)
        cases.append(Case(threshold, error.worst, error.joint, np.array(error.errors),
                          np.array(error.peaks), found, seconds, time.perf_counter() - start,
                          old, old_seconds))
        _print_case(cases[-1])
    reported = cases[-1].peaks  # the same search of the same F in every case
    peak_ok = not np.any(_exceeds(peaks, reported, reported))
    print("  max |F_i| (N m, N): reported " + ", ".join(f"{p:.6g}" for p in reported)
          + "; independent " + ", ".join(f"{e:+.2%}" for e in peaks / reported - 1)
          + f" ({peak_seconds:.0f} s) {verdict(peak_ok)}")
    return cases, peak_ok and not any(c.exceeds().any() for c in cases)


def _print_case(case: Case) -> None:
    relative = case.errors / case.peaks
    independent = case.independent / case.peaks
    exceeds = case.exceeds()
    before = ("" if case.before is None else
              f"; before: {case.before_seconds:.1f} s, worst {case.before.worst:.2%} (joint "
              f"{case.before.joint})")
    print(f"  eps = {case.threshold:g}: reported worst {case.worst:.2%} (joint {case.joint}), "
          f"product search {case.seconds:.1f} s{before}; independent "
          f"{case.independent_seconds:.0f} s: {verdict(not exceeds.any())}")
    print(f"    joint  {'reported':>10s}  {'independent':>11s}  {'excess':>9s}"
          + (f"  {'before':>10s}" if case.before is not None else ""))
    for i in range(len(case.peaks)):
        excess = (f"{case.independent[i] / case.errors[i] - 1:+.2%}"
                  if case.errors[i] > ROUND_OFF * case.peaks[i] else "round-off")
        old = ("" if case.before is None else
               f"  {_percent(case.before.errors[i] / case.before.peaks[i]):>10s}")
        print(f"    {i + 1:5d}  {_percent(relative[i]):>10s}  {_percent(independent[i]):>11s}"
              f"  {excess:>9s}{old}" + ("  FAIL" if exceeds[i] else ""))


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
