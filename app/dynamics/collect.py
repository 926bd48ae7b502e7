"""A function collected on the parametric symbols, the way the paper writes the D functions.

The paper (§3, "zero/non-zero parametric symbols", and the D_ij of Eq. 2 it prints for the
Stanford arm) writes a function as a sum of groups: a constant of the arm (a mass, a first
moment m z̄, a second moment J_xx, a length, gravity, or a product of them) times the
polynomial in the joint variables (S_i, C_i of revolute joints, d_i of prismatic ones) that it
multiplies — D11 = … + J_xx5 (2 − S₂² − S₅² + …) + 2 m z̄₅ d₃ S₂ (C₂ S₄ S₅ + S₂ C₅) + ….
The canonical form the engine derives is that polynomial fully expanded; this module only
regroups its monomials, exactly: every coefficient is the engine's own number (a rational in
symbolic mode, the float in numeric mode), nothing is rounded, nothing is parsed.

:func:`collect_on_parameters` does the grouping; :class:`Collected` prints it as text, LaTeX
and presentation MathML (one ``<math>`` per piece too, so that a page can break the lines
between pieces: MathML does not break lines in Chromium).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import symengine as se
import sympy

from app.dynamics.printing import latex_name, to_sympy

Power = tuple[sympy.Symbol, int]
"""A symbol and its exponent (≥ 1)."""

MATH_OPEN = '<math xmlns="http://www.w3.org/1998/Math/MathML">'
_TIMES = "<mo>&InvisibleTimes;</mo>"
_MINUS = "−"  # U+2212, the typeset minus


@dataclass(frozen=True)
class Term:
    """One monomial of a group's polynomial: ``number · Π variables^k``."""

    number: sympy.Number
    variables: tuple[Power, ...]


@dataclass(frozen=True)
class Group:
    """``number · Π parameters^k · Π common^k · (Σ terms)``: the terms carry no factor common
    to all of them (it is in ``common``), and the first term's number is positive."""

    number: sympy.Number
    parameters: tuple[Power, ...]
    common: tuple[Power, ...]
    terms: tuple[Term, ...]

    @property
    def coefficient(self) -> sympy.Expr:
        """The group's coefficient: its number times its parameter monomial."""
        return self.number * _product(self.parameters)

    def as_sympy(self) -> sympy.Expr:
        inner = sympy.Add(*(t.number * _product(t.variables) for t in self.terms))
        return sympy.Mul(self.coefficient, _product(self.common), inner, evaluate=False)

    def as_symengine(self) -> se.Basic:
        inner = se.Integer(0)
        for t in self.terms:
            inner += _se_number(t.number) * _se_product(t.variables)
        return _se_number(self.number) * _se_product(self.parameters) \
            * _se_product(self.common) * inner


@dataclass(frozen=True)
class Collected:
    """A function as a sum of :class:`Group`; ``as_symengine()`` is the function itself."""

    groups: tuple[Group, ...]

    def as_symengine(self) -> se.Basic:
        """The collected form multiplied out (symengine), for checks: equal to the function."""
        total = se.Integer(0)
        for group in self.groups:
            total += group.as_symengine()
        return total

    @property
    def size(self) -> int:
        """Top-level terms as written: one per group (each monomial without a parameter is a
        group of its own)."""
        return len(self.groups)

    def _written(self, style: _Style) -> str:
        text = "".join(p for k, g in enumerate(self.groups) for p in _pieces(style, g, k == 0))
        return text or style.number(sympy.Integer(0))

    def as_text(self) -> str:
        """Plain text in the engine's notation, e.g. ``Jxx5*(2 - S2**2) + 2*mz5*S2*d3``."""
        return self._written(_TEXT)

    def as_latex(self) -> str:
        """LaTeX with the paper's subscripts (``printing.latex_name``)."""
        return self._written(_LATEX)

    def as_mathml(self) -> str:
        """The whole collected form in one ``<math>``."""
        return f"{MATH_OPEN}<mrow>{self._written(_MATHML)}</mrow></math>"

    def mathml_pieces(self) -> list[list[str]]:
        """Presentation MathML, group by group, each group as the pieces a line may break
        between (each a complete ``<math>``): ``J_xx5 (2``, ``− S₂²``, …, ``+ S₂² S₅²)``."""
        return [[f"{MATH_OPEN}<mrow>{piece}</mrow></math>" for piece in _pieces(_MATHML, g, k == 0)]
                for k, g in enumerate(self.groups)]


def collect_on_parameters(expr: se.Basic, variables: Sequence[se.Symbol],
                          parameters: Sequence[se.Symbol]) -> Collected:
    """``expr`` (a polynomial, as the engine derives D_ij, D_ijk, D_i: Eqs. 2–4) collected on
    its parameter monomials, the paper's grouping (§3): the monomials that share a product of
    ``parameters`` form one group, written as that product times the polynomial in
    ``variables`` (the joint variables S_i, C_i, d_i) they multiply, with the rational factor
    and the product of joint variables common to that polynomial taken out. A symbol in
    neither list counts as a variable. The monomials without any parameter stay top-level
    terms (in numeric mode, where the parameters are numbers, that is all of them: nothing to
    collect). Exact: ``collected.as_symengine() − expr`` expands to 0.

    Groups come in the order of the parameters (link by link, inertial parameters before
    lengths and gravity), terms by degree, then by joint.
    """
    expanded = se.expand(expr)
    if expanded == 0:
        return Collected(())
    parameter_order = _parameter_order([to_sympy(p) for p in parameters])
    variable_order = {to_sympy(v): k for k, v in enumerate(variables)}
    by_parameters: dict[tuple[Power, ...], list[Term]] = {}
    for number, powers in _monomials(expanded):
        for s in powers:  # symbols of neither list: after the joint variables, by name
            if s not in parameter_order:
                variable_order.setdefault(s, len(variable_order) + _natural(s.name)[0])
        params = tuple(sorted(((s, e) for s, e in powers.items() if s in parameter_order),
                              key=lambda p: parameter_order[p[0]]))
        joint = tuple(sorted(((s, e) for s, e in powers.items() if s not in parameter_order),
                             key=lambda p: _variable_rank(p[0], variable_order)))
        by_parameters.setdefault(params, []).append(Term(number, joint))
    groups: list[Group] = []
    for params, terms in by_parameters.items():
        terms.sort(key=lambda t: _term_key(t, variable_order))
        if not params:  # the monomials without a parameter: each a top-level term
            groups.extend(Group(t.number, (), (), (Term(sympy.Integer(1), t.variables),))
                          for t in terms)
            continue
        groups.append(_group(params, terms, variable_order))
    groups.sort(key=lambda g: _group_key(g, parameter_order, variable_order))
    return Collected(tuple(groups))


# -------------------------------------------------------------------------------- grouping


def _number(value: se.Basic) -> sympy.Number:
    """A symengine number as the same sympy number (exact: integers and rationals by their
    numerator and denominator, a float by its double)."""
    if value.is_Integer:
        return sympy.Integer(int(value))
    if value.is_Rational:
        p, q = value.get_num_den()
        return sympy.Rational(int(p), int(q))
    return sympy.Float(float(value))


def _monomials(expanded: se.Basic) -> list[tuple[sympy.Number, dict[sympy.Symbol, int]]]:
    """The monomials of an expanded polynomial: (number, {symbol: exponent})."""
    out = []
    for term in expanded.args if isinstance(expanded, se.Add) else (expanded,):
        number, powers = sympy.Integer(1), {}
        for factor in term.args if isinstance(term, se.Mul) else (term,):
            if factor.is_Number:
                number = _number(factor)
            elif factor.is_Symbol:
                powers[sympy.Symbol(factor.name)] = 1
            elif (factor.is_Pow and factor.args[0].is_Symbol and factor.args[1].is_Integer
                  and int(factor.args[1]) > 0):
                powers[sympy.Symbol(factor.args[0].name)] = int(factor.args[1])
            else:
                raise ValueError(f"not a polynomial in its symbols: {factor}")
        out.append((number, powers))
    return out


def _group(params: tuple[Power, ...], terms: list[Term], order: dict) -> Group:
    """One parameter monomial's group: the common joint-variable factor and the rational
    content (sign of the first term) taken out when there is more than one term."""
    if len(terms) == 1:
        (term,) = terms
        return Group(term.number, params, term.variables, (Term(sympy.Integer(1), ()),))
    common = _common_factor(terms, order)
    content = _content([t.number for t in terms])
    rest = tuple(Term(t.number / content, _divide(t.variables, common)) for t in terms)
    return Group(content, params, common, rest)


def _common_factor(terms: list[Term], order: dict) -> tuple[Power, ...]:
    shared: dict[sympy.Symbol, int] | None = None
    for term in terms:
        powers = dict(term.variables)
        shared = powers if shared is None else {s: min(e, powers[s]) for s, e in shared.items()
                                                if s in powers}
    return tuple(sorted((shared or {}).items(), key=lambda p: _variable_rank(p[0], order)))


def _divide(powers: tuple[Power, ...], by: tuple[Power, ...]) -> tuple[Power, ...]:
    less = dict(by)
    return tuple((s, e - less.get(s, 0)) for s, e in powers if e - less.get(s, 0) > 0)


def _content(numbers: list[sympy.Number]) -> sympy.Number:
    """The largest rational dividing every number, with the sign of the first; 1 (or −1)
    when a number is not rational (floats are left as they are)."""
    sign = -1 if numbers[0] < 0 else 1
    if not all(isinstance(n, sympy.Rational) for n in numbers):
        return sympy.Integer(sign)
    fractions = [Fraction(int(n.p), int(n.q)) for n in numbers]
    numerator = math.gcd(*(f.numerator for f in fractions))
    denominator = math.lcm(*(f.denominator for f in fractions))
    return sign * sympy.Rational(numerator, denominator)


# -------------------------------------------------------------------------------- ordering

_CATEGORY = re.compile(r"^(m|mx|my|mz|J[xyz]{2}|Jm)\d+$")


def _natural(name: str) -> tuple[int, str]:
    digits = re.search(r"(\d+)$", name)
    return (int(digits.group(1)) if digits else 0, name)


def _parameter_order(parameters: list[sympy.Symbol]) -> dict[sympy.Symbol, int]:
    """Inertial parameters (m, m x̄, J, rotor) link by link first, then lengths and angles,
    then gravity: the order the paper's groups read in ("m₃ d₃² S₂²", masses before lengths)."""
    def category(s: sympy.Symbol) -> int:
        return 0 if _CATEGORY.match(s.name) else 2 if re.fullmatch(r"g[xyz]", s.name) else 1
    ranked = sorted(enumerate(parameters), key=lambda p: (category(p[1]), p[0]))
    return {s: k for k, (_, s) in enumerate(ranked)}


def _variable_rank(s: sympy.Symbol, order: dict) -> tuple[int, int]:
    """Joint by joint, S_i before C_i (the paper writes S₂ C₂)."""
    joint = _natural(s.name)[0]
    return (order.get(s, 10**6) if not re.fullmatch(r"[SC]\d+", s.name) else
            min(order.get(sympy.Symbol(f"S{joint}"), 10**6),
                order.get(sympy.Symbol(f"C{joint}"), 10**6)), 0 if s.name[0] == "S" else 1)


def _term_key(term: Term, order: dict) -> tuple:
    degree = sum(e for _, e in term.variables)
    return (degree, [(_variable_rank(s, order), -e) for s, e in term.variables])


def _group_key(group: Group, parameters: dict, variables: dict) -> tuple:
    own = [(parameters[s], -e) for s, e in group.parameters]
    return (bool(group.parameters), sorted(own), _term_key(Term(group.number, group.common),
                                                           variables))


# -------------------------------------------------------------------------------- printing


def _product(powers: tuple[Power, ...]) -> sympy.Expr:
    return sympy.Mul(*(s**e for s, e in powers))


def _se_product(powers: tuple[Power, ...]) -> se.Basic:
    out = se.Integer(1)
    for s, e in powers:
        out *= se.Symbol(s.name) ** e
    return out


def _se_number(number: sympy.Number) -> se.Basic:
    if isinstance(number, sympy.Rational):
        return se.Rational(int(number.p), int(number.q))
    return se.RealDouble(float(number))


def _number_text(number: sympy.Number) -> str:
    """A coefficient as written: a rational as p/q, a float by its shortest exact repr."""
    return str(number) if isinstance(number, sympy.Rational) else repr(float(number))


def _latex_symbol(name: str) -> str:
    return f"g_{{{name[1]}}}" if re.fullmatch(r"g[xyz]", name) else latex_name(name)


@dataclass(frozen=True)
class _Style:
    """How one notation writes signs, numbers, powers and products."""

    plus: str
    minus: str
    first_minus: str
    times: str
    open: str
    close: str
    number: Callable[[sympy.Number], str]
    power: Callable[[sympy.Symbol, int], str]


_MATHML = _Style(
    # a sign opening a piece would be set as a prefix, tight against its term: the space an
    # infix sign has after it (MathML's mediummathspace), so "+ J_xx1" reads as a sum
    plus='<mo rspace="0.2222em">+</mo>', minus=f'<mo rspace="0.2222em">{_MINUS}</mo>',
    first_minus=f"<mo>{_MINUS}</mo>",
    times=_TIMES, open="<mo>(</mo>", close="<mo>)</mo>",
    number=lambda n: (sympy.mathml(n, printer="presentation") if isinstance(n, sympy.Rational)
                      else f"<mn>{_number_text(n)}</mn>"),
    power=lambda s, e: sympy.mathml(s**e, printer="presentation"))
_TEXT = _Style(
    plus=" + ", minus=" - ", first_minus="-", times="*", open="(", close=")",
    number=_number_text, power=lambda s, e: s.name if e == 1 else f"{s.name}**{e}")
_LATEX = _Style(
    plus=" + ", minus=" - ", first_minus="-", times=" ", open=r"\left(", close=r"\right)",
    number=lambda n: sympy.latex(n) if isinstance(n, sympy.Rational) else _number_text(n),
    power=lambda s, e: _latex_symbol(s.name) + ("" if e == 1 else f"^{{{e}}}"))


def _monomial(style: _Style, number: sympy.Number, powers: tuple[Power, ...], *, first: bool,
              head: bool = False) -> str:
    """``± number · powers``: the sign omitted for a positive first term, a factor 1 omitted
    (but a lone 1 written, unless it is the head of a parenthesis)."""
    sign = (style.first_minus if number < 0 else "") if first else (
        style.minus if number < 0 else style.plus)
    magnitude = abs(number)
    parts = [style.power(s, e) for s, e in powers]
    if magnitude != 1 or (not parts and not head):
        parts.insert(0, style.number(magnitude))
    return sign + style.times.join(parts)


def _pieces(style: _Style, group: Group, first: bool) -> list[str]:
    """A group as the pieces a line may break between: ``head (term₁``, ``± term₂``, …,
    ``± termₙ)``; one piece when it has one term."""
    factors = group.parameters + group.common
    if len(group.terms) == 1:
        (term,) = group.terms
        return [_monomial(style, group.number * term.number, factors + term.variables,
                          first=first)]
    head = _monomial(style, group.number, factors, first=first, head=True)
    bare = not factors and abs(group.number) == 1  # "−(…)": no product sign after the sign
    pieces = [_monomial(style, t.number, t.variables, first=k == 0)
              for k, t in enumerate(group.terms)]
    pieces[0] = head + ("" if bare else style.times) + style.open + pieces[0]
    pieces[-1] += style.close
    return pieces
