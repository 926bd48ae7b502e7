"""Why a standard parameter is not identifiable alone: the sentence the page and the API give
beside each one (docs/identification.md, "Base parameters").

The rank test (``base_parameters.py``) says *which* parameters have no effect (a zero column
of Y) and which act only in combinations; Khalil's rules (``regrouping.py``) say *why*, from
the geometry: a parameter without effect is explained by the first rule whose combination
involves only parameters without effect (e.g. link 1's products of inertia when it turns
about a fixed axis), and one acting only in combinations by the base parameters it enters.
A zero column no single rule accounts for (special geometry) gets the rank test's own reason.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.printing import combination_latex, combination_mathml
from app.dynamics.regressor import LINK_PARAMETERS, Drives, inertia_basis
from app.dynamics.regrouping import Relation, regressor_summary, regrouping_relations

NO_EFFECT = "no effect on any joint force: its column of Y is zero at every state"


def _rule_sentence(arm: Arm, relation: Relation, names: list[str]) -> str:
    """The rule of ``relation`` in words; ``names``: the parameters it involves."""
    j = relation.joint
    revolute = arm.joints[j - 1].type == "R"
    kinds = {name.rstrip("0123456789") for name in names}
    if relation.rule == "base":
        return ("link 1 turns about the fixed axis 1: its mass along the axis (∫z² dm, "
                "m z̄, m in the axis' frame) has no effect" if revolute else
                "link 1 translates without turning: its second moments have no effect")
    if relation.rule == "first link":
        if not revolute:
            return "link 1 translates along a fixed axis: only its mass acts"
        if kinds & {"mx", "my", "mz", "MX", "MY", "MZ"}:  # E = e_x e_4ᵀ + …: first moments
            return ("gravity is along axis 1: link 1's first moments across the axis have "
                    "no effect")
        return ("link 1 turns about the fixed axis 1: only its inertia about that axis acts, "
                "not its products of inertia nor the difference of the moments across it")
    if relation.rule == "planar":
        return (f"links 1 to {j} turn about parallel axes: link {j}'s inertia across that "
                "direction has no effect")
    if relation.rule == "rotor":
        return f"the rotor's J_a,{j} acts as link {j}'s inertia about axis {j}"
    return (f"joint {j} turns link {j} about its axis: its mass along the axis acts as link "
            f"{j - 1}'s would, which has no effect" if revolute else
            f"joint {j} translates link {j}: its second moments act as link {j - 1}'s would, "
            "which have no effect")


def reasons(arm: Arm, result: BaseParameters, drives: Drives = "arm") -> dict[str, str]:
    """``{standard parameter: why}`` for every parameter not identifiable alone: the rule
    that makes a parameter without effect so, or the base parameters a parameter enters."""
    names = [p.name for p in result.standard]
    relations = regrouping_relations(arm, drives)
    if result.standard and result.standard[0].kind not in LINK_PARAMETERS:
        T = inertia_basis(arm, drives)[1]  # π = T π_Khalil: a relation v is T⁻¹ v there
        vectors = [np.linalg.solve(T, r.vector) for r in relations]
    else:
        vectors = [r.vector for r in relations]
    without = set(result.unidentifiable)
    joint_of = {p.name: p.joint for p in result.standard}
    explaining: list[tuple[Relation, list[str]]] = []
    for relation, vector in zip(relations, vectors):
        support = [names[k] for k in np.flatnonzero(np.abs(vector) > 1e-9 * np.abs(vector).max())]
        if support and set(support) <= without:
            explaining.append((relation, support))
    why: dict[str, str] = {}
    for name in result.unidentifiable:  # its own joint's rule first, then the narrowest
        candidates = [(relation.joint != joint_of[name], len(support), k)
                      for k, (relation, support) in enumerate(explaining) if name in support]
        if candidates:
            relation, support = explaining[min(candidates)[2]]
            why[name] = _rule_sentence(arm, relation, support)
    for name in result.unidentifiable:
        why.setdefault(name, NO_EFFECT)
    entered: dict[str, list[str]] = {}
    for base in result.base:
        for name in base.coefficients:
            entered.setdefault(name, []).append(base.name)
    for name in result.combinations:
        into = entered.get(name, [])
        why[name] = (f"identifiable only in combination with others: in {', '.join(into)}"
                     if into else "identifiable only in combination with others")
    return why


def typeset_summary(arm: Arm, drives: Drives = "arm", basis: str = "pseudo-inertia"
                    ) -> dict[str, Any]:
    """``regressor_summary`` with what the page shows beside the zero map: each base
    parameter's expression as LaTeX and MathML (``printing.py``, from the coefficients the
    rank test found, never from text) and ``why`` (:func:`reasons`)."""
    result = base_parameters(arm, drives, basis=basis)
    summary = regressor_summary(arm, drives, basis, result=result)
    for entry in summary["base"]:
        entry["latex"] = combination_latex(entry["coefficients"])
        entry["mathml"] = combination_mathml(entry["coefficients"])
    summary["why"] = reasons(arm, result, drives)
    return summary
