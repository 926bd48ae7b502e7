"""Joint locking: an arm with some joints held fixed, as an arm with fewer joints (§4).

The paper's figure for the Stanford arm is for "the first three joints ... assuming only that
the wrist joints are fixed". :func:`lock_joints` makes that model exactly: each locked joint is
held at a given value, and the links it no longer moves are lumped into the last moving link
before them (total mass; centre of mass; inertia tensor about the new centre of mass by the
parallel-axis theorem, all in that moving link's DH frame). The result is an ordinary
:class:`~app.dynamics.arm.Arm` whose D_ij, D_ijk, D_i (Eqs. 2–4) equal the original arm's rows
and columns of the moving joints when the locked joints have zero velocity and acceleration.

Geometry. The new arm needs a standard DH row for every moving joint (whatever the original's
convention or joint form: modified DH and origin + axis joints are re-expressed as standard
rows, their frames chosen by the DH rules; a tool is lumped into the link that carries it).
Where the locked
transform between two moving joints keeps the next joint's axis on the z axis of the moving
link's frame (e.g. locked wrist joints at the end, or a locked joint whose axis is the next
joint's axis) the rows are the original ones (θ and d absorb a rotation about and a shift along
z). Otherwise the moving link's frame is re-chosen by the DH rules (x along the common normal to
the next moving axis) and its row and inertia are expressed in that frame: still exact.

Locked joints before the first moving joint hold their links fixed to the base; those links
load no moving joint and are dropped. A DH row has no base transform, so:

- if the fixed transform to the first moving joint is a rotation about and a shift along the
  base z axis, it is folded into that joint's DH row (θ, d): exact, nothing else changes;
- otherwise the base frame becomes the frame of the first moving joint's axis and gravity is
  re-expressed in it (``rebase=True``, the default); an arm with a ``base`` placement gets
  the moved placement instead, gravity staying in world axes. The dynamics are exactly the
  same; what
  changes is where the base frame sits, which ``source`` records. With ``rebase=False`` this
  case raises :class:`LockError` instead.
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Any

import numpy as np
from pydantic import ValidationError

from app.dynamics.arm import Arm, ArmError, Joint, finite_number, parse_angle, symmetry_holds
from app.dynamics.errors import FieldError
from app.dynamics.frames import (
    arm_geometry,
    axis_frame,
    joint_matrices,
    placement_matrix,
    rpy_angles,
)
from app.dynamics.kinematics import dh_matrices
from app.dynamics.mass import lumped_mass_properties

EXACT = 1e-12
"""Tolerance (relative to a unit length or angle) under which a value is an exact 0 or 90°."""
LINE = 1e-9
"""Tolerance for two joint axes being the same line."""


class LockError(FieldError):
    """A bad lock request at ``("lock", "5")`` (the joint number as the mapping's key):
    ``lock.5: ...``."""


# ---------------------------------------------------------------- transforms


def _cos_sin(angle: float) -> tuple[float, float]:
    """cos and sin, exactly 0 or ±1 at multiples of 90 degrees (no 6e-17 residues)."""
    quarter = angle / (math.pi / 2)
    if abs(quarter - round(quarter)) <= EXACT:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][round(quarter) % 4]
    return math.cos(angle), math.sin(angle)


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """A = Rz(theta) Tz(d) Tx(a) Rx(alpha), 4x4."""
    ct, st = _cos_sin(theta)
    ca, sa = _cos_sin(alpha)
    return dh_matrices(ct, st, d, a, ca, sa)


def joint_matrix(joint: Joint, q: float) -> np.ndarray:
    """A_i(q) of one standard DH row: q added to theta (R) or to d (P)."""
    if joint.type == "R":
        return dh_matrix(joint.theta + q, joint.d, joint.a, joint.alpha)
    return dh_matrix(joint.theta, joint.d + q, joint.a, joint.alpha)


def is_standard_dh(arm: Arm) -> bool:
    """Whether every joint is a standard DH row (the rows can then be kept as they are)."""
    return arm.convention == "standard" and all(joint.form == "dh" for joint in arm.joints)


def _snap_angle(angle: float) -> float:
    angle = math.atan2(math.sin(angle), math.cos(angle))  # (-π, π]
    quarter = angle / (math.pi / 2)
    if abs(quarter - round(quarter)) <= EXACT:
        return round(quarter) * (math.pi / 2) if round(quarter) != -2 else math.pi
    return angle


def _snap_length(value: float) -> float:
    return 0.0 if abs(value) <= EXACT else float(value)


def dh_parameters(X: np.ndarray) -> tuple[float, float, float, float]:
    """(theta, d, a, alpha) of a transform of the form Rz Tz Tx Rx; ValueError otherwise."""
    theta = _snap_angle(math.atan2(X[1, 0], X[0, 0]))
    alpha = _snap_angle(math.atan2(X[2, 1], X[2, 2]))
    ct, st = _cos_sin(theta)
    d = _snap_length(X[2, 3])
    a = _snap_length(X[0, 3] * ct + X[1, 3] * st)
    if not np.allclose(dh_matrix(theta, d, a, alpha), X, atol=1e-9):
        raise ValueError("not a Denavit–Hartenberg transform")
    return theta, d, a, alpha


def _same_line(F: np.ndarray, G: np.ndarray) -> bool:
    """Whether the z axes of frames F and G are the same directed line."""
    if F[:3, 2] @ G[:3, 2] < 1 - EXACT:
        return False
    offset = G[:3, 3] - F[:3, 3]
    along = offset @ F[:3, 2]
    return bool(np.linalg.norm(offset - along * F[:3, 2]) <= LINE * max(1.0, abs(along)))


def frame_to_axis(W: np.ndarray, axis: np.ndarray) -> tuple[tuple[float, float, float, float],
                                                             np.ndarray]:
    """The DH row (theta, d, a, alpha) from frame W to a frame whose z axis is the z axis of
    frame ``axis`` (both 4x4, base coordinates), and that frame: x along the common normal.

    For parallel axes the common normal through W's origin is taken (d = 0)."""
    local = np.linalg.solve(W, axis)
    p, u = local[:3, 3], local[:3, 2]
    cross = np.array([-u[1], u[0], 0.0])  # z × u
    sin_alpha = np.linalg.norm(cross)
    if sin_alpha > LINE:
        n = cross / sin_alpha
        t = (p @ u - p[2] * u[2]) / (u[2] ** 2 - 1)  # closest point p + t u on the axis
        d = p[2] + t * u[2]
        a = (p + t * u - np.array([0.0, 0.0, d])) @ n
        alpha = math.atan2(sin_alpha, u[2])
    else:
        radial = np.array([p[0], p[1], 0.0])
        a = float(np.linalg.norm(radial))
        n = radial / a if a > LINE else np.array([1.0, 0.0, 0.0])
        a = a if a > LINE else 0.0
        d = 0.0
        alpha = 0.0 if u[2] > 0 else math.pi
    row = (_snap_angle(math.atan2(n[1], n[0])), _snap_length(d), _snap_length(a),
           _snap_angle(alpha))
    return row, W @ dh_matrix(*row)


# ---------------------------------------------------------------- mass properties


def _chop(values: np.ndarray, scale: float) -> list[float]:
    return [0.0 if abs(v) <= EXACT * scale else float(v) for v in np.ravel(values)]


# ---------------------------------------------------------------- locking


def _joint_numbers(numbers: list[int]) -> str:
    """[4, 5, 6] → "4-6"; [1, 3] → "1, 3"."""
    runs: list[list[int]] = []
    for number in sorted(numbers):
        if runs and number == runs[-1][-1] + 1:
            runs[-1].append(number)
        else:
            runs.append([number])
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 2 else ", ".join(map(str, r)) for r in runs)


_JOINT_KEY = re.compile(r"[1-9][0-9]?", re.ASCII)
"""A joint number as text: ASCII digits, no sign, space or leading zero (" 1", "01" and "１"
name no joint; ``int()`` would take them all)."""


def parse_lock(arm: Arm, locked: Any) -> dict[int, float]:
    """Validate a lock request {joint number (from 1): value}; values are radians or text such
    as "90deg" (revolute) or metres (prismatic), within the joint's limits."""
    if not isinstance(locked, dict):
        raise LockError(("lock",), "expected a mapping {joint number: value}, e.g. {\"4\": 0}")
    out: dict[int, float] = {}
    for key, value in locked.items():
        if isinstance(key, bool) or not (isinstance(key, numbers.Integral) or
                                         (isinstance(key, str) and _JOINT_KEY.fullmatch(key))):
            raise LockError(("lock", str(key)), f"joint numbers are integers 1..{arm.n}")
        number = int(key)
        if not 1 <= number <= arm.n:
            raise LockError(("lock", str(key)),
                            f"no joint {number}; the arm has joints 1..{arm.n}")
        if number in out:
            raise LockError(("lock", str(key)), f"joint {number} given twice")
        joint = arm.joints[number - 1]
        try:
            if joint.type == "P" and isinstance(value, str) and re.search(r"[a-z]\s*$", value):
                raise ValueError("metres (a plain number) for a prismatic joint")
            if isinstance(value, bool) or not isinstance(value, (numbers.Real, str)):
                raise ValueError("expected a number" + (" or e.g. '90deg'"
                                                        if joint.type == "R" else ""))
            number_value = parse_angle(value if isinstance(value, str) else finite_number(value))
        except ValueError as error:
            raise LockError(("lock", str(key)), str(error)) from None
        if joint.limits and not joint.limits[0] - 1e-9 <= number_value <= joint.limits[1] + 1e-9:
            unit = "m" if joint.type == "P" else "rad"
            raise LockError(("lock", str(key)), f"{number_value:g} {unit} is outside joint "
                            f"{number}'s limits [{joint.limits[0]:g}, {joint.limits[1]:g}] {unit}")
        out[number] = number_value
    return out


def parse_lock_text(text: str) -> dict[str, str]:
    """"4=0,5=0,6=90deg" (the CLI's --lock) → {"4": "0", ...} for :func:`lock_joints`.

    Values stay text here; :func:`parse_lock` reads them (numbers or angle text), so a value
    is never evaluated."""
    out: dict[str, str] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        match = re.fullmatch(r"([0-9]+)\s*=\s*(\S+)", item, re.ASCII)
        if not match:
            raise LockError(("lock",), f"{item!r} is not JOINT=VALUE (e.g. 4=0 or 5=90deg)")
        out[match.group(1)] = match.group(2)
    if not out:
        raise LockError(("lock",), "give JOINT=VALUE pairs, e.g. 4=0,5=0,6=0")
    return out


def lock_joints(arm: Arm, locked: dict[int, float] | dict[str, Any], *,
                rebase: bool = True) -> Arm:
    """The arm with the given joints (numbered from 1) held at the given values (rad or m).

    Each locked joint's link, with any following locked links, is lumped into the last moving
    link before it; links before the first moving joint are fixed to the base and dropped.
    E.g. the Stanford arm with joints 4–6 locked at 0 is a 3-joint R R P arm. See the module
    docstring for how the base is handled (``rebase``). LockError names the bad field.
    """
    values = parse_lock(arm, locked)
    if not values:
        return arm
    moving = [i for i in range(1, arm.n + 1) if i not in values]
    if not moving:
        raise LockError(("lock",), "every joint is locked; leave at least one joint moving")

    # frames of the original arm at the reference configuration (moving joints at 0), and
    # the axis frame of each joint (z along its axis; frame i-1 in standard DH)
    frames, axes = [np.eye(4)], [np.eye(4)]
    for index, geometry in enumerate(arm_geometry(arm), start=1):
        axes.append(frames[-1] @ axis_frame(geometry))
        frames.append(frames[-1] @ joint_matrices(geometry, values.get(index, 0.0)))
    standard = is_standard_dh(arm)

    notes: list[str] = []
    base, gravity, placement = _base_frame(arm, axes, moving[0], rebase, notes)
    joints = []
    previous = base
    for position, number in enumerate(moving):
        following = moving[position + 1] if position + 1 < len(moving) else arm.n + 1
        frame = frames[number]
        if following <= arm.n and (not standard or not _same_line(frame, axes[following])):
            # locked joints (or another convention) turn the next moving axis off this link's
            # z: re-choose the frame by the DH rules
            _, frame = frame_to_axis(previous, axes[following])
        elif following > arm.n and not standard:
            frame = previous  # the last link in its joint's axis frame: the row (0, 0, 0, 0)
        joints.append(_moving_link(arm, number, following, previous, frame, frames, standard))
        previous = frame

    name, source = _describe(arm, values, moving, notes)
    data = {
        "name": name,
        "source": source,
        "gravity": _chop(gravity, float(np.linalg.norm(gravity)) or 1.0),
        **({"base": placement} if placement else {}),
        "joints": joints,
        "poses": {key: [pose[i - 1] for i in moving] for key, pose in arm.poses.items()},
    }
    try:
        return Arm.model_validate(data)
    except ValidationError as error:  # a lumped link the validators reject: a bug, not input
        raise RuntimeError("lock: the locked arm is invalid "
                           f"({ArmError.from_validation(error, ('arm',))})") from None


def _base_frame(arm: Arm, axes: list[np.ndarray], first: int, rebase: bool,
                notes: list[str]) -> tuple[np.ndarray, np.ndarray, dict[str, Any] | None]:
    """The new base frame (in the original frame 0), gravity in it and the new arm's base
    placement, with locked joints before joint ``first`` (``axes``: the joints' axis frames).

    An arm with a base keeps gravity in world axes and gets the moved base as its placement;
    one without gets gravity re-expressed in the moved frame 0."""
    gravity = np.array(arm.gravity, dtype=float)
    placement = arm.base.model_dump(mode="json") if arm.base else None
    if first > 1:
        fixed = _joint_numbers(list(range(1, first)))
        plural = first > 2
        notes.append(f"link{'s' if plural else ''} {fixed} {'are' if plural else 'is'} fixed "
                     f"to the base and load{'' if plural else 's'} no moving joint: dropped")
    if _same_line(np.eye(4), axes[first]):  # folded into joint `first`'s theta and d
        return np.eye(4), gravity, placement
    if not rebase:
        raise LockError(
            ("lock",), f"joint {first}'s axis is not the base z axis, and a standard DH row "
            "has no base transform to carry the difference; lock with rebase to move the base "
            "frame onto that axis (gravity re-expressed), or leave those joints free")
    base = axes[first]
    notes.append(f"the base frame is moved onto joint {first}'s axis (with the locked "
                 "values); " + ("the base placement carries the move" if arm.base else
                                "gravity is re-expressed in it") + ", so the dynamics are "
                 "unchanged")
    if arm.base is None:
        return base, base[:3, :3].T @ gravity, None
    from_world = placement_matrix(arm.base) @ base
    return base, gravity, {"xyz": _chop(from_world[:3, 3], 1.0),
                           "rpy": _chop(np.array(rpy_angles(from_world[:3, :3])), 1.0)}


def _describe(arm: Arm, values: dict[int, float], moving: list[int],
              notes: list[str]) -> tuple[str, str]:
    """The locked arm's name and source: what was locked and lumped, and the joint map."""
    locked_text = ", ".join(
        f"joint {i} at {v:g} {'m' if arm.joints[i - 1].type == 'P' else 'rad'}"
        for i, v in sorted(values.items()))
    for position, number in enumerate(moving):
        following = moving[position + 1] if position + 1 < len(moving) else arm.n + 1
        if following > number + 1:
            lumped = list(range(number + 1, following))
            notes.append(f"link{'s' if len(lumped) > 1 else ''} {_joint_numbers(lumped)} "
                         f"lumped into link {number}")
    mapping = ", ".join(f"{new} is {old}" for new, old in enumerate(moving, start=1))
    summary = (f"Locked from {arm.name!r}: {locked_text}; " + "; ".join(notes)
               + f". Joint numbers here and in the original: {mapping}.")
    source = (summary + ("\n\nOriginal source: " + arm.source if arm.source else ""))[:10_000]
    name = (f"{arm.name[:150]} (joint{'s' if len(values) > 1 else ''} "
            f"{_joint_numbers(list(values))} locked)")
    return name, source


def _moving_link(arm: Arm, number: int, following: int, previous: np.ndarray,
                 frame: np.ndarray, frames: list[np.ndarray], standard: bool = True
                 ) -> dict[str, Any]:
    """The DH row and lumped link of moving joint ``number`` (links number..following-1, and
    the tool with link n), with the row from frame ``previous`` to ``frame`` (base
    coordinates, reference pose); ``standard``: the arm's rows are standard DH rows."""
    original = arm.joints[number - 1]
    X = np.linalg.solve(previous, frame)
    if standard and np.allclose(X, joint_matrix(original, 0.0), atol=EXACT, rtol=0):
        theta, d, a, alpha = original.theta, original.d, original.a, original.alpha
    else:
        theta, d, a, alpha = dh_parameters(X)
    parts = []
    for link in range(number, following):
        joint = arm.joints[link - 1]
        relative = np.linalg.solve(frame, frames[link])
        R, p = relative[:3, :3], relative[:3, 3]
        parts.append((joint.mass, R @ np.array(joint.com) + p,
                      R @ joint.inertia.matrix() @ R.T))
        if link == arm.n and arm.tool is not None:
            tool = arm.tool
            parts.append((tool.mass, R @ np.array(tool.com) + p, R @ tool.inertia.matrix() @ R.T))
    unchanged = (following == number + 1 and np.array_equal(frame, frames[number])
                 and not (number == arm.n and arm.tool is not None))
    if unchanged:
        mass, com, inertia = original.mass, list(original.com), original.inertia.model_dump()
    else:
        mass, com_array, tensor = lumped_mass_properties(parts)
        com = _chop(com_array, 1.0)
        scale = float(np.abs(np.diag(tensor)).max())
        entries = _chop(tensor, scale)
        inertia = {"xx": entries[0], "yy": entries[4], "zz": entries[8], "xy": entries[1],
                   "xz": entries[2], "yz": entries[5]}
    row = {"type": original.type, "theta": theta, "d": d, "a": a, "alpha": alpha,
           "limits": list(original.limits) if original.limits else None,
           "mass": mass, "com": com, "inertia": inertia}
    if original.torque_limit is not None:  # the moving joint keeps its actuator
        row["torque_limit"] = original.torque_limit
    candidate = Joint.model_validate(row)
    kept = tuple(claim for claim in original.symmetry if symmetry_holds(candidate, claim))
    drive = {name: getattr(original, name).model_dump() for name in ("rotor", "friction")
             if getattr(original, name) is not None}  # the moving joint keeps its drive
    return {**row, "symmetry": list(kept), **drive}
