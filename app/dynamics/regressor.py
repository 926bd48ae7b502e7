"""The dynamics linear in the inertial parameters: F = Y(q, q̇, q̈) π, numeric and symbolic.

Every F_i of Eq. 1 is linear in the entries of the pseudo-inertia matrices J_p (paper, after
Eq. 4: Eqs. 2–4 are traces of U J_p Uᵀ products), and the drive's terms (``actuators.py``) are
linear in J_a,i, b_i, f_i. So F = Y π with π the *standard parameters*, per link p the ten
entries of J_p

    Jxx_p, Jxy_p, Jxz_p, Jyy_p, Jyz_p, Jzz_p  (second moments about frame p's origin,
                                              ∫x² dm, ∫xy dm, …: the inertia about the origin
                                              is I_o = tr(Σ) 1 − Σ, so Khalil's XX = Jyy + Jzz,
                                              XY = −Jxy, …)
    mx_p, my_p, mz_p                          (first moments m r̄, frame p)
    m_p                                       (mass)

(named as the parameter table names them, ``parameters.py``, docs/notation.md), then per joint
with a drive the drive's parameters Ja_i (= G² J_m, with a rotor), Bv_i and Fc_i (with
friction). A tool is part of the last link's parameters (``mass.effective_links``): its values
add to link n's, its columns are link n's; a base only turns gravity (``frames.gravity_in_base``).

How Y is computed: by Newton–Euler linear in π (Atkeson, An & Hollerbach 1986; Khalil &
Dombre, *Modeling, Identification and Control of Robots*, §12.3), not by differentiating the
symbolic Eq. 1. Link p's wrench about its frame origin is linear in its ten parameters,
(f_p, n_p) = A_p(ω_p, ω̇_p, v̇_p) π_p, with a 6×10 A_p of the link's velocity and acceleration
(forward recursion, the same as ``app/analysis/rnea.py``'s, in every joint form); F_j's
column of a parameter of link p ≥ j is the projection on joint j's axis of that column's wrench
carried back from frame p to joint j (backward recursion). Why: the derivation of Eq. 1 keeps
zero inertial parameters as exact zeros (their columns would be lost, but identification needs
every column whatever the file's values), expands a dense arm's functions only within a budget
(``representation.py``), and costs seconds for 7 joints, while this recursion is O(n²) vector
operations for every form, vectorised over all samples at once (numpy arrays as the scalars: a
few ms for 400 states of a 7-joint arm). The same recursion run on symengine scalars gives the
symbolic regressor (:func:`regressor_expressions`), which generated code prints; the tests check
Y π against Pinocchio's inverse dynamics and the rank of Y against Pinocchio's
``computeJointTorqueRegressor``, Y's columns against the paper's Eq. 1 (∂F/∂π of the
symbolic derivation), and the symbolic Y against the numeric one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import symengine as se

from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.frames import arm_geometry, factor_entries, gravity_in_base, product
from app.dynamics.mass import effective_links
from app.dynamics.parameters import arm_parameters, joint_variable, pseudo_inertia_entries

LINK_PARAMETERS: tuple[str, ...] = ("Jxx", "Jxy", "Jxz", "Jyy", "Jyz", "Jzz", "mx", "my",
                                    "mz", "m")
"""The ten standard parameters of a link, in the order of its columns (Khalil's order XX, XY,
XZ, YY, YZ, ZZ, MX, MY, MZ, M with the paper's pseudo-inertia entries for the inertia)."""
DRIVE_PARAMETERS: tuple[str, ...] = ("Ja", "Bv", "Fc")
"""A joint's drive parameters: actuator inertia G² J_m, viscous and Coulomb friction."""
Drives = Literal["arm", "all", "none"]
DRIVES: tuple[str, ...] = ("arm", "all", "none")
_EXACT = 1e-15  # fixed rotations' entries within this of 0 or ±1 are exact (as rnea.py's)


class RegressorError(FieldError):
    """Bad regressor input at its field (``("drives",)``, ``("samples", "q")``)."""


@dataclass(frozen=True)
class StandardParameter:
    """One column of Y: its name (``Jxx2``, ``Ja3``), joint (1-based), kind (an entry of
    :data:`LINK_PARAMETERS` or :data:`DRIVE_PARAMETERS`) and the arm's value of it."""

    name: str
    joint: int
    kind: str
    value: float


def _drive_kinds(arm: Arm, index: int, drives: str) -> list[str]:
    """The drive parameters joint ``index`` (0-based) has columns for: ``arm`` those of its
    rotor (Ja) and friction (Bv, Fc), ``all`` all three, ``none`` none."""
    if drives == "all":
        return list(DRIVE_PARAMETERS)
    if drives == "none":
        return []
    joint = arm.joints[index]
    return (["Ja"] if joint.rotor is not None else []) + (
        ["Bv", "Fc"] if joint.friction is not None else [])


def check_drives(drives: str) -> str:
    """``drives`` if it is one of :data:`DRIVES`, else RegressorError at ``drives``."""
    if drives not in DRIVES:
        raise RegressorError(("drives",), f"{drives!r} is not one of {', '.join(DRIVES)}")
    return drives


def standard_parameters(arm: Arm, drives: Drives = "arm") -> list[StandardParameter]:
    """The columns of Y in order: per joint i its link's ten parameters, then its drive's
    (:func:`_drive_kinds`), with the arm's values (the tool lumped into link n)."""
    check_drives(drives)
    out = []
    for index, link in enumerate(effective_links(arm)):
        i = index + 1
        entries = pseudo_inertia_entries(link)
        out += [StandardParameter(f"{kind}{i}", i, kind, float(entries[kind]))
                for kind in LINK_PARAMETERS]
        drive = {"Ja": link.rotor.reflected if link.rotor else 0.0,
                 "Bv": link.friction.viscous if link.friction else 0.0,
                 "Fc": link.friction.coulomb if link.friction else 0.0}
        out += [StandardParameter(f"{kind}{i}", i, kind, float(drive[kind]))
                for kind in _drive_kinds(arm, index, drives)]
    return out


INERTIA_PARAMETERS: tuple[str, ...] = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ",
                                       "M")
"""Khalil's ten standard parameters of a link: the inertia tensor about the frame origin
(XX = ∫(y² + z²) dm, XY = −∫xy dm, …), the first moments and the mass — the same ten as
:data:`LINK_PARAMETERS` in another basis (XX = Jyy + Jzz, XY = −Jxy, MX = mx, …)."""
_FROM_INERTIA = {"Jxx": {"XX": -0.5, "YY": 0.5, "ZZ": 0.5}, "Jyy": {"XX": 0.5, "YY": -0.5,
                                                                    "ZZ": 0.5},
                 "Jzz": {"XX": 0.5, "YY": 0.5, "ZZ": -0.5}, "Jxy": {"XY": -1.0},
                 "Jxz": {"XZ": -1.0}, "Jyz": {"YZ": -1.0}, "mx": {"MX": 1.0},
                 "my": {"MY": 1.0}, "mz": {"MZ": 1.0}, "m": {"M": 1.0}}


def inertia_basis(arm: Arm, drives: Drives = "arm"
                  ) -> tuple[list[StandardParameter], np.ndarray]:
    """Khalil's standard parameters (:data:`INERTIA_PARAMETERS` per link, the drive's as they
    are) and the matrix T with π = T π_Khalil, so that Y_Khalil = Y T."""
    ours = standard_parameters(arm, drives)
    where = {p.name: k for k, p in enumerate(ours)}
    theirs: list[StandardParameter] = []
    T = np.zeros((len(ours), len(ours)))
    for k, p in enumerate(ours):
        if p.kind not in LINK_PARAMETERS:
            theirs.append(p)
            T[k, k] = 1.0
            continue
        kind = INERTIA_PARAMETERS[LINK_PARAMETERS.index(p.kind)]
        J = {q.kind: q.value for q in ours if q.joint == p.joint and q.kind in LINK_PARAMETERS}
        value = {"XX": J["Jyy"] + J["Jzz"], "YY": J["Jxx"] + J["Jzz"], "ZZ": J["Jxx"] + J["Jyy"],
                 "XY": -J["Jxy"], "XZ": -J["Jxz"], "YZ": -J["Jyz"], "MX": J["mx"],
                 "MY": J["my"], "MZ": J["mz"], "M": J["m"]}[kind]
        theirs.append(StandardParameter(f"{kind}{p.joint}", p.joint, kind, float(value)))
    for k, p in enumerate(ours):
        if p.kind in LINK_PARAMETERS:
            for kind, weight in _FROM_INERTIA[p.kind].items():
                T[k, where[f"{LINK_PARAMETERS[INERTIA_PARAMETERS.index(kind)]}{p.joint}"]] = weight
    return theirs, T


def parameter_values(arm: Arm, drives: Drives = "arm") -> np.ndarray:
    """π: the arm's standard parameters, in the order of Y's columns."""
    return np.array([p.value for p in standard_parameters(arm, drives)])


# ----------------------------------------------------------- scalars: arrays or expressions


def _zero(x: Any) -> bool:
    return (isinstance(x, (int, float)) and x == 0) or (isinstance(x, se.Basic) and x == 0)


def _one(x: Any) -> bool:
    return (isinstance(x, (int, float)) and x == 1) or (isinstance(x, se.Basic) and x == 1)


def _mul(a: Any, b: Any) -> Any:
    """a b, free when either is an exact 0 or 1 (constants are Python or symengine numbers,
    variables numpy arrays or symengine expressions)."""
    if _zero(a) or _zero(b):
        return 0
    if _one(a):
        return b
    if _one(b):
        return a
    return a * b


def _sum(*terms: Any) -> Any:
    kept = [t for t in terms if not _zero(t)]
    if not kept:
        return 0
    if any(isinstance(t, se.Basic) for t in kept):
        return se.Add(*kept)
    total = kept[0]
    for term in kept[1:]:
        total = total + term
    return total


def _neg(a: Any) -> Any:
    return 0 if _zero(a) else -a


def _cross(a: list, b: list) -> list:
    return [_sum(_mul(a[1], b[2]), _neg(_mul(a[2], b[1]))),
            _sum(_mul(a[2], b[0]), _neg(_mul(a[0], b[2]))),
            _sum(_mul(a[0], b[1]), _neg(_mul(a[1], b[0])))]


def _add(*vectors: list) -> list:
    return [_sum(*components) for components in zip(*vectors)]


def _scale(c: Any, v: list) -> list:
    return [_mul(c, x) for x in v]


def _dot(a: list, b: list) -> Any:
    return _sum(*[_mul(x, y) for x, y in zip(a, b)])


def _times(matrix: list, v: list) -> list:
    return [_sum(*[_mul(matrix[r][k], v[k]) for k in range(3)]) for r in range(3)]


def _transposed(matrix: list) -> list:
    return [[matrix[c][r] for c in range(3)] for r in range(3)]


# ----------------------------------------------------------------------- the joints


@dataclass(frozen=True)
class _Joint:
    """Joint i's constants in link frame i (rnea.py's names): A_i = B · M(q) · P with the
    fixed rotation R_B and translation t_B of B, R_P of P; the axis u = R_Pᵀ e_z and the arm
    r₀ = R_Pᵀ t_P from the joint's point to o_i (plus u d_i for a prismatic joint)."""

    type: str
    rotation_before: list
    joint_point: list
    rotation_after: list
    axis: list
    arm: list
    offset: float


def _snap(value: float) -> float:
    nearest = float(round(value))
    return nearest if abs(value - nearest) <= _EXACT else float(value)


def _numeric_joints(arm: Arm, number: Callable[[float], Any]) -> list[_Joint]:
    joints = []
    for geometry in arm_geometry(arm):
        before, after = product(geometry.before), product(geometry.after)
        rotation_after = after[:3, :3]
        axis = rotation_after.T @ np.array([0.0, 0.0, 1.0])
        arm_vector = rotation_after.T @ after[:3, 3]
        joints.append(_Joint(
            geometry.type, [[number(_snap(x)) for x in row] for row in before[:3, :3]],
            [number(float(x)) for x in before[:3, 3]],
            [[number(_snap(x)) for x in row] for row in rotation_after],
            [number(_snap(x)) for x in axis], [number(float(x)) for x in arm_vector],
            geometry.offset))
    return joints


def _factor_matrix(factors: list) -> se.DenseMatrix:
    """Π of the parameter table's symbolic factors (kind, cos, sin) / (kind, length, 0)."""
    out = se.eye(4)
    for kind, first, second in factors:
        rows = (factor_entries(kind, first, second) if kind[0] == "R"
                else factor_entries(kind, 1, 0, first))
        out = out * se.DenseMatrix([list(row) for row in rows])
    return out.expand()


def _symbolic_joints(arm: Arm) -> tuple[list[_Joint], list[se.Basic]]:
    """The joints with the parameter table's symbols (symbolic mode), and ḡ's symbols."""
    params = arm_parameters(arm, "symbolic")
    joints = []
    for k, geometry in enumerate(arm_geometry(arm)):
        before, after = _factor_matrix(params.before[k]), _factor_matrix(params.after[k])
        rotation_after = [[after[r, c] for c in range(3)] for r in range(3)]
        transposed = _transposed(rotation_after)
        axis = [se.expand(x) for x in _times(transposed, [0, 0, 1])]
        arm_vector = [se.expand(x) for x in _times(transposed, [after[r, 3] for r in range(3)])]
        joints.append(_Joint(geometry.type, [[before[r, c] for c in range(3)] for r in range(3)],
                             [before[r, 3] for r in range(3)], rotation_after, axis, arm_vector,
                             geometry.offset))
    return joints, list(params.gravity)


# ------------------------------------------------------------------- the recursion


def _basic(value: Any) -> se.Basic:
    """``value`` (a symengine expression, or a number the recursion computed) as a symengine
    expression. Written out rather than ``sympify``: nothing here ever parses text."""
    if isinstance(value, se.Basic):
        return value
    if isinstance(value, int | np.integer):
        return se.Integer(int(value))
    if isinstance(value, float | np.floating):
        return se.RealDouble(float(value))
    raise TypeError(f"not a number or an expression: {type(value).__name__}")


class _Names:
    """Where intermediate values go: kept as they are (numbers, arrays) or, for expressions,
    named as assignments of a straight-line program so expressions stay small."""

    def __init__(self, symbolic: bool) -> None:
        self.symbolic = symbolic
        self.assignments: list[tuple[se.Symbol, se.Basic]] = []

    def vector(self, prefix: str, v: list) -> list:
        if not self.symbolic:
            return v
        out = []
        for axis, value in zip("xyz", v):
            value = _basic(value)
            if value.is_Number or value.is_Symbol or (
                    value.is_Mul and len(value.args) == 2 and value.args[0].is_Number
                    and abs(float(value.args[0])) == 1 and value.args[1].is_Symbol):
                out.append(value)
                continue
            symbol = se.Symbol(f"{prefix}{axis}")
            self.assignments.append((symbol, value))
            out.append(symbol)
        return out


def _to_link(joint: _Joint, cos: Any, sin: Any, v: list) -> list:
    """R_iᵀ v = R_Pᵀ Rz(θ)ᵀ R_Bᵀ v."""
    w = _times(_transposed(joint.rotation_before), v)
    w = [_sum(_mul(cos, w[0]), _mul(sin, w[1])), _sum(_neg(_mul(sin, w[0])), _mul(cos, w[1])),
         w[2]]
    return _times(_transposed(joint.rotation_after), w)


def _to_parent(joint: _Joint, cos: Any, sin: Any, v: list) -> list:
    """R_i v = R_B Rz(θ) R_P v."""
    w = _times(joint.rotation_after, v)
    w = [_sum(_mul(cos, w[0]), _neg(_mul(sin, w[1]))), _sum(_mul(sin, w[0]), _mul(cos, w[1])),
         w[2]]
    return _times(joint.rotation_before, w)


def wrench_columns(omega: list, omega_dot: list, accel: list) -> list[tuple[list, list]]:
    """A_p: the wrench (force, moment about the frame origin) of a link per unit of each of its
    ten parameters (:data:`LINK_PARAMETERS`), in its frame, from its angular velocity ω,
    angular acceleration ω̇ and the acceleration v̇ of its origin (gravity included):

        f = m v̇ + ω̇ × MS + ω × (ω × MS),   n = I_o ω̇ + ω × (I_o ω) + MS × v̇,

    I_o = tr(Σ) 1 − Σ with Σ the second moments (Jxx…Jyz) and MS = (mx, my, mz)."""
    zero = [0, 0, 0]

    def tensor_column(u: tuple[int, int], w: list) -> list:
        # (I ω) per unit of tensor entry I_ab (I_ab = I_ba): e_a w_b + e_b w_a (once if a = b)
        a, b = u
        out = [0, 0, 0]
        out[a] = w[b]
        if a != b:
            out[b] = w[a]
        return out

    tensor = {}
    for key in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
        tensor[key] = _add(tensor_column(key, omega_dot),
                           _cross(omega, tensor_column(key, omega)))
    xx, xy, xz, yy, yz, zz = (tensor[k] for k in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))
    columns = [(zero, _add(yy, zz)), (zero, _scale(-1, xy)), (zero, _scale(-1, xz)),
               (zero, _add(xx, zz)), (zero, _scale(-1, yz)), (zero, _add(xx, yy))]
    for k in range(3):
        unit = [1 if r == k else 0 for r in range(3)]
        force = _add(_cross(omega_dot, unit), _cross(omega, _cross(omega, unit)))
        columns.append((force, _cross(unit, accel)))
    columns.append((list(accel), zero))
    return columns


@dataclass(frozen=True)
class _Variables:
    """Joint i's variables: cos, sin of θ_i (R; 1, 0 for P), d_i (P), q̇_i, q̈_i, sign(q̇_i)."""

    cos: Any
    sin: Any
    length: Any
    qd: Any
    qdd: Any
    sgn: Any


def _recursion(arm: Arm, joints: list[_Joint], variables: list[_Variables], gravity: list,
               names: _Names, drives: str, stack: Callable[[list], Any] | None
               ) -> dict[tuple[int, int], Any]:
    """Y's nonzero entries {(row, column): value}: the forward recursion of velocities and
    accelerations, every link's :func:`wrench_columns`, carried back joint by joint.

    ``stack`` (numeric) stacks a link's ten columns into one vector of (10, N) arrays, so every
    backward step is one vectorised operation per link; without it each column is carried on
    its own (symbolic)."""
    n = arm.n
    omega, omega_dot = [0, 0, 0], [0, 0, 0]
    accel = [_neg(g) for g in gravity]
    link_columns: list[list[tuple[list, list]]] = []
    for k, (joint, var) in enumerate(zip(joints, variables)):
        i = k + 1
        t = joint.joint_point
        if not all(_zero(x) for x in t):
            accel = names.vector(f"aj{i}", _add(accel, _cross(omega_dot, t), _cross(
                omega, names.vector(f"wt{i}", _cross(omega, t)))))
        u = joint.axis
        rotated_omega = names.vector(f"wr{i}", _to_link(joint, var.cos, var.sin, omega))
        rotated_omega_dot = names.vector(f"wdr{i}", _to_link(joint, var.cos, var.sin,
                                                             omega_dot))
        rotated_accel = names.vector(f"ar{i}", _to_link(joint, var.cos, var.sin, accel))
        r = joint.arm
        if joint.type == "R":
            omega = names.vector(f"w{i}", _add(rotated_omega, _scale(var.qd, u)))
            omega_dot = names.vector(f"wd{i}", _add(
                rotated_omega_dot, _scale(var.qdd, u), _scale(var.qd, _cross(rotated_omega, u))))
            extra = [0, 0, 0]
        else:
            omega, omega_dot = rotated_omega, rotated_omega_dot
            r = _add(r, _scale(var.length, u))
            extra = _add(_scale(_mul(2, var.qd), _cross(omega, u)), _scale(var.qdd, u))
        accel = names.vector(f"a{i}", _add(rotated_accel, _cross(omega_dot, r), _cross(
            omega, names.vector(f"wp{i}", _cross(omega, r))), extra))
        link_columns.append(wrench_columns(omega, omega_dot, accel))
    # column indices: per joint its link's ten, then its drive's
    offsets, drive_columns, column = [], [], 0
    for k in range(n):
        offsets.append(column)
        column += len(LINK_PARAMETERS)
        kinds = _drive_kinds(arm, k, drives)
        drive_columns.append({kind: column + m for m, kind in enumerate(kinds)})
        column += len(kinds)
    entries: dict[tuple[int, int], Any] = {}
    # carried: (first column, columns, (force, moment about o_i) in frame i)
    carried: list[tuple[list[int], list, list]] = []
    for k in range(n - 1, -1, -1):
        i, joint, var = k + 1, joints[k], variables[k]
        r = joint.arm if joint.type == "R" else _add(joint.arm, _scale(var.length, joint.axis))
        own = link_columns[k]
        cols = list(range(offsets[k], offsets[k] + len(LINK_PARAMETERS)))
        if stack is not None:
            carried.append((cols, stack([f for f, _ in own]), stack([m for _, m in own])))
        else:
            carried += [([c], f, m) for c, (f, m) in zip(cols, own)]
        moved = []
        for columns_of, force, moment in carried:
            about_joint = _add(moment, _cross(r, force))  # about the joint's point o_J,i
            value = _dot(joint.axis, about_joint if joint.type == "R" else force)
            if stack is not None:
                entries[(k, tuple(columns_of))] = value
            elif not _zero(value):
                entries[(k, columns_of[0])] = value
            if k > 0:
                tag = f"{i}_{columns_of[0]}"
                parent_force = names.vector(f"fc{tag}", _to_parent(joint, var.cos, var.sin,
                                                                    force))
                parent_moment = _add(_to_parent(joint, var.cos, var.sin, about_joint),
                                     _cross(joint.joint_point, parent_force))
                moved.append((columns_of, parent_force,
                              names.vector(f"nc{tag}", parent_moment)))
        carried = moved
        for kind, rate in (("Ja", var.qdd), ("Bv", var.qd), ("Fc", var.sgn)):
            if kind in drive_columns[k]:
                entries[(k, drive_columns[k][kind])] = rate
    return entries


def regressor(arm: Arm, q: Any, qd: Any, qdd: Any, drives: Drives = "arm") -> np.ndarray:
    """Y(q, q̇, q̈) at N states, (N, n, P): F = Y π with π = :func:`parameter_values`
    (columns :func:`standard_parameters`); sign(0) = 0 in the Coulomb columns."""
    check_drives(drives)
    q, qd, qdd = (_samples(arm, value, name) for value, name in ((q, "q"), (qd, "qd"),
                                                                 (qdd, "qdd")))
    if not q.shape == qd.shape == qdd.shape:
        raise RegressorError(("samples",), f"q, qd and qdd have different shapes {q.shape}, "
                             f"{qd.shape}, {qdd.shape}")
    count = q.shape[0]
    joints = _numeric_joints(arm, float)
    variables = []
    for k, joint in enumerate(joints):
        value = q[:, k] + joint.offset
        if joint.type == "R":
            variables.append(_Variables(np.cos(value), np.sin(value), 0, qd[:, k], qdd[:, k],
                                        np.sign(qd[:, k])))
        else:
            variables.append(_Variables(1, 0, value, qd[:, k], qdd[:, k], np.sign(qd[:, k])))

    def stack(vectors: list) -> list:
        return [np.stack([np.broadcast_to(np.asarray(v[a], float), (count,)) for v in vectors])
                for a in range(3)]

    gravity = [float(g) for g in gravity_in_base(arm)]
    entries = _recursion(arm, joints, variables, gravity, _Names(False), drives, stack)
    width = len(standard_parameters(arm, drives))
    out = np.zeros((count, arm.n, width))
    for (row, columns), value in entries.items():
        value = np.asarray(value, float)
        if isinstance(columns, tuple):
            out[:, row, list(columns)] = np.broadcast_to(value, (len(columns), count)).T
        else:
            out[:, row, columns] = np.broadcast_to(value, (count,))
    return out


def _samples(arm: Arm, value: Any, name: str) -> np.ndarray:
    """(N, n) floats from a list of states (or one state), or RegressorError at the field."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise RegressorError(("samples", name), "expected numbers, one row per state") from None
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != arm.n:
        raise RegressorError(("samples", name), f"expected rows of {arm.n} values (one per "
                             f"joint), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise RegressorError(("samples", name), "must be finite")
    return array


def regressor_expressions(arm: Arm, mode: Literal["numeric", "symbolic"] = "numeric",
                          drives: Drives = "arm"
                          ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[list[se.Basic]]]:
    """The symbolic Y: (assignments, rows) of a straight-line program whose outputs are Y's
    n × P entries, in the joint variables S_i, C_i (revolute), d_i (prismatic) and the rates
    qd_i, qdd_i, sgn_i (= sign(q̇_i)), with the arm's geometric numbers (``numeric``) or the
    parameter table's symbols (``symbolic``: a_i, d_i, ca_i, …, gx, gy, gz). Only the
    assignments the rows use are kept."""
    check_drives(drives)
    if mode == "numeric":
        joints = _numeric_joints(arm, _se_number)
        gravity: list = [_se_number(float(g)) for g in gravity_in_base(arm)]
    elif mode == "symbolic":
        joints, gravity = _symbolic_joints(arm)
    else:
        raise RegressorError(("mode",), f"{mode!r} is not numeric or symbolic")
    variables = []
    for k, (joint, link) in enumerate(zip(joints, effective_links(arm))):
        i = k + 1
        var = joint_variable(i, link, joint.offset)
        rates = se.Symbol(f"qd{i}"), se.Symbol(f"qdd{i}"), se.Symbol(f"sgn{i}")
        if joint.type == "R":
            variables.append(_Variables(var.cos, var.sin, 0, *rates))
        else:
            variables.append(_Variables(1, 0, var.length, *rates))
    names = _Names(True)
    entries = _recursion(arm, joints, variables, gravity, names, drives, None)
    width = len(standard_parameters(arm, drives))
    rows = [[se.Integer(0)] * width for _ in range(arm.n)]
    for (row, column), value in entries.items():
        rows[row][column] = _basic(value)
    return live_assignments(names.assignments, [x for row in rows for x in row]), rows


def _se_number(value: float) -> se.Basic:
    if value in (0.0, 1.0, -1.0):
        return se.Integer(int(value))
    return se.RealDouble(value)


def live_assignments(assignments: list[tuple[se.Symbol, se.Basic]], outputs: list[se.Basic]
                     ) -> list[tuple[se.Symbol, se.Basic]]:
    """Only the assignments the ``outputs`` need, in their order."""
    needed: set = set()
    for out in outputs:
        needed |= out.free_symbols
    kept = []
    for symbol, value in reversed(assignments):
        if symbol in needed:
            kept.append((symbol, value))
            needed |= value.free_symbols
    return kept[::-1]
