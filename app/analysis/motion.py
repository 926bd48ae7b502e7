"""Motions along which the terms of Eq. 1 are weighed, and the workspace sample set (§3–5).

One pydantic v2 schema (``MotionSpec``, a union tagged by ``"type"``) serves the CLI and the
API; :func:`sample_motion` turns a spec into a :class:`Trajectory` of N samples (t, q, q̇, q̈).

- ``quintic``: joint-space quintic, rest to rest, between two poses in ``duration`` seconds:
  q(t) = q0 + (q1 − q0) s(τ), s = 10τ³ − 15τ⁴ + 6τ⁵, τ = t / T (zero q̇ and q̈ at both ends).
- ``sinusoid``: q_i(t) = c_i + A_i sin(2π f_i t + φ_i), per-joint lists or broadcast scalars.
- ``spline``: a cubic spline through via poses (clamped: zero end velocities by default).
- ``samples``: explicit (t, q); q̇ and q̈ from a cubic spline through them (not-a-knot).

Common: ``samples`` (the count N), ``speed`` s > 0 (the same path in T/s: q̇ scales by s, q̈ by
s²) and ``on_limits``. A motion that leaves a joint's limits is an error naming the field, the
joint and the time (``on_limits: "error"``, the default); with ``on_limits: "warn"`` it is kept
as it is and the trajectory carries a warning. It is never clamped: a clamped path would have
velocities and accelerations that do not belong to it. A sinusoid whose range c ± |A| leaves
the limits is treated like any other motion (error by default): there is no silent
"saturation", and the user who wants to study an over-range sinusoid says so with ``"warn"``.

Poses are lists of n values (revolute joints: radians or text such as ``"90deg"``; prismatic
joints: metres, plain numbers) or the name of a pose of the arm (``arm.poses``).

The **workspace** (:class:`WorkspaceSpec`, :func:`workspace_samples`) is the paper's
simplification "without making any assumption on the motion": q uniform within the joint
limits, q̇ and q̈ uniform within ± bounds, deterministic for a seed.

Errors are :class:`MotionError` (a ValueError) whose message starts with the field path,
e.g. ``motion.to: unknown pose 'x' (poses: home, reach)``.
"""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    model_validator,
)
from scipy.interpolate import CubicSpline

from app.dynamics.arm import Arm, parse_angle

MAX_SAMPLES = 100_000
DEFAULT_SAMPLES = 500
PRISMATIC_RANGE = (-0.5, 0.5)
"""Workspace range (m) of a prismatic joint that has no limits (a documented default)."""
LIMIT_TOLERANCE = 1e-9
"""Slack (rad or m) on the limit check, so that a pose exactly on a limit is inside."""


class MotionError(ValueError):
    """A bad motion or workspace: the message starts with the field path."""


def _finite(value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError("expected a number")
    if not math.isfinite(value):
        raise ValueError("must be finite")
    return float(value)


def _joint_entry(value: Any) -> float | str:
    """A joint value as given: a finite number, or angle text (checked now, typed later)."""
    if isinstance(value, str):
        parse_angle(value)  # raises a ValueError naming the problem
        return value
    return _finite(value)


def _listify(value: Any) -> Any:
    """numpy arrays (from Python callers) as lists; anything else unchanged."""
    return value.tolist() if isinstance(value, np.ndarray) else value


def _entries(value: Any) -> list[float | str]:
    """Joint values, each a number or angle text."""
    value = _listify(value)
    if not isinstance(value, (list, tuple)):
        raise ValueError("expected a list of joint values")
    if len(value) > 64:
        raise ValueError("too many values")
    entries = []
    for index, item in enumerate(value):
        try:
            entries.append(_joint_entry(item))
        except ValueError as error:
            raise ValueError(f"[{index}]: {error}") from None
    return entries


def _pose_ref(value: Any) -> list[float | str] | str:
    """A pose: a list of joint values, or the name of a pose of the arm."""
    value = _listify(value)
    if isinstance(value, str):
        if not 1 <= len(value) <= 200:
            raise ValueError("a pose name has 1 to 200 characters")
        return value
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError("expected one value per joint, got none")
        return _entries(value)
    raise ValueError("expected a list of joint values or the name of a pose of the arm")


def _per_joint_value(value: Any) -> list[float | str] | float | str:
    """One value per joint (a list), or one value for every joint."""
    value = _listify(value)
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError("expected one value per joint, got none")
        return _entries(value)
    return _joint_entry(value)


def _bounds(value: Any) -> list[float] | float:
    """A non-negative bound per joint (a list), or one for every joint."""
    value = _listify(value)
    items = value if isinstance(value, (list, tuple)) else [value]
    out = []
    for index, item in enumerate(items):
        try:
            number = _finite(item)
            if number < 0:
                raise ValueError("must be >= 0")
        except ValueError as error:
            raise ValueError(f"[{index}]: {error}" if items is value else str(error)) from None
        out.append(number)
    if isinstance(value, (list, tuple)):
        if not out or len(out) > 64:
            raise ValueError("expected one value per joint")
        return out
    return out[0]


Finite = Annotated[float, BeforeValidator(_finite)]
PoseRef = Annotated[list[float | str] | str, BeforeValidator(_pose_ref)]
"""A pose: n joint values (radians or text such as "90deg"; metres), or a pose name."""
PoseList = Annotated[list[float | str], BeforeValidator(_entries)]
PerJoint = Annotated[list[float | str] | float | str, BeforeValidator(_per_joint_value)]
"""n values, or one value for every joint."""
Bounds = Annotated[list[float] | float, BeforeValidator(_bounds)]
Count = Annotated[int, Field(ge=2, le=MAX_SAMPLES, strict=True)]
Positive = Annotated[float, Field(gt=0), BeforeValidator(_finite)]
Boundary = Literal["clamped", "natural", "not-a-knot"]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    speed: Positive = 1.0
    on_limits: Literal["error", "warn"] = "error"


class Quintic(_Spec):
    """Joint-space quintic, rest to rest, from one pose to another in ``duration`` seconds."""

    type: Literal["quintic"]
    from_: PoseRef = Field(alias="from")
    to: PoseRef
    duration: Positive
    samples: Count = DEFAULT_SAMPLES


class Sinusoid(_Spec):
    """q_i = centre_i + amplitude_i sin(2π frequency_i t + phase_i); frequency in Hz."""

    type: Literal["sinusoid"]
    centre: PerJoint
    amplitude: PerJoint
    frequency: Bounds
    phase: PerJoint = 0.0
    duration: Positive
    samples: Count = DEFAULT_SAMPLES


class Spline(_Spec):
    """A cubic spline through via poses at ``times`` (default: evenly over ``duration``,
    default 1 s per segment); ``boundary`` "clamped" gives zero velocity at both ends."""

    type: Literal["spline"]
    via: Annotated[list[PoseRef], BeforeValidator(_listify),
                   Field(min_length=2, max_length=10_000)]
    times: Annotated[list[Finite], BeforeValidator(_listify),
                     Field(min_length=2, max_length=10_000)] | None = None
    duration: Positive | None = None
    boundary: Boundary = "clamped"
    samples: Count = DEFAULT_SAMPLES

    @model_validator(mode="after")
    def _times(self) -> Spline:
        if self.times is not None:
            if self.duration is not None:
                raise ValueError("times: give times or duration, not both")
            if len(self.times) != len(self.via):
                raise ValueError(f"times: {len(self.times)} times for {len(self.via)} via "
                                 "points")
            _check_increasing(self.times, "times")
        return self


class Samples(_Spec):
    """Explicit samples (t, q); q̇ and q̈ from a cubic spline through them. By default the
    trajectory is at the given times; ``samples`` resamples it evenly."""

    type: Literal["samples"]
    t: Annotated[list[Finite], BeforeValidator(_listify),
                 Field(min_length=2, max_length=MAX_SAMPLES)]
    q: Annotated[list[PoseList], BeforeValidator(_listify),
                 Field(min_length=2, max_length=MAX_SAMPLES)]
    boundary: Boundary = "not-a-knot"
    samples: Count | None = None

    @model_validator(mode="after")
    def _shape(self) -> Samples:
        if len(self.q) != len(self.t):
            raise ValueError(f"q: {len(self.q)} rows for {len(self.t)} times")
        _check_increasing(self.t, "t")
        return self


def _check_increasing(values: list[float], name: str) -> None:
    for index in range(1, len(values)):
        if not values[index] > values[index - 1]:
            raise ValueError(f"{name}[{index}]: times must increase strictly "
                             f"({values[index]:g} after {values[index - 1]:g})")


MotionSpec = Annotated[Quintic | Sinusoid | Spline | Samples, Field(discriminator="type")]
MOTION_TYPES = ("quintic", "sinusoid", "spline", "samples")
_MOTION_ADAPTER: TypeAdapter = TypeAdapter(MotionSpec)


class WorkspaceSpec(BaseModel):
    """Random samples over the workspace: q uniform within the joint limits (±π for a
    revolute joint without limits, ``prismatic_range`` for a prismatic one), q̇ and q̈
    uniform within ± ``velocity`` and ± ``acceleration`` (one bound, or one per joint)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    samples: Annotated[int, Field(ge=1, le=MAX_SAMPLES, strict=True)] = DEFAULT_SAMPLES
    velocity: Bounds = 1.0
    acceleration: Bounds = 1.0
    seed: Annotated[int, Field(ge=0, le=2**63 - 1, strict=True)] = 0
    prismatic_range: tuple[Finite, Finite] = PRISMATIC_RANGE

    @model_validator(mode="after")
    def _ordered(self) -> WorkspaceSpec:
        low, high = self.prismatic_range
        if not low < high:
            raise ValueError("prismatic_range: give [lower, upper] with lower < upper")
        return self


@dataclass
class Trajectory:
    """N samples of a motion: t (N,), q, qd, qdd (N, n) and warnings about it."""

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


# ---------------------------------------------------------------- parsing


_FIELD_MESSAGE = re.compile(r"^[a-z_]+(\[\d+\])?: ")


def _location(loc: tuple[Any, ...], root: str) -> str:
    parts = [root]
    for position, item in enumerate(loc):
        if isinstance(item, int):
            parts[-1] += f"[{item}]"
        elif position == 0 and root == "motion" and item in MOTION_TYPES:
            continue  # the union's tag, not a field
        else:
            parts.append(str(item))
    return ".".join(parts)


def _describe(error: ValidationError, root: str) -> str:
    """One line: the field path, then what is wrong with it."""
    first = error.errors()[0]
    kind, msg = first["type"], first["msg"].replace("Value error, ", "")
    if kind == "union_tag_not_found":
        return f"{root}.type: missing; one of {', '.join(MOTION_TYPES)}"
    if kind == "union_tag_invalid":
        tag = first.get("ctx", {}).get("tag")
        return f"{root}.type: unknown motion type {tag!r}; one of {', '.join(MOTION_TYPES)}"
    where = _location(first["loc"], root)
    if kind == "extra_forbidden":
        return f"{where}: unknown field"
    if msg.startswith("["):
        return f"{where}{msg}"
    if _FIELD_MESSAGE.match(msg):  # a model-level check naming its own field
        return f"{where}.{msg}"
    return f"{where}: {msg}"


def parse_motion(data: Any) -> Quintic | Sinusoid | Spline | Samples:
    """Validate a motion document (a parsed JSON object); MotionError names the field."""
    if isinstance(data, (Quintic, Sinusoid, Spline, Samples)):
        return data
    if not isinstance(data, dict):
        raise MotionError("motion: expected an object with a \"type\" "
                          f"({', '.join(MOTION_TYPES)})")
    try:
        return _MOTION_ADAPTER.validate_python(data)
    except ValidationError as error:
        raise MotionError(_describe(error, "motion")) from None


def motion_json_schema() -> dict[str, Any]:
    """The JSON Schema of a motion document (for the API's documentation and clients)."""
    return _MOTION_ADAPTER.json_schema(by_alias=True)


def parse_workspace(data: Any) -> WorkspaceSpec:
    """Validate a workspace document; MotionError names the field."""
    if isinstance(data, WorkspaceSpec):
        return data
    if data is None:
        return WorkspaceSpec()
    if not isinstance(data, dict):
        raise MotionError("workspace: expected an object (samples, velocity, acceleration, "
                          "seed)")
    try:
        return WorkspaceSpec.model_validate(data)
    except ValidationError as error:
        raise MotionError(_describe(error, "workspace")) from None


# ---------------------------------------------------------------- resolving values


def _joint_value(arm: Arm, index: int, value: float | str, where: str) -> float:
    joint = arm.joints[index]
    if joint.type == "P" and isinstance(value, str):
        raise MotionError(f"{where}: joint {index + 1} is prismatic: give metres (a plain "
                          f"number), not {value!r}")
    return parse_angle(value) if isinstance(value, str) else float(value)


def resolve_pose(arm: Arm, pose: list[float | str] | str, where: str) -> np.ndarray:
    """A pose (n values or a pose name) as n floats (radians, metres)."""
    if isinstance(pose, str):
        if pose not in arm.poses:
            names = ", ".join(arm.poses) if arm.poses else "the arm has none"
            raise MotionError(f"{where}: unknown pose {pose!r} (poses: {names})")
        return np.array(arm.poses[pose], dtype=float)
    if len(pose) != arm.n:
        raise MotionError(f"{where}: {len(pose)} values for {arm.n} joints")
    return np.array([_joint_value(arm, i, v, f"{where}[{i}]") for i, v in enumerate(pose)])


def _per_joint(arm: Arm, value: Any, where: str) -> np.ndarray:
    if isinstance(value, list):
        if len(value) != arm.n:
            raise MotionError(f"{where}: {len(value)} values for {arm.n} joints")
        return np.array([_joint_value(arm, i, v, f"{where}[{i}]") for i, v in enumerate(value)])
    return np.array([_joint_value(arm, i, value, where) for i in range(arm.n)])


def _plain_per_joint(n: int, value: float | list[float], where: str) -> np.ndarray:
    if isinstance(value, list):
        if len(value) != n:
            raise MotionError(f"{where}: {len(value)} values for {n} joints")
        return np.array(value, dtype=float)
    return np.full(n, float(value))


# ---------------------------------------------------------------- sampling


def quintic_profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ."""
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return s, ds, dds


def _spline(t: np.ndarray, q: np.ndarray, boundary: str, t_out: np.ndarray):
    spline = CubicSpline(t, q, axis=0, bc_type=boundary)
    return spline(t_out), spline(t_out, 1), spline(t_out, 2)


def _base_path(arm: Arm, spec) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, q, q̇, q̈) of the motion at speed 1."""
    if isinstance(spec, Quintic):
        start = resolve_pose(arm, spec.from_, "motion.from")
        end = resolve_pose(arm, spec.to, "motion.to")
        T = spec.duration
        t = np.linspace(0.0, T, spec.samples)
        s, ds, dds = quintic_profile(t / T)
        delta = end - start
        return (t, start + np.outer(s, delta), np.outer(ds / T, delta),
                np.outer(dds / T**2, delta))
    if isinstance(spec, Sinusoid):
        centre = _per_joint(arm, spec.centre, "motion.centre")
        amplitude = _per_joint(arm, spec.amplitude, "motion.amplitude")
        frequency = _plain_per_joint(arm.n, spec.frequency, "motion.frequency")
        phase = np.array([parse_angle(v) for v in _as_list(spec.phase, arm.n, "motion.phase")])
        t = np.linspace(0.0, spec.duration, spec.samples)
        omega = 2 * np.pi * frequency
        angle = np.outer(t, omega) + phase
        return (t, centre + amplitude * np.sin(angle), amplitude * omega * np.cos(angle),
                -amplitude * omega**2 * np.sin(angle))
    if isinstance(spec, Spline):
        via = np.array([resolve_pose(arm, pose, f"motion.via[{index}]")
                        for index, pose in enumerate(spec.via)])
        if spec.times is not None:
            knots = np.array(spec.times, dtype=float)
        else:
            duration = spec.duration if spec.duration is not None else len(via) - 1.0
            knots = np.linspace(0.0, duration, len(via))
        t = np.linspace(knots[0], knots[-1], spec.samples)
        return (t, *_spline(knots, via, spec.boundary, t))
    if isinstance(spec, Samples):
        knots = np.array(spec.t, dtype=float)
        q = np.array([resolve_pose(arm, row, f"motion.q[{index}]")
                      for index, row in enumerate(spec.q)])
        t = knots if spec.samples is None else np.linspace(knots[0], knots[-1], spec.samples)
        return (t, *_spline(knots, q, spec.boundary, t))
    raise MotionError(f"motion: unsupported spec {type(spec).__name__}")


def _as_list(value: Any, n: int, where: str) -> list:
    if isinstance(value, list):
        if len(value) != n:
            raise MotionError(f"{where}: {len(value)} values for {n} joints")
        return value
    return [value] * n


def _limit_field(arm: Arm, spec: Any, joint: int, low: float, high: float) -> str:
    """The field of the spec that puts joint ``joint`` (0-based) outside [low, high]."""
    out = lambda value: not low - LIMIT_TOLERANCE <= value <= high + LIMIT_TOLERANCE
    if isinstance(spec, Quintic):  # monotone between its ends: an end is out
        end = resolve_pose(arm, spec.to, "motion.to")[joint]
        return "motion.to" if out(end) else "motion.from"
    if isinstance(spec, Sinusoid):
        centre = _per_joint(arm, spec.centre, "motion.centre")[joint]
        return "motion.centre" if out(centre) else "motion.amplitude"
    points, name = (spec.via, "via") if isinstance(spec, Spline) else (spec.q, "q")
    for index, point in enumerate(points):
        if out(resolve_pose(arm, point, f"motion.{name}[{index}]")[joint]):
            return f"motion.{name}[{index}]"
    return f"motion.{name}"  # the spline overshoots between its points


def _quantity(value: float, joint_type: str) -> str:
    if joint_type == "P":
        return f"{value:.6g} m"
    return f"{value:.6g} rad ({math.degrees(value):.4g} deg)"


def check_limits(arm: Arm, spec: Any, t: np.ndarray, q: np.ndarray) -> list[str]:
    """Problems of a sampled path with the joint limits, one per joint (the first time out).

    Checked at every sample, which includes the ends and the via points or given samples."""
    problems = []
    for index, joint in enumerate(arm.joints):
        if joint.limits is None:
            continue
        low, high = joint.limits
        column = q[:, index]
        outside = (column < low - LIMIT_TOLERANCE) | (column > high + LIMIT_TOLERANCE)
        if not outside.any():
            continue
        first = int(np.argmax(outside))
        value = column[first]
        below = value < low
        side, bound = ("below its lower", low) if below else ("above its upper", high)
        extreme = column.min() if below else column.max()
        problems.append(
            f"{_limit_field(arm, spec, index, low, high)}: joint {index + 1} leaves its limits "
            f"at t = {t[first]:.4g} s: {_quantity(value, joint.type)} is {side} limit "
            f"{_quantity(bound, joint.type)} (reaches {_quantity(extreme, joint.type)})")
    return problems


def sample_motion(arm: Arm, spec: Any) -> Trajectory:
    """Sample a motion (a spec or a motion document) on ``arm``: t (N,), q, q̇, q̈ (N, n).

    The speed factor s replays the same path in 1/s of the time: t → t/s, q̇ → s q̇,
    q̈ → s² q̈. Leaving a joint limit raises MotionError (``on_limits: "error"``) or adds a
    warning (``"warn"``); values are never clamped.
    """
    spec = parse_motion(spec)
    t, q, qd, qdd = _base_path(arm, spec)
    s = spec.speed
    t, qd, qdd = t / s, qd * s, qdd * s**2
    for name, array in (("q", q), ("qd", qd), ("qdd", qdd)):
        if not np.isfinite(array).all():
            raise MotionError(f"motion: the sampled {name} is not finite (values too large?)")
    problems = check_limits(arm, spec, t, q)
    if problems and spec.on_limits == "error":
        raise MotionError(problems[0] + (f" (and {len(problems) - 1} more joints)"
                                         if len(problems) > 1 else ""))
    return Trajectory(t, q, qd, qdd, problems)


def workspace_ranges(arm: Arm, spec: WorkspaceSpec) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Lower and upper q of the workspace per joint, and warnings for assumed ranges."""
    low, high, warnings = [], [], []
    for index, joint in enumerate(arm.joints, start=1):
        if joint.limits is not None:
            lo, hi = joint.limits
        elif joint.type == "R":
            lo, hi = -math.pi, math.pi
        else:
            lo, hi = spec.prismatic_range
            warnings.append(f"workspace: joint {index} is prismatic without limits; sampled "
                            f"in [{lo:g}, {hi:g}] m (workspace.prismatic_range)")
        low.append(lo)
        high.append(hi)
    return np.array(low), np.array(high), warnings


def workspace_samples(arm: Arm, spec: Any = None) -> Trajectory:
    """Uniform random samples over the workspace (deterministic for ``spec.seed``).

    q uniform within the joint limits (±π for revolute joints without limits), q̇ and q̈
    uniform within the ± bounds; t = 0, 1, ..., N−1 (a sample index, not a time).
    """
    spec = parse_workspace(spec)
    n, N = arm.n, spec.samples
    velocity = _plain_per_joint(n, spec.velocity, "workspace.velocity")
    acceleration = _plain_per_joint(n, spec.acceleration, "workspace.acceleration")
    low, high, warnings = workspace_ranges(arm, spec)
    rng = np.random.default_rng(spec.seed)
    q = rng.uniform(low, high, size=(N, n))
    qd = rng.uniform(-velocity, velocity, size=(N, n))
    qdd = rng.uniform(-acceleration, acceleration, size=(N, n))
    return Trajectory(np.arange(N, dtype=float), q, qd, qdd, warnings)
