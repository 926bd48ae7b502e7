"""Is a factored function identically zero? Exact arithmetic at random points (Schwartz–Zippel).

A function D of the paper is a polynomial P in S_i, C_i (revolute joints), d_i (prismatic
joints) and, with parameters as symbols, in the parameters (a generic twist is a pair c, s
with c² + s² = 1). Each (C, S) pair is written through the rational parametrisation of the
unit circle, C = (1 − t²)/(1 + t²), S = 2t/(1 + t²), so P is zero on the circles exactly when
N(t, …) = P · Π_g (1 + t_g²)^{d_g} is the zero polynomial, d_g being P's degree in the pair g;
N has total degree D ≤ Σ_pairs 2 d_g + Σ_others d_v (:meth:`dag.Graph.degrees` bounds each
d from the graph).

The graph is evaluated exactly (rationals: FLINT's ``fmpq`` from python-flint, or python's
``Fraction`` without it; no floating point) at points whose t and
other random inputs are drawn independently and uniformly from the integers
T = {−2^19, …, 2^19 − 1}:

* a nonzero value at any point proves the function nonzero (found first, cheaply, as a
  nonzero residue mod the prime 2^31 − 1: the reduction of a rational whose denominator is
  prime to p is a ring homomorphism, so a nonzero residue proves the rational nonzero; only
  the functions whose residue is 0 are evaluated in rationals);
* if N ≢ 0, a point gives 0 with probability at most D/|T| (Schwartz–Zippel), so a function
  zero at k independent points is reported zero with a false-zero probability at most
  (D/|T|)^k, stated with it (``ZeroTest.bound``); where its expansion is small (``dag.expand``
  within a budget) the zero is also confirmed symbolically (``ZeroTest.confirmed``).

Parameters that are not random (numeric mode: the arm's values) are exact as given: a float's
exact binary value, and a generic fixed angle the point of the unit circle at the rational
t nearest tan(α/2) with a denominator up to 2^26, within round-off of (cos α, sin α) and
exactly on the circle, so that the identities c² + s² = 1 the structure relies on hold
exactly.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import symengine as se

from app.dynamics.canonical import reduce_unit_pairs
from app.dynamics.dag import ExpansionTooLargeError, Schedule, expand, run_modular
from app.dynamics.factored import FactoredFunctions

SET_BITS = 20
SET_SIZE = 2 ** SET_BITS
"""|T|: random inputs are integers in [−2^19, 2^19)."""
POINTS = 3
"""Independent points at which a function must vanish to be reported zero."""
CONFIRM_BUDGET = 400
"""Terms within which a zero is confirmed by expansion (any one product; all of them
together at most 10 times that): beyond, the random points' bound stands."""


def circle_point(t: Fraction) -> tuple[Fraction, Fraction]:
    """(C, S) = ((1 − t²)/(1 + t²), 2t/(1 + t²)): a rational point of the unit circle."""
    d = 1 + t * t
    return (1 - t * t) / d, 2 * t / d


ANGLE_DENOMINATOR = 2 ** 26
"""t of a fixed angle: the closest rational with a denominator up to this to tan(α/2)
(|error| ≲ 2^-52 for |t| ≤ 1: within round-off of the float, with half its digits)."""


def exact_angle(cos: float, sin: float) -> tuple[Fraction, Fraction]:
    """A rational point of the unit circle at t ≈ tan(α/2), α = atan2(sin, cos): within
    round-off of (cos, sin) (see :data:`ANGLE_DENOMINATOR`) and exactly on the circle."""
    t = Fraction(math.tan(math.atan2(sin, cos) / 2)).limit_denominator(ANGLE_DENOMINATOR)
    return circle_point(t)


@dataclass(frozen=True)
class ZeroTest:
    """The verdict on one function: zero or not, at how many points, the false-zero bound."""

    zero: bool
    points: int
    degree: int = 0
    confirmed: bool = False
    """Zero, and its expansion is exactly 0 (no probability left)."""

    @property
    def bound(self) -> float:
        """Probability that a nonzero function looked zero at all ``points`` (0 if confirmed
        or nonzero)."""
        if not self.zero or self.confirmed:
            return 0.0
        return min(1.0, self.degree / SET_SIZE) ** self.points

    def evidence(self) -> str:
        """A sentence saying how the verdict was reached."""
        if not self.zero:
            return "nonzero at an exact random point"
        if self.confirmed:
            return "exactly 0 (confirmed by expansion)"
        return (f"zero in exact arithmetic at {self.points} independent random points "
                f"(degree ≤ {self.degree}, |T| = 2^{SET_BITS}: false-zero probability ≤ "
                f"{self.bound:.1e}, Schwartz–Zippel)")


@dataclass(frozen=True)
class Setting:
    """Which inputs are random and what the others are.

    ``fixed``: input symbol → exact value (Fraction); ``random``: input symbols drawn from T
    each point; ``pairs``: (cos, sin) input pairs drawn as circle points; ``aliases``: input
    → the drawn symbol whose value it takes (a pseudo-inertia entry sharing a parameter
    symbol); every other input is 0."""

    fixed: Mapping[se.Symbol, Fraction]
    random: Sequence[se.Symbol]
    pairs: Sequence[tuple[se.Symbol, se.Symbol]]
    aliases: Mapping[se.Symbol, se.Symbol] = field(default_factory=dict)


def _groups(functions: FactoredFunctions, pairs: Sequence[tuple[se.Symbol, se.Symbol]]
            ) -> tuple[list[int], list[int]]:
    """Input groups (a pair is one group) and each group's weight (2 for a pair, else 1)."""
    inputs = functions.graph.inputs
    group: dict[se.Symbol, int] = {}
    weights: list[int] = []
    for cos, sin in pairs:
        group[cos] = group[sin] = len(weights)
        weights.append(2)
    out = []
    for symbol in inputs:
        if symbol not in group:
            group[symbol] = len(weights)
            weights.append(1)
        out.append(group[symbol])
    return out, weights


class ZeroTester:
    """Exact random-point zero tests of the functions of one graph."""

    def __init__(self, functions: FactoredFunctions,
                 pairs: Sequence[tuple[se.Symbol, se.Symbol]], seed: int = 20260113) -> None:
        self.functions = functions
        self.pairs = list(pairs)
        groups, self.weights = _groups(functions, self.pairs)
        self.group_of = dict(zip(functions.graph.inputs, groups))
        self._degrees: np.ndarray | None = None
        self.groups = groups
        self.rng = random.Random(seed)
        self._schedules: dict[tuple[int, ...], Schedule] = {}

    def _schedule(self, outputs: tuple[int, ...]) -> Schedule:
        found = self._schedules.get(outputs)
        if found is None:
            found = self._schedules[outputs] = self.functions.graph.schedule(outputs)
        return found

    def degrees(self) -> np.ndarray:
        if self._degrees is None:
            self._degrees = self.functions.graph.degrees(self.groups)
        return self._degrees

    def degree(self, node: int, random_symbols: set[se.Symbol]) -> int:
        """D: the bound of N's total degree in the random inputs (module docstring)."""
        row = self.degrees()[node]
        chosen = {self.group_of[s] for s in random_symbols}
        return int(sum(self.weights[g] * int(row[g]) for g in chosen))

    def _draw(self) -> Fraction:
        return Fraction(self.rng.randrange(-SET_SIZE // 2, SET_SIZE // 2))

    def point(self, setting: Setting) -> list[Fraction]:
        """One random point of ``setting`` in the order of the graph's inputs."""
        values: dict[se.Symbol, Fraction] = dict(setting.fixed)
        for symbol in setting.random:
            values[symbol] = self._draw()
        for cos, sin in setting.pairs:
            values[cos], values[sin] = circle_point(self._draw())
        for symbol, target in setting.aliases.items():
            values[symbol] = values[target]
        return [values.get(s, Fraction(0)) for s in self.functions.graph.inputs]

    def random_symbols(self, setting: Setting) -> set[se.Symbol]:
        inputs = set(self.group_of)
        return {s for s in (*setting.random, *setting.aliases) if s in inputs} | {
            s for pair in setting.pairs for s in pair}

    def test(self, keys: Sequence[tuple[int, ...]], setting: Setting | Sequence[Setting],
             points: int = POINTS) -> dict[tuple[int, ...], ZeroTest]:
        """The verdict on each function of ``keys`` (``factored`` keys, i ≤ j, j ≤ k).

        Several settings (probe directions) are tried together, point by point: a function is
        zero when it vanishes at ``points`` points of every setting."""
        settings = [setting] if isinstance(setting, Setting) else list(setting)
        nodes = {key: self.functions.node(key) for key in keys}
        result: dict[tuple[int, ...], ZeroTest] = {}
        pending = []
        for key, node in nodes.items():
            if node == 0:  # folded to the constant 0: exact
                result[key] = ZeroTest(True, 0, 0, confirmed=True)
            else:
                pending.append(key)
        random_symbols = self.random_symbols(settings[0])
        for _ in range(points):
            if not pending:
                break
            rows = [self.point(s) for s in settings]
            # a nonzero residue proves a value nonzero (cheap, int64); the rest exactly
            modular = run_modular(self._schedule(tuple(nodes[k] for k in pending)), rows)
            if modular is not None:
                undecided = [key for column, key in enumerate(pending)
                             if not modular[:, column].any()]
                for key in pending:
                    if key not in undecided:
                        result[key] = ZeroTest(False, 1)
                pending = undecided
                if not pending:
                    break
            schedule = self._schedule(tuple(nodes[k] for k in pending))
            cells = np.empty((len(settings), len(self.functions.graph.inputs)), dtype=object)
            cells[...] = rows
            values = schedule.run(cells, exact=True)
            still = []
            for column, key in enumerate(pending):
                if any(values[r, column] != 0 for r in range(len(settings))):
                    result[key] = ZeroTest(False, 1)
                else:
                    still.append(key)
            pending = still
        for key in pending:
            result[key] = ZeroTest(True, points, self.degree(nodes[key], random_symbols))
        return {key: result[key] for key in keys}

    def confirm(self, key: tuple[int, ...], setting: Setting, test: ZeroTest,
                budget: int = CONFIRM_BUDGET) -> ZeroTest:
        """``test`` confirmed by expanding the function in ``setting`` (random inputs as
        symbols, the others exact rationals, (cos, sin) pairs reduced by C² → 1 − S²) when
        the expansion stays within ``budget`` terms: exactly 0 confirms it, anything else
        proves it nonzero."""
        if not test.zero or test.confirmed:
            return test
        randoms = self.random_symbols(setting)
        symbols: list[se.Basic] = []
        for s in self.functions.graph.inputs:
            if s in setting.aliases:
                symbols.append(setting.aliases[s])
            elif s in randoms:
                symbols.append(s)
            elif s in setting.fixed:
                value = setting.fixed[s]
                symbols.append(se.Rational(value.numerator, value.denominator))
            else:
                symbols.append(se.Integer(0))
        pairs = list(setting.pairs)
        try:
            value = expand(self.functions.graph, self.functions.node(key), symbols,
                           lambda e: reduce_unit_pairs(e, pairs), budget, 10 * budget)
            value = reduce_unit_pairs(value, pairs)
        except ExpansionTooLargeError:
            return test
        if value == 0:
            return ZeroTest(True, test.points, test.degree, confirmed=True)
        return ZeroTest(False, test.points)  # the expansion is exact: it is not zero
