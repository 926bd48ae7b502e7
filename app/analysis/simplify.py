"""Simplification inside a function: drop its insignificant monomials (paper, §3–4).

A D function in canonical form is a sum of monomials in S_i, C_i, d_i. Over a set of samples
(the workspace, "without making any assumption on the motion", or a motion) each monomial
has a value; greedy dropping removes the monomial whose removal raises the worst error least
while the rest keep the target accuracy (greedy adding is tried too; the smaller set is kept)

    accuracy = 1 − max |f − f_kept| / max |f|     (over the samples),

with the original coefficients (nothing refitted: the kept terms are terms of the exact
function). The worst pointwise relative error max |f − f_kept| / |f| is reported too.

The representation matters: with C_i² → 1 − S_i² (the canonical form) the monomials of a
function like the Stanford D11 do not cancel each other, so few carry most of its value; the
other choice, S_i² → 1 − C_i², is tried as well and the one needing fewer operations is kept.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import symengine as se

from app.analysis.basis import Basis, bases
from app.analysis.codegen import (
    FORM_LABELS,
    GeneratedCode,
    build_program,
    exact_force_counts,
    force_polynomials,
    force_program,
    generate,
)
from app.analysis.error_bound import (
    Box,
    ErrorBound,
    Forces,
    Maximum,
    error_along,
    error_over_box,
    largest_trig,
    model_forces,
    monomial_bound,
)
from app.analysis.horner import polynomial
from app.analysis.motion import Samples
from app.analysis.results import ModelError, SimplifiedFunction, SimplifyReport
from app.analysis.significance import kept_terms, term_values
from app.dynamics.actuators import sign, sign_symbols
from app.dynamics.canonical import canonical, reduce_unit_pairs
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate, joint_variables
from app.dynamics.model import (
    DerivedModel,
    canonical_function_name,
    function_name,
    parse_function_name,
    rate_symbols,
)
from app.dynamics.printing import as_latex, as_mathml, as_text


class SimplifyError(FieldError):
    """Bad simplification input at its field (``("accuracy",)``, ``("function",)``)."""


@dataclass(frozen=True)
class Simplified:
    """One function, exact and with its insignificant monomials dropped."""

    name: str
    exact: se.Basic
    simplified: se.Basic
    representation: str  # "S^2" (C² eliminated) or "C^2" (S² eliminated)
    monomials_exact: int
    monomials_kept: int
    accuracy: float  # 1 − max error / peak over the samples
    max_error: float
    worst_pointwise: float


def _alternative(expr: se.Basic, model: DerivedModel) -> se.Basic:
    """The function with S_i² → 1 − C_i² (C_i kept to any power, S_i at most to the first)."""
    pairs = [(v.sin, v.cos) for v in model.params.variables if v.type == "R"]
    return reduce_unit_pairs(expr, pairs)


def monomial_columns(expr: se.Basic, variables: list[se.Symbol], inputs: np.ndarray
                     ) -> tuple[list[se.Basic], np.ndarray]:
    """The monomials of ``expr`` in ``variables`` and their values (N, K), coefficients
    included, with ``inputs`` (N, len(variables)) the variables' values."""
    terms, columns = [], []
    for exponents, coefficient in polynomial(expr, variables).items():
        value = np.full(len(inputs), float(coefficient))
        term = coefficient
        for k, power in enumerate(exponents):
            if power:
                value = value * inputs[:, k] ** power
                term = term * variables[k] ** power
        terms.append(term)
        columns.append(value)
    return terms, (np.stack(columns, axis=1) if columns else np.zeros((len(inputs), 0)))


def monomial_values(model: DerivedModel, expr: se.Basic, q: np.ndarray
                    ) -> tuple[list[se.Basic], np.ndarray]:
    """The monomials of a D function and their values along q (N, K)."""
    inputs = joint_variables(model, np.asarray(q, float))  # (N, len(variables))
    return monomial_columns(expr, model.variables, inputs)


def _accuracy(f: np.ndarray, kept: np.ndarray, peak: float) -> float:
    return 1 - float(np.abs(f - kept).max()) / peak


def greedy_dropping(values: np.ndarray, accuracy: float) -> list[int]:
    """Columns of ``values`` (N, K) left after greedy dropping: repeatedly drop the monomial
    whose removal hurts least while 1 − max|f − kept| / max|f| stays ≥ ``accuracy``.

    Dropping (backward) keeps groups of monomials that cancel each other together, which
    adding one at a time (forward) cannot see."""
    f = values.sum(axis=1)
    peak = float(np.abs(f).max()) if len(f) else 0.0
    kept = list(range(values.shape[1]))
    if peak == 0.0:
        return []
    dropped_sum = np.zeros_like(f)
    while kept:
        errors = np.abs(dropped_sum[:, None] + values[:, kept]).max(axis=0)
        best = int(np.argmin(errors))
        if 1 - errors[best] / peak < accuracy:
            break
        dropped_sum = dropped_sum + values[:, kept[best]]
        kept.pop(best)
    return kept


def greedy_adding(values: np.ndarray, accuracy: float) -> list[int]:
    """Columns chosen by greedy forward selection until the accuracy is reached."""
    f = values.sum(axis=1)
    peak = float(np.abs(f).max()) if len(f) else 0.0
    chosen: list[int] = []
    if peak == 0.0:
        return chosen
    current = np.zeros_like(f)
    remaining = list(range(values.shape[1]))
    while remaining and _accuracy(f, current, peak) < accuracy:
        residual = (f - current)[:, None] - values[:, remaining]
        best = remaining[int(np.argmin(np.abs(residual).max(axis=0)))]
        chosen.append(best)
        remaining.remove(best)
        current = current + values[:, best]
    return chosen


def greedy_selection(values: np.ndarray, accuracy: float) -> list[int]:
    """The smaller of the greedy dropping and greedy adding selections."""
    candidates = [greedy_dropping(values, accuracy), greedy_adding(values, accuracy)]
    return min(candidates, key=len)


def _measure(f: np.ndarray, kept: np.ndarray) -> tuple[float, float, float]:
    peak = float(np.abs(f).max()) if len(f) else 0.0
    error = np.abs(f - kept)
    max_error = float(error.max()) if len(f) else 0.0
    scale = np.abs(f)
    meaningful = scale > 1e-12 * max(peak, 1e-300)
    pointwise = float((error[meaningful] / scale[meaningful]).max()) if meaningful.any() else 0.0
    return (1 - max_error / peak if peak > 0 else 1.0), max_error, pointwise


def simplify_function(model: DerivedModel, name: str, samples: Samples,
                      accuracy: float = 0.95) -> Simplified:
    """Drop the insignificant monomials of one D function to the target ``accuracy``."""
    if model.mode != "numeric":
        raise ValueError("model: simplification needs the numeric model")  # a caller's bug
    if not 0 < accuracy <= 1:
        raise SimplifyError(("accuracy",), "must lie in (0, 1]")
    try:
        indices = parse_function_name(name, model.n)
    except ValueError as error:
        raise SimplifyError(("function",), str(error)) from None
    exact = model.function(name)
    best = None
    for representation, expr in (("S^2", exact), ("C^2", _alternative(exact, model))):
        terms, values = monomial_values(model, expr, samples.q)
        chosen = greedy_selection(values, accuracy)
        kept = se.Add(*[terms[k] for k in chosen]) if chosen else se.Integer(0)
        f = values.sum(axis=1)
        acc, max_error, pointwise = _measure(f, values[:, chosen].sum(axis=1))
        candidate = Simplified(function_name(indices), exact, kept, representation, len(terms),
                               len(chosen), acc, max_error, pointwise)
        cost = _expr_ops(model, kept, search=0)  # a quick comparison
        if best is None or (cost["mul"] + cost["add"], len(chosen)) < best[0]:
            best = ((cost["mul"] + cost["add"], len(chosen)), candidate)
    return best[1]


def _expr_ops(model: DerivedModel, expr: se.Basic, search: int | None = None
              ) -> dict[str, int]:
    """Operations of the generated code for one expression."""
    return build_program(model, [expr], ["f"], search=search).ops.as_dict()


def simplified_model(model: DerivedModel, functions: dict[str, se.Basic]) -> DerivedModel:
    """The model with some functions replaced (simplified), everything else as derived."""
    D_ij, D_ijk, D_i = dict(model.D_ij), dict(model.D_ijk), dict(model.D_i)
    pairs = model.params.unit_pairs
    for name, expr in functions.items():
        i = parse_function_name(name, model.n)
        if len(i) == 2:
            D_ij[(min(i), max(i))] = canonical(expr, pairs)
        elif len(i) == 3:
            D_ijk[(i[0], min(i[1:]), max(i[1:]))] = canonical(expr, pairs)
        else:
            D_i[i[0]] = canonical(expr, pairs)
    return dataclasses.replace(model, D_ij=D_ij, D_ijk=D_ijk, D_i=D_i,
                               timings={**model.timings, "simplified": 1.0}, exact=False)


def _function_entry(model: DerivedModel, result: Simplified) -> SimplifiedFunction:
    return {
        "function": result.name,
        "exact": as_text(result.exact), "simplified": as_text(result.simplified),
        "latex": {"exact": as_latex(result.exact), "simplified": as_latex(result.simplified)},
        "mathml": {"exact": as_mathml(result.exact),
                   "simplified": as_mathml(result.simplified)},
        "representation": result.representation,
        "monomials": {"exact": result.monomials_exact, "kept": result.monomials_kept},
        "accuracy": {"relative_to_peak": result.accuracy, "max_error": result.max_error,
                     "worst_pointwise_relative_error": result.worst_pointwise},
        "ops": {"exact": _expr_ops(model, result.exact),
                "simplified": _expr_ops(model, result.simplified)},
    }


def function_of_q(model: DerivedModel, expr: se.Basic) -> Forces:
    """One D function (of q only) as a model for error_bound: (q, q̇, q̈) → (N, 1)."""
    compiled = se.Lambdify(model.variables, [expr])

    def value(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        inputs = joint_variables(model, np.asarray(q, float))
        return np.asarray(compiled(inputs)).reshape(len(inputs), -1)

    return value


def _error(exact: Forces, approximate: Forces, samples: Samples, box: Box | None
           ) -> ModelError:
    if box is None:
        return error_along(exact, approximate, samples).as_dict()
    return error_over_box(exact, approximate, box, samples).as_dict()


def simplify_report(model: DerivedModel, function: str | None, samples: Samples,
                    accuracy: float = 0.95, box: Box | None = None) -> SimplifyReport:
    """One function simplified, or every nonzero function and the force equations built
    from the simplified functions (their accuracy along the samples, and op counts).

    ``error``: the worst error over ``box`` (the workspace the samples were drawn from), found
    by search (error_bound.py), or along the samples (a motion) when there is no box."""
    if function is not None:
        result = simplify_function(model, function, samples, accuracy)
        error = _error(function_of_q(model, result.exact),
                       function_of_q(model, result.simplified), samples, box)
        return {"target_accuracy": accuracy, "samples": len(samples.q),
                **_function_entry(model, result), "error": error}
    if model.representation == "factored":
        # every function would be expanded, which a dense arm's budget refuses for most: the
        # error names the arm (the user gave no function), not an internal "function: D11"
        raise FieldError(("arm",), f"{model.representation_reason}; its functions cannot "
                         "all be simplified one by one: name one function (--function / "
                         "\"function\"), or ask for the significance ranking or the exact "
                         "code (Newton–Euler), which need no expansion")
    distinct = {}
    for indices, expr in model.functions():
        name = function_name(indices)
        key = canonical_function_name(indices)  # D21 is D12, D132 is D123
        if expr != 0 and key not in distinct:
            distinct[key] = name
    results = {name: simplify_function(model, name, samples, accuracy)
               for name in distinct.values()}
    reduced = simplified_model(model, {n: r.simplified for n, r in results.items()})
    exact_F = evaluate(model, samples.q, samples.qd, samples.qdd).F
    simple_F = evaluate(reduced, samples.q, samples.qd, samples.qdd).F
    peaks = np.abs(exact_F).max(axis=0)
    errors = np.abs(exact_F - simple_F).max(axis=0)
    return {
        "target_accuracy": accuracy, "samples": len(samples.q),
        "functions": {n: _function_entry(model, r) for n, r in results.items()},
        "forces": {f"F{i + 1}": {"accuracy": float(1 - errors[i] / peaks[i]) if peaks[i] else 1.0}
                   for i in range(model.n)},
        "ops": {**exact_force_counts(model), "simplified": force_program(reduced).ops.as_dict()},
        "error": _error(model_forces(model), model_forces(reduced), samples, box),
    }


@dataclass(frozen=True)
class SimplifiedForces:
    """F_1..F_n with their insignificant sub-terms (monomials) dropped, in ``basis``."""

    polynomials: list[se.Basic]
    basis: Basis
    monomials_exact: int
    monomials_kept: int
    threshold: float
    program: Any = None
    """The program :func:`simplify_forces` chose the basis by (Horner in the fixed orders,
    ``build_program(search=0)``), kept so that a sweep of models can count each without
    factoring it again; None where the polynomials were changed after."""


def _basis_inputs(model: DerivedModel, basis: Basis, samples: Samples) -> np.ndarray:
    """Values of the basis variables, then q̇, q̈ and sign(q̇), along the samples (N, m)."""
    return _inputs(basis, samples.q, samples.qd, samples.qdd)


def _inputs(basis: Basis, q, qd, qdd) -> np.ndarray:
    qd = np.asarray(qd, float)
    return np.concatenate([basis.values(np.asarray(q, float)), qd, np.asarray(qdd, float),
                           sign(qd)], axis=1)


def _variables(model: DerivedModel, basis: Basis) -> list[se.Symbol]:
    """The variables of the force polynomials in ``basis``: its symbols, qd, qdd, sgn."""
    qd, qdd = rate_symbols(model.n)
    return basis.symbols + qd + qdd + sign_symbols(model.n)


def force_monomial_values(model: DerivedModel, forces: list[se.Basic], samples: Samples,
                          basis: Basis) -> list[tuple[list[se.Basic], np.ndarray]]:
    """Per F_i (written in ``basis``), its monomials and their values along the samples."""
    variables = _variables(model, basis)
    inputs = _basis_inputs(model, basis, samples)
    return [monomial_columns(force, variables, inputs) for force in forces]


def _drop_subterms(model: DerivedModel, forces: list[se.Basic], samples: Samples,
                   threshold: float, basis: Basis) -> SimplifiedForces:
    kept_polys, total, kept_count = [], 0, 0
    for terms, values in force_monomial_values(model, forces, samples, basis):
        f = values.sum(axis=1)
        peak = float(np.abs(f).max()) if len(f) else 0.0
        shares = np.abs(values).max(axis=0) / peak if peak > 0 else np.zeros(len(terms))
        keep = [t for t, s in zip(terms, shares) if s >= threshold]
        kept_polys.append(se.Add(*keep) if keep else se.Integer(0))
        total += len(terms)
        kept_count += len(keep)
    return SimplifiedForces(kept_polys, basis, total, kept_count, threshold)


def simplify_forces(model: DerivedModel, samples: Samples, threshold: float,
                    forces: list[se.Basic] | None = None, *, quick: bool = False
                    ) -> SimplifiedForces:
    """Drop every sub-term (monomial) of each F_i whose peak |value| along the samples is
    below ``threshold`` × peak |F_i| — the significance criterion applied inside the
    functions, as Armstrong, Khatib & Burdick (1986) did for the PUMA at 1 %.

    Sub-terms depend on the variables they are written in: each basis of
    ``basis.bases(model)`` is tried and the one whose program is cheapest kept.
    """
    forces = forces if forces is not None else force_polynomials(model)
    names = [f"F{i}" for i in range(1, model.n + 1)]
    best = None
    for basis in bases(model):
        candidate = _drop_subterms(model, [basis.convert(f) for f in forces], samples,
                                   threshold, basis)
        program = build_program(model, candidate.polynomials, names, basis=basis, search=0,
                                quick=quick)
        ops = program.ops
        if best is None or ops.mul + ops.add < best[0]:
            best = (ops.mul + ops.add, dataclasses.replace(
                candidate, program=None if quick else program))
    return best[1]


def forces_accuracy(model: DerivedModel, simplified: SimplifiedForces, samples: Samples,
                    exact: np.ndarray | None = None) -> dict[str, dict[str, float]]:
    """Max and RMS error of simplified F_i along the samples relative to the exact peak
    (``exact``: the exact F (N, n) when already known)."""
    compiled = se.Lambdify(_variables(model, simplified.basis), simplified.polynomials,
                           cse=True)
    inputs = _basis_inputs(model, simplified.basis, samples)
    values = np.asarray(compiled(inputs)).reshape(len(inputs), -1)
    if exact is None:
        exact = evaluate(model, samples.q, samples.qd, samples.qdd).F
    result = {}
    for i in range(model.n):
        peak = float(np.abs(exact[:, i]).max())
        error = exact[:, i] - values[:, i]
        result[f"F{i + 1}"] = {
            "max": float(np.abs(error).max()) / peak if peak > 0 else 0.0,
            "rms": float(np.sqrt(np.mean(error**2))) / peak if peak > 0 else 0.0,
        }
    return result


def simplify_at_threshold(model: DerivedModel, samples: Samples, threshold: float, *,
                          quick: bool = False) -> SimplifiedForces:
    """The simplified model at ε: the terms of share ≥ ε along the samples, then, inside
    them, the sub-terms of share ≥ ε (what `termscope codegen --threshold` generates)."""
    kept = kept_terms(term_values(model, samples), threshold)
    return simplify_forces(model, samples, threshold, force_polynomials(model, kept),
                           quick=quick)


def simplified_forces(model: DerivedModel, simplified: SimplifiedForces) -> Forces:
    """The simplified F̂_1..F̂_n as a function of (q, q̇, q̈), compiled once."""
    compiled = se.Lambdify(_variables(model, simplified.basis), simplified.polynomials,
                           cse=True)

    def forces(q: np.ndarray, qd_: np.ndarray, qdd_: np.ndarray) -> np.ndarray:
        inputs = _inputs(simplified.basis, q, qd_, qdd_)
        return np.asarray(compiled(inputs)).reshape(len(inputs), -1)

    return forces


def simplified_error(model: DerivedModel, simplified: SimplifiedForces, samples: Samples,
                     box: Box | None, peaks: list[Maximum] | None = None) -> ErrorBound:
    """The worst error of the simplified F over ``box`` (searched, seeded by ``samples``), or
    along ``samples`` when there is no box (a motion): error_bound.py."""
    approximate = simplified_forces(model, simplified)
    if box is None:
        return error_along(model_forces(model), approximate, samples)
    error = error_over_box(model_forces(model), approximate, box, samples, peaks=peaks)
    return dataclasses.replace(error, bound=simplified_bound(model, simplified, box,
                                                             error.peaks))


def _largest_values(model: DerivedModel, basis: Basis, box: Box) -> list[float]:
    """The largest |value| over the box of each basis variable, then of q̇, q̈ and sign(q̇)."""
    largest = []
    for variable in basis.variables:
        index = [j - 1 for j in variable.joints]
        low = float(box.low[index].sum()) + variable.offset
        high = float(box.high[index].sum()) + variable.offset
        largest.append(max(abs(low), abs(high)) if variable.kind == "length"
                       else largest_trig(variable.kind, low, high))
    return (largest + [float(v) for v in box.velocity] + [float(a) for a in box.acceleration]
            + [1.0] * model.n)


def simplified_bound(model: DerivedModel, simplified: SimplifiedForces, box: Box,
                     peaks: list[float]) -> float | None:
    """A proven upper bound of the simplified F's worst error over ``box``: F − F̂ written
    out (the dropped terms and sub-terms), each monomial at its largest over the box
    (error_bound.monomial_bound); ``peaks``: attained max |F_i| (the search's)."""
    variables = _variables(model, simplified.basis)
    exact = [simplified.basis.convert(f) for f in force_polynomials(model)]
    dropped = [polynomial(se.expand(f - f_hat), variables)
               for f, f_hat in zip(exact, simplified.polynomials)]
    return monomial_bound(dropped, _largest_values(model, simplified.basis, box), peaks)


def error_text(error: ErrorBound) -> str:
    """One line for a code header: the worst error, its joint and the box (or the motion)."""
    if error.box is None:
        where = f"along the motion ({error.samples} samples)"
    else:
        v, a = error.box.velocity, error.box.acceleration
        bound = lambda x: f"{x[0]:g}" if np.all(x == x[0]) else "[" + ", ".join(
            f"{u:g}" for u in x) + "]"
        where = (f"over the box q in the joint limits, |qd| <= {bound(v)}, |qdd| <= "
                 f"{bound(a)} (searched: {error.samples} samples, {error.starts} local "
                 f"searches per joint)")
    bound = (f"; proven bound {error.bound:.2%} (monomial by monomial)"
             if error.bound is not None else "")
    return (f"worst error {error.worst:.2%} of max |F_{error.joint}| (joint {error.joint}) "
            f"{where}{bound}")


def exact_instead(why: str, exact: dict[str, Any]) -> str:
    """The note of a simplified model that is not built or would cost no less than the exact
    one: ``why``, then that the exact model is answered (error 0); ``exact``: the exact F's
    counts as ``codegen.exact_force_counts`` gives them."""
    ops = exact["exact"]
    return (f"{why}: the exact model is generated instead ({ops['mul']} mul, {ops['add']} "
            f"add, {FORM_LABELS[exact['exact_form']]}; error 0)")


def simplified_code(model: DerivedModel, samples: Samples, threshold: float, *,
                    lang: str = "c", description: str = "", box: Box | None = None,
                    reduced: SimplifiedForces | None = None,
                    error: ErrorBound | None = None) -> GeneratedCode:
    """Generated code of the model at ``threshold`` (:func:`simplify_at_threshold`, or
    ``reduced`` if given), its header and ``error`` giving the worst error over ``box`` (or
    along ``samples`` without a box).

    Never costlier than the exact model: a dense arm (factored representation: its functions
    are not expanded, so no terms can be dropped) and a simplified model whose program costs
    at least the exact one's (mul + add; a many-joint arm, where Newton–Euler beats any closed
    form) get the exact model, with a ``note`` saying why."""
    if model.representation == "factored":
        return _exact_code(model, lang, description, exact_instead(
            f"no simplified model at threshold {threshold:g}: {model.representation_reason}",
            exact_force_counts(model)))
    reduced = reduced or simplify_at_threshold(model, samples, threshold)
    error = error or simplified_error(model, reduced, samples, box)
    text = f"terms and sub-terms of share >= {threshold:g} kept; {error_text(error)}"
    code = generate(model, lang=lang, polynomials=reduced.polynomials, basis=reduced.basis,
                    description="; ".join(filter(None, [text, description])))
    exact = exact_force_counts(model)
    if code.ops["mul"] + code.ops["add"] >= exact["exact"]["mul"] + exact["exact"]["add"]:
        return _exact_code(model, lang, description, exact_instead(
            f"the simplified model at threshold {threshold:g} would cost {code.ops['mul']} "
            f"mul, {code.ops['add']} add, no less than the exact model", exact))
    return dataclasses.replace(code, error=error.as_dict())


def _exact_code(model: DerivedModel, lang: str, description: str, note: str
                ) -> GeneratedCode:
    code = generate(model, lang=lang, description="; ".join(filter(None, [note, description])))
    return dataclasses.replace(code, note=note)
