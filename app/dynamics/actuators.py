"""The drive's terms of F_i beside Eq. 1's: actuator inertia, viscous and Coulomb friction.

The paper's F_i (Eq. 1) is the links' rigid-body force; a joint's drive adds, each a kind of
term of its own (``vocabulary.ACTUATOR_KINDS``):

* actuator inertia J_a,i q̈_i, J_a,i = G_i² J_m,i: the rotor of inertia J_m behind a gear of
  ratio G (``Joint.rotor``). It is kept out of the paper's D_ii, so the significance ranking
  shows it apart from the links' effective inertia; D_ii + J_a,i is the diagonal of
  Pinocchio's mass matrix with ``model.armature`` = J_a (the tests check it);
* viscous friction b_i q̇_i and Coulomb friction f_i sign(q̇_i) (``Joint.friction``), with
  sign(0) = 0: no Coulomb force at rest.

So F_i = Σ_j D_ij q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i + J_a,i q̈_i + b_i q̇_i + f_i sign(q̇_i).

Each coefficient is one parameter (``parameters.ArmParameters.armature``, ``viscous``,
``coulomb``): a number in numeric mode, a symbol ``Ja_i``, ``Bv_i``, ``Fc_i`` in symbolic mode,
exactly 0 without a rotor or friction. Their names are those of the terms' functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import symengine as se

from app.dynamics.parameters import ArmParameters
from app.dynamics.vocabulary import TermKind


@dataclass(frozen=True)
class ActuatorFamily:
    """One of the drive's kinds: its coefficient (a parameter list) and its rate."""

    kind: TermKind
    prefix: str  # the function's name: prefix + joint, e.g. "Ja2"
    attribute: str  # the ArmParameters list holding the coefficients
    rate: str  # "qdd" (q̈_i), "qd" (q̇_i) or "sign" (sign(q̇_i))


FAMILIES: tuple[ActuatorFamily, ...] = (
    ActuatorFamily("actuator_inertia", "Ja", "armature", "qdd"),
    ActuatorFamily("viscous_friction", "Bv", "viscous", "qd"),
    ActuatorFamily("coulomb_friction", "Fc", "coulomb", "sign"),
)
FAMILY_BY_KIND: dict[str, ActuatorFamily] = {f.kind: f for f in FAMILIES}


def sign_symbols(n: int) -> list[se.Symbol]:
    """Symbols sgn1..sgnn standing for sign(q̇_i) in the force polynomials (codegen)."""
    return [se.Symbol(f"sgn{i}") for i in range(1, n + 1)]


def sign(qd: np.ndarray) -> np.ndarray:
    """sign(q̇) with sign(0) = 0 (numpy's convention, and C's (x > 0) − (x < 0))."""
    return np.sign(np.asarray(qd, dtype=float))


def coefficient(params: ArmParameters, family: ActuatorFamily, joint: int) -> se.Basic:
    """The coefficient of ``family``'s term of F_joint (1-based): J_a,i, b_i or f_i."""
    return getattr(params, family.attribute)[joint - 1]


def coefficients(params: ArmParameters, values: dict[se.Symbol, float] | None = None
                 ) -> np.ndarray:
    """(3, n) numbers: J_a, b, f per joint (rows in FAMILIES' order), symbols read from the
    parameter table (or ``values``, which override it)."""
    table = {**params.values, **(values or {})}
    rows = []
    for family in FAMILIES:
        row = []
        for expr in getattr(params, family.attribute):
            row.append(float(table[expr]) if expr.is_Symbol else float(expr))
        rows.append(row)
    return np.array(rows, dtype=float).reshape(len(FAMILIES), params.n)


def has_actuators(params: ArmParameters) -> bool:
    """Whether any joint has a nonzero actuator coefficient (structurally)."""
    return any(expr != 0 for family in FAMILIES for expr in getattr(params, family.attribute))


def actuator_forces(params: ArmParameters, qd: np.ndarray, qdd: np.ndarray,
                    values: dict[se.Symbol, float] | None = None) -> np.ndarray:
    """J_a,i q̈_i + b_i q̇_i + f_i sign(q̇_i) along N samples, (N, n)."""
    qd, qdd = np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)
    inertia, viscous, coulomb = coefficients(params, values)
    return inertia * qdd + viscous * qd + coulomb * sign(qd)


def actuator_expressions(params: ArmParameters, qd: list[se.Basic], qdd: list[se.Basic],
                         sgn: list[se.Basic]) -> list[se.Basic]:
    """The drive's part of each F_i as expressions, J_a,i qdd_i + b_i qd_i + f_i sgn_i."""
    rates = {"qdd": qdd, "qd": qd, "sign": sgn}
    return [se.Add(*[coefficient(params, f, i) * rates[f.rate][i - 1] for f in FAMILIES])
            for i in range(1, params.n + 1)]
