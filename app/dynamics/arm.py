"""The arm description: a frozen, validated Denavit–Hartenberg table with link inertias.

One schema (pydantic v2) serves the arm files in ``arms/``, the CLI and the API.
Standard (Paul) DH convention, as in the paper: A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha);
for a revolute joint q_i is added to theta, for a prismatic joint to d.

Angles are a number (radians) or a number followed by ``deg``; text is parsed with a
regular expression, never evaluated.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

MAX_JOINTS = 8
ARMS_DIR = Path(__file__).resolve().parents[2] / "arms"

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_ANGLE_TEXT = re.compile(rf"^\s*({_NUMBER})\s*(deg|rad)?\s*$")

Symmetry = Literal["com_on_z", "Ixx=Iyy", "Iyy=Izz", "Ixx=Izz", "principal"]
"""Declared parameter symmetries of a link (in its DH frame):
``com_on_z`` the centre of mass lies on the z axis; ``Ixx=Iyy`` (etc.) two principal moments
about the centre of mass are equal; ``principal`` the frame's axes are principal axes."""


def parse_angle(value: Any) -> float:
    """An angle in radians from a number (radians) or text such as ``"-90deg"``."""
    if isinstance(value, bool):
        raise ValueError("expected a number or a string such as '90deg'")
    if isinstance(value, (int, float)):
        number = float(value)
    elif isinstance(value, str):
        match = _ANGLE_TEXT.match(value)
        if not match:
            raise ValueError(f"{value!r} is not an angle: use a number (radians) or e.g. '90deg'")
        number = float(match.group(1))
        if match.group(2) == "deg":
            number = math.radians(number)
    else:
        raise ValueError("expected a number or a string such as '90deg'")
    if not math.isfinite(number):
        raise ValueError("must be finite")
    return number


def _plain_number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError("expected a number")
    if not math.isfinite(value):
        raise ValueError("must be finite")
    return float(value)


Angle = Annotated[float, BeforeValidator(parse_angle)]
Finite = Annotated[float, BeforeValidator(_plain_number)]
Vector3 = tuple[Finite, Finite, Finite]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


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


class Joint(_Frozen):
    """One row of the DH table and the link the joint moves (link i, described in frame i)."""

    type: Literal["R", "P"]
    theta: Angle = 0.0
    d: Finite = 0.0
    a: Finite = 0.0
    alpha: Angle = 0.0
    limits: tuple[float, float] | None = None
    mass: Finite
    com: Vector3 = (0.0, 0.0, 0.0)
    inertia: Inertia
    symmetry: tuple[Symmetry, ...] = ()

    @model_validator(mode="before")
    @classmethod
    def _parse_limits(cls, data: Any) -> Any:
        # Limits are angles for R joints and metres for P joints: parse them knowing the type.
        if isinstance(data, dict) and data.get("limits") is not None:
            limits = data["limits"]
            if not isinstance(limits, (list, tuple)) or len(limits) != 2:
                raise ValueError("limits: give two values [lower, upper]")
            if data.get("type") == "P":
                if any(isinstance(value, str) for value in limits):
                    raise ValueError("limits: metres (plain numbers) for a prismatic joint")
                parsed = [_plain_number(v) for v in limits]
            else:
                parsed = [parse_angle(v) for v in limits]
            data = {**data, "limits": tuple(parsed)}
        return data

    @field_validator("mass")
    @classmethod
    def _positive_mass(cls, value: float) -> float:
        if value <= 0:
            raise ValueError("mass must be > 0")
        return value

    @field_validator("limits")
    @classmethod
    def _ordered(cls, value: tuple[float, float] | None) -> tuple[float, float] | None:
        if value is not None and not value[0] < value[1]:
            raise ValueError("limits must be ordered: lower < upper")
        return value

    @model_validator(mode="after")
    def _symmetries_hold(self) -> Joint:
        for claim in self.symmetry:
            if not symmetry_holds(self, claim):
                raise ValueError(f"symmetry: {claim!r} is declared but the values do not "
                                 "satisfy it")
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


class Arm(_Frozen):
    """A serial arm: the immutable description every derivation starts from."""

    name: str = Field(min_length=1, max_length=200)
    source: str = Field(default="", max_length=10_000)
    gravity: Vector3 = (0.0, 0.0, -9.81)
    joints: tuple[Joint, ...] = Field(min_length=1, max_length=MAX_JOINTS)
    poses: dict[str, tuple[float, ...]] = Field(default_factory=dict)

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
                raise ValueError(f"poses.{name}: give one value per joint")
            if types and len(values) != len(types):
                raise ValueError(f"poses.{name}: {len(values)} values for {len(types)} joints")
            parsed = []
            for index, value in enumerate(values):
                try:
                    if index < len(types) and types[index] == "P":
                        if isinstance(value, str):
                            raise ValueError("metres (a plain number) for a prismatic joint")
                        parsed.append(_plain_number(value))
                    else:
                        parsed.append(parse_angle(value))
                except (TypeError, ValueError) as error:
                    raise ValueError(f"poses.{name}[{index}]: {error}") from None
            poses[name] = tuple(parsed)
        return {**data, "poses": poses}

    @model_validator(mode="after")
    def _poses_within_limits(self) -> Arm:
        for name, values in self.poses.items():
            for index, (value, joint) in enumerate(zip(values, self.joints)):
                if joint.limits and not joint.limits[0] <= value <= joint.limits[1]:
                    raise ValueError(f"poses.{name}[{index}]: {value:g} is outside joint "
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


class ArmError(ValueError):
    """A bad arm file: the message names the field."""


def describe_validation_error(error: ValidationError) -> str:
    """One line naming the first bad field, e.g. ``joints[3].mass: mass must be > 0``.

    Joints are numbered from 1, as in the paper.
    """
    first = error.errors()[0]
    return f"{format_location(first['loc'])}: {first['msg']}".replace("Value error, ", "")


def format_location(loc: tuple[Any, ...]) -> str:
    """A field path such as ``joints[3].inertia.xx`` (joints counted from 1)."""
    parts: list[str] = []
    previous = None
    for item in loc:
        if isinstance(item, int):
            parts[-1:] = [f"{parts[-1]}[{item + 1 if previous == 'joints' else item}]"] \
                if parts else [f"[{item}]"]
        else:
            parts.append(str(item))
        previous = item
    return ".".join(parts) or "arm"


def arm_from_data(data: Any) -> Arm:
    """Validate a parsed arm document; raise :class:`ArmError` naming the bad field."""
    if not isinstance(data, dict):
        raise ArmError("arm: expected a mapping with name, joints, ...")
    try:
        return Arm.model_validate(data)
    except ValidationError as error:
        raise ArmError(describe_validation_error(error)) from None


def load_arm(path_or_name: str | Path) -> Arm:
    """Load an arm from a YAML or JSON file, or by the name of a file in ``arms/``."""
    import json

    import yaml

    path = Path(path_or_name)
    if not path.exists():
        candidate = ARMS_DIR / f"{path_or_name}.yaml"
        if candidate.exists() and re.fullmatch(r"[A-Za-z0-9_\-]+", str(path_or_name)):
            path = candidate
        else:
            raise ArmError(f"arm: no file {str(path_or_name)!r} and no arm of that name in arms/")
    text = path.read_text(encoding="utf-8")
    try:
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as error:
        raise ArmError(f"arm: {path.name} does not parse: {str(error).splitlines()[0]}") from None
    return arm_from_data(data)


def library_arms() -> list[str]:
    """Names of the arm files shipped in ``arms/``."""
    return sorted(path.stem for path in ARMS_DIR.glob("*.yaml"))
