"""The arm description: a frozen, validated Denavit–Hartenberg table with link inertias.

One schema (pydantic v2) serves the arm files in ``arms/``, the CLI and the API.
A joint is a DH row in the arm's ``convention``: ``standard`` (Paul, as in the paper),
A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), or ``modified`` (Craig), A_i = Rx(alpha) Tx(a) Rz(theta)
Tz(d) with the row's alpha, a being Craig's alpha_{i-1}, a_{i-1}; for a revolute joint q_i is
added to theta, for a prismatic joint to d. Or a joint is a fixed ``origin`` (xyz, rpy) then a
motion about or along a unit ``axis``, as URDF has it (``app/dynamics/frames.py``). The arm may
sit on a ``base`` placement in the world (gravity is then in world axes) and carry a ``tool``
on its last link.

Angles are a number (radians) or a number followed by ``deg``; text is parsed with a
regular expression, never evaluated.

Bad input raises :class:`ArmError`, a FieldError whose ``loc`` counts joints from 0 (as
pydantic's) and whose message counts them from 1 (as the paper and the arm files do):
``joints[3].mass: mass must be > 0`` is at ``("arm", "joints", 2, "mass")``. The core reads no
files: ``app/arm_files.py`` loads arm files and the library in ``arms/``.
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from app.dynamics.errors import FieldError, format_loc

MAX_JOINTS = 8
MAX_MAGNITUDE = 1e6
"""The largest |value| of any number of an arm, in SI units (m, kg, kg m², rad, m/s²).

Far beyond any arm (a 1000 km link, a 1000 t link), and small enough that no product the
derivation forms overflows: a pseudo-inertia entry is at most m r² ≤ 1e18, D_ij and D_ijk
sum a few hundred such products, F multiplies them by rates (≤ 1e6 per motion and workspace
bound, squared): all ≪ 1.8e308. Past it, products overflow to inf/nan, which the canonical
form reads as zero and reports wrong zeros (e.g. joint 2 ``a: 1e200``)."""

_NUMBER = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
# ASCII only: float() also reads "٣" (an Arabic-Indic three) and \s matches any Unicode space.
_ANGLE_TEXT = re.compile(rf"\s*({_NUMBER})\s*(deg|rad)?\s*", re.ASCII)

Symmetry = Literal["com_on_z", "Ixx=Iyy", "Iyy=Izz", "Ixx=Izz", "principal"]
"""Declared parameter symmetries of a link (in its DH frame):
``com_on_z`` the centre of mass lies on the z axis; ``Ixx=Iyy`` (etc.) two principal moments
about the centre of mass are equal; ``principal`` the frame's axes are principal axes."""


def out_of_range(written: str) -> str:
    """The one message for a number written as text past the float range ("1e400", which a
    page's field sends when the number it read is infinite), in a length field and an angle
    field alike (they said "expected a number" and "must be finite"); the field itself is
    named by the error's ``loc``. It starts as every non-finite number's message does."""
    shown = written if len(written) <= 24 else f"{written[:10]}…{written[-6:]}"
    return (f"must be finite: {shown} is out of range (|value| at most {MAX_MAGNITUDE:g}, "
            "SI units)")


def _as_float(value: numbers.Real) -> float:
    """``float(value)``, or ValueError for an integer past the float range (JSON's
    ``1`` followed by 400 zeros is a Python int, which float() refuses with OverflowError)."""
    try:
        return float(value)
    except OverflowError:
        raise ValueError("must be finite: the number is out of range") from None


def _overflowing(value: Any) -> bool:
    """Whether ``value`` is a number written as text that is past the float range ("1e400"):
    what a page's field sends when the number it read is infinite."""
    return (isinstance(value, str) and _ANGLE_TEXT.fullmatch(value) is not None
            and math.isinf(float(_ANGLE_TEXT.fullmatch(value).group(1))))


def parse_angle(value: Any) -> float:
    """An angle in radians from a number (radians) or text such as ``"-90deg"``."""
    if isinstance(value, bool):
        raise ValueError("expected a number or a string such as '90deg'")
    if isinstance(value, (int, float)):
        number = _as_float(value)
    elif isinstance(value, str):
        match = _ANGLE_TEXT.fullmatch(value)
        if not match:
            raise ValueError(f"{value!r} is not an angle: use a number (radians) or e.g. '90deg'")
        number = float(match.group(1))
        if math.isinf(number):
            raise ValueError(out_of_range(value.strip()))
        if match.group(2) == "deg":
            number = math.radians(number)
    else:
        raise ValueError("expected a number or a string such as '90deg'")
    if not math.isfinite(number):
        raise ValueError("must be finite")
    return number


def finite_number(value: Any) -> float:
    """A finite real number (numpy scalars included); booleans and numeric text are not."""
    if _overflowing(value) and not _ANGLE_TEXT.fullmatch(value).group(2):
        raise ValueError(out_of_range(value.strip()))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError("expected a number")
    number = _as_float(value)
    if not math.isfinite(number):
        raise ValueError("must be finite")
    return number


def bounded(value: float) -> float:
    """``value`` if |value| ≤ MAX_MAGNITUDE (see there why), else ValueError."""
    if abs(value) > MAX_MAGNITUDE:
        raise ValueError(f"|value| must be at most {MAX_MAGNITUDE:g} (SI units); "
                         f"got {value:g}")
    return value


Angle = Annotated[float, BeforeValidator(parse_angle), AfterValidator(bounded)]
Finite = Annotated[float, BeforeValidator(finite_number), AfterValidator(bounded)]
Vector3 = tuple[Finite, Finite, Finite]


def positive_mass(value: float) -> float:
    """A link's or a payload's mass: > 0 (a massless body has no inertia to give)."""
    if value <= 0:
        raise ValueError("mass must be > 0")
    return value


Mass = Annotated[Finite, AfterValidator(positive_mass)]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


SNAP = 1e-9
"""Angles within this of a multiple of 90° (and axis components within this of 0 or ±1) are
made exact, so the structure stays sparse (docs/arm-files.md)."""


def snap_angle(angle: float) -> float:
    """``angle`` made an exact multiple of π/2 when within :data:`SNAP` of one."""
    quarter = angle / (math.pi / 2)
    if angle != 0 and abs(quarter - round(quarter)) <= SNAP / (math.pi / 2):
        return round(quarter) * (math.pi / 2)
    return angle


class Placement(_Frozen):
    """A fixed transform T(xyz) R(rpy), as URDF's ``<origin>``: translation xyz (m), then the
    rotation Rz(yaw) Ry(pitch) Rx(roll) (fixed axes roll, pitch, yaw), rpy = (roll, pitch, yaw).
    Angles within 1e-9 of a multiple of 90° are snapped to it (``snapped`` says which)."""

    xyz: Vector3 = (0.0, 0.0, 0.0)
    rpy: tuple[Angle, Angle, Angle] = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _snap(self) -> Placement:
        snapped = tuple(snap_angle(value) for value in self.rpy)
        object.__setattr__(self, "rpy", snapped)
        return self


def snapped_fields(raw: Any, placement: Placement | None, prefix: str) -> list[str]:
    """Names of the rpy angles of ``raw`` (the input) that :class:`Placement` snapped."""
    if placement is None or not isinstance(raw, dict) or raw.get("rpy") is None:
        return []
    out = []
    for name, given, value in zip(("roll", "pitch", "yaw"), raw["rpy"], placement.rpy):
        try:
            if parse_angle(given) != value:
                out.append(f"{prefix}.rpy.{name}")
        except ValueError:
            continue
    return out


class Inertia(_Frozen):
    """Inertia tensor about the centre of mass, in the axes of the link's DH frame, kg m^2.

    Tensor entries: xy is I_xy = -∫ x y dm (and likewise xz, yz).
    """

    xx: Finite
    yy: Finite
    zz: Finite
    xy: Finite = 0.0
    xz: Finite = 0.0
    yz: Finite = 0.0

    def matrix(self) -> np.ndarray:
        """The 3x3 tensor."""
        return np.array(
            [[self.xx, self.xy, self.xz], [self.xy, self.yy, self.yz], [self.xz, self.yz, self.zz]]
        )

    @model_validator(mode="after")
    def _physical(self) -> Inertia:
        scale = max(abs(self.xx), abs(self.yy), abs(self.zz), 1e-300)
        tol = 1e-9 * scale
        eigenvalues = np.linalg.eigvalsh(self.matrix())
        if eigenvalues.min() < -tol:
            raise ValueError("inertia: not positive semi-definite")
        a, b, c = self.xx, self.yy, self.zz
        for name, lhs, rhs in (("xx + yy >= zz", a + b, c), ("yy + zz >= xx", b + c, a),
                               ("xx + zz >= yy", a + c, b)):
            if lhs < rhs - tol:
                raise ValueError(f"inertia: violates the triangle inequality {name}")
        return self


class Rotor(_Frozen):
    """The joint's motor: rotor inertia J_m (kg m², about its own axis) behind a gear of ratio
    G (motor turns per joint turn). Its reflected inertia J_a,i = G² J_m is a term of F_i of
    its own, J_a,i q̈_i (``app/dynamics/actuators.py``), beside the paper's D_ii q̈_i (Eq. 1);
    D_ii + J_a,i is Pinocchio's mass matrix entry with ``model.armature``. The rotor's
    gyroscopic coupling is neglected."""

    inertia: Finite = 0.0
    gear_ratio: Finite = 1.0

    @field_validator("inertia")
    @classmethod
    def _non_negative(cls, value: float) -> float:
        if value < 0:
            raise ValueError("rotor inertia must be >= 0")
        return value

    @field_validator("gear_ratio")
    @classmethod
    def _geared(cls, value: float) -> float:
        # G = 0 would reflect no inertia whatever J_m is; a negative G (a drive turning the
        # other way, as in Corke's PUMA 560 table) reflects G² J_m like its opposite
        if value == 0:
            raise ValueError("gear ratio must not be 0 (motor turns per joint turn: 1 for a "
                             "direct drive)")
        return value

    @property
    def reflected(self) -> float:
        """G² J_m, kg m² (or kg for a prismatic joint's drive)."""
        return self.gear_ratio ** 2 * self.inertia


def _non_negative(what: str) -> AfterValidator:
    def check(value: float) -> float:
        if value < 0:
            raise ValueError(f"{what} must be >= 0")
        return value
    return AfterValidator(check)


class Friction(_Frozen):
    """The joint's friction, referred to the joint: viscous b_i (N·m·s/rad, or N·s/m for a
    prismatic joint) and Coulomb f_i (N·m, or N), adding b_i q̇_i + f_i sign(q̇_i) to F_i
    (sign(0) = 0), each a term of its own (``app/dynamics/actuators.py``)."""

    viscous: Annotated[Finite, _non_negative("viscous friction")] = 0.0
    coulomb: Annotated[Finite, _non_negative("Coulomb friction")] = 0.0


class Joint(_Frozen):
    """One row of the DH table and the link the joint moves (link i, described in frame i)."""

    type: Literal["R", "P"]
    theta: Angle = 0.0
    d: Finite = 0.0
    a: Finite = 0.0
    alpha: Angle = 0.0
    limits: tuple[float, float] | None = None
    mass: Mass
    com: Vector3 = (0.0, 0.0, 0.0)
    inertia: Inertia
    symmetry: tuple[Symmetry, ...] = ()
    origin: Placement | None = None
    """The URDF form: a fixed transform from frame i-1 to the joint frame (then ``axis``)."""
    axis: Vector3 | None = None
    """The URDF form: the unit axis (joint frame) the joint turns about or slides along."""
    rotor: Rotor | None = None
    """The joint's motor (rotor inertia and gear ratio): the term J_a,i q̈_i, J_a,i = G² J_m."""
    friction: Friction | None = None
    """The joint's friction: the terms b_i q̇_i (viscous) and f_i sign(q̇_i) (Coulomb)."""

    torque_limit: Finite | None = None
    """The actuator's rating at the joint, N·m (R) or N (P), when published: the reference the
    significance of the joint's terms is measured against (docs/significance.md)."""

    @property
    def form(self) -> Literal["dh", "transform"]:
        """``dh`` (a DH row in the arm's convention) or ``transform`` (origin, then axis)."""
        return "transform" if self.origin is not None or self.axis is not None else "dh"

    @model_validator(mode="before")
    @classmethod
    def _parse_limits(cls, data: Any) -> Any:
        # Limits are angles for R joints and metres for P joints: parse them knowing the type.
        if isinstance(data, dict) and data.get("limits") is not None:
            limits = data["limits"]
            if not isinstance(limits, (list, tuple)) or len(limits) != 2:
                raise FieldError(("limits",), "give two values [lower, upper]")
            if data.get("type") == "P":
                if any(isinstance(value, str) for value in limits):
                    raise FieldError(("limits",), "metres (plain numbers) for a prismatic joint")
                read = finite_number
            else:
                read = parse_angle
            parsed = []
            for index, value in enumerate(limits):
                try:
                    parsed.append(bounded(read(value)))
                except ValueError as error:
                    raise FieldError(("limits", index), str(error)) from None
            data = {**data, "limits": tuple(parsed)}
        return data

    @field_validator("torque_limit")
    @classmethod
    def _positive_limit(cls, value: float | None) -> float | None:
        if value is not None and value <= 0:
            raise ValueError("torque_limit must be > 0")
        return value

    @field_validator("limits")
    @classmethod
    def _ordered(cls, value: tuple[float, float] | None) -> tuple[float, float] | None:
        if value is not None and not value[0] < value[1]:
            raise ValueError("limits must be ordered: lower < upper")
        return value

    @model_validator(mode="after")
    def _transform_form(self) -> Joint:
        if self.form == "dh":
            return self
        for name in ("theta", "d", "a", "alpha"):
            if getattr(self, name) != 0:
                raise FieldError((name,), "a joint given by origin and axis has no DH "
                                 f"{name}: put it in origin")
        axis = np.array(self.axis if self.axis is not None else (0.0, 0.0, 1.0))
        norm = float(np.linalg.norm(axis))
        if not norm > 1e-9:
            raise FieldError(("axis",), "the axis must not be zero")
        unit = []
        for value in axis / norm:
            nearest = float(round(value))
            unit.append(nearest if abs(value - nearest) <= SNAP else float(value))
        unit_array = np.array(unit)
        unit_array = unit_array / np.linalg.norm(unit_array)
        object.__setattr__(self, "axis", tuple(float(x) for x in unit_array))
        if self.origin is None:
            object.__setattr__(self, "origin", Placement())
        return self

    @model_validator(mode="after")
    def _symmetries_hold(self) -> Joint:
        for claim in self.symmetry:
            if not symmetry_holds(self, claim):
                raise FieldError(("symmetry",), f"{claim!r} is declared but the values do "
                                 "not satisfy it")
        return self


def symmetry_holds(joint: Joint, claim: str) -> bool:
    """Whether the numeric values of ``joint`` satisfy a declared symmetry (to 1e-9 relative)."""
    inertia = joint.inertia
    scale = max(abs(inertia.xx), abs(inertia.yy), abs(inertia.zz), 1e-300)
    close = lambda u, v: abs(u - v) <= 1e-9 * scale
    match claim:
        case "com_on_z":
            return joint.com[0] == 0 and joint.com[1] == 0
        case "Ixx=Iyy":
            return close(inertia.xx, inertia.yy)
        case "Iyy=Izz":
            return close(inertia.yy, inertia.zz)
        case "Ixx=Izz":
            return close(inertia.xx, inertia.zz)
        case "principal":
            return inertia.xy == 0 and inertia.xz == 0 and inertia.yz == 0
    raise ValueError(f"unknown symmetry {claim!r}")


class Payload(_Frozen):
    """A tool or payload rigidly fixed to the last link: mass, centre of mass and inertia about
    it, in the last link's frame (as a link's own)."""

    mass: Mass
    com: Vector3 = (0.0, 0.0, 0.0)
    inertia: Inertia


Convention = Literal["standard", "modified"]


class Arm(_Frozen):
    """A serial arm: the immutable description every derivation starts from."""

    name: str = Field(min_length=1, max_length=200)
    source: str = Field(default="", max_length=10_000)
    convention: Convention = "standard"
    """How DH rows are read: standard (Paul) or modified (Craig); see the module docstring."""
    gravity: Vector3 = (0.0, 0.0, -9.81)
    base: Placement | None = None
    """Where frame 0 sits in the world; gravity is then given in world axes."""
    tool: Payload | None = None
    joints: tuple[Joint, ...] = Field(min_length=1, max_length=MAX_JOINTS)
    poses: dict[str, tuple[float, ...]] = Field(default_factory=dict)
    snapped: tuple[str, ...] = ()
    """Angles snapped to a multiple of 90° (within 1e-9), by field: set on validation."""

    @model_validator(mode="before")
    @classmethod
    def _record_snapped(cls, data: Any) -> Any:
        # Which angles the placements snap: told in the arm's summary. Computed from the
        # input, so an arm written out and read back records nothing new (already exact).
        if not isinstance(data, dict) or data.get("snapped"):
            return data
        notes: list[str] = []
        try:
            if isinstance(data.get("base"), dict):
                notes += snapped_fields(data["base"], Placement.model_validate(data["base"]),
                                        "base")
            for index, joint in enumerate(data.get("joints") or []):
                origin = joint.get("origin") if isinstance(joint, dict) else None
                if isinstance(origin, dict):
                    notes += snapped_fields(origin, Placement.model_validate(origin),
                                            f"joints[{index + 1}].origin")
                axis = joint.get("axis") if isinstance(joint, dict) else None
                if isinstance(axis, (list, tuple)) and len(axis) == 3:
                    values = [finite_number(x) for x in axis]
                    norm = math.sqrt(sum(x * x for x in values))
                    if norm > 1e-9 and any(0 < abs(x / norm - round(x / norm)) <= SNAP
                                           for x in values):
                        notes.append(f"joints[{index + 1}].axis")
        except (ValidationError, ValueError, TypeError, AttributeError):
            return data  # the fields' own validation names the error
        return {**data, "snapped": tuple(notes)} if notes else data

    @model_validator(mode="before")
    @classmethod
    def _parse_poses(cls, data: Any) -> Any:
        if not isinstance(data, dict) or not isinstance(data.get("poses"), dict):
            return data
        joints = data.get("joints")
        types = [j.get("type") if isinstance(j, dict) else getattr(j, "type", None)
                 for j in joints] if isinstance(joints, (list, tuple)) else []
        poses = {}
        for name, values in data["poses"].items():
            if not isinstance(values, (list, tuple)):
                raise FieldError(("poses", name), "give one value per joint")
            if types and len(values) != len(types):
                raise FieldError(("poses", name), f"{len(values)} values for {len(types)} joints")
            parsed = []
            for index, value in enumerate(values):
                try:
                    if index < len(types) and types[index] == "P":
                        if isinstance(value, str):
                            raise ValueError("metres (a plain number) for a prismatic joint")
                        parsed.append(bounded(finite_number(value)))
                    else:
                        parsed.append(bounded(parse_angle(value)))
                except (TypeError, ValueError) as error:
                    raise FieldError(("poses", name, index), str(error)) from None
            poses[name] = tuple(parsed)
        return {**data, "poses": poses}

    @model_validator(mode="after")
    def _poses_within_limits(self) -> Arm:
        for name, values in self.poses.items():
            for index, (value, joint) in enumerate(zip(values, self.joints)):
                if joint.limits and not joint.limits[0] <= value <= joint.limits[1]:
                    raise FieldError(("poses", name, index), f"{value:g} is outside joint "
                                     f"{index + 1}'s limits {list(joint.limits)}")
        return self

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def joint_types(self) -> str:
        """Joint types as a string such as ``"RRPRRR"``."""
        return "".join(joint.type for joint in self.joints)


class ArmError(FieldError):
    """A bad arm: ``loc`` starts at ``"arm"`` and counts joints from 0 (as pydantic's), the
    message counts them from 1 (as the paper and docs/arm-files.md): ``joints[3].mass``."""

    @property
    def path(self) -> str:
        inner = self.loc[1:] if self.loc[:1] == ("arm",) else self.loc
        return format_loc(inner, count_from_one={"joints"}) or "arm"


def arm_from_data(data: Any) -> Arm:
    """Validate a parsed arm document; raise :class:`ArmError` naming the bad field."""
    if not isinstance(data, dict):
        raise ArmError(("arm",), "expected a mapping with name, joints, ...")
    try:
        return Arm.model_validate(data)
    except ValidationError as error:
        raise ArmError.from_validation(error, ("arm",)) from None
