"""Khalil's regrouping rules in closed form, for every joint form: the cross-check of the
numerical base parameters (``base_parameters.py``).

Each rule is an exact linear relation between standard parameters that has no effect on F —
a vector v with Y v = 0 for every state — derived from the geometry alone (Khalil &
Kleinfinger 1987; Gautier & Khalil 1990; Khalil & Dombre, *Modeling, Identification and
Control of Robots*, §12.5). In the paper's pseudo-inertias they read, with joint j's transform
A_j = B_j · M(q_j) · P_j (``frames.py``: M a rotation Rz or a translation Tz, B_j and P_j
fixed) and J'_j = P_j J_j P_jᵀ link j's pseudo-inertia in the frame of its motion:

* **general rule, revolute joint j** (Khalil: YY_j, MZ_j, M_j into link j − 1): Rz(q) fixes
  e_z and e_4, so the entries of J'_j in those rows and columns — ∫z'² dm, m z̄', m — are a
  body on the joint's axis: T_0^{j−1} B_j Rz E Rzᵀ B_jᵀ (T_0^{j−1})ᵀ = T_0^{j−1} B_j E B_jᵀ
  (T_0^{j−1})ᵀ, the same mass distribution as J_{j−1} += B_j E B_jᵀ on link j − 1. For each
  such unit E: J_j = P_j⁻¹ E P_j⁻ᵀ on link j acts as J_{j−1} = B_j E B_jᵀ on link j − 1.
* **general rule, prismatic joint j** (Khalil: the inertia XX_j … ZZ_j into link j − 1):
  Tz(q) fixes every direction, so the second-moment block of J'_j (no first moment, no mass)
  moves with link j − 1: the six unit E of that block, as above.
* **the first moving link** (link 0 is the base, which does not move: the rules above give
  J_0, no effect): a revolute joint 1 turns link 1 about a fixed axis, so of J'_1's
  second moments only ∫(x'² + y'²) dm (the inertia about the axis) acts: J'xx − J'yy, J'xy,
  J'xz, J'yz have no effect, nor m x̄', m ȳ' when gravity is along the axis; the rotor's
  J_a,1 q̈_1 is the term of that inertia. A prismatic joint 1 translates link 1 along a fixed
  axis: only its mass acts.
* **rotors** (Khalil: Ia_j regrouped with ZZ_j): J_a,j q̈_j is the Lagrange term of
  ½ J_a,j q̇_j², the kinetic energy of a body on link j with inertia J_a,j about axis j and
  none across it, whenever the link's angular velocity along axis j is q̇_j alone: joint 1,
  and joint 2 after a prismatic joint 1 or about an axis perpendicular to axis 1.
* **planar links** (Khalil's rule for axes parallel from the base): while every fixed
  rotation between the motions keeps z (axes parallel to axis 1, prismatic joints between
  them of any direction), the links turn about that one direction only, so a revolute link's
  J'xx − J'yy, J'xy, J'xz, J'yz have no effect, as link 1's.

The rules for special geometry (parallel or intersecting axes, Khalil's particular rules)
are not listed: the numerical test finds those combinations too (``base_parameters``), and
the tests check that every rule listed here is in the null space of the stacked regressor
and that, on arms without special geometry, the rules account for all of it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.frames import arm_geometry, gravity_in_base, product
from app.dynamics.regressor import LINK_PARAMETERS, Drives, standard_parameters

_INDEX = {"Jxx": (0, 0), "Jxy": (0, 1), "Jxz": (0, 2), "Jyy": (1, 1), "Jyz": (1, 2),
          "Jzz": (2, 2), "mx": (0, 3), "my": (1, 3), "mz": (2, 3), "m": (3, 3)}


def pseudo_inertia(entries: np.ndarray) -> np.ndarray:
    """The 4 × 4 pseudo-inertia matrix of a link's ten parameters (LINK_PARAMETERS' order)."""
    J = np.zeros((4, 4))
    for value, name in zip(entries, LINK_PARAMETERS):
        r, c = _INDEX[name]
        J[r, c] = J[c, r] = value
    return J


def parameter_entries(J: np.ndarray) -> np.ndarray:
    """The ten parameters of a pseudo-inertia matrix (LINK_PARAMETERS' order)."""
    return np.array([J[_INDEX[name]] for name in LINK_PARAMETERS])


def _unit(r: int, c: int) -> np.ndarray:
    E = np.zeros((4, 4))
    E[r, c] = E[c, r] = 1.0
    return E


_NEEDLE = np.diag([0.5, 0.5, -0.5, 0.0])
"""Σ of a body with unit inertia about z and none about x, y (I = e_z e_zᵀ, Σ = tr(I)/2 − I):
its kinetic energy ½ (ω · e_z)² is a rotor's ½ J_a q̇_j² when ω · e_z = q̇_j."""


@dataclass(frozen=True)
class Relation:
    """One rule: ``vector`` over the standard parameters (Y's columns) with Y · vector = 0."""

    rule: str
    joint: int
    vector: np.ndarray


def regrouping_relations(arm: Arm, drives: Drives = "arm") -> list[Relation]:
    """The relations of the module docstring's rules for ``arm``, over the columns of
    ``standard_parameters(arm, drives)``."""
    columns = standard_parameters(arm, drives)
    where = {p.name: k for k, p in enumerate(columns)}
    relations: list[Relation] = []

    def vector(parts: list[tuple[int, np.ndarray]], extra: dict[str, float] | None = None
               ) -> np.ndarray:
        out = np.zeros(len(columns))
        for joint, J in parts:
            for value, name in zip(parameter_entries(J), LINK_PARAMETERS):
                out[where[f"{name}{joint}"]] += value
        for name, value in (extra or {}).items():
            out[where[name]] += value
        return out

    geometries = arm_geometry(arm)
    planar = True
    for k, geometry in enumerate(geometries):
        j = k + 1
        before, after = product(geometry.before), product(geometry.after)
        inverse = np.linalg.inv(after)

        def on_link(E: np.ndarray, inverse: np.ndarray = inverse) -> np.ndarray:
            return inverse @ E @ inverse.T  # J_j with J'_j = P_j J_j P_jᵀ = E
        if geometry.type == "R":
            invariant = [_unit(2, 2), _unit(2, 3), _unit(3, 3)]
        else:
            invariant = [_unit(r, c) for r in range(3) for c in range(r, 3)]
        for E in invariant:
            parts = [(j, on_link(E))]
            if j > 1:
                parts.append((j - 1, -(before @ E @ before.T)))
            relations.append(Relation("general" if j > 1 else "base", j, vector(parts)))
        if j > 1:  # the links turn about one direction so far: joint j's z if it keeps it
            z = (product(geometries[j - 2].after)[:3, :3] @ before[:3, :3]) @ [0.0, 0.0, 1.0]
            planar = planar and bool(np.abs(np.abs(z[2]) - 1.0) <= 1e-12)
        # a rotor whose axis stays perpendicular to every earlier joint's rotation: joint 1,
        # joint 2 after a prismatic joint 1 or about an axis perpendicular to axis 1
        perpendicular = j == 1 or (j == 2 and (geometries[0].type == "P" or bool(
            abs((product(geometries[0].after)[:3, :3] @ before[:3, :3])[2, 2]) <= 1e-12)))
        if geometry.type == "R" and perpendicular and f"Ja{j}" in where:
            relations.append(Relation("rotor", j, vector([(j, -on_link(_NEEDLE))],
                                                         {f"Ja{j}": 1.0})))
        if planar and geometry.type == "R":
            relations += [Relation("planar" if j > 1 else "first link", j,
                                   vector([(j, on_link(E))]))
                          for E in (_unit(0, 0) - _unit(1, 1), _unit(0, 1), _unit(0, 2),
                                    _unit(1, 2))]
        if j > 1:
            continue
        if geometry.type == "R":
            gravity = before[:3, :3].T @ np.array(gravity_in_base(arm))
            if np.abs(gravity[:2]).max() <= 1e-12 * max(1.0, float(np.abs(gravity).max())):
                relations += [Relation("first link", 1, vector([(1, on_link(E))]))
                              for E in (_unit(0, 3), _unit(1, 3))]
        else:
            relations += [Relation("first link", 1, vector([(1, on_link(_unit(r, 3)))]))
                          for r in range(3)]
    return relations


def relations_rank(relations: list[Relation]) -> int:
    """How many independent combinations the rules regroup (or find without effect)."""
    if not relations:
        return 0
    M = np.array([r.vector / np.linalg.norm(r.vector) for r in relations])
    singular = np.linalg.svd(M, compute_uv=False)
    return int((singular > 1e-9 * singular[0]).sum())


def regressor_summary(arm: Arm, drives: Drives = "arm", basis: str = "pseudo-inertia",
                      result: BaseParameters | None = None) -> dict[str, Any]:
    """The base parameters of ``arm`` as plain data (``BaseParameters.as_dict``), with the
    arm's name and how many of the combinations without effect the rules above explain:
    the answer of ``termscope regressor`` and of ``POST /api/regressor``; ``result``: the
    rank test of the same arm, drives and basis when the caller has it already."""
    result = result or base_parameters(arm, drives, basis=basis)
    explained = relations_rank(regrouping_relations(arm, drives))
    return {"arm": arm.name, **result.as_dict(),
            "regrouping_rules": {"explained": explained,
                                 "null_space": len(result.standard) - result.count}}
