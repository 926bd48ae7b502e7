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
candidates by a derivative-free local search: coordinate line searches, each a batch of
trial steps evaluated in one call of the vectorised regressor (:class:`_Search`), within a
bounded number of candidates. Why not Powell's method (the first version): its line searches
evaluate one candidate at a time, and a call of the regressor costs nearly the same for one
candidate as for ten, so 300 of Powell's evaluations took 3–9 s on a 6- or 7-joint arm and
left half the coordinates untried; 1000 batched candidates take about a second and end at a
lower cond on six of the seven library arms (docs/identification.md, "Time").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.errors import FieldError
from app.dynamics.regressor import Drives, regressor

CANDIDATES = 40
EVALUATIONS = 1000
"""Candidates the line searches evaluate (100 batches of STEPS): measured against Powell's
300 single evaluations, a lower cond on six of the seven library arms in a fifth of the time
(docs/identification.md, "Time")."""
GRID = 100
"""Samples per period where the criterion is evaluated."""
CHUNK = 4000
"""States per call of the regressor (a batch of 40 candidates: ~20 MB of Y)."""
STEPS = np.array([-3.0, -1.5, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.5, 3.0])
"""One coordinate's trial steps, in units of its joint's coefficients' RMS: one batch."""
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
           progress: Callable[[float, str], None] | None = None) -> Excitation:
    """The exciting trajectory of ``arm`` (module docstring); ``progress(fraction, note)``
    after each batch of candidates (a job's progress; the note says the stage and the best
    cond so far)."""
    if not (np.isfinite(period) and 0 < period <= 1e4):
        raise ExcitationError(("duration",), "a period in seconds, > 0 and at most 10000")
    if not 1 <= harmonics <= 20:
        raise ExcitationError(("harmonics",), "from 1 to 20 harmonics")
    n = arm.n
    limits = (_bounds(arm)[1], _per_joint(velocity, n, "velocity"),
              _per_joint(acceleration, n, "acceleration"))
    center = _bounds(arm)[0]
    # BLAS threads on matrices this small cost more than they give (tens of ms a Gram matrix
    # on two busy cores against 0.1 ms on one): one thread, as error_bound.py's box search
    with threadpool_limits(limits=1):
        base = base_parameters(arm, drives)
        search = _Search(arm, base, center, limits, period, harmonics,
                         CANDIDATES + evaluations + 1, progress)
        rng = np.random.default_rng(seed)
        starts = rng.normal(size=(CANDIDATES, 2 * n * harmonics))
        scores = search.conditions(starts, f"{CANDIDATES} random starts")
        best = int(np.argmin(scores))
        x, _ = _refine(search, starts[best], float(scores[best]), evaluations, rng)
        a, b = search.scaled(x[None])
        condition = float(search.conditions(x[None], "done")[0])
    return Excitation(period, harmonics, center, a[0], b[0], condition, float(scores[best]),
                      base)


class _Search:
    """The criterion over a batch of candidates: K coefficient vectors scaled to the bounds,
    their K × GRID states through one call of the vectorised regressor, K Gram matrices and
    their eigenvalues at once. The regressor's cost is mostly per call (its recursion is a few
    thousand numpy operations whatever the number of states), so a batch of candidates costs
    little more than one (docs/identification.md, "Time")."""

    def __init__(self, arm: Arm, base: BaseParameters, center: np.ndarray,
                 limits: tuple[np.ndarray, np.ndarray, np.ndarray], period: float,
                 harmonics: int, budget: int,
                 progress: Callable[[float, str], None] | None) -> None:
        self.arm, self.base, self.center, self.limits = arm, base, center, limits
        self.period, self.harmonics = period, harmonics
        self.budget, self.progress, self.done = budget, progress, 0
        self.t = np.linspace(0.0, period, GRID, endpoint=False)
        # the bounds on a grid fine enough that no peak falls between its points by more
        # than (π / BOUND_GRID)² / 2 ≈ 3e-5 of it
        self.fine = np.linspace(0.0, period, BOUND_GRID * harmonics, endpoint=False)

    def scaled(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(a, b), each (K, n, L): every candidate scaled joint by joint to the largest motion
        within the bounds (q − q0, q̇ and q̈ are linear in the joint's coefficients)."""
        n, harmonics = self.arm.n, self.harmonics
        a = x[:, : n * harmonics].reshape(-1, n, harmonics)
        b = x[:, n * harmonics:].reshape(-1, n, harmonics)
        half, v_max, a_max = self.limits
        q, qd, qdd = fourier_batch(np.zeros(n), a, b, self.period, self.fine)
        peak = np.maximum.reduce([np.abs(q).max(axis=1) / half,
                                  np.abs(qd).max(axis=1) / v_max,
                                  np.abs(qdd).max(axis=1) / a_max])  # (K, n)
        factor = np.where(peak > 0, 1.0 / np.where(peak > 0, peak, 1.0), 0.0)[:, :, None]
        return a * factor, b * factor

    def conditions(self, x: np.ndarray, note: str) -> np.ndarray:
        """cond(W_B) of each candidate (rows of ``x``), in chunks of at most CHUNK states;
        ``note`` is the progress's."""
        per = max(1, CHUNK // GRID)
        out = np.concatenate([self._conditions(x[k: k + per]) for k in range(0, len(x), per)])
        self.done += len(x)
        if self.progress is not None:
            self.progress(min(self.done / self.budget, 1.0), note)
        return out

    def _conditions(self, x: np.ndarray) -> np.ndarray:
        a, b = self.scaled(x)
        q, qd, qdd = fourier_batch(self.center, a, b, self.period, self.t)  # (K, GRID, n)
        K, n = len(x), self.arm.n
        flat = [v.reshape(K * GRID, n) for v in (q, qd, qdd)]
        W = regressor(self.arm, *flat, self.base.drives)[:, :, self.base.independent]
        W = W.reshape(K, GRID * n, -1)
        # cond(W) = √cond(WᵀW): the eigenvalues of a b × b matrix, not an SVD of N n × b
        eigen = np.linalg.eigvalsh(np.matmul(W.transpose(0, 2, 1), W))
        low, high = eigen[:, 0], eigen[:, -1]
        ok = low > 1e-300 * high
        return np.where(ok, np.sqrt(high / np.where(ok, low, 1.0)), 1e150)


def _refine(search: _Search, x: np.ndarray, score: float, evaluations: int,
            rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """A coordinate search with batched line searches, from ``x``: each step tries STEPS
    multiples of one coordinate's scale (the RMS of its joint's coefficients: a joint's
    coefficients matter only relatively, every candidate being scaled joint by joint) as one
    batch, and keeps the best that lowers cond; the coordinates in a seeded random order,
    the steps halved after a pass that kept none. ``evaluations`` candidates in all."""
    size = len(x)
    joint = (np.arange(size) % (size // 2)) // search.harmonics
    scale = 1.0
    left = evaluations
    while left >= len(STEPS):
        kept = 0
        for i in rng.permutation(size):
            if left < len(STEPS):
                break
            rms = np.sqrt(np.mean(x[joint == joint[i]] ** 2)) or 1.0
            trial = np.repeat(x[None], len(STEPS), axis=0)
            trial[:, i] += scale * rms * STEPS
            scores = search.conditions(trial, f"line searches, cond {score:.4g}")
            left -= len(STEPS)
            best = int(np.argmin(scores))
            if scores[best] < score:
                x, score, kept = trial[best], float(scores[best]), kept + 1
        if not kept:
            scale *= 0.5
    return x, score


def fourier_batch(center: np.ndarray, a: np.ndarray, b: np.ndarray, period: float,
                  t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`fourier` of K series at once: a, b (K, n, L) → (q, q̇, q̈), each (K, len(t), n)."""
    omega = 2 * np.pi / period
    harmonic = np.arange(1, a.shape[2] + 1)
    phase = omega * np.outer(t, harmonic)  # (N, L)
    sin, cos = np.sin(phase), np.cos(phase)
    K, n, L = a.shape

    def times(basis: np.ndarray, c: np.ndarray) -> np.ndarray:
        # (N, L) @ (L, K n): one matrix product (einsum's loops were 10 x slower)
        return (basis @ c.reshape(K * n, L).T).reshape(len(t), K, n).transpose(1, 0, 2)

    q = center + times(sin, a / (omega * harmonic)) - times(cos, b / (omega * harmonic))
    qd = times(cos, a) + times(sin, b)
    qdd = times(-sin * omega * harmonic, a) + times(cos * omega * harmonic, b)
    return q, qd, qdd
