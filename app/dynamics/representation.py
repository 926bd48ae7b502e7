"""Which representation a derivation uses, and the factored one's model data.

* ``expanded`` — the canonical expanded form (``lagrange.py``, ``canonical.py``): sparse
  and fast when every fixed angle is a multiple of 90° (the paper's arms, most real ones),
  where cos and sin are exactly 0 or ±1.
* ``factored`` — the shared expression graph of ``factored.py``: chosen when a fixed angle
  (a twist, an origin's rpy, an axis's inclination) is generic, since the expanded form then
  loses its sparsity (expanded, the zeros of a 5-joint arm with generic twists took 65 s, a
  6-joint one did not finish in 120 s). The functions are expanded only on demand
  (:class:`LazyFunctions`: one function, to display or simplify it, within
  ``EXPANSION_BUDGET`` terms); evaluation compiles the graph (``evaluate.py``) and zeros
  are found by exact arithmetic at random points (``identity.py``).

:func:`choose_representation` decides from the structure (the symbolic parameter table).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from fractions import Fraction
from functools import cached_property
from typing import Literal

import symengine as se

from app.dynamics.arm import Arm
from app.dynamics.canonical import canonical, reduce_unit_pairs
from app.dynamics.dag import ExpansionTooLargeError, expand
from app.dynamics.factored import ENTRY_NAMES, FactoredFunctions, entry_name, factored_functions
from app.dynamics.identity import Setting, ZeroTest, ZeroTester, exact_angle
from app.dynamics.kinematics import link_transform
from app.dynamics.parameters import ArmParameters, arm_parameters
from app.dynamics.vocabulary import Mode

Representation = Literal["expanded", "factored"]
REPRESENTATIONS: tuple[Representation, ...] = ("expanded", "factored")
EXPANSION_BUDGET = 20_000
"""Terms past which one function is not expanded (display, simplification)."""


def generic_angles(params: ArmParameters) -> list[str]:
    """The fixed angles of a symbolic table that are not multiples of 90° (by cos name)."""
    joints = {v.cos for v in params.variables if v.type == "R"}
    names = []
    for cos, _ in params.unit_pairs:
        if cos not in joints:
            stem = str(cos)[1:]
            base = stem.rstrip("0123456789")
            names.append({"a": "alpha", "th": "theta"}.get(base, base) + stem[len(base):])
    return names


DENSE_TERMS = 500
"""Terms of the symbolic transform products A_j⋯A_n (:func:`transform_terms`) past which an
arm with right angles only is dense too (many nonzero offsets: an 8-joint URDF-style arm
with every origin's xyz nonzero has 860–940 and took minutes expanded); the library arms have
21–311 (iiwa7)."""
PROBE_CAP = 2000
"""Terms at which :func:`transform_terms` stops counting."""


def _terms(expr: se.Basic) -> int:
    if expr == 0:
        return 0
    return len(expr.args) if isinstance(expr, se.Add) else 1


def transform_terms(arm: Arm, cap: int = PROBE_CAP) -> tuple[int, bool]:
    """Σ_j terms of the symbolic A_j⋯A_n (each product expanded, as the expanded derivation
    keeps them), and whether the count stopped at ``cap``: milliseconds, a measure of how
    large the expanded form grows."""
    params = arm_parameters(arm, "symbolic")
    product = None
    total = 0
    for j in range(arm.n, 0, -1):
        link = link_transform(params, j)
        product = link if product is None else (link * product).applyfunc(se.expand)
        total += sum(_terms(entry) for entry in product)
        if total > cap:
            return total, True
    return total, False


def choose_representation(arm: Arm) -> tuple[Representation, str]:
    """The representation for ``arm``, and why (see the module docstring): ``factored``
    when a fixed angle is generic, or when the transforms have more than
    :data:`DENSE_TERMS` terms expanded; else ``expanded``."""
    angles = generic_angles(arm_parameters(arm, "symbolic"))
    if angles:
        shown = ", ".join(angles[:4]) + (", …" if len(angles) > 4 else "")
        return "factored", (f"{len(angles)} fixed angle(s) not a multiple of 90° ({shown}): "
                            "kept as a shared factored graph, expanded only on demand")
    terms, _ = transform_terms(arm, DENSE_TERMS)
    if terms > DENSE_TERMS:
        return "factored", (f"right angles, but the expanded transforms have more than "
                            f"{DENSE_TERMS} terms: kept as a shared factored graph, expanded "
                            "only on demand")
    return "expanded", (f"every fixed angle is a multiple of 90° and the expanded transforms "
                        f"have {terms} terms: the expanded canonical form stays sparse")


def _exact(value: float) -> Fraction:
    return Fraction(float(value))


class Factored:
    """The factored functions of one arm structure, with the arm's values and the zero tests.

    Built from the arm: the structural graph (symbolic table inputs: compiled for evaluation,
    expanded on demand) and, for the zero tests, the graph with every pseudo-inertia entry an
    input (``full``)."""

    def __init__(self, arm: Arm) -> None:
        self.arm = arm
        self.params = arm_parameters(arm, "symbolic")
        self.functions: FactoredFunctions = factored_functions(self.params)

    @cached_property
    def full(self) -> FactoredFunctions:
        return factored_functions(self.params, full_inertia=True)

    @cached_property
    def tester(self) -> ZeroTester:
        joint_pairs = [(v.cos, v.sin) for v in self.params.variables if v.type == "R"]
        return ZeroTester(self.full, list(dict.fromkeys(joint_pairs + self.params.unit_pairs)))

    # ------------------------------------------------------------ settings of the inputs
    @property
    def joint_pairs(self) -> list[tuple[se.Symbol, se.Symbol]]:
        return [(v.cos, v.sin) for v in self.params.variables if v.type == "R"]

    @property
    def prismatic(self) -> list[se.Symbol]:
        return [v.length for v in self.params.variables if v.type == "P"]

    def _angle_pairs(self) -> list[tuple[se.Symbol, se.Symbol]]:
        joints = {c for c, _ in self.joint_pairs}
        return [(c, s) for c, s in self.params.unit_pairs if c not in joints]

    def kinematic_values(self, arm: Arm | None = None) -> dict[se.Symbol, Fraction]:
        """The parameter values of ``arm`` (default the structure's own; the same structure),
        exact (generic angles on the unit circle)."""
        table = self.params.values if arm is None or arm is self.arm else \
            arm_parameters(arm, "symbolic").values
        values = {s: _exact(v) for s, v in table.items()}
        for cos, sin in self._angle_pairs():
            values[cos], values[sin] = exact_angle(table[cos], table[sin])
        return values

    def values_setting(self, arm: Arm | None = None) -> Setting:
        """Numeric mode: the joint variables random, the parameters the arm's values."""
        arm = arm or self.arm
        numeric = arm_parameters(arm, "numeric")
        fixed = self.kinematic_values(arm)
        for link, J in zip(self.full.inertia_symbols or [], numeric.J):
            for r in range(4):
                for c in range(r, 4):
                    fixed[link[entry_name(r, c)]] = _exact(float(J[r, c]))
        return Setting(fixed, self.prismatic, self.joint_pairs)

    def structure_setting(self, params: ArmParameters | None = None) -> Setting:
        """Symbolic mode: every input random (the inertial entries as the table ``params``,
        default the arm's own, has them: zero, or one random value per symbol)."""
        params = params or self.params
        pairs = self.joint_pairs + self._angle_pairs()
        paired = {s for pair in pairs for s in pair}
        kinematic = [s for s in self.params.values if s not in paired]
        drawn = {s for J in params.J for s in J.free_symbols}
        aliases = {}
        for link, J in zip(self.full.inertia_symbols or [], params.J):
            for r in range(4):
                for c in range(r, 4):
                    if J[r, c] != 0:
                        aliases[link[entry_name(r, c)]] = J[r, c]
        return Setting({}, [*self.prismatic, *kinematic, *sorted(drawn, key=str)], pairs,
                       aliases)

    def probe_setting(self, directions: Mapping[int, Mapping[str, float]]) -> Setting:
        """What a zero rests on: the joint variables random, the kinematics and gravity the
        arm's, no rotor, the pseudo-inertias a probe direction ({link: {entry: value}})."""
        fixed = self.kinematic_values()
        for symbol in self.params.armature:
            if isinstance(symbol, se.Symbol):
                fixed[symbol] = Fraction(0)
        for index, entries in directions.items():
            link = (self.full.inertia_symbols or [])[index - 1]
            for name in ENTRY_NAMES:
                fixed[link[name]] = _exact(entries.get(name, 0.0))
        return Setting(fixed, self.prismatic, self.joint_pairs)

    def test(self, keys, setting: Setting) -> dict[tuple[int, ...], ZeroTest]:
        return self.tester.test(keys, setting)

    # ------------------------------------------------------------ expansion on demand
    def expand(self, key: tuple[int, ...], mode: Mode, values: Mapping[se.Symbol, float],
               budget: int | None = None) -> se.Basic:
        """One function expanded to the canonical form: numeric mode with ``values``;
        ExpansionTooLargeError past ``budget`` terms (default :data:`EXPANSION_BUDGET`)."""
        budget = EXPANSION_BUDGET if budget is None else budget
        inputs = self.functions.graph.inputs
        variables = set(self.functions.variables)
        joint = [(v.cos, v.sin) for v in self.params.variables if v.type == "R"]
        if mode == "numeric":
            symbols = [s if s in variables else se.RealDouble(values[s]) for s in inputs]
            pairs = joint
        else:
            symbols, pairs = list(inputs), self.params.unit_pairs
        expr = expand(self.functions.graph, self.functions.node(key), symbols,
                      lambda e: reduce_unit_pairs(e, pairs), budget)
        return canonical(expr, pairs)


class LazyFunctions(Mapping):
    """D_ij, D_ijk or D_i of a factored model by key, expanded on first use (a zero function
    is 0 at once, from the zero test); ExpansionTooLargeError past ``EXPANSION_BUDGET``."""

    def __init__(self, factored: Factored, keys: list, mode: Mode,
                 values: Mapping[se.Symbol, float], zeros: _ZeroPattern) -> None:
        self.factored, self._keys, self._mode = factored, keys, mode
        self._values, self.zeros = values, zeros
        self._cache: dict = {}

    def _full_key(self, key) -> tuple[int, ...]:
        return key if isinstance(key, tuple) else (key,)

    def __getitem__(self, key) -> se.Basic:
        if key not in self._cache:
            if key not in self._keys:
                raise KeyError(key)
            full = self._full_key(key)
            if self.zeros.zero(full):
                self._cache[key] = se.Integer(0)
            else:
                try:
                    self._cache[key] = self.factored.expand(full, self._mode, self._values)
                except ExpansionTooLargeError as error:
                    name = "D" + "".join(str(i) for i in full)
                    raise ExpansionTooLargeError(("function",), (
                        f"{name}: its expanded form has {error.message} (budget "
                        f"{EXPANSION_BUDGET} terms): the arm's generic angles make it dense; "
                        "evaluate it instead")) from None
        return self._cache[key]

    def __iter__(self) -> Iterator:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)

    def __eq__(self, other: object) -> bool:
        return self is other

    __hash__ = object.__hash__


class _ZeroPattern:
    """Which functions of a factored model are zero in its own mode (tested once, lazily)."""

    def __init__(self, factored: Factored, mode: Mode, arm: Arm) -> None:
        self._factored, self._mode, self._arm = factored, mode, arm
        self._tests: dict[tuple[int, ...], ZeroTest] | None = None

    @property
    def tests(self) -> dict[tuple[int, ...], ZeroTest]:
        if self._tests is None:
            f = self._factored
            setting = (f.values_setting(self._arm) if self._mode == "numeric"
                       else f.structure_setting())
            self._tests = f.test(f.functions.keys(), setting)
        return self._tests

    def zero(self, key: tuple[int, ...]) -> bool:
        return self.tests[key].zero


def factored_functions_of(factored: Factored, mode: Mode, arm: Arm
                          ) -> tuple[LazyFunctions, LazyFunctions, LazyFunctions, _ZeroPattern]:
    """The lazy D_ij, D_ijk, D_i mappings of ``arm`` (its values in numeric mode)."""
    values = arm_parameters(arm, "symbolic").values
    zeros = _ZeroPattern(factored, mode, arm)
    f = factored.functions
    return (LazyFunctions(factored, list(f.D_ij), mode, values, zeros),
            LazyFunctions(factored, list(f.D_ijk), mode, values, zeros),
            LazyFunctions(factored, list(f.D_i), mode, values, zeros), zeros)


__all__ = [
    "EXPANSION_BUDGET",
    "REPRESENTATIONS",
    "ExpansionTooLargeError",
    "Factored",
    "LazyFunctions",
    "Representation",
    "choose_representation",
    "factored_functions_of",
    "generic_angles",
]
