"""A derived model as plain data: each function's expression, zero class and operation counts.

The CLI prints it and the API returns it; both call :func:`describe_model`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import symengine as se

from app.dynamics.actuators import FAMILIES, coefficient
from app.dynamics.lagrange import generalized_force
from app.dynamics.model import DerivedModel, all_function_indices, function_name, rate_symbols
from app.dynamics.opcount import MonomialStats, OpCount, count_ops_cse, monomial_stats
from app.dynamics.zeros import ZeroInfo, classify_zeros


def force_expressions(model: DerivedModel) -> list[se.Basic]:
    """F_1..F_n (Eq. 1) expanded, in the joint rates and the canonical joint variables; the
    drive's terms J_a,i q̈_i + b_i q̇_i + f_i sign(q̇_i) are listed apart
    (:func:`actuator_summary`)."""
    qd, qdd = rate_symbols(model.n)
    return [se.expand(f) for f in generalized_force(model.D_ij, model.D_ijk, model.D_i, model.n,
                                                      qd, qdd)]


def actuator_summary(model: DerivedModel) -> dict[str, dict[str, str]]:
    """The drive's nonzero functions ``Ja_i``, ``Bv_i``, ``Fc_i``: expression and kind."""
    return {f"{family.prefix}{i}": {"expression": str(value), "kind": family.kind}
            for i in range(1, model.n + 1) for family in FAMILIES
            if (value := coefficient(model.params, family, i)) != 0}


def trig_symbols(model: DerivedModel) -> list[se.Symbol]:
    """S_i, C_i of the revolute joints."""
    return [s for v in model.params.variables if v.type == "R" for s in (v.sin, v.cos)]


def function_ops(model: DerivedModel, expr: se.Basic) -> dict[str, dict[str, int]]:
    """Counts of one expression: as expanded, and after CSE (parameters folded as constants)."""
    return function_counts(model, expr).as_dict()


@dataclass(frozen=True)
class FunctionCounts:
    """One function's counts: expanded, after its own CSE, and the S_i, C_i it uses."""

    expanded: OpCount
    cse: OpCount
    trig: frozenset
    stats: MonomialStats

    def as_dict(self) -> dict[str, dict[str, int]]:
        return {"expanded": self.expanded.as_dict(), "cse": self.cse.as_dict()}


def function_counts(model: DerivedModel, expr: se.Basic) -> FunctionCounts:
    """:class:`FunctionCounts` of ``expr`` (the free symbols read once for both forms)."""
    constants = list(model.params.values)
    trig = frozenset(expr.free_symbols & set(trig_symbols(model)))
    stats = monomial_stats(expr, constants)
    shared = count_ops_cse([expr], trig_symbols=(), constants=constants)
    return FunctionCounts(OpCount(stats.ops.mul, stats.ops.add, len(trig)),
                          OpCount(shared.mul, shared.add, len(trig)), trig, stats)


def all_function_counts(model: DerivedModel) -> dict[se.Basic, FunctionCounts]:
    """Counts of every distinct function of ``model`` (D12 and D21 are one expression)."""
    counts: dict[se.Basic, FunctionCounts] = {}
    for _, expr in model.functions():
        if expr not in counts:
            counts[expr] = function_counts(model, expr)
    return counts


def _nonzero_terms(model: DerivedModel, i: int) -> list[tuple[se.Basic, int]]:
    """The nonzero terms of F_i (Eq. 1) as (D function, rate factors): D_i (0), D_ij q̈_j (1),
    D_ijj q̇_j² (2), D_ijk q̇_j q̇_k for j < k (3: with D_ijk + D_ikj = 2 D_ijk, the 2 too)."""
    n = model.n
    terms: list[tuple[se.Basic, int]] = []
    if model.D_i[i] != 0:
        terms.append((model.D_i[i], 0))
    terms += [(model.inertia(i, j), 1) for j in range(1, n + 1) if model.inertia(i, j) != 0]
    terms += [(model.coriolis(i, j, k), 2 if j == k else 3) for j in range(1, n + 1)
              for k in range(j, n + 1) if model.coriolis(i, j, k) != 0]
    return terms


def eq1_ops(model: DerivedModel, joints: list[int], counts: dict[se.Basic, FunctionCounts]
            ) -> OpCount:
    """F_i for ``joints`` as the Lagrangian closed form evaluates them (Eq. 1): each distinct
    D function once (after its own CSE), then Σ D_ij q̈_j + Σ_{j≤k} D_ijk q̇_j q̇_k (×2 for
    j < k) + D_i, each rate product q̇_j q̇_k (and 2 q̇_j q̇_k) formed once for all joints."""
    functions: dict[se.Basic, None] = {}
    mul = add = 0
    products: set[tuple[int, int]] = set()
    for i in joints:
        terms = _nonzero_terms(model, i)
        add += max(len(terms) - 1, 0)
        n = model.n
        for j in range(1, n + 1):
            for k in range(j, n + 1):
                if model.coriolis(i, j, k) != 0 and (j, k) not in products:
                    products.add((j, k))
                    mul += 1 if j == k else 2  # q̇_j² or 2 q̇_j q̇_k
        for function, rates in terms:
            functions.setdefault(function, None)
            mul += 1 if rates else 0  # D × (the rate or the rate product)
    total = sum((counts[f].cse for f in functions), OpCount())
    used = frozenset().union(*(counts[f].trig for f in functions))
    return OpCount(total.mul + mul, total.add + add, len(used))


def expanded_force_ops(model: DerivedModel, i: int, counts: dict[se.Basic, FunctionCounts]
                       ) -> OpCount:
    """The count of the expanded F_i, composed from its functions' monomials: the terms of
    Eq. 1 carry distinct rate monomials, so expanding F_i merges no monomials."""
    mul = monomials = 0
    trig: frozenset = frozenset()
    for function, rates in _nonzero_terms(model, i):
        counts_f = counts[function]
        product = counts_f.stats.times_rates((0, 1, 2, 2)[rates], rates == 3)
        mul += product.mul
        monomials += counts_f.stats.monomials
        trig |= counts_f.trig
    return OpCount(mul, max(monomials - 1, 0), len(trig))


def forces_ops(model: DerivedModel, counts: dict[se.Basic, FunctionCounts] | None = None
               ) -> dict[str, Any]:
    """Counts of each F_i and of all of them together.

    ``expanded``: the expanded F_i as they stand (:func:`expanded_force_ops`). ``cse``: the
    Lagrangian closed form, each D function after its own CSE, then Eq. 1 (:func:`eq1_ops`);
    a function shared by several F_i (D_12 in F_1 and F_2) is counted once in ``all``.
    Composing the per-function counts keeps this linear in the number of functions: one CSE
    over all the expanded F_i together took 12 s for the iiwa7 (docs/operation-counts.md).
    """
    counts = counts if counts is not None else all_function_counts(model)
    expanded = [expanded_force_ops(model, i, counts) for i in range(1, model.n + 1)]
    each = {f"F{i}": {"expanded": expanded[i - 1].as_dict(),
                      "cse": eq1_ops(model, [i], counts).as_dict()}
            for i in range(1, model.n + 1)}
    total = sum(expanded, OpCount())
    used = frozenset().union(*(c.trig for c in counts.values()))
    return {"each": each, "all": {
        "expanded": OpCount(total.mul, total.add, len(used)).as_dict(),
        "cse": eq1_ops(model, list(range(1, model.n + 1)), counts).as_dict()}}


NOT_EXPANDED = "(not expanded: factored representation; ask for this function alone)"
"""The expression text of a nonzero function of a factored model in a whole-model summary:
a dense arm's functions are expanded only one at a time, on demand (representation.py)."""


def _factored_ops(model: DerivedModel, zeros: dict[str, ZeroInfo], forces: bool
                  ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Per-function counts and F's counts of a factored model, from its graph (each shared
    node once, parameter-only nodes folded as constants): ``expanded`` is None (not
    expanded), ``cse`` the graph's; F_i adds Eq. 1's rate products as :func:`eq1_ops`."""
    factored = model.factored_graph
    assert factored is not None
    functions = factored.functions
    graph = functions.graph
    variables = [graph.inputs.index(s) for s in functions.variables]
    depends = graph.variable_nodes(variables)
    trig = {graph.inputs.index(s) for s in trig_symbols(model)}

    def count(nodes: list[int]) -> dict[str, int]:
        mul, add, used = graph.operations(nodes, depends)
        return {"mul": mul, "add": add, "trig": len(used & trig)}

    per: dict[str, dict[str, Any]] = {}
    for indices in all_function_indices(model.n):
        name = function_name(indices)
        per[name] = {"expanded": None, "cse": count([functions.node(indices)])}
    if not forces:
        return per, {}
    n = model.n

    def nonzero(*indices: int) -> bool:
        return not zeros[function_name(indices)].zero

    def force(joints: list[int]) -> dict[str, int]:
        nodes, mul, add, products = [], 0, 0, set()
        for i in joints:
            terms = [(i,)] if nonzero(i) else []
            terms += [(i, j) for j in range(1, n + 1) if nonzero(i, j)]
            terms += [(i, j, k) for j in range(1, n + 1) for k in range(j, n + 1)
                      if nonzero(i, j, k)]
            add += max(len(terms) - 1, 0)
            for term in terms:
                nodes.append(functions.node(term))
                if len(term) > 1:
                    mul += 1
                if len(term) == 3 and term[1:] not in products:
                    products.add(term[1:])
                    mul += 1 if term[1] == term[2] else 2
        shared = count(nodes)
        return {"mul": shared["mul"] + mul, "add": shared["add"] + add, "trig": shared["trig"]}

    each = {f"F{i}": {"expanded": None, "cse": force([i])} for i in range(1, n + 1)}
    return per, {"each": each, "all": {"expanded": None,
                                       "cse": force(list(range(1, n + 1)))}}


def _describe_factored(model: DerivedModel, zeros: dict[str, ZeroInfo], ops: bool,
                       forces: bool) -> dict[str, Any]:
    """:func:`describe_model` of a factored model, expanding nothing: a zero function is
    "0", a nonzero one :data:`NOT_EXPANDED` (views expand one function on demand), the
    counts from the graph."""
    per, force_ops = _factored_ops(model, zeros, forces) if ops else ({}, {})
    functions = {}
    for indices in all_function_indices(model.n):
        name = function_name(indices)
        info = zeros[name]
        entry: dict[str, Any] = {"expression": "0" if info.zero else NOT_EXPANDED,
                                 "zero": info.zero, "class": info.kind, "reason": info.reason}
        if ops:
            entry["ops"] = per[name]
        functions[name] = entry
    result = _header(model)
    result["functions"] = functions
    result["actuators"] = actuator_summary(model)
    if ops and forces:
        result["F"] = {f"F{i}": {"expression": NOT_EXPANDED} for i in range(1, model.n + 1)}
        result["F_ops"] = force_ops
    elif ops:
        result["F_ops"] = _factored_ops(model, zeros, True)[1]
    return result


def _header(model: DerivedModel) -> dict[str, Any]:
    return {
        "arm": model.arm.name, "mode": model.mode, "n": model.n,
        "joint_types": model.arm.joint_types, "seconds": round(model.seconds, 4),
        "snapped": list(model.arm.snapped),  # angles made exact multiples of 90° (arm.py)
        "representation": model.representation,
        "representation_reason": model.representation_reason,
        "parameters": {str(s): {"value": v, "definition": model.params.definitions[str(s)]}
                       for s, v in model.params.values.items()},
    }


def describe_model(model: DerivedModel, *, zeros: dict[str, ZeroInfo] | None = None,
                   ops: bool = True, forces: bool = True) -> dict[str, Any]:
    """Every function with its expression, zero class and reason, and its operation counts;
    ``forces``: also the expanded F_i (Eq. 1) as text (their counts need no expansion).
    A factored model (``representation.py``) is described without expanding it."""
    zeros = zeros or classify_zeros(model)
    if model.factored_graph is not None:
        return _describe_factored(model, zeros, ops, forces)
    functions = {}
    counted = all_function_counts(model) if ops else {}
    texts: dict[se.Basic, str] = {}
    for indices, expr in model.functions():
        name = function_name(indices)
        info = zeros[name]
        if expr not in texts:
            texts[expr] = str(expr)
        entry: dict[str, Any] = {"expression": texts[expr], "zero": info.zero,
                                 "class": info.kind, "reason": info.reason}
        if ops:
            entry["ops"] = counted[expr].as_dict()
        functions[name] = entry
    result = _header(model)
    result["functions"] = functions
    result["actuators"] = actuator_summary(model)
    if ops and forces:
        result["F"] = {f"F{i}": {"expression": str(f)}
                       for i, f in enumerate(force_expressions(model), 1)}
    if ops:
        result["F_ops"] = forces_ops(model, counted)
    return result
