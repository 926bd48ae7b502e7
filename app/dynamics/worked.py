"""One function of the paper worked out term by term: the sum of Eq. 2, 3 or 4 on the arm.

The engine never computes D_ij, D_ijk or D_i as the paper writes them (``lagrange.py``: the
composite pseudo-inertias, the Christoffel route). A lecture needs the paper's own sum: which
links p enter it, each term Tr(U_pj J_p U_piᵀ) (or −m_p ḡ U_pi r̄_p) as the matrix products
give it and after the reduction C² → 1 − S² (``canonical.py``), which terms vanish and why,
and that the terms add up to the engine's function. :func:`worked_derivation` builds that as
plain data, printed by ``printing.py`` (nothing here parses text: the names are indices).

Why a term vanishes is read off its coefficients. A term is linear in J_p's entries:
Tr(U_a J U_bᵀ) = Σ_rs J_rs (U_aᵀ U_b)_rs, and −ḡ U_pi J_p[:, 4] weighs only m x̄, m ȳ, m z̄, m.
When every coefficient reduces to 0 the term vanishes by the geometry (joint types and axes:
Eqs. 5, 6 and §3's "basic geometry"); when the entries it weighs are zero on this arm, by the
zero pseudo-inertia entries (§3's zero parametric symbols); otherwise the weighed entries
cancel (a declared symmetry, Ixx = Iyy, or equal values).

Sizes are bounded: a dense arm's T_0^p has thousands of monomials per entry, and a trace of
two of them millions. A term whose product would pass ``budget`` monomials is listed, not
expanded, and a printed form past ``max_printed`` monomials is counted, not typeset.
"""

from __future__ import annotations

from typing import Any

import symengine as se

from app.dynamics.canonical import canonical, chop, largest_coefficient
from app.dynamics.dag import ExpansionTooLargeError
from app.dynamics.kinematics import Kinematics
from app.dynamics.lagrange import trace
from app.dynamics.model import DerivedModel, canonical_indices, function_name, parse_function_name
from app.dynamics.printing import as_latex, as_mathml, as_text, latex_name

BUDGET = 200_000
"""Largest product (monomials of U_a × of U_b × J_p's nonzero entries) a term is expanded at."""
MAX_PRINTED = 80
"""Most monomials a term is typeset with (LaTeX, MathML); past it only counted."""

ENTRY = [["Jxx", "Jxy", "Jxz", "mx"], ["Jxy", "Jyy", "Jyz", "my"],
         ["Jxz", "Jyz", "Jzz", "mz"], ["mx", "my", "mz", "m"]]
"""The name of each entry of a pseudo-inertia matrix J_p (``parameters._pseudo_inertia``)."""

_MATH = '<math xmlns="http://www.w3.org/1998/Math/MathML">{}</math>'


def _monomials(expr: se.Basic) -> int:
    return 0 if expr == 0 else len(se.Add.make_args(expr))


def _size(matrix: se.DenseMatrix) -> int:
    """The largest entry's monomials (at least 1)."""
    return max(1, *(_monomials(matrix[r, c]) for r in range(4) for c in range(4)))


def _largest(matrix: se.DenseMatrix) -> float:
    """The largest numeric coefficient in a matrix's entries (numeric mode: the size that
    round-off in a product of such matrices is relative to)."""
    return max(largest_coefficient(matrix[r, c]) for r in range(matrix.rows)
               for c in range(matrix.cols))


def printed(expr: se.Basic, max_printed: int = MAX_PRINTED) -> dict[str, Any]:
    """An expression as text, LaTeX and MathML with its monomial count; past ``max_printed``
    monomials only the count (``typeset`` False), so the answer stays small."""
    count = _monomials(expr)
    if count > max_printed:
        return {"monomials": count, "typeset": False, "text": None, "latex": None,
                "mathml": None}
    return {"monomials": count, "typeset": True, "text": as_text(expr),
            "latex": as_latex(expr), "mathml": as_mathml(expr)}


def _tok(index: str) -> str:
    """A subscript token: <mi> for the letter p, <mn> for a number."""
    tag = "mi" if index.isalpha() else "mn"
    return f"<{tag}>{index}</{tag}>"


def _sub(base: str, index: str) -> str:
    return f"<msub><mi>{base}</mi>{_tok(index)}</msub>"


def _trace_forms(kind: str, p: str, idx: tuple[int, ...]) -> tuple[str, str]:
    """LaTeX and MathML (the inner row) of one term's symbol: Tr(U_pj J_p U_piᵀ),
    Tr(U_pjk J_p U_piᵀ), −m_p ḡ U_pi r̄_p; ``p`` a link's number or "p" (digits and that
    letter only in them)."""
    i = idx[0]
    if kind == "gravity":
        latex = rf"-m_{{{p}}}\,\bar{{g}}\,U_{{{p}{i}}}\,\bar{{r}}_{{{p}}}"
        mathml = (f"<mo>−</mo>{_sub('m', p)}<mover><mi>g</mi><mo>‾</mo></mover>"
                  f"<msub><mi>U</mi><mrow>{_tok(p)}<mn>{i}</mn></mrow></msub>"
                  f"<msub><mover><mi>r</mi><mo>‾</mo></mover>{_tok(p)}</msub>")
        return latex, mathml
    inner = "".join(str(x) for x in idx[1:])
    latex = (rf"\operatorname{{Tr}}\left(U_{{{p}{inner}}}\,J_{{{p}}}\,U_{{{p}{i}}}^{{T}}"
             r"\right)")
    mathml = (f"<mi>Tr</mi><mo>(</mo><msub><mi>U</mi><mrow>{_tok(p)}<mn>{inner}</mn></mrow>"
              f"</msub>{_sub('J', p)}<msubsup><mi>U</mi><mrow>{_tok(p)}<mn>{i}</mn></mrow>"
              f"<mi>T</mi></msubsup><mo>)</mo>")
    return latex, mathml


def _sum_forms(kind: str, idx: tuple[int, ...], first: int, n: int) -> dict[str, str]:
    """The paper's sum for this function, with its range evaluated: LaTeX and MathML."""
    name = "".join(str(x) for x in idx)
    bound = {"inertia": "max(i, j)", "coriolis": "max(i, j, k)", "gravity": "i"}[kind]
    term_latex, term_mathml = _trace_forms(kind, "p", idx)
    latex = f"D_{{{name}}} = \\sum_{{p={first}}}^{{{n}}} {term_latex}"
    mathml = _MATH.format(
        f"<mrow>{_sub('D', name)}<mo>=</mo><munderover><mo>∑</mo><mrow><mi>p</mi><mo>=</mo>"
        f"<mn>{first}</mn></mrow><mn>{n}</mn></munderover>{term_mathml}</mrow>")
    return {"latex": latex, "mathml": mathml, "bound": f"p ≥ {bound} = {first}"}


def _coefficients(kind: str, kin: Kinematics, p: int, idx: tuple[int, ...], base: int
                  ) -> dict[str, se.Basic]:
    """Each J_p entry's coefficient in the term (by entry name, symmetric pairs summed),
    reduced: what the term weighs."""
    pairs = kin.params.unit_pairs
    i = idx[0]
    if kind == "gravity":
        g = se.DenseMatrix(1, 4, [*kin.params.gravity, 0])
        U = kin.U(p, i)
        row, scale = -(g * U), _largest(g) * _largest(U)
        return {ENTRY[r][3]: canonical(row[0, r], pairs, scale=scale) for r in range(4)}
    left = kin.U(p, idx[1], base=base) if kind == "inertia" else kin.U2(p, idx[1], idx[2],
                                                                         base=base)
    right = kin.U(p, i, base=base)
    K, scale = left.T * right, _largest(left) * _largest(right)
    out: dict[str, se.Basic] = {}
    for r in range(4):
        for s in range(4):
            name = ENTRY[r][s]
            out[name] = out.get(name, se.Integer(0)) + K[r, s]
    return {name: canonical(value, pairs, scale=scale) for name, value in out.items()}


def _why_zero(kind: str, kin: Kinematics, p: int, idx: tuple[int, ...], base: int
              ) -> dict[str, Any]:
    """Why a term that reduced to 0 vanishes: geometry, zero entries of J_p, or cancelling
    entries (see the module docstring)."""
    J = kin.params.J[p - 1]
    if all(J[r, s] == 0 for r in range(4) for s in range(4)):
        return {"why": "inertia", "reason": f"J_{p} = 0: link {p} has no mass", "weighed": []}
    coefficients = _coefficients(kind, kin, p, idx, base)
    weighed = [name for name, c in coefficients.items() if c != 0]
    if not weighed:
        return {"why": "geometry", "weighed": [], "reason": (
            f"geometry: every coefficient of J_{p}'s entries reduces to 0 (the joint types and "
            "axes alone make it vanish, for any masses)")}
    index = {name: (r, s) for r, row in enumerate(ENTRY) for s, name in enumerate(row)}
    values = {name: J[index[name]] for name in weighed}
    names = [f"{name}{p}" for name in weighed]
    if all(v == 0 for v in values.values()):
        return {"why": "inertia", "weighed": names, "reason": (
            f"zero pseudo-inertia entries: it weighs only {', '.join(names)}, which are 0 on "
            "this arm")}
    return {"why": "cancel", "weighed": names, "reason": (
        f"the entries it weighs ({', '.join(names)}) cancel: equal by a declared symmetry or "
        "by their values")}


def _term(kind: str, kin: Kinematics, p: int, idx: tuple[int, ...], base: int, *,
          budget: int, max_printed: int) -> tuple[dict[str, Any], se.Basic | None]:
    """One term of the sum: its symbol, before and after the reduction, and why it vanishes;
    with its reduced value (None when too large to expand)."""
    pairs = kin.params.unit_pairs
    latex, mathml = _trace_forms(kind, str(p), idx)
    entry: dict[str, Any] = {"p": p, "latex": latex,
                             "mathml": _MATH.format(f"<mrow>{mathml}</mrow>")}
    J = kin.params.J[p - 1]
    nonzero = sum(1 for r in range(4) for s in range(4) if J[r, s] != 0)
    i = idx[0]
    if kind == "gravity":
        U = kin.U(p, i)
        estimate = _size(U) * 4
    else:
        left = kin.U(p, idx[1], base=base) if kind == "inertia" else kin.U2(
            p, idx[1], idx[2], base=base)
        U = kin.U(p, i, base=base)
        estimate = _size(left) * _size(U) * max(nonzero, 1)
    if estimate > budget:
        entry.update(too_large=True, estimate=estimate, before=None, after=None, zero=None,
                     reason=f"not expanded: its product would have up to {estimate} "
                            f"monomials (the limit is {budget})")
        return entry, None
    if kind == "gravity":
        g = se.DenseMatrix(1, 4, [*kin.params.gravity, 0])
        raw = se.expand(-(g * U * J[:, 3])[0, 0])
        scale = _largest(g) * _largest(U) * _largest(J)
    else:
        raw = se.expand(trace(left * J * U.T))
        scale = _largest(left) * _largest(U) * _largest(J)
    value = canonical(raw, pairs, scale=scale)  # round-off of the products
    entry.update(too_large=False, before=printed(raw, max_printed),
                 after=printed(value, max_printed), zero=value == 0,
                 reduced=_monomials(raw) - _monomials(value))
    if value == 0:
        entry.update(_why_zero(kind, kin, p, idx, base))
        if raw == 0:
            entry["vanishes"] = "as multiplied out"
        else:
            entry["vanishes"] = "after C² → 1 − S²"
    return entry, value


def _agrees(total: se.Basic, engine: se.Basic) -> bool:
    """Whether the sum of the terms is the engine's function: exactly (symbols, rationals), or
    to round-off against the larger of their coefficients (numeric mode)."""
    difference = se.expand(total - engine)
    if difference == 0:
        return True
    scale = max(largest_coefficient(total), largest_coefficient(engine))
    return chop(difference, scale=scale) == 0


def worked_derivation(model: DerivedModel, name: str, *, budget: int = BUDGET,
                      max_printed: int = MAX_PRINTED) -> dict[str, Any]:
    """The paper's sum for function ``name`` (D_ij: Eq. 2, D_ijk: Eq. 3, D_i: Eq. 4) written
    out term by term on ``model``'s arm and parameters (its mode: symbols or numbers).

    Answers ``name`` (as asked) and ``canonical`` (D21 → D12, D132 → D123: the paper's
    D_ij = D_ji, D_ijk = D_ikj), ``equation``, ``kind``, ``sum`` (the sum with its range, LaTeX
    and MathML), ``excluded`` (the p below the range and why), ``terms`` (per p: the term's
    symbol, ``before`` and ``after`` C² → 1 − S² printed, ``zero`` and, when zero, ``why``:
    geometry / inertia / cancel with the ``reason`` and the entries it ``weighed``),
    ``total`` (the sum of the reduced terms, printed) and ``agrees`` (that sum equals the
    engine's function exactly, or to round-off in numeric mode; None when a term was too
    large to expand or the engine's own function is). ValueError for a bad name.

    U_pj enters with its common left factor T_0^{m−1}, m = min of the indices, dropped
    (trace invariance, exact once C² + S² = 1: ``lagrange.py``); Eq. 4 keeps T_0^p (gravity
    is given in frame 0).
    """
    return _worked(model, name, budget, max_printed)[1]


def term_values(model: DerivedModel, name: str, *, budget: int = BUDGET) -> list[se.Basic | None]:
    """The reduced terms of :func:`worked_derivation`'s sum, p ascending (None: too large to
    expand): what the tests add up against the engine's function."""
    return _worked(model, name, budget, MAX_PRINTED)[0]


def _worked(model: DerivedModel, name: str, budget: int, max_printed: int
            ) -> tuple[list[se.Basic | None], dict[str, Any]]:
    n = model.n
    asked = parse_function_name(name, n)
    idx = canonical_indices(asked)
    kind = {2: "inertia", 3: "coriolis", 1: "gravity"}[len(idx)]
    equation = {"inertia": 2, "coriolis": 3, "gravity": 4}[kind]
    first = max(idx)
    base = 0 if kind == "gravity" else min(idx) - 1
    kin = Kinematics(model.params)
    excluded = [{"p": p, "reason": (  # the largest index's joint lies beyond link p
        f"U_{p}{first} = ∂T_0^{p}/∂q_{first} = 0: link {p} does not move with joint {first}")}
        for p in range(1, first)]
    terms, values = [], []
    for p in range(first, n + 1):
        entry, value = _term(kind, kin, p, idx, base, budget=budget, max_printed=max_printed)
        terms.append(entry)
        values.append(value)
    complete = all(v is not None for v in values)
    total = sum((v for v in values if v is not None), se.Integer(0))
    total = canonical(total, model.params.unit_pairs) if complete else None
    agrees: bool | None = None
    engine_note = ""
    if complete:
        try:
            agrees = _agrees(total, model.function(function_name(idx)))
        except ExpansionTooLargeError as error:
            engine_note = f"the engine's function is too large to expand: {error}"
    return values, {
        "name": function_name(asked), "canonical": function_name(idx), "n": n,
        "mode": model.mode, "kind": kind, "equation": equation,
        "sum": _sum_forms(kind, idx, first, n), "first": first,
        "excluded": excluded, "terms": terms,
        "total": printed(total, max_printed) if total is not None else None,
        "agrees": agrees, "note": engine_note,
        "left_factor": None if kind == "gravity" or base == 0 else (
            f"T_0^{base} dropped from every U (trace invariance)"),
        "entries": {f"{e}{p}": latex_name(f"{e}{p}") for p in range(first, n + 1)
                    for e in ("Jxx", "Jyy", "Jzz", "Jxy", "Jxz", "Jyz", "mx", "my", "mz", "m")},
        "budget": budget, "max_printed": max_printed,
    }
