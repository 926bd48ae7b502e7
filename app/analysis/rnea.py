"""Customised recursive Newton–Euler: the inverse dynamics F_1..F_n as straight-line code.

The paper's closed form (Eq. 1) is one way to compute the joint forces; the other is the
recursive Newton–Euler algorithm (Luh, Walker & Paul 1980), generated symbolically with the
arm's numbers in place and every product with an exact 0 or ±1 dropped — the method behind
SYMORO (Khalil & Kleinfinger 1987; Khalil & Creusot 1997). Each link i, in its DH frame i
(A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), R_i = Rz(θ_i) Rx(α_i)):

forward, from the base (ω_0 = ω̇_0 = 0, v̇_0 = −g, gravity as a base acceleration):
    ω_i = R_iᵀ ω_{i−1} + u_i q̇_i                          (revolute; u_i = R_iᵀ z_{i−1})
    ω̇_i = R_iᵀ ω̇_{i−1} + u_i q̈_i + (R_iᵀ ω_{i−1}) × u_i q̇_i
    v̇_i = R_iᵀ v̇_{i−1} + ω̇_i × p_i + ω_i × (ω_i × p_i)     (+ 2 ω_i × u_i ḋ_i + u_i d̈_i)
    F_i = m_i v̇_i + ω̇_i × MS_i + ω_i × (ω_i × MS_i)
    N_i = J_i ω̇_i + ω_i × (J_i ω_i) + MS_i × v̇_i
backward, from the tip (f_{n+1} = n_{n+1} = 0):
    f_i = F_i + R_{i+1} f_{i+1}
    n_i = N_i + R_{i+1} n_{i+1} + p_i × f_i
    F_i (the joint force) = u_i · n_i (revolute) or u_i · f_i (prismatic)
then the drive's terms (``app/dynamics/actuators.py``): F_i += J_a,i q̈_i + b_i q̇_i +
f_i sgn_i, sgn_i = sign(q̇_i), with the arm's numbers (none without a rotor or friction)

with p_i = R_iᵀ (o_i − o_{i−1}) = (a_i, d_i sin α_i, d_i cos α_i), u_i = (0, sin α_i, cos α_i),
MS_i = m_i r̄_i the first moment and J_i the inertia about the frame origin (the inertial
parameters in which the dynamics are linear, as the paper's pseudo-inertias J_i). Every
nonzero, non-trivial component is named, so expressions stay small; code generation
(``codegen.py``) then shares common subexpressions and counts with the same rules as the
closed form (docs/operation-counts.md), and picks the cheaper program.
"""

from __future__ import annotations

import numpy as np
import symengine as se

from app.dynamics.arm import Arm, Joint
from app.dynamics.parameters import exact_trig

Vector = list[se.Basic]


def _number(value: float) -> se.Basic:
    """An exact 0 or ±1 (so products with them vanish or are free), else the float."""
    if value == 0.0:
        return se.Integer(0)
    if value in (1.0, -1.0):
        return se.Integer(int(value))
    return se.RealDouble(float(value))


def _trig(angle: float) -> tuple[se.Basic, se.Basic]:
    """(cos, sin) of a constant angle, exact at multiples of 90 degrees."""
    exact = exact_trig(angle)
    if exact is not None:
        return se.Integer(exact[0]), se.Integer(exact[1])
    return _number(float(np.cos(angle))), _number(float(np.sin(angle)))


def _cross(a: Vector, b: Vector) -> Vector:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(*vectors: Vector) -> Vector:
    return [se.Add(*components) for components in zip(*vectors)]


def _scale(c: se.Basic, v: Vector) -> Vector:
    return [c * x for x in v]


def _dot(a: Vector, b: Vector) -> se.Basic:
    return se.Add(*[x * y for x, y in zip(a, b)])


def _times(matrix: list[list[se.Basic]], v: Vector) -> Vector:
    return [se.Add(*[matrix[r][k] * v[k] for k in range(3)]) for r in range(3)]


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


def _rotation_transposed(cos: se.Basic, sin: se.Basic, cos_a: se.Basic, sin_a: se.Basic,
                         v: Vector) -> Vector:
    """R_iᵀ v = Rx(−α) Rz(−θ) v."""
    x = cos * v[0] + sin * v[1]
    y = -sin * v[0] + cos * v[1]
    z = v[2]
    return [x, cos_a * y + sin_a * z, -sin_a * y + cos_a * z]


def _rotation(cos: se.Basic, sin: se.Basic, cos_a: se.Basic, sin_a: se.Basic, v: Vector
              ) -> Vector:
    """R_i v = Rz(θ) Rx(α) v."""
    y = cos_a * v[1] - sin_a * v[2]
    z = sin_a * v[1] + cos_a * v[2]
    return [cos * v[0] - sin * y, sin * v[0] + cos * y, z]


def rnea_expressions(arm: Arm) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """(assignments, outputs F_1..F_n) of the recursive Newton–Euler inverse dynamics, in the
    joint basis S_i, C_i (revolute), d_i (prismatic) and the rates qd_i, qdd_i."""
    n = arm.n
    program = _Program()
    zero = se.Integer(0)
    omega: Vector = [zero] * 3
    omega_dot: Vector = [zero] * 3
    accel: Vector = [_number(-g) for g in arm.gravity]
    frames = []
    forces: list[tuple[Vector, Vector]] = []
    for i, joint in enumerate(arm.joints, start=1):
        cos_a, sin_a = _trig(joint.alpha)
        qd, qdd = se.Symbol(f"qd{i}"), se.Symbol(f"qdd{i}")
        if joint.type == "R":
            cos, sin = se.Symbol(f"C{i}"), se.Symbol(f"S{i}")
            d = _number(joint.d)
        else:
            cos, sin = _trig(joint.theta)
            d = se.Symbol(f"d{i}")
        frames.append((cos, sin, cos_a, sin_a))
        u = [zero, sin_a, cos_a]
        p = [_number(joint.a), d * sin_a, d * cos_a]
        rotated_omega = program.vector(f"wr{i}", _rotation_transposed(cos, sin, cos_a, sin_a,
                                                                      omega))
        rotated_omega_dot = _rotation_transposed(cos, sin, cos_a, sin_a, omega_dot)
        rotated_accel = _rotation_transposed(cos, sin, cos_a, sin_a, accel)
        if joint.type == "R":
            omega = program.vector(f"w{i}", _add(rotated_omega, _scale(qd, u)))
            omega_dot = program.vector(f"wd{i}", _add(
                rotated_omega_dot, _scale(qdd, u), _scale(qd, _cross(rotated_omega, u))))
            extra: Vector = [zero] * 3
        else:
            omega, omega_dot = rotated_omega, program.vector(f"wd{i}", rotated_omega_dot)
            extra = _add(_scale(2 * qd, _cross(omega, u)), _scale(qdd, u))
        accel = program.vector(f"a{i}", _add(
            rotated_accel, _cross(omega_dot, p), _cross(omega, program.vector(
                f"wp{i}", _cross(omega, p))), extra))
        mass = joint.mass
        first = [_number(mass * c) for c in joint.com]
        com = np.asarray(joint.com, float)
        inertia = joint.inertia.matrix() + mass * (com @ com * np.eye(3) - np.outer(com, com))
        J = [[_number(inertia[r][c]) for c in range(3)] for r in range(3)]
        omega_first = program.vector(f"wm{i}", _cross(omega, first))
        force = program.vector(f"F{i}", _add(_scale(_number(mass), accel),
                                             _cross(omega_dot, first),
                                             _cross(omega, omega_first)))
        momentum = program.vector(f"Jw{i}", _times(J, omega))
        moment = program.vector(f"N{i}", _add(_times(J, omega_dot), _cross(omega, momentum),
                                              _cross(first, accel)))
        forces.append((force, moment))
        del p  # p is recomputed in the backward pass (it depends on d_i only)
    outputs: list[se.Basic] = [zero] * n
    f_next: Vector = [zero] * 3
    n_next: Vector = [zero] * 3
    for i in range(n, 0, -1):
        joint = arm.joints[i - 1]
        cos_a, sin_a = frames[i - 1][2], frames[i - 1][3]
        d = _number(joint.d) if joint.type == "R" else se.Symbol(f"d{i}")
        p = [_number(joint.a), d * sin_a, d * cos_a]
        force, moment = forces[i - 1]
        if i < n:
            f_next = _rotation(*frames[i], f_next)
            n_next = _rotation(*frames[i], n_next)
        f_i = program.vector(f"f{i}", _add(force, f_next))
        n_i = program.vector(f"n{i}", _add(moment, n_next, _cross(p, f_i)))
        u = [zero, sin_a, cos_a]
        outputs[i - 1] = _dot(u, n_i if joint.type == "R" else f_i) + _drive(joint, i)
        f_next, n_next = f_i, n_i
    return _live(program.assignments, outputs)


def _drive(joint: Joint, i: int) -> se.Basic:
    """The drive's terms of F_i: J_a,i qdd_i + b_i qd_i + f_i sgn_i (0 without a drive)."""
    inertia = joint.rotor.reflected if joint.rotor else 0.0
    viscous, coulomb = ((joint.friction.viscous, joint.friction.coulomb) if joint.friction
                        else (0.0, 0.0))
    return (_number(inertia) * se.Symbol(f"qdd{i}") + _number(viscous) * se.Symbol(f"qd{i}")
            + _number(coulomb) * se.Symbol(f"sgn{i}"))


def _live(assignments: list[tuple[se.Symbol, se.Basic]], outputs: list[se.Basic]
          ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """Only the assignments the outputs need (e.g. not the base's moment components that no
    joint axis projects)."""
    needed: set[se.Basic] = set()
    for out in outputs:
        needed |= out.free_symbols
    kept = []
    for symbol, value in reversed(assignments):
        if symbol in needed:
            kept.append((symbol, value))
            needed |= value.free_symbols
    return kept[::-1], outputs
