"""Expressions as text, LaTeX and presentation MathML (sympy's printers).

Only expressions the engine built are printed; nothing here parses text.
"""

from __future__ import annotations

import re
from fractions import Fraction

import symengine as se
import sympy

_NAME = re.compile(r"^(S|C|d|a|m|mx|my|mz|Jxx|Jyy|Jzz|Jxy|Jxz|Jyz|ca|sa|cth|sth|qd|qdd)(\d+)$")
_LATEX_BASE = {
    "S": "S", "C": "C", "d": "d", "a": "a", "m": "m", "mx": r"m\bar{x}", "my": r"m\bar{y}",
    "mz": r"m\bar{z}", "ca": r"\cos\alpha", "sa": r"\sin\alpha", "cth": r"\cos\theta",
    "sth": r"\sin\theta", "qd": r"\dot{q}", "qdd": r"\ddot{q}",
}


def to_sympy(expr: se.Basic) -> sympy.Expr:
    """The same expression as a sympy object (symengine's own converter, no text)."""
    return expr._sympy_() if hasattr(expr, "_sympy_") else sympy.Integer(int(expr))


def latex_name(name: str) -> str:
    """LaTeX for a termscope symbol name: S2 → S_{2}, Jxx3 → J_{3,xx}, mx4 → m\\bar{x}_{4}."""
    match = _NAME.match(name)
    if not match:
        return sympy.latex(sympy.Symbol(name))
    base, index = match.groups()
    if base.startswith("J"):
        return f"J_{{{index},{base[1:]}}}"
    if base.startswith("g"):
        return f"g_{{{base[1:]}}}"
    return f"{_LATEX_BASE.get(base, base)}_{{{index}}}"


def _symbol_names(expr: sympy.Expr) -> dict[sympy.Symbol, str]:
    names = {s: latex_name(s.name) for s in expr.free_symbols}
    for axis in "xyz":
        names.update({s: f"g_{{{axis}}}" for s in expr.free_symbols if s.name == f"g{axis}"})
    return names


def as_text(expr: se.Basic) -> str:
    """Plain text, e.g. ``2*S2*C2*Jxx2 + m3*d3**2``."""
    return str(to_sympy(expr))


def as_latex(expr: se.Basic) -> str:
    """LaTeX with the paper's subscripts."""
    value = to_sympy(expr)
    return sympy.latex(value, symbol_names=_symbol_names(value))


def as_mathml(expr: se.Basic) -> str:
    """Presentation MathML wrapped in <math> (browsers render it natively)."""
    body = sympy.mathml(to_sympy(expr), printer="presentation")
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML">{body}</math>'


# -- linear combinations of named parameters: the base parameters β = π_b + Σ K π_d ---------

_PARAMETER = re.compile(r"^(Jxx|Jyy|Jzz|Jxy|Jxz|Jyz|mx|my|mz|m|Ja|Bv|Fc"
                        r"|XX|XY|XZ|YY|YZ|ZZ|MX|MY|MZ|M)(\d+)$")
_PARAMETER_LATEX = {"mx": r"m\bar{x}", "my": r"m\bar{y}", "mz": r"m\bar{z}", "m": "m",
                    "Ja": "J_{{a,{i}}}", "Bv": "b_{{{i}}}", "Fc": "f_{{{i}}}"}
_PARAMETER_MATHML = {"mx": "mx̄", "my": "mȳ", "mz": "mz̄", "m": "m", "Ja": "J_a,{i}",
                     "Bv": "b", "Fc": "f"}


def _parameter_symbols(name: str) -> tuple[str, sympy.Symbol]:
    """A standard parameter's LaTeX and the symbol sympy's MathML printer sets as the paper
    writes it (J_{i,xx}, m x̄_i, J_{a,i}, b_i, f_i; Khalil's XX_i … M_i)."""
    match = _PARAMETER.match(name)
    if not match:
        return sympy.latex(sympy.Symbol(name)), sympy.Symbol(name)
    base, index = match.groups()
    if base.startswith("J") and base != "Ja":
        return latex_name(name), sympy.Symbol(f"J_{index},{base[1:]}")
    if base in _PARAMETER_LATEX:
        latex = _PARAMETER_LATEX[base]
        latex = latex.format(i=index) if "{i}" in latex else f"{latex}_{{{index}}}"
        shown = _PARAMETER_MATHML[base]
        return latex, sympy.Symbol(shown.format(i=index) if "{i}" in shown
                                   else f"{shown}_{index}")
    return f"{base}_{{{index}}}", sympy.Symbol(f"{base}_{index}")


def _coefficient(value: float) -> sympy.Number:
    """A coefficient as the engine snapped it: an integer or a binary fraction exactly (½,
    −¼: the regrouping's own numbers), else the float as written (the arm's geometry: 0.3001,
    and 0.65 not 13/20, 0.16 = a₂² not 4/25)."""
    fraction = Fraction(value).limit_denominator(64)
    if float(fraction) == value and 64 % fraction.denominator == 0:
        return sympy.Rational(fraction.numerator, fraction.denominator)
    return sympy.Float(repr(value), 15)


def _combination(coefficients: dict[str, float], index: int) -> sympy.Expr:
    """Σ k π in the given order (``order="none"`` keeps it: the kept parameter first)."""
    terms = [sympy.Mul(_coefficient(k), _parameter_symbols(name)[index], evaluate=False)
             if k != 1 else _parameter_symbols(name)[index]
             for name, k in coefficients.items() if k != 0]
    if not terms:
        return sympy.Integer(0)
    return terms[0] if len(terms) == 1 else sympy.Add(*terms, evaluate=False)


def combination_latex(coefficients: dict[str, float]) -> str:
    """LaTeX of a base parameter's expression ``{name: coefficient}``: ``J_{4,zz} + J_{5,yy}``."""
    expr = _combination(coefficients, 1)
    names = {sympy.Symbol(_parameter_symbols(name)[1].name): _parameter_symbols(name)[0]
             for name in coefficients}
    return sympy.latex(expr, order="none", symbol_names=names)


def combination_mathml(coefficients: dict[str, float]) -> str:
    """Presentation MathML of the same, wrapped in <math>."""
    body = sympy.mathml(_combination(coefficients, 1), printer="presentation", order="none")
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML">{body}</math>'
