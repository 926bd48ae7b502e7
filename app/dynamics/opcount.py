"""Operation counts: multiplications, additions and trigonometric evaluations.

The rules (docs/operation-counts.md):

* ``a + b + c`` is two additions; a subtraction is an addition (a sign is free: ``a - 2 b``
  is one multiplication and one addition).
* ``a b c`` is two multiplications; a numeric factor of ±1 is free, any other is one.
* an integer power x^e takes the multiplications of binary exponentiation
  (⌊log2 e⌋ + popcount(e) − 1: x² one, x³ two, x⁴ two); x^-e one more (the division).
* ``constants`` (parameter symbols in symbolic mode) fold: a product of constants is one
  constant, as a product of numbers is in numeric mode.
* trig counts the distinct S_i = sin θ_i and C_i = cos θ_i used (sin q2 and cos q2 are two).
* after common-subexpression elimination each shared subexpression is counted once.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import symengine as se


@dataclass(frozen=True)
class OpCount:
    """Multiplications, additions, trigonometric evaluations."""

    mul: int = 0
    add: int = 0
    trig: int = 0

    def __add__(self, other: OpCount) -> OpCount:
        return OpCount(self.mul + other.mul, self.add + other.add, self.trig + other.trig)

    def as_dict(self) -> dict[str, int]:
        return {"mul": self.mul, "add": self.add, "trig": self.trig}


def power_cost(exponent: int) -> int:
    """Multiplications for x**exponent by binary exponentiation (+1 for a negative one)."""
    e = abs(exponent)
    cost = e.bit_length() - 1 + bin(e).count("1") - 1 if e > 1 else 0
    return cost + (1 if exponent < 0 else 0)


def _is_constant(expr, constants: frozenset) -> bool:
    return bool(expr.is_Number) or expr in constants or (
        bool(expr.is_Pow) and _is_constant(expr.args[0], constants)
        and bool(expr.args[1].is_Integer))


def _arith(expr, constants: frozenset) -> tuple[int, int]:
    """(multiplications, additions) of one expression tree.

    Duck-typed (``is_Add``, ``is_Mul``, ...): counts symengine and sympy trees alike, so code
    generation can count exactly the sympy objects it prints.
    """
    if expr.is_Number or expr.is_Symbol:
        return 0, 0
    if expr.is_Add:
        mul, add = 0, len(expr.args) - 1
        for arg in expr.args:
            m, a = _arith(arg, constants)
            mul, add = mul + m, add + a
        return mul, add
    if expr.is_Mul:
        coefficient = [f for f in expr.args if f.is_Number]
        rest = [f for f in expr.args if not f.is_Number]
        folded = [f for f in rest if _is_constant(f, constants)]
        variable = [f for f in rest if not _is_constant(f, constants)]
        has_constant = bool(folded) or any(abs(float(c)) != 1 for c in coefficient)
        operands = len(variable) + (1 if has_constant else 0)
        mul, add = max(operands - 1, 0), 0
        for factor in variable:
            m, a = _arith(factor, constants)
            mul, add = mul + m, add + a
        return mul, add
    if expr.is_Pow:
        base, exponent = expr.args
        m, a = _arith(base, constants)
        if exponent.is_Integer:
            return m + power_cost(int(exponent)), a
        return m + 1, a  # a non-integer power: one operation, should not occur here
    # a function such as sin: its argument's operations (trig counted separately)
    mul = add = 0
    for arg in expr.args:
        m, a = _arith(arg, constants)
        mul, add = mul + m, add + a
    return mul, add


def trig_count(exprs: Iterable[se.Basic], trig_symbols: Iterable[se.Symbol]) -> int:
    """Distinct trigonometric inputs (S_i, C_i) the expressions use."""
    wanted = set(trig_symbols)
    used: set[se.Basic] = set()
    for expr in exprs:
        used |= expr.free_symbols & wanted
    return len(used)


def count_ops(exprs: Sequence[se.Basic], *, trig_symbols: Iterable[se.Symbol],
              constants: Iterable[se.Symbol] = ()) -> OpCount:
    """Operations to evaluate ``exprs`` as written (each one separately, nothing shared)."""
    constant_set = frozenset(constants)
    mul = add = 0
    for expr in exprs:
        m, a = _arith(expr, constant_set)
        mul, add = mul + m, add + a
    return OpCount(mul, add, trig_count(exprs, trig_symbols))


def count_ops_cse(exprs: Sequence[se.Basic], *, trig_symbols: Iterable[se.Symbol],
                  constants: Iterable[se.Symbol] = ()) -> OpCount:
    """Operations after common-subexpression elimination over all of ``exprs`` together."""
    trig_symbols = list(trig_symbols)
    replacements, reduced = se.cse(list(exprs))
    constant_set = set(constants)
    pieces = list(reduced)
    for symbol, value in replacements:
        if constant_set and value.free_symbols <= constant_set:
            constant_set.add(symbol)  # made of constants only: folded, computed once ahead
        else:
            pieces.append(value)
    counted = count_ops(pieces, trig_symbols=[], constants=constant_set)
    return OpCount(counted.mul, counted.add, trig_count(exprs, trig_symbols))
