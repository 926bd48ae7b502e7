"""Exciting trajectories: a periodic motion whose measured torques determine every base
parameter well, the motion ``identification.identify`` is fed with.

Each joint follows a finite Fourier series (Swevers, Ganseman, Tükel, De Schutter & Van
Brussel 1997), periodic with the period T, so it can be repeated and its measurements averaged:

    q_i(t)  = q0_i + Σ_l [a_il sin(l ω t) − b_il cos(l ω t)] / (l ω),    ω = 2π / T
    q̇_i(t)  = Σ_l a_il cos(l ω t) + b_il sin(l ω t)
    q̈_i(t)  = Σ_l l ω [−a_il sin(l ω t) + b_il cos(l ω t)]

q0 is the middle of the joint's limits (±π for a revolute joint without, ±0.5 m for a
prismatic one). The criterion is the condition number of W_B, the base regressor stacked over
the trajectory's samples (Gautier & Khalil 1992): the smaller, the more evenly every base
parameter is excited and the less noise its estimate takes. Bounds are kept exactly by
scaling: q − q0, q̇ and q̈ of joint i are linear in its coefficients, so every candidate is
scaled joint by joint to the largest motion within 90 % of the half-range, the velocity bound
and the acceleration bound; the scaled criterion is minimised from the best of random
candidates by a derivative-free local search (Powell, a bounded number of evaluations).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.errors import FieldError
from app.dynamics.regressor import Drives, regressor

CANDIDATES = 40
EVALUATIONS = 300
GRID = 100
"""Samples per period where the criterion is evaluated."""
BOUND_GRID = 400
"""Samples per period and harmonic where the bounds are kept."""


class ExcitationError(FieldError):
    """Bad excitation option at its field (``("duration",)``, …)."""


@dataclass(frozen=True)
class Excitation:
    """The optimised trajectory: Fourier coefficients, samples, and its condition number."""

    period: float
    harmonics: int
    center: np.ndarray  # q0 (n,)
    a: np.ndarray  # (n, L)
    b: np.ndarray  # (n, L)
    condition: float
    initial_condition: float
    base: BaseParameters

    def samples(self, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(t, q, q̇, q̈) at ``count`` times over one period."""
        t = np.linspace(0.0, self.period, count, endpoint=False)
        return (t, *fourier(self.center, self.a, self.b, self.period, t))

    def as_dict(self, count: int) -> dict[str, Any]:
        t, q, qd, qdd = self.samples(count)
        return {"period": self.period, "harmonics": self.harmonics,
                "condition_number": self.condition,
                "initial_condition_number": self.initial_condition,
                "base_count": self.base.count,
                "coefficients": {"q0": self.center.tolist(), "a": self.a.tolist(),
                                 "b": self.b.tolist()},
                "t": t.tolist(), "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist()}


def fourier(center: np.ndarray, a: np.ndarray, b: np.ndarray, period: float, t: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈), each (len(t), n), of the series (module docstring)."""
    omega = 2 * np.pi / period
    harmonic = np.arange(1, a.shape[1] + 1)
    phase = omega * np.outer(t, harmonic)  # (N, L)
    sin, cos = np.sin(phase), np.cos(phase)
    q = center + (sin @ (a / (omega * harmonic)).T - cos @ (b / (omega * harmonic)).T)
    qd = cos @ a.T + sin @ b.T
    qdd = (-sin * omega * harmonic) @ a.T + (cos * omega * harmonic) @ b.T
    return q, qd, qdd


def _bounds(arm: Arm) -> tuple[np.ndarray, np.ndarray]:
    """(q0, half-range) per joint: the limits' middle and 90 % of their half-width."""
    center, half = [], []
    for joint in arm.joints:
        low, high = joint.limits or ((-np.pi, np.pi) if joint.type == "R" else (-0.5, 0.5))
        center.append(0.5 * (low + high))
        half.append(0.45 * (high - low))
    return np.array(center), np.array(half)


def _per_joint(value: Any, n: int, name: str) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, float), (n,)) if np.ndim(value) == 0 else \
        np.asarray(value, float)
    if array.shape != (n,) or not np.isfinite(array).all() or (array <= 0).any():
        raise ExcitationError((name,), f"one positive number, or one per joint ({n})")
    return np.array(array)


def excite(arm: Arm, *, period: float = 10.0, harmonics: int = 5, velocity: Any = 1.0,
           acceleration: Any = 1.0, drives: Drives = "arm", seed: int = 0,
           evaluations: int = EVALUATIONS,
           progress: Callable[[float], None] | None = None) -> Excitation:
    """The exciting trajectory of ``arm`` (module docstring); ``progress(fraction)`` after
    each evaluation of the criterion (a job's progress: the search takes seconds)."""
    from scipy.optimize import minimize  # scipy.optimize: 0.3 s at import, only for this

    if not (np.isfinite(period) and 0 < period <= 1e4):
        raise ExcitationError(("duration",), "a period in seconds, > 0 and at most 10000")
    if not 1 <= harmonics <= 20:
        raise ExcitationError(("harmonics",), "from 1 to 20 harmonics")
    n = arm.n
    v_max, a_max = _per_joint(velocity, n, "velocity"), _per_joint(acceleration, n, "acceleration")
    center, half = _bounds(arm)
    base = base_parameters(arm, drives)
    t = np.linspace(0.0, period, GRID, endpoint=False)
    # the bounds on a grid fine enough that no peak falls between its points by more than
    # (π / BOUND_GRID)² / 2 ≈ 3e-5 of it
    fine = np.linspace(0.0, period, BOUND_GRID * harmonics, endpoint=False)
    zero = np.zeros(n)

    def scaled(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a, b = x[: n * harmonics].reshape(n, harmonics), x[n * harmonics:].reshape(n, harmonics)
        q, qd, qdd = fourier(zero, a, b, period, fine)
        peak = np.maximum.reduce([np.abs(q).max(axis=0) / half, np.abs(qd).max(axis=0) / v_max,
                                  np.abs(qdd).max(axis=0) / a_max])
        factor = np.where(peak > 0, 1.0 / np.where(peak > 0, peak, 1.0), 0.0)[:, None]
        return a * factor, b * factor

    done = [0]
    budget = CANDIDATES + evaluations + 1

    def criterion(x: np.ndarray) -> float:
        done[0] += 1
        if progress is not None:
            progress(min(done[0] / budget, 1.0))
        a, b = scaled(x)
        q, qd, qdd = fourier(center, a, b, period, t)
        W = regressor(arm, q, qd, qdd, base.drives)[:, :, base.independent]
        W = W.reshape(-1, W.shape[-1])
        # cond(W) = √cond(WᵀW): the eigenvalues of a b × b matrix, not an SVD of N n × b
        eigen = np.linalg.eigvalsh(W.T @ W)
        return float(np.sqrt(eigen[-1] / eigen[0])) if eigen[0] > 1e-300 * eigen[-1] else 1e150

    rng = np.random.default_rng(seed)
    starts = [rng.normal(size=2 * n * harmonics) for _ in range(CANDIDATES)]
    scores = [criterion(x) for x in starts]
    best = int(np.argmin(scores))
    x = starts[best]
    if evaluations > 0:  # none: the best random start as it is
        found = minimize(lambda x: np.log(criterion(x)), starts[best], method="Powell",
                         options={"maxfev": evaluations, "xtol": 1e-3, "ftol": 1e-4})
        x = found.x if np.exp(found.fun) <= scores[best] else starts[best]
    a, b = scaled(x)
    return Excitation(period, harmonics, center, a, b, criterion(x), float(scores[best]), base)
