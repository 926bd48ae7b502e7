"""Which dynamic functions are identically zero, and why (paper, Eqs. 5, 6 and §3).

Every function gets one class, the first that applies:

* ``eq5`` — D_ijk ≡ 0 for i = j > k (Eq. 5), and D_iii; with D_ijk = D_ikj also i = k > j.
  Equivalently i = max(j, k): such functions "do not exist physically for any arm".
* ``eq6`` — D_ijk ≡ 0 when joint min(j, k) is prismatic (Eq. 6, j linear and j ≤ k, with
  D_ijk = D_ikj): U_pjk vanishes because a translation's derivative operator kills the
  last row of every later transform.
* ``geometry`` — zero by the kinematic geometry: for any inertial values, given the joint
  types, lengths, twists and the direction of gravity.
* ``inertial_zeros`` — zero because inertial parameters are written as 0 (a centre-of-mass
  component, a product of inertia): with those made nonzero it is not zero. Seven of the
  paper's 35 Stanford zeros (D36, D56, D6, D356, D366, D466, D566) rest on link 6's centre of
  mass lying on z.
* ``symmetry`` — zero only once the declared parameter symmetries (e.g. link 5 COM on z,
  Ixx = Iyy) are applied.
* ``parameters`` — zero for these numeric values only (numeric mode).
* ``nonzero``.

What a zero rests on (``ZeroInfo.rests_on``: the zero inertial parameters and the declared
symmetries it needs) is found with probe directions: the arm's numbers for its kinematics,
and as its only inertial parameters one symbol per pseudo-inertia entry written as zero and
one per declared symmetry (a perturbation that breaks it). The functions are linear in the
pseudo-inertia entries (Eqs. 2–4), so a zero rests on exactly the symbols whose direction
makes it nonzero, tested in exact arithmetic at random points (:func:`zero_causes`).

A ``factored`` model (``representation.py``) is classified without expanding anything
(:func:`classify_factored`): each function is tested by exact arithmetic at random points
(``identity.py``), with the Schwartz–Zippel bound of a false zero in ``ZeroInfo.bound``.

The classes' labels, colours and descriptions are in :mod:`app.dynamics.vocabulary`.
"""

from __future__ import annotations

import dataclasses
import random
from dataclasses import dataclass

import symengine as se

from app.dynamics.arm import Arm, Joint
from app.dynamics.identity import ZeroTest
from app.dynamics.model import (
    DerivedModel,
    all_function_indices,
    canonical_indices,
    derive,
    function_name,
)
from app.dynamics.parameters import (
    ENTRY_DEFINITIONS,
    arm_parameters,
    pseudo_inertia_structure,
)
from app.dynamics.representation import Factored
from app.dynamics.vocabulary import ZeroClass


@dataclass(frozen=True)
class ZeroInfo:
    """The class of one function and a sentence saying why."""

    kind: ZeroClass
    reason: str
    rests_on: tuple[str, ...] = ()
    """The zero inertial parameters and declared symmetries it needs (empty for eq5, eq6,
    geometry: those hold whatever the inertial values)."""
    evidence: str = "expansion"
    """How the verdict was reached: ``expansion`` (the canonical expanded form is exactly 0
    or not: the expanded path), or for a factored model the sentence of ``identity.ZeroTest``
    (exact random points, with the Schwartz–Zippel bound of a false zero)."""
    bound: float = 0.0
    """Probability that a nonzero function was reported zero (0: certain)."""

    @property
    def zero(self) -> bool:
        return self.kind != "nonzero"


def zero_by_equation_5(i: int, j: int, k: int) -> bool:
    """Eq. 5: D_ijk ≡ 0 for i = j > k, D_iii ≡ 0, and (D_ijk = D_ikj) i = k > j."""
    return i == max(j, k)


def zero_by_equation_6(arm: Arm, j: int, k: int) -> bool:
    """Eq. 6: D_ijk ≡ 0 when the joint min(j, k) is prismatic."""
    return arm.joints[min(j, k) - 1].type == "P"


def without_symmetries(arm: Arm) -> Arm:
    """The same arm with no declared symmetries."""
    joints = tuple(joint.model_copy(update={"symmetry": ()}) for joint in arm.joints)
    return arm.model_copy(update={"joints": joints})


def _symmetry_text(arm: Arm) -> str:
    claims = [f"link {i}: {', '.join(j.symmetry)}" for i, j in enumerate(arm.joints, 1)
              if j.symmetry]
    return "; ".join(claims)


def classify_zeros(model: DerivedModel, *, symbolic: DerivedModel | None = None,
                   unsymmetric: DerivedModel | None = None) -> dict[str, ZeroInfo]:
    """The class of every function of ``model``, by paper name (both orders of j, k).

    ``symbolic`` and ``unsymmetric`` are the symbolic derivations of the arm with and without
    its declared symmetries; they are derived here when not given.
    """
    arm = model.arm
    has_symmetries = any(joint.symmetry for joint in arm.joints)
    if model.factored_graph is not None:
        return classify_factored(model)
    path = model.representation
    if symbolic is None:
        symbolic = model if model.mode == "symbolic" else derive(arm, "symbolic",
                                                                representation=path)
    if unsymmetric is None and has_symmetries:
        unsymmetric = derive(without_symmetries(arm), "symbolic", representation=path)
    flag = lambda other, name: se.Integer(0) if other.is_zero(name) else se.Integer(1)
    result: dict[str, ZeroInfo] = {}
    for indices, expr in model.functions():
        name = function_name(indices)
        result[name] = _classify(arm, indices, expr, flag(symbolic, name),
                                 flag(unsymmetric, name) if unsymmetric else None)
    candidates = [name for name, info in result.items() if info.kind in ("geometry", "symmetry")]
    causes = zero_causes(arm, candidates)
    for name in candidates:
        info, rests_on = result[name], causes[name]
        if info.kind == "geometry" and rests_on:
            info = ZeroInfo("inertial_zeros", "zero because inertial parameters are written as "
                                              f"zero: {'; '.join(rests_on)}")
        elif info.kind == "symmetry" and rests_on:
            claims = [r for r in rests_on if r.endswith("(declared)")]
            zeros = [r for r in rests_on if not r.endswith("(declared)")]
            info = ZeroInfo("symmetry", f"zero by the declared symmetries ({'; '.join(claims)})"
                            + (f", and inertial parameters written as zero: {'; '.join(zeros)}"
                               if zeros else ""))
        result[name] = dataclasses.replace(info, rests_on=tuple(rests_on))
    return result


_PROBE_SEED = 20260101


def _perturbations(joint: Joint, index: int) -> tuple[dict[str, se.Basic], dict[str, str]]:
    """Link ``index``'s probe entries {entry: expression in probe symbols} and {probe symbol:
    what it stands for}: a symbol per pseudo-inertia entry written as zero, and per declared
    symmetry a symbol times the (generic) change of each entry when only it is dropped."""
    bare = joint.model_copy(update={"symmetry": ()})
    structure = pseudo_inertia_structure(bare, index)
    entries: dict[str, se.Basic] = {name: se.Integer(0) for name in structure}
    meaning: dict[str, str] = {}
    for name, expression in structure.items():
        if expression == 0:
            symbol = se.Symbol(f"{name}{index}")
            entries[name] += symbol
            meaning[str(symbol)] = f"link {index}: {ENTRY_DEFINITIONS[name]} = 0"
    symmetric = pseudo_inertia_structure(joint, index)
    generator = random.Random(_PROBE_SEED + index)
    for claim in joint.symmetry:
        others = tuple(c for c in joint.symmetry if c != claim)
        without = pseudo_inertia_structure(joint.model_copy(update={"symmetry": others}), index)
        symbols = set().union(*(e.free_symbols for e in without.values()))
        point = {sym: se.RealDouble(generator.uniform(0.5, 2.0)) for sym in symbols}
        change = {name: float(se.expand((without[name] - symmetric[name]).xreplace(point)))
                  for name in structure}
        if any(abs(c) > 1e-12 for c in change.values()):
            symbol = se.Symbol(f"sym{index}_{len(meaning)}")
            meaning[str(symbol)] = f"link {index}: {claim} (declared)"
            for name, c in change.items():
                if abs(c) > 1e-12:
                    entries[name] += se.RealDouble(c) * symbol
    return entries, meaning


def zero_causes(arm: Arm, names: list[str], factored: Factored | None = None
                ) -> dict[str, list[str]]:
    """For each function in ``names`` (zero for ``arm``), the zero inertial parameters and
    declared symmetries it rests on; [] when it is zero whatever the inertial values
    (kinematic geometry).

    The functions are linear in the pseudo-inertia entries (Eqs. 2–4), so a zero rests on a
    probe symbol exactly when it is nonzero with the pseudo-inertias set to that symbol's
    direction alone (the arm's kinematics and gravity, no rotor): tested in exact arithmetic
    at random points of the factored graph (``identity.py``), for either representation.
    (An expanded probe in floating point kept round-off residues such as 2.2e-16 S5 C5 Jxy5
    as a dependence.)"""
    if not names:
        return {}
    factored = factored or Factored(arm)
    keys = list(dict.fromkeys(canonical_indices(tuple(int(c) for c in name[1:])) for name in names))
    # a function of indices I involves only links p >= max(I) (Eqs. 2-4): probe those only
    first = min(max(key) for key in keys)
    found: dict[tuple[int, ...], list[tuple[str, str]]] = {key: [] for key in keys}
    for index, joint in enumerate(arm.joints, start=1):
        if index < first:
            continue
        relevant = [k for k in keys if max(k) <= index]
        entries, meaning = _perturbations(joint, index)
        for symbol_name, what in meaning.items():
            symbol = se.Symbol(symbol_name)
            direction = {name: float(se.diff(expr, symbol)) for name, expr in entries.items()}
            tests = factored.test(relevant, factored.probe_setting({index: direction}))
            for key in relevant:
                if not tests[key].zero:
                    found[key].append((symbol_name, what))
    canonical = {name: canonical_indices(tuple(int(c) for c in name[1:])) for name in names}
    return {name: [what for _, what in sorted(found[canonical[name]])] for name in names}


def _classify(arm: Arm, indices: tuple[int, ...], expr, symbolic_expr, unsymmetric_expr
              ) -> ZeroInfo:
    if len(indices) == 3:
        i, j, k = indices
        if zero_by_equation_5(i, j, k):
            which = ("D_iii" if i == j == k else "i = j > k" if i == j
                     else "i = k > j, D_ijk = D_ikj")
            return ZeroInfo("eq5", f"Eq. 5 ({which}): does not exist physically for any arm")
        if zero_by_equation_6(arm, j, k):
            m = min(j, k)
            return ZeroInfo("eq6", f"Eq. 6: joint {m} is prismatic and {m} = min(j, k), so "
                                   f"U_p{j}{k} = 0")
    if expr != 0:
        return ZeroInfo("nonzero", "nonzero")
    if symbolic_expr != 0:
        return ZeroInfo("parameters", "zero for these numeric parameter values, not for the "
                                      "arm's structure (nonzero with parameters as symbols)")
    if unsymmetric_expr is not None and unsymmetric_expr != 0:
        return ZeroInfo("symmetry", f"zero by the declared symmetries ({_symmetry_text(arm)})")
    return ZeroInfo("geometry", "zero by the arm's kinematic geometry (joint types, lengths, "
                                "twists, gravity direction): it cancels identically whatever "
                                "the inertial parameters")


# ------------------------------------------------------------------ factored models


def classify_factored(model: DerivedModel) -> dict[str, ZeroInfo]:
    """:func:`classify_zeros` of a factored model without expanding it (``identity.py``):
    the same classes, each function tested by exact arithmetic at random points in the
    model's own mode (numeric: the arm's values; symbolic: every parameter random), the
    zero ones again with parameters random (``parameters``), without the declared
    symmetries (``symmetry``), and per probe direction for what they rest on."""
    arm, factored = model.arm, model.factored_graph
    assert factored is not None
    own = model.D_ij.zeros.tests  # type: ignore[attr-defined]
    keys = factored.functions.keys()

    def by_index(key: tuple[int, ...]) -> bool:
        return len(key) == 3 and (zero_by_equation_5(*key) or zero_by_equation_6(arm, *key[1:]))

    zero = [k for k in keys if own[k].zero and not by_index(k)]
    own_setting = (factored.values_setting(arm) if model.mode == "numeric"
                   else factored.structure_setting())
    tests = dict(own)
    for key in zero:
        tests[key] = factored.tester.confirm(key, own_setting, own[key])
    zero = [k for k in zero if tests[k].zero]
    structure = (factored.test(zero, factored.structure_setting())
                 if model.mode == "numeric" else {k: tests[k] for k in zero})
    unsymmetric: dict[tuple[int, ...], ZeroTest] = {}
    if any(joint.symmetry for joint in arm.joints):
        table = arm_parameters(without_symmetries(arm), "symbolic")
        unsymmetric = factored.test([k for k in zero if structure[k].zero],
                                    factored.structure_setting(table))
    verdict = lambda test: se.Integer(0) if test is None or test.zero else se.Integer(1)
    result: dict[str, ZeroInfo] = {}
    for indices in all_function_indices(model.n):
        key = canonical_indices(indices)
        test = tests[key]
        info = _classify(arm, indices, verdict(test), verdict(structure.get(key)),
                         verdict(unsymmetric.get(key)) if unsymmetric else None)
        if info.kind not in ("eq5", "eq6"):
            info = dataclasses.replace(info, evidence=test.evidence(), bound=test.bound)
        result[function_name(indices)] = info
    candidates = [name for name, info in result.items() if info.kind in ("geometry", "symmetry")]
    causes = zero_causes(arm, candidates, factored)
    for name in candidates:
        info, rests_on = result[name], causes[name]
        if info.kind == "geometry" and rests_on:
            info = dataclasses.replace(info, kind="inertial_zeros", reason=(
                "zero because inertial parameters are written as zero: " + "; ".join(rests_on)))
        elif info.kind == "symmetry" and rests_on:
            claims = [r for r in rests_on if r.endswith("(declared)")]
            zeros = [r for r in rests_on if not r.endswith("(declared)")]
            info = dataclasses.replace(info, reason=(
                f"zero by the declared symmetries ({'; '.join(claims)})"
                + (f", and inertial parameters written as zero: {'; '.join(zeros)}"
                   if zeros else "")))
        result[name] = dataclasses.replace(info, rests_on=tuple(rests_on))
    return result


def zero_names(info: dict[str, ZeroInfo]) -> list[str]:
    """Names of the zero functions, in the paper's order."""
    return [name for name, item in info.items() if item.zero]
