"""What the page and a saved report show of a closed-loop simulation (``simulate.py``).

Two answers, both JSON-ready:

* :func:`run_answer`, one run (`termscope simulate`'s answer) with its series thinned to a
  few hundred points: a 2 s run at 1 kHz has 2001 states per joint, more than a plot's
  width in pixels, so the page is sent every k-th one (the last always), the tracking error
  max and RMS still over every step;
* :func:`sweep_answer`, the trade-off: the exact model and the models simplified at each ε
  tracking the same motion in lockstep (``simulate.tradeoff``), one row per model (its
  operations, max and RMS error), and for each its tracking error per joint and its states
  at the same thinned instants, so that choosing a model in the plot needs no new request.

Both report progress through ``progress(fraction, stage)`` (the web runs them as jobs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from app.analysis.motion import parse_motion, sample_motion
from app.analysis.simulate import (
    OMEGA,
    STEP,
    ZETA,
    KeepInertia,
    Law,
    Progress,
    Simulation,
    SimulationError,
    run_simulation,
    tradeoff,
)
from app.dynamics.arm import Arm
from app.dynamics.model import DerivedModel

POINTS = 300
"""States per series sent by default (a plot's width)."""


def _quiet(fraction: float, stage: str) -> None:
    """No progress wanted."""


def thinned(count: int, points: int) -> np.ndarray:
    """Indices of ``points`` evenly spaced rows of ``count`` (all when fewer), first and last
    included."""
    if count <= points:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, points).round().astype(int))


DIGITS = 6
"""Significant digits of the series sent (a plot's; the errors span 1e-11 to 1 rad, so
digits, not decimals): a sweep's answer is a third of its size at full precision."""


def _rounded(x: float) -> float | None:
    return float(f"{x:.{DIGITS}g}") if math.isfinite(x) else None


def _rows(values: np.ndarray, index: np.ndarray) -> list[list[float | None]]:
    """Rows at ``index`` to :data:`DIGITS` digits, a diverged run's non-finite numbers as
    null (JSON)."""
    return [[_rounded(x) for x in row] for row in values[index].tolist()]


def motion_duration(arm: Arm, motion: Any) -> float:
    """The motion's duration in seconds (from its own samples)."""
    samples = sample_motion(arm, parse_motion(motion))
    return float(samples.t[-1] - samples.t[0])


def run_answer(arm: Arm, motion: Any, *, points: int = POINTS,
               progress: Progress | None = None, **options: Any) -> dict[str, Any]:
    """``simulate.run_simulation`` (``options``: law, threshold, error, perturb, seed,
    keep_inertia, step, omega, zeta, limits, model) with ``t``, ``q``, ``q_desired``,
    ``tau`` and the tracking error ``error`` = q_d − q at ``points`` instants."""
    report = progress or _quiet
    report(0.1, "the controller's model")
    result = run_simulation(arm, motion, series=True, **options)
    report(0.9, "the answer")
    t = np.asarray(result.pop("t"))
    index = thinned(len(t), points)
    q, desired = np.asarray(result.pop("q")), np.asarray(result.pop("q_desired"))
    tau = np.asarray(result.pop("tau"))
    result.update({"t": t[index].tolist(), "q": _rows(q, index),
                   "q_desired": _rows(desired, index), "tau": _rows(tau, index),
                   "error": _rows(desired - q, index)})
    report(1.0, "done")
    return result


def _run_series(sim: Simulation, index: np.ndarray) -> dict[str, Any]:
    finite = bool(np.isfinite(sim.q).all())
    errors = sim.tracking_error() if finite else None
    return {"error": _rows(sim.error, index), "q": _rows(sim.q, index),
            "tracking_error": errors, "warnings": list(sim.warnings)}


def sweep_answer(arm: Arm, motion: Any, thresholds: Sequence[float], *,
                 law: Law = "computed-torque", omega: float = OMEGA, zeta: float = ZETA,
                 step: float = STEP, keep_inertia: KeepInertia | None = None,
                 points: int = POINTS, model: DerivedModel | None = None,
                 progress: Progress | None = None) -> dict[str, Any]:
    """The trade-off for ``thresholds`` (``simulate.tradeoff``): ``rows`` (exact first, then
    each ε: mul, add, trig, form, max, RMS, clipped, joints without feedback) and per model
    ``runs[k]`` its error per joint and states at ``t``, with ``q_desired`` at ``t``."""
    if not thresholds:
        raise SimulationError(("thresholds",), "give at least one threshold")
    simulations: list[Simulation] = []
    rows = tradeoff(arm, motion, thresholds, law=law, step=step, omega=omega, zeta=zeta,
                    keep_inertia=keep_inertia, model=model, progress=progress or _quiet,
                    simulations=simulations)
    first = simulations[0]
    index = thinned(len(first.t), points)
    for row in rows:
        for key in ("max", "rms"):
            if not math.isfinite(row[key]):
                row[key] = None  # diverged: JSON has no infinity
    return {
        "rows": rows,
        "t": first.t[index].tolist(),
        "q_desired": _rows(first.q_desired, index),
        "runs": [_run_series(sim, index) for sim in simulations],
        "controller": {"law": law, "omega": omega, "zeta": zeta},
        "keep_inertia": keep_inertia,
        "integrator": {"method": "rk4", "step": first.step, "steps": first.steps},
        "chosen_on": "the motion",
    }
