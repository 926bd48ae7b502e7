"""Greedy multivariate Horner factoring of sparse polynomials, to cut multiplications.

sympy's ``horner`` nests in a fixed variable order; for these polynomials (dozens of
variables, each monomial using a few) a greedy choice — factor out the variable that the most
monomials share, recurse on the quotient and the rest — does much better, and trying a few
tie-breaking orders and keeping the cheapest after CSE costs little. Written here because no
well-kept library offers multivariate greedy Horner.
"""

from __future__ import annotations

from collections.abc import Sequence

import symengine as se

from app.dynamics.opcount import count_ops

Monomial = tuple[int, ...]
Polynomial = dict[Monomial, se.Basic]


def polynomial(expr: se.Basic, variables: Sequence[se.Symbol]) -> Polynomial:
    """{exponents over ``variables``: coefficient} of an expanded expression."""
    index = {v: k for k, v in enumerate(variables)}
    result: Polynomial = {}
    for term in se.Add.make_args(se.expand(expr)):
        if term == 0:
            continue
        exponents = [0] * len(variables)
        coefficient = se.Integer(1)
        for factor in se.Mul.make_args(term):
            base, power = (factor.args if factor.is_Pow else (factor, se.Integer(1)))
            if base in index and power.is_Integer:
                exponents[index[base]] += int(power)
            else:
                coefficient *= factor
        key = tuple(exponents)
        result[key] = result.get(key, se.Integer(0)) + coefficient
    return {k: v for k, v in result.items() if v != 0}


def _leaf(monomial: Monomial, coefficient: se.Basic, variables: Sequence[se.Symbol]) -> se.Basic:
    value = coefficient
    for variable, power in zip(variables, monomial):
        if power:
            value = value * variable**power
    return value


def horner(poly: Polynomial, variables: Sequence[se.Symbol], priority: Sequence[int]
           ) -> se.Basic:
    """Greedy Horner form: factor out the variable most monomials share (ties by ``priority``,
    lower first), recurse on quotient and remainder."""
    if not poly:
        return se.Integer(0)
    counts = [0] * len(variables)
    for monomial in poly:
        for k, power in enumerate(monomial):
            if power:
                counts[k] += 1
    best = max(range(len(variables)), key=lambda k: (counts[k], -priority[k]), default=None)
    if best is None or counts[best] < 2:
        return se.Add(*[_leaf(m, c, variables) for m, c in poly.items()])
    quotient: Polynomial = {}
    remainder: Polynomial = {}
    for monomial, coefficient in poly.items():
        if monomial[best]:
            reduced = list(monomial)
            reduced[best] -= 1
            quotient[tuple(reduced)] = coefficient
        else:
            remainder[monomial] = coefficient
    factored = variables[best] * horner(quotient, variables, priority)
    return factored + horner(remainder, variables, priority) if remainder else factored


def _orders(variables: Sequence[se.Symbol]) -> list[list[int]]:
    """Tie-breaking priorities to try: as given, rates first, rates last, reversed."""
    n = len(variables)
    natural = list(range(n))
    is_rate = [str(v).startswith("qd") for v in variables]
    rates_first = [k if is_rate[k] else k + n for k in range(n)]
    rates_last = [k + n if is_rate[k] else k for k in range(n)]
    return [natural, rates_first, rates_last, natural[::-1]]


def cost(exprs: Sequence[se.Basic]) -> int:
    """Multiplications plus additions after CSE (the figure the orders are compared by)."""
    replacements, reduced = se.cse(list(exprs))
    counted = count_ops([v for _, v in replacements] + list(reduced), trig_symbols=[])
    return counted.mul + counted.add


def best_horner(polys: Sequence[Polynomial], variables: Sequence[se.Symbol]) -> list[se.Basic]:
    """Horner forms of all ``polys`` under the variable order that costs least after CSE."""
    best, best_cost = None, None
    for priority in _orders(variables):
        candidate = [horner(p, variables, priority) for p in polys]
        candidate_cost = cost(candidate)
        if best_cost is None or candidate_cost < best_cost:
            best, best_cost = candidate, candidate_cost
    return best or []
