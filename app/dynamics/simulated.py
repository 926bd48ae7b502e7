"""Identification on simulated measurements: what the page's "simulated identification" panel
and ``POST /api/identify/simulate`` run (docs/identification.md).

A user who has no arm to measure still wants to know how well a motion and a sensor would
determine the base parameters. So: the exciting trajectory of ``excitation.py`` (periodic,
least cond(W_B) within the bounds), the torques of the derived model along it — the paper's
Eq. 1 plus the drive's terms (``evaluate.py``), a computation independent of the regressor the
estimate uses — plus seeded Gaussian noise of a given standard deviation on every joint, then
least squares (``identification.py``). Answered beside the true base parameters β = C π of
the arm: noise-free data recovers them to round-off (the check that Eq. 1 and Y_B β agree),
noisy data within the reported standard deviations about as often as a normal law says.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import base_parameters
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate
from app.dynamics.excitation import EVALUATIONS, excite
from app.dynamics.identification import MIN_ROWS_PER_PARAMETER, identify
from app.dynamics.model import DerivedModel
from app.dynamics.regressor import Drives

Progress = Callable[[float, str], None]


def _quiet(fraction: float, stage: str) -> None:
    """No progress wanted."""


def check_simulated(arm: Arm, *, noise: float, samples: int, drives: Drives = "arm") -> int:
    """The request's own errors, before any search (the API answers them as 422 before it
    queues the job): a bad noise level, too few samples for the base parameters (their count,
    ~20 ms, answered)."""
    if not (np.isfinite(noise) and noise >= 0):
        raise FieldError(("noise",), "a standard deviation >= 0 (N·m, N for a prismatic joint)")
    with threadpool_limits(limits=1):  # a QR of 400 n × P: BLAS threads only slow it down
        count = base_parameters(arm, drives).count
    if samples * arm.n < MIN_ROWS_PER_PARAMETER * count:
        raise FieldError(("samples",), f"{samples} states give {samples * arm.n} equations "
                                       f"for {count} base parameters: at least "
                                       f"{-(-MIN_ROWS_PER_PARAMETER * count // arm.n)}")
    return count


def simulated_identification(model: DerivedModel, *, noise: float, samples: int = 300,
                             seed: int = 0, drives: Drives = "arm", period: float = 10.0,
                             harmonics: int = 5, velocity: float = 1.0,
                             acceleration: float = 1.0, evaluations: int = EVALUATIONS,
                             weighted: bool = False, progress: Progress = _quiet
                             ) -> dict[str, Any]:
    """Excite, measure (Eq. 1 + noise of standard deviation ``noise``, N·m or N, seeded by
    ``seed`` as the trajectory's search is), identify; β̂ ± σ beside the true β.
    ``progress(fraction, stage)``: the search's share is its candidates evaluated."""
    arm = model.arm
    check_simulated(arm, noise=noise, samples=samples, drives=drives)
    progress(0.0, "exciting trajectory: random starts")
    excitation = excite(arm, period=period, harmonics=harmonics, velocity=velocity,
                        acceleration=acceleration, drives=drives, seed=seed,
                        evaluations=evaluations,
                        progress=lambda f, note: progress(0.8 * f, f"exciting trajectory: {note}"))
    progress(0.8, f"torques of the model (Eq. 1) along it, cond(W_B) "
                  f"{excitation.condition:.4g}")
    _, q, qd, qdd = excitation.samples(samples)
    exact = evaluate(model, q, qd, qdd).F
    rng = np.random.default_rng(seed)
    measured = exact + noise * rng.standard_normal(exact.shape)
    progress(0.95, f"least squares: {excitation.base.count} base parameters from "
                   f"{samples * arm.n} equations")
    with threadpool_limits(limits=1):
        result = identify(arm, q, qd, qdd, measured, drives, weighted=weighted,
                          base=excitation.base)
    true = excitation.base.values
    error = result.estimate - true
    with np.errstate(divide="ignore", invalid="ignore"):
        in_std = np.abs(error) / result.deviation
    scale = float(np.abs(true).max()) if true.size else 0.0
    answer = result.as_dict()
    for entry, value, e in zip(answer["base"], true, error):
        entry["true"] = float(value)
        entry["error"] = float(e)
    progress(1.0, "identified")
    return {"arm": arm.name, **answer, "noise": float(noise), "seed": seed, "drives": drives,
            "excitation": {"period": excitation.period, "harmonics": excitation.harmonics,
                           "condition_number": excitation.condition,
                           "initial_condition_number": excitation.initial_condition,
                           "samples": samples},
            "tau_rms": np.sqrt((exact ** 2).mean(axis=0)).tolist(),
            "max_error_relative": float(np.abs(error).max() / scale) if scale > 0 else 0.0,
            "within_one_std": int((in_std <= 1).sum()),
            "within_two_std": int((in_std <= 2).sum())}
