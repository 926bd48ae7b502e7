"""Sampling a motion: the :class:`Trajectory` of N samples (t, q, q̇, q̈), and the joint limits.

:func:`sample_motion` turns a spec into a Trajectory. Common to every motion: ``samples``
(the count N), ``speed`` s > 0 (the same path in T/s: q̇ scales by s, q̈ by s²) and
``on_limits``. A motion that leaves a joint's limits is an error naming the field, the joint
and the time (``on_limits: "error"``, the default); with ``on_limits: "warn"`` it is kept as
it is and the trajectory carries a warning. It is never clamped: a clamped path would have
velocities and accelerations that do not belong to it. A sinusoid whose range c ± |A| leaves
the limits is treated like any other motion (error by default): there is no silent
"saturation", and the user who wants to study an over-range sinusoid says so with ``"warn"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from app.analysis.motion.spec import Motion, MotionError, Outside, parse_motion
from app.dynamics.arm import Arm

LIMIT_TOLERANCE = 1e-9
"""Slack (rad or m) on the limit check, so that a pose exactly on a limit is inside."""


class Samples(Protocol):
    """What the analysis needs of a trajectory: t (N,), q, qd, qdd (N, n)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass
class Trajectory:
    """N samples of a motion: t (N,), q, qd, qdd (N, n) and warnings about it (a Samples)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    warnings: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.q.shape[1]

    def __len__(self) -> int:
        return len(self.t)

    def as_lists(self) -> dict[str, Any]:
        return {"t": self.t.tolist(), "q": self.q.tolist(), "qd": self.qd.tolist(),
                "qdd": self.qdd.tolist(), "warnings": list(self.warnings)}


def _quantity(value: float, joint_type: str) -> str:
    if joint_type == "P":
        return f"{value:.6g} m"
    return f"{value:.6g} rad ({math.degrees(value):.4g} deg)"


def _outside(low: float, high: float) -> Outside:
    return lambda value: not low - LIMIT_TOLERANCE <= value <= high + LIMIT_TOLERANCE


def _joints_out(arm: Arm, q: np.ndarray) -> list[int]:
    """The joints (0-based) that leave their limits (± LIMIT_TOLERANCE) at some sample: one
    comparison of all samples with all limits (a joint without limits is never out)."""
    limits = [joint.limits or (-math.inf, math.inf) for joint in arm.joints]
    low = np.array([limit[0] for limit in limits], dtype=float) - LIMIT_TOLERANCE
    high = np.array([limit[1] for limit in limits], dtype=float) + LIMIT_TOLERANCE
    return np.flatnonzero(((q < low) | (q > high)).any(axis=0)).tolist()


def check_limits(arm: Arm, spec: Motion, t: np.ndarray, q: np.ndarray) -> list[MotionError]:
    """Problems of a sampled path with the joint limits, one per joint (the first time out),
    each at the field of ``spec`` that puts the joint out.

    Checked at every sample, which includes the ends and the via points or given samples."""
    problems = []
    for index in _joints_out(arm, q):
        joint = arm.joints[index]
        low, high = joint.limits
        column = q[:, index]
        outside = (column < low - LIMIT_TOLERANCE) | (column > high + LIMIT_TOLERANCE)
        first = int(np.argmax(outside))
        value = column[first]
        below = value < low
        side, bound = ("below its lower", low) if below else ("above its upper", high)
        extreme = column.min() if below else column.max()
        problems.append(MotionError(
            spec.limit_field(arm, index, _outside(low, high)),
            f"joint {index + 1} leaves its limits at t = {t[first]:.4g} s: "
            f"{_quantity(value, joint.type)} is {side} limit {_quantity(bound, joint.type)} "
            f"(reaches {_quantity(extreme, joint.type)})"))
    return problems


def sample_motion(arm: Arm, spec: Any) -> Trajectory:
    """Sample a motion (a spec or a motion document) on ``arm``: t (N,), q, q̇, q̈ (N, n).

    The speed factor s replays the same path in 1/s of the time: t → t/s, q̇ → s q̇,
    q̈ → s² q̈. Leaving a joint limit raises MotionError (``on_limits: "error"``) or adds a
    warning (``"warn"``); values are never clamped.
    """
    spec = parse_motion(spec)
    # Overflow gives inf (checked below) rather than a warning or an OverflowError.
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        try:
            t, q, qd, qdd = spec.path(arm)
        except (OverflowError, FloatingPointError):
            raise MotionError(("motion",), "the motion overflows (values too large)") from None
        if spec.speed != 1:  # at speed 1 the division and products change no bit
            s = np.float64(spec.speed)
            t, qd, qdd = t / s, qd * s, qdd * s**2
    for name, array in (("t", t), ("q", q), ("qd", qd), ("qdd", qdd)):
        if not np.isfinite(array).all():
            raise MotionError(("motion",), f"the sampled {name} is not finite (values too "
                                           "large or times too close?)")
    problems = check_limits(arm, spec, t, q)
    if problems and spec.on_limits == "error":
        first = problems[0]
        more = f" (and {len(problems) - 1} more joints)" if len(problems) > 1 else ""
        raise MotionError(first.loc, first.message + more)
    return Trajectory(t, q, qd, qdd, [str(problem) for problem in problems])
