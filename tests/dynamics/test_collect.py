"""The functions collected on the parametric symbols (app/dynamics/collect.py, the paper's §3
grouping): exactly the function, and actually grouped.

* Identity: the collected form multiplied out minus the function expands to 0, on every function
  of the Stanford arm (symbolic and numeric) and of random arms (any joint form, R/P mix,
  arbitrary twists, base and tool) — computed from the groups' own numbers, nothing parsed.
* Grouping: each group's coefficient is a number times a parameter monomial, its polynomial
  holds joint variables only, no two groups share a parameter monomial, no factor is left
  common to a group's terms; Stanford's D11 has fewer top-level terms collected than expanded.
* Printing: the MathML pieces a page breaks between are the whole MathML, piece for piece.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import symengine as se
import sympy
from random_arms import random_arm

from app.arm_files import load_arm
from app.dynamics.collect import MATH_OPEN, Collected, collect_on_parameters
from app.dynamics.model import DerivedModel, derive, function_name


@pytest.fixture(scope="module")
def stanford() -> DerivedModel:
    return derive(load_arm("stanford"), "symbolic")


def collected(model: DerivedModel, expr: se.Basic) -> Collected:
    return collect_on_parameters(expr, model.variables, model.params.symbols)


def assert_identical(model: DerivedModel) -> int:
    """Every function of ``model``: collected − original expands to exactly 0. Answers how
    many functions were nonzero."""
    nonzero = 0
    for indices, expr in model.functions():
        form = collected(model, expr)
        difference = se.expand(form.as_symengine() - expr)
        # exactly zero: 0, or 0.0 where the coefficients are floats (numeric mode)
        assert difference.is_Number and float(difference) == 0.0, function_name(indices)
        nonzero += expr != 0
    return nonzero


def assert_grouped(model: DerivedModel, form: Collected) -> None:
    parameters = {sympy.Symbol(s.name) for s in model.params.symbols}
    variables = {sympy.Symbol(s.name) for s in model.variables}
    monomials = []
    for group in form.groups:
        coefficient = group.coefficient
        assert coefficient.free_symbols <= parameters
        assert len(sympy.Add.make_args(coefficient)) == 1  # a monomial: one product
        assert all(isinstance(f, (sympy.Number, sympy.Symbol, sympy.Pow))
                   for f in sympy.Mul.make_args(coefficient)), coefficient
        for term in group.terms:
            assert {s for s, _ in term.variables} <= variables
        assert {s for s, _ in group.common} <= variables
        if len(group.terms) > 1:  # nothing common left inside the parenthesis
            shared = set.intersection(*({s for s, _ in t.variables} for t in group.terms))
            assert not shared, (coefficient, shared)
            assert group.terms[0].number > 0
        if group.parameters:
            monomials.append(group.parameters)
    assert len(monomials) == len(set(monomials)), "two groups with one parameter monomial"


def test_every_stanford_function_is_its_collected_form(stanford):
    assert assert_identical(stanford) > 50
    assert assert_identical(stanford.as_numeric) > 50


@pytest.mark.parametrize("case", range(6))
@pytest.mark.slow
def test_random_arms_are_their_collected_forms(case):
    rng = np.random.default_rng(9000 + case)
    form = ("standard", "modified", "transform")[case % 3]
    n = (1, 2, 3, 2, 3, 5)[case]
    # arbitrary DH twists up to 3 joints; right angles beyond and for origin + axis joints (an
    # arbitrary rpy is three symbolic angle pairs per joint: a symbolic derivation of minutes)
    arm = random_arm(rng, n, prismatic_first=case % 2 == 1, form=form, base=case == 4,
                     tool=case >= 3, nice_angles=n > 3 or form == "transform")
    model = derive(arm, "symbolic")
    assert assert_identical(model) > 0
    for _, expr in model.functions():
        assert_grouped(model, collected(model, expr))


def test_stanford_d11_is_grouped_as_the_paper_writes_it(stanford):
    expr = stanford.function("D11")
    form = collected(stanford, expr)
    expanded_terms = len(se.expand(expr).args)
    assert form.size < expanded_terms, (form.size, expanded_terms)
    assert len(form.groups) < expanded_terms
    assert_grouped(stanford, form)
    # the groups the paper's D11 has: J_xx5 times a trig polynomial, m z̄5 with d3 taken out
    by_monomial = {tuple((s.name, e) for s, e in g.parameters): g for g in form.groups}
    jxx5 = by_monomial[(("Jxx5", 1),)]
    assert len(jxx5.terms) > 3 and jxx5.number == 1
    mz5 = by_monomial[(("mz5", 1),)]
    assert mz5.number == 2 and {s.name for s, _ in mz5.common} == {"S2", "d3"}
    # masses and moments of inertia lead each product, link by link
    first_link = [int(re.search(r"\d+$", g.parameters[0][0].name).group())
                  for g in form.groups if g.parameters]
    assert first_link == sorted(first_link)


def test_numeric_functions_stay_flat(stanford):
    """Numbers in place of the parameters: nothing to collect, one top-level term per
    monomial (the expanded form)."""
    numeric = stanford.as_numeric
    expr = numeric.function("D11")
    form = collected(numeric, expr)
    assert form.size == len(se.expand(expr).args)
    assert all(not g.parameters and not g.common for g in form.groups)


def test_mathml_pieces_are_the_whole_mathml(stanford):
    form = collected(stanford, stanford.function("D11"))
    pieces = form.mathml_pieces()
    assert len(pieces) == len(form.groups)
    body = "".join(p[len(MATH_OPEN) + len("<mrow>"):-len("</mrow></math>")]
                   for group in pieces for p in group)
    assert form.as_mathml() == f"{MATH_OPEN}<mrow>{body}</mrow></math>"
    for group, parts in zip(form.groups, pieces):
        assert len(parts) == len(group.terms)
        if len(parts) > 1:
            assert "<mo>(</mo>" in parts[0] and parts[-1].endswith("<mo>)</mo></mrow></math>")
    wrapped = sum(len(g.terms) > 1 for g in form.groups)
    assert form.as_latex().count(r"\left(") == wrapped == form.as_text().count("(")
    assert form.as_text().startswith("Jxx1 + Jzz1 + Jxx2*(1 - S2**2)")


def test_zero_collects_to_zero(stanford):
    form = collected(stanford, se.Integer(0))
    assert form.groups == () and form.as_text() == "0" and form.size == 0
