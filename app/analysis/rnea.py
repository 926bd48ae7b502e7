"""Customised recursive Newton–Euler: the inverse dynamics F_1..F_n as straight-line code.

The paper's closed form (Eq. 1) is one way to compute the joint forces; the other is the
recursive Newton–Euler algorithm (Luh, Walker & Paul 1980), generated symbolically with the
arm's numbers in place and every product with an exact 0 or ±1 dropped — the method behind
SYMORO (Khalil & Kleinfinger 1987; Khalil & Creusot 1997).

Every joint form the arm file accepts is one product A_i(q) = B_i · M(q_i + offset_i) · P_i
(``app/dynamics/frames.py``): fixed factors B_i (translation t_B, rotation R_B), the motion M
(Rz for R, Tz for P) and fixed factors P_i (t_P, R_P). Standard DH has B_i = I; modified DH
P_i = Tz(d) (R) or I (P); URDF-style joints B_i = T(xyz) R(rpy) R₀, P_i = R₀ᵀ. Everything is
written in link frame i, where the joint axis u_i = R_Pᵀ e_z and the arm from the joint's
point o_J,i = o_{i−1} + t_B to o_i, r_i = R_Pᵀ t_P (+ u_i d_i for P), are constants, and
R_iᵀ = R_Pᵀ Rz(q_i)ᵀ R_Bᵀ:

forward, from the base (ω_0 = ω̇_0 = 0, v̇_0 = −ḡ, gravity in frame 0 as a base acceleration):
    a_J = v̇_{i−1} + ω̇_{i−1} × t_B + ω_{i−1} × (ω_{i−1} × t_B)   (the joint point; 0 term in DH)
    ω_i = R_iᵀ ω_{i−1} + u_i q̇_i                                  (revolute)
    ω̇_i = R_iᵀ ω̇_{i−1} + u_i q̈_i + (R_iᵀ ω_{i−1}) × u_i q̇_i
    v̇_i = R_iᵀ a_J + ω̇_i × r_i + ω_i × (ω_i × r_i)   (+ 2 ω_i × u_i ḋ_i + u_i d̈_i, prismatic)
    F_i = m_i v̇_i + ω̇_i × MS_i + ω_i × (ω_i × MS_i)
    N_i = J_i ω̇_i + ω_i × (J_i ω_i) + MS_i × v̇_i                  (about o_i)
backward, from the tip (f_{n+1} = n_{n+1} = 0), with f'_{i+1} = R_{i+1} f_{i+1}:
    f_i = F_i + f'_{i+1}
    n_i = N_i + R_{i+1} n_{i+1} + t_B,i+1 × f'_{i+1} + r_i × f_i    (about o_J,i)
    F_i (the joint force) = u_i · n_i (revolute) or u_i · f_i (prismatic)
then the drive's terms (``app/dynamics/actuators.py``): F_i += J_a,i q̈_i + b_i q̇_i +
f_i sgn_i, sgn_i = sign(q̇_i), with the arm's numbers (none without a rotor or friction).

MS_i = m_i r̄_i is the first moment and J_i the inertia about the frame origin (the inertial
parameters in which the dynamics are linear, as the paper's pseudo-inertias J_i); a tool's are
added to the last link's. ḡ is the gravity in frame 0 (``frames.gravity_in_base``: a base's
rotation re-expresses the world's). Every nonzero, non-trivial component is named, so
expressions stay small; code generation (``codegen.py``) then shares common subexpressions
and counts with the same rules as the closed form (docs/operation-counts.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import symengine as se

from app.dynamics.arm import Arm, Joint, Payload
from app.dynamics.frames import JointGeometry, arm_geometry, gravity_in_base, product
from app.dynamics.parameters import joint_variable
from app.dynamics.regressor import live_assignments

Vector = list[se.Basic]
Matrix = list[list[se.Basic]]
LinkConstants = tuple[float, np.ndarray, np.ndarray, tuple[float, float, float]]
"""A link's m, MS = m r̄ (3), J about the frame origin (3 × 3) and its drive's (J_a, b, f)."""
ZERO = se.Integer(0)
_EXACT = 1e-15
"""Entries of a fixed rotation within this of 0 or ±1 are exact: round-off of a product of
exact factors (Rz(φ) Ry(ψ) Ry(−ψ) …) would otherwise cost multiplications by 1e-17."""


def _number(value: float) -> se.Basic:
    """An exact 0 or ±1 (so products with them vanish or are free), else the float."""
    if value in (0.0, 1.0, -1.0):
        return se.Integer(int(value))
    return se.RealDouble(float(value))


def _unit(value: float) -> se.Basic:
    """An entry of a rotation or a unit axis: exact within :data:`_EXACT` of 0 or ±1."""
    nearest = round(value)
    return _number(float(nearest) if abs(value - nearest) <= _EXACT else value)


def _vector(values, number=_number) -> Vector:
    return [number(float(x)) for x in values]


def _matrix(values: np.ndarray) -> Matrix:
    return [[_unit(float(x)) for x in row] for row in values]


def _entry(value, number=_number) -> se.Basic:
    """A constant as ``number`` makes it, or an expression (a parameter left as an input of
    the generated code, ``regressor_code.py``) as it is."""
    return value if isinstance(value, se.Basic) else number(float(value))


def _cross(a: Vector, b: Vector) -> Vector:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(*vectors: Vector) -> Vector:
    return [se.Add(*components) for components in zip(*vectors)]


def _scale(c: se.Basic, v: Vector) -> Vector:
    return [c * x for x in v]


def _dot(a: Vector, b: Vector) -> se.Basic:
    return se.Add(*[x * y for x, y in zip(a, b)])


def _times(matrix: Matrix, v: Vector) -> Vector:
    return [se.Add(*[matrix[r][k] * v[k] for k in range(3)]) for r in range(3)]


def _transposed(matrix: Matrix) -> Matrix:
    return [[matrix[c][r] for c in range(3)] for r in range(3)]


def _is_zero(v: Vector) -> bool:
    return all(x == 0 for x in v)


class _Program:
    """Assignments of named intermediate values; trivial values are propagated, not named."""

    def __init__(self) -> None:
        self.assignments: list[tuple[se.Symbol, se.Basic]] = []

    def name(self, prefix: str, value: se.Basic) -> se.Basic:
        value = se.expand(value) if _worth_expanding(value) else value
        if value.is_Number or value.is_Symbol or (
                value.is_Mul and len(value.args) == 2 and value.args[0].is_Number
                and abs(float(value.args[0])) == 1 and value.args[1].is_Symbol):
            return value  # 0, ±1, a number, x, −x: nothing to compute
        symbol = se.Symbol(f"{prefix}")
        self.assignments.append((symbol, value))
        return symbol

    def vector(self, prefix: str, v: Vector) -> Vector:
        return [self.name(f"{prefix}{axis}", x) for axis, x in zip("xyz", v)]


def _worth_expanding(value: se.Basic) -> bool:
    """Products of a number and a sum are distributed (c (a + b) → c a + c b costs the
    same additions and lets numbers fold: 2 (0.5 x + y) → x + 2 y)."""
    return value.is_Mul and any(a.is_Add for a in value.args) and len(value.args) == 2 \
        and any(a.is_Number for a in value.args)


@dataclass(frozen=True)
class _Link:
    """Joint i's constants and variables in link frame i (the module docstring's names)."""

    index: int
    type: str
    rotation_before: Matrix  # R_B
    rotation_after: Matrix  # R_P
    joint_point: Vector  # t_B, in frame i−1
    axis: Vector  # u = R_Pᵀ e_z, in frame i
    arm_to_origin: Vector  # r = R_Pᵀ t_P (+ u d_i for P), in frame i
    cos: se.Basic  # C_i (R) or 1 (P)
    sin: se.Basic  # S_i (R) or 0 (P)

    def to_link(self, program: _Program, v: Vector, prefix: str) -> Vector:
        """R_iᵀ v = R_Pᵀ Rz(q_i)ᵀ R_Bᵀ v: a vector of frame i−1 in frame i."""
        v = self._named(program, _times(_transposed(self.rotation_before), v), prefix + "b")
        v = [self.cos * v[0] + self.sin * v[1], -self.sin * v[0] + self.cos * v[1], v[2]]
        return _times(_transposed(self.rotation_after), v)

    def to_parent(self, program: _Program, v: Vector, prefix: str) -> Vector:
        """R_i v = R_B Rz(q_i) R_P v: a vector of frame i in frame i−1."""
        v = self._named(program, _times(self.rotation_after, v), prefix + "p")
        v = [self.cos * v[0] - self.sin * v[1], self.sin * v[0] + self.cos * v[1], v[2]]
        return _times(self.rotation_before, v)

    def _named(self, program: _Program, v: Vector, prefix: str) -> Vector:
        # a non-trivial fixed rotation's result is named, so the motion's products stay small
        return program.vector(prefix, v) if any(x.is_Add for x in v) else v


def _link(geometry: JointGeometry, joint: Joint, index: int) -> _Link:
    before, after = product(geometry.before), product(geometry.after)
    rotation_after = after[:3, :3]
    axis = rotation_after.T @ np.array([0.0, 0.0, 1.0])
    variable = joint_variable(index, joint, geometry.offset)
    arm_to_origin = _vector(rotation_after.T @ after[:3, 3])
    if geometry.type == "R":
        cos, sin = variable.cos, variable.sin
    else:
        cos, sin = se.Integer(1), ZERO
        arm_to_origin = _add(arm_to_origin, _scale(variable.length, _vector(axis, _unit)))
    return _Link(index, geometry.type, _matrix(before[:3, :3]), _matrix(rotation_after),
                 _vector(before[:3, 3]), _vector(axis, _unit), arm_to_origin, cos, sin)


def inertial_parameters(joint: Joint, tool: Payload | None = None
                        ) -> tuple[float, np.ndarray, np.ndarray]:
    """(m, MS = m r̄, J about the frame origin) of link i, with the ``tool`` rigidly added."""
    bodies = [(joint.mass, np.asarray(joint.com, float), joint.inertia.matrix())]
    if tool is not None:
        bodies.append((tool.mass, np.asarray(tool.com, float), tool.inertia.matrix()))
    mass, first, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for m, com, about_com in bodies:
        mass += m
        first += m * com
        inertia += about_com + m * (com @ com * np.eye(3) - np.outer(com, com))
    return mass, first, inertia


def rnea_expressions(arm: Arm, parameters: list[LinkConstants] | None = None
                     ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """(assignments, outputs F_1..F_n) of the recursive Newton–Euler inverse dynamics, in the
    joint basis S_i, C_i (revolute), d_i (prismatic) and the rates qd_i, qdd_i, sgn_i.

    ``parameters`` (per joint: m, MS, J about the origin, (J_a, b, f)) replace the arm's own,
    e.g. the base parameters placed on the standard ones they are kept as (their zeros then
    cost nothing: ``app/analysis/regressor_code.py``); an entry may be a symbol, an input of
    the generated code."""
    n = arm.n
    program = _Program()
    links = [_link(g, j, i) for i, (g, j) in enumerate(zip(arm_geometry(arm), arm.joints), 1)]
    omega: Vector = [ZERO] * 3
    omega_dot: Vector = [ZERO] * 3
    accel: Vector = [_number(-g) for g in gravity_in_base(arm)]
    wrenches: list[tuple[Vector, Vector]] = []
    for link, joint in zip(links, arm.joints):
        i, u, r = link.index, link.axis, link.arm_to_origin
        qd, qdd = se.Symbol(f"qd{i}"), se.Symbol(f"qdd{i}")
        t = link.joint_point
        if not _is_zero(t):
            accel = program.vector(f"aj{i}", _add(accel, _cross(omega_dot, t), _cross(
                omega, program.vector(f"wt{i}", _cross(omega, t)))))
        rotated_omega = program.vector(f"wr{i}", link.to_link(program, omega, f"wr{i}"))
        rotated_omega_dot = link.to_link(program, omega_dot, f"wdr{i}")
        rotated_accel = link.to_link(program, accel, f"ar{i}")
        if link.type == "R":
            omega = program.vector(f"w{i}", _add(rotated_omega, _scale(qd, u)))
            omega_dot = program.vector(f"wd{i}", _add(
                rotated_omega_dot, _scale(qdd, u), _scale(qd, _cross(rotated_omega, u))))
            extra: Vector = [ZERO] * 3
        else:
            omega, omega_dot = rotated_omega, program.vector(f"wd{i}", rotated_omega_dot)
            extra = _add(_scale(2 * qd, _cross(omega, u)), _scale(qdd, u))
        accel = program.vector(f"a{i}", _add(
            rotated_accel, _cross(omega_dot, r), _cross(omega, program.vector(
                f"wp{i}", _cross(omega, r))), extra))
        mass, first_moment, inertia = (parameters[i - 1][:3] if parameters is not None else
                                       inertial_parameters(joint, arm.tool if i == n else None))
        first = [_entry(x) for x in first_moment]
        J = [[_entry(x, _unit) for x in row] for row in inertia]
        omega_first = program.vector(f"wm{i}", _cross(omega, first))
        force = program.vector(f"F{i}", _add(_scale(_entry(mass), accel),
                                             _cross(omega_dot, first),
                                             _cross(omega, omega_first)))
        momentum = program.vector(f"Jw{i}", _times(J, omega))
        moment = program.vector(f"N{i}", _add(_times(J, omega_dot), _cross(omega, momentum),
                                              _cross(first, accel)))
        wrenches.append((force, moment))
    outputs: list[se.Basic] = [ZERO] * n
    f_child: Vector = [ZERO] * 3  # f'_{i+1} = R_{i+1} f_{i+1}, in frame i
    n_child: Vector = [ZERO] * 3  # R_{i+1} n_{i+1} + t_B,i+1 × f'_{i+1}
    for i in range(n, 0, -1):
        link = links[i - 1]
        force, moment = wrenches[i - 1]
        f_i = program.vector(f"f{i}", _add(force, f_child))
        n_i = program.vector(f"n{i}", _add(moment, n_child, _cross(link.arm_to_origin, f_i)))
        outputs[i - 1] = (_dot(link.axis, n_i if link.type == "R" else f_i)
                          + (_drive_terms(i, *parameters[i - 1][3]) if parameters is not None
                             else _drive(arm.joints[i - 1], i)))
        if i > 1:
            f_child = program.vector(f"fc{i}", link.to_parent(program, f_i, f"fc{i}"))
            n_child = _add(link.to_parent(program, n_i, f"nc{i}"),
                           _cross(link.joint_point, f_child))
    return _live(program.assignments, outputs)


def _drive(joint: Joint, i: int) -> se.Basic:
    """The drive's terms of F_i: J_a,i qdd_i + b_i qd_i + f_i sgn_i (0 without a drive)."""
    inertia = joint.rotor.reflected if joint.rotor else 0.0
    viscous, coulomb = ((joint.friction.viscous, joint.friction.coulomb) if joint.friction
                        else (0.0, 0.0))
    return _drive_terms(i, inertia, viscous, coulomb)


def _drive_terms(i: int, inertia: float, viscous: float, coulomb: float) -> se.Basic:
    return (_entry(inertia) * se.Symbol(f"qdd{i}") + _entry(viscous) * se.Symbol(f"qd{i}")
            + _entry(coulomb) * se.Symbol(f"sgn{i}"))


def _live(assignments: list[tuple[se.Symbol, se.Basic]], outputs: list[se.Basic]
          ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """Only the assignments the outputs need (e.g. not the base's moment components that no
    joint axis projects)."""
    return live_assignments(assignments, outputs), outputs
