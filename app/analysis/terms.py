"""The terms of the force equations (paper, Eq. 1) and their kinds (paper, §2).

F_i = Σ_j D_ij q̈_j + Σ_j D_ijj q̇_j² + Σ_{j<k} (D_ijk + D_ikj) q̇_j q̇_k + D_i, and each term
has the kind the paper names: D_ii q̈_i effective inertia, D_ij q̈_j (j ≠ i) coupling inertia,
D_ijj q̇_j² centripetal, (D_ijk + D_ikj) q̇_j q̇_k Coriolis, D_i gravity loading. A joint's
drive adds three kinds of its own (``app/dynamics/actuators.py``): actuator inertia
J_a,i q̈_i, viscous friction b_i q̇_i and Coulomb friction f_i sign(q̇_i), whose functions are
named ``Ja_i``, ``Bv_i``, ``Fc_i``. The kinds' labels and colours are in
:mod:`app.dynamics.vocabulary`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import symengine as se

from app.dynamics.actuators import FAMILIES, FAMILY_BY_KIND, coefficient
from app.dynamics.model import DerivedModel, function_name
from app.dynamics.vocabulary import ACTUATOR_KINDS, TermKind
from app.dynamics.vocabulary import KINDS as KINDS  # re-exported: significance reads it here


@dataclass(frozen=True)
class Term:
    """One term of F_i: multiplicity × function × rate.

    ``rate``: ("qdd", j, 0) q̈_j, ("qd", j, k) q̇_j q̇_k, ("rate", j, 0) q̇_j, ("sign", j, 0)
    sign(q̇_j), or None (gravity)."""

    joint: int  # i, 1-based
    kind: TermKind
    function: tuple[int, ...]  # (i, j), (i, j, k) or (i,)
    rate: tuple[str, int, int] | None
    multiplicity: int = 1  # 2 for a Coriolis pair j < k

    @property
    def actuator(self) -> bool:
        """Whether the term is one of the drive's (actuator inertia, friction)."""
        return self.kind in ACTUATOR_KINDS

    @cached_property
    def name(self) -> str:
        """The function's name, e.g. "D123" (the paper's), or "Ja2", "Bv2", "Fc2"."""
        if self.actuator:
            return f"{FAMILY_BY_KIND[self.kind].prefix}{self.function[0]}"
        return function_name(self.function)

    @cached_property
    def label(self) -> str:
        """A readable label such as ``D12 qdd2``, ``D122 qd2^2``, ``2 D123 qd2 qd3``, ``D1``,
        ``Ja2 qdd2``, ``Bv2 qd2``, ``Fc2 sign(qd2)``."""
        if self.rate is None:
            return self.name
        kind, j, k = self.rate
        if kind == "qdd":
            return f"{self.name} qdd{j}"
        if kind == "rate":
            return f"{self.name} qd{j}"
        if kind == "sign":
            return f"{self.name} sign(qd{j})"
        if j == k:
            return f"{self.name} qd{j}^2"
        return f"2 {self.name} qd{j} qd{k}"

    def coefficient(self, model: DerivedModel) -> se.Basic:
        """The term's function: D_ij, D_ijk, D_i of the model, or the drive's J_a,i, b_i, f_i
        (its parameters)."""
        if self.actuator:
            return coefficient(model.params, FAMILY_BY_KIND[self.kind], self.function[0])
        return model.function(self.name)

    def rate_expression(self, qd: list[se.Symbol], qdd: list[se.Symbol],
                        sgn: list[se.Symbol] | None = None) -> se.Basic:
        """The rate factor as an expression in qd1.., qdd1.., sgn1.. (with its multiplicity)."""
        if self.rate is None:
            return se.Integer(1)
        kind, j, k = self.rate
        if kind == "qdd":
            return qdd[j - 1]
        if kind == "rate":
            return qd[j - 1]
        if kind == "sign":
            if sgn is None:  # a caller's bug
                raise ValueError("rate_expression: a Coulomb term needs the sign symbols")
            return sgn[j - 1]
        return self.multiplicity * qd[j - 1] * qd[k - 1]


_RATE = {"qdd": "qdd", "qd": "rate", "sign": "sign"}  # actuators.py's rates as Term rates


def force_terms(model: DerivedModel, joint: int, *, include_zero: bool = False) -> list[Term]:
    """The terms of F_joint (Eq. 1, then the drive's), leaving out identically zero functions
    unless asked."""
    n, i = model.n, joint
    terms: list[Term] = []
    for j in range(1, n + 1):
        terms.append(Term(i, "effective_inertia" if j == i else "coupling_inertia", (i, j),
                          ("qdd", j, 0)))
    for j in range(1, n + 1):
        for k in range(j, n + 1):
            kind: TermKind = "centripetal" if j == k else "coriolis"
            terms.append(Term(i, kind, (i, j, k), ("qd", j, k), 1 if j == k else 2))
    terms.append(Term(i, "gravity", (i,), None))
    terms += [Term(i, family.kind, (i,), (_RATE[family.rate], i, 0)) for family in FAMILIES]
    if include_zero:
        return terms
    # a dense arm's functions are tested for zero without expanding them (model.is_zero)
    return [t for t in terms if (t.coefficient(model) != 0 if t.actuator
                                 else not model.is_zero(t.name))]


def all_force_terms(model: DerivedModel) -> list[list[Term]]:
    """force_terms for every joint, [F_1 terms, ..., F_n terms]."""
    return [force_terms(model, i) for i in range(1, model.n + 1)]
