"""Motion specs: the schema of a motion document, its parsing, and each motion's path.

One pydantic v2 schema (``MotionSpec``, a union tagged by ``"type"``) serves the CLI and the
API. Each spec's :meth:`path` gives (t, q, q̇, q̈) on an arm at speed 1:

- ``quintic``: joint-space quintic, rest to rest, between two poses in ``duration`` seconds:
  q(t) = q0 + (q1 − q0) s(τ), s = 10τ³ − 15τ⁴ + 6τ⁵, τ = t / T (zero q̇ and q̈ at both ends).
- ``sinusoid``: q_i(t) = c_i + A_i sin(2π f_i t + φ_i), per-joint lists or broadcast scalars.
- ``spline``: a cubic spline through via poses (clamped: zero end velocities by default).
- ``samples`` (:class:`GivenSamples`): explicit (t, q); q̇ and q̈ from a cubic spline through
  them (not-a-knot).

Poses are lists of n values (revolute joints: radians or text such as ``"90deg"``; prismatic
joints: metres, plain numbers) or the name of a pose of the arm (``arm.poses``).

Errors are :class:`MotionError`, a FieldError at the field (``loc`` starts at ``"motion"``
or ``"workspace"``), e.g. ``motion.to: unknown pose 'x' (poses: home, reach)``.
"""

from __future__ import annotations

from collections.abc import Callable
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

from app.dynamics.arm import Arm, finite_number, parse_angle
from app.dynamics.errors import FieldError, Loc

MAX_SAMPLES = 100_000
DEFAULT_SAMPLES = 500
MAX_TIME = 1e6
"""Largest duration (s), and largest and smallest speed factor: 11 days, a millionfold.
With MAX_RATE they keep every product of the sampling finite (q̈ ~ Δq / T² · s², A ω²):
past them Python's float power raises OverflowError."""
MIN_TIME = 1e-6
MAX_RATE = 1e6
"""Largest frequency (Hz) and workspace velocity and acceleration bound (rad/s, rad/s²;
m/s, m/s²): numpy's uniform() overflows on a range near 1e308."""

PathSamples = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""(t (N,), q, q̇, q̈ (N, n)) along a motion's path."""
Outside = Callable[[float], bool]
"""Whether a joint value is outside that joint's limits."""


class MotionError(FieldError):
    """A bad motion or workspace; ``loc`` starts at ``"motion"`` or ``"workspace"``."""


# ---------------------------------------------------------------- values as given


def _joint_entry(value: Any) -> float | str:
    """A joint value as given: a finite number, or angle text (checked now, typed later)."""
    if isinstance(value, str):
        parse_angle(value)  # raises a ValueError naming the problem
        return value
    return finite_number(value)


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
            raise FieldError((index,), str(error)) from None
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


def _bound(value: Any) -> float:
    number = finite_number(value)
    if number < 0:
        raise ValueError("must be >= 0")
    if number > MAX_RATE:
        raise ValueError(f"must be at most {MAX_RATE:g}")
    return number



def _bounds(value: Any) -> list[float] | float:
    """A non-negative bound per joint (a list), or one for every joint."""
    value = _listify(value)
    if not isinstance(value, (list, tuple)):
        return _bound(value)
    if not value or len(value) > 64:
        raise ValueError("expected one value per joint")
    bounds = []
    for index, item in enumerate(value):
        try:
            bounds.append(_bound(item))
        except ValueError as error:
            raise FieldError((index,), str(error)) from None
    return bounds


Finite = Annotated[float, BeforeValidator(finite_number)]
PoseRef = Annotated[list[float | str] | str, BeforeValidator(_pose_ref)]
"""A pose: n joint values (radians or text such as "90deg"; metres), or a pose name."""
PoseList = Annotated[list[float | str], BeforeValidator(_entries)]
PerJoint = Annotated[list[float | str] | float | str, BeforeValidator(_per_joint_value)]
"""n values, or one value for every joint."""
Bounds = Annotated[list[float] | float, BeforeValidator(_bounds)]
Count = Annotated[int, Field(ge=2, le=MAX_SAMPLES, strict=True)]
Positive = Annotated[float, Field(ge=MIN_TIME, le=MAX_TIME), BeforeValidator(finite_number)]
"""A duration (s) or speed factor within [MIN_TIME, MAX_TIME]."""
Boundary = Literal["clamped", "natural", "not-a-knot"]


def _check_increasing(values: list[float], name: str) -> None:
    for index in range(1, len(values)):
        if not values[index] > values[index - 1]:
            raise FieldError((name, index), f"times must increase strictly "
                                            f"({values[index]:g} after {values[index - 1]:g})")


# ---------------------------------------------------------------- values on an arm


def _joint_value(arm: Arm, index: int, value: float | str, where: Loc, angle: bool) -> float:
    """One joint's value as a float: angle text in radians; metres (a plain number) for a
    prismatic joint unless the value is an ``angle`` whatever the joint (a phase)."""
    if isinstance(value, str):
        if arm.joints[index].type == "P" and not angle:
            raise MotionError(where, f"joint {index + 1} is prismatic: give metres (a plain "
                                     f"number), not {value!r}")
        return parse_angle(value)
    return float(value)


def per_joint(arm: Arm, value: Any, where: Loc, *, angle: bool = False) -> np.ndarray:
    """n floats from a list of n values, or from one value for every joint (see
    :func:`_joint_value` for the units); ``where`` is the field, for errors."""
    if isinstance(value, list):
        if len(value) != arm.n:
            raise MotionError(where, f"{len(value)} values for {arm.n} joints")
        located = [(index, item, (*where, index)) for index, item in enumerate(value)]
    elif not isinstance(value, str):  # one number for every joint: its float n times
        return np.full(arm.n, float(value))
    else:
        located = [(index, value, where) for index in range(arm.n)]
    return np.array([_joint_value(arm, index, item, loc, angle)
                     for index, item, loc in located], dtype=float)


def resolve_pose(arm: Arm, pose: list[float | str] | str, where: Loc) -> np.ndarray:
    """A pose (n values or a pose name) as n floats (radians, metres)."""
    if isinstance(pose, str):
        if pose not in arm.poses:
            names = ", ".join(arm.poses) if arm.poses else "the arm has none"
            raise MotionError(where, f"unknown pose {pose!r} (poses: {names})")
        return np.array(arm.poses[pose], dtype=float)
    return per_joint(arm, pose, where)


def quintic_profile(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ."""
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return s, ds, dds


def _spline(t: np.ndarray, q: np.ndarray, boundary: str, t_out: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    spline = CubicSpline(t, q, axis=0, bc_type=boundary)
    return spline(t_out), spline(t_out, 1), spline(t_out, 2)


def _first_out(arm: Arm, points: list, name: str, joint: int, out: Outside) -> Loc:
    """The first of the via points or samples ``points`` that puts ``joint`` out, or the whole
    field when every point is inside (the spline overshoots between them)."""
    for index, point in enumerate(points):
        if out(resolve_pose(arm, point, ("motion", name, index))[joint]):
            return ("motion", name, index)
    return ("motion", name)


# ---------------------------------------------------------------- the specs


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    speed: Positive = 1.0
    on_limits: Literal["error", "warn"] = "error"

    def path(self, arm: Arm) -> PathSamples:
        """(t, q, q̇, q̈) of the motion on ``arm`` at speed 1."""
        raise NotImplementedError

    def limit_field(self, arm: Arm, joint: int, out: Outside) -> Loc:
        """The field that puts ``joint`` (0-based) out of its limits (``out(value)``)."""
        raise NotImplementedError


class Quintic(_Spec):
    """Joint-space quintic, rest to rest, from one pose to another in ``duration`` seconds."""

    type: Literal["quintic"]
    from_: PoseRef = Field(alias="from")
    to: PoseRef
    duration: Positive
    samples: Count = DEFAULT_SAMPLES

    def path(self, arm: Arm) -> PathSamples:
        start = resolve_pose(arm, self.from_, ("motion", "from"))
        end = resolve_pose(arm, self.to, ("motion", "to"))
        T = self.duration
        t = np.linspace(0.0, T, self.samples)
        s, ds, dds = quintic_profile(t / T)
        delta = end - start
        return (t, start + np.outer(s, delta), np.outer(ds / T, delta),
                np.outer(dds / T**2, delta))

    def limit_field(self, arm: Arm, joint: int, out: Outside) -> Loc:
        # monotone between its ends: an end is out
        end = resolve_pose(arm, self.to, ("motion", "to"))[joint]
        return ("motion", "to") if out(end) else ("motion", "from")


class Sinusoid(_Spec):
    """q_i = centre_i + amplitude_i sin(2π frequency_i t + phase_i); frequency in Hz."""

    type: Literal["sinusoid"]
    centre: PerJoint
    amplitude: PerJoint
    frequency: Bounds
    phase: PerJoint = 0.0
    duration: Positive
    samples: Count = DEFAULT_SAMPLES

    def path(self, arm: Arm) -> PathSamples:
        centre = per_joint(arm, self.centre, ("motion", "centre"))
        amplitude = per_joint(arm, self.amplitude, ("motion", "amplitude"))
        frequency = per_joint(arm, self.frequency, ("motion", "frequency"))
        phase = per_joint(arm, self.phase, ("motion", "phase"), angle=True)
        t = np.linspace(0.0, self.duration, self.samples)
        omega = 2 * np.pi * frequency
        angle = np.outer(t, omega) + phase
        sine = np.sin(angle)  # once for q and q̈
        return (t, centre + amplitude * sine, amplitude * omega * np.cos(angle),
                -amplitude * omega**2 * sine)

    def limit_field(self, arm: Arm, joint: int, out: Outside) -> Loc:
        centre = per_joint(arm, self.centre, ("motion", "centre"))[joint]
        return ("motion", "centre") if out(centre) else ("motion", "amplitude")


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
                raise FieldError(("times",), "give times or duration, not both")
            if len(self.times) != len(self.via):
                raise FieldError(("times",), f"{len(self.times)} times for {len(self.via)} "
                                             "via points")
            _check_increasing(self.times, "times")
        return self

    def path(self, arm: Arm) -> PathSamples:
        via = np.array([resolve_pose(arm, pose, ("motion", "via", index))
                        for index, pose in enumerate(self.via)])
        if self.times is not None:
            knots = np.array(self.times, dtype=float)
        else:
            duration = self.duration if self.duration is not None else len(via) - 1.0
            knots = np.linspace(0.0, duration, len(via))
        t = np.linspace(knots[0], knots[-1], self.samples)
        return (t, *_spline(knots, via, self.boundary, t))

    def limit_field(self, arm: Arm, joint: int, out: Outside) -> Loc:
        return _first_out(arm, self.via, "via", joint, out)


class GivenSamples(_Spec):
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
    def _shape(self) -> GivenSamples:
        if len(self.q) != len(self.t):
            raise FieldError(("q",), f"{len(self.q)} rows for {len(self.t)} times")
        _check_increasing(self.t, "t")
        return self

    def path(self, arm: Arm) -> PathSamples:
        knots = np.array(self.t, dtype=float)
        q = np.array([resolve_pose(arm, row, ("motion", "q", index))
                      for index, row in enumerate(self.q)])
        t = knots if self.samples is None else np.linspace(knots[0], knots[-1], self.samples)
        return (t, *_spline(knots, q, self.boundary, t))

    def limit_field(self, arm: Arm, joint: int, out: Outside) -> Loc:
        return _first_out(arm, self.q, "q", joint, out)


Motion = Quintic | Sinusoid | Spline | GivenSamples
MotionSpec = Annotated[Motion, Field(discriminator="type")]
MOTION_TYPES = ("quintic", "sinusoid", "spline", "samples")
_MOTION_ADAPTER: TypeAdapter = TypeAdapter(MotionSpec)


# ---------------------------------------------------------------- parsing


def spec_error(error: ValidationError, root: str, tags: tuple[str, ...] = ()) -> MotionError:
    """The MotionError for the first error of a motion (``tags``: the motion types) or
    workspace document."""
    first = error.errors()[0]
    kind = first["type"]
    types = ", ".join(MOTION_TYPES)
    if kind == "union_tag_not_found":
        return MotionError((root, "type"), f"missing; one of {types}")
    if kind == "union_tag_invalid":
        tag = first.get("ctx", {}).get("tag")
        return MotionError((root, "type"), f"unknown motion type {tag!r}; one of {types}")
    located = MotionError.from_validation(error, (root,), tags=tags)
    if kind == "extra_forbidden":
        return MotionError(located.loc, "unknown field")
    return located


def parse_motion(data: Any) -> Motion:
    """Validate a motion document (a parsed JSON object); MotionError names the field."""
    if isinstance(data, (Quintic, Sinusoid, Spline, GivenSamples)):
        return data
    if not isinstance(data, dict):
        raise MotionError(("motion",), "expected an object with a \"type\" "
                                       f"({', '.join(MOTION_TYPES)})")
    try:
        return _MOTION_ADAPTER.validate_python(data)
    except ValidationError as error:
        raise spec_error(error, "motion", MOTION_TYPES) from None


def motion_json_schema() -> dict[str, Any]:
    """The JSON Schema of a motion document (for the API's documentation and clients)."""
    return _MOTION_ADAPTER.json_schema(by_alias=True)
