"""The derived model: everything computed from an arm, kept apart from the arm itself.

``derive(arm, mode)`` is the one entry point: it returns a :class:`DerivedModel` holding the
canonical D_ij (Eq. 2), D_ijk (Eq. 3) and D_i (Eq. 4) of the arm, with the parameter table
they are written in. Names follow the paper: D_ij → ``"D12"``, D_ijk → ``"D455"``,
D_i → ``"D6"`` (indices from 1).

A model holds no compiled code: what is computed from it (the compiled evaluator, term
layouts, generated programs) lives in :class:`PerModel` caches keyed weakly by the model, so a
model dropped by its holders is freed with everything computed from it. ``with_arm`` re-bases a
model on another arm of the same structure, sharing its expressions (and their compiled code).
"""

from __future__ import annotations

import dataclasses
import re
import threading
import time
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterator
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Generic, Literal, TypeVar

import symengine as se

from app.dynamics.arm import Arm
from app.dynamics.canonical import chop
from app.dynamics.kinematics import Kinematics
from app.dynamics.lagrange import coriolis_functions, gravity_functions, inertia_functions
from app.dynamics.parameters import ArmParameters, arm_parameters, structure_key
from app.dynamics.representation import (
    Factored,
    Representation,
    choose_representation,
    factored_functions_of,
)
from app.dynamics.vocabulary import Mode

Kind = Literal["inertia", "coriolis", "gravity"]
Progress = Callable[[float, str], None]
T = TypeVar("T")


def all_function_indices(n: int) -> Iterator[tuple[int, ...]]:
    """Every function's indices in the order the paper lists them: D_ij (Eq. 2), D_ijk
    (Eq. 3), D_i (Eq. 4), each index from 1 to n."""
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            yield (i, j)
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            for k in range(1, n + 1):
                yield (i, j, k)
    for i in range(1, n + 1):
        yield (i,)


def function_name(indices: tuple[int, ...]) -> str:
    """The paper's name of a function: (1, 2) → "D12", (4, 5, 5) → "D455", (6,) → "D6"."""
    return "D" + "".join(str(i) for i in indices)


def rate_symbols(n: int) -> tuple[list[se.Symbol], list[se.Symbol]]:
    """Symbols qd1..qdn and qdd1..qddn for the joint velocities and accelerations of Eq. 1."""
    return ([se.Symbol(f"qd{i}") for i in range(1, n + 1)],
            [se.Symbol(f"qdd{i}") for i in range(1, n + 1)])


@dataclass(frozen=True, eq=False)
class DerivedModel:
    """The dynamic projection functions of one arm in one parameter mode.

    Compared and hashed by identity: caches of what is computed from it key on the model
    object, weakly (:class:`PerModel`). Pickles without its parameter table (symengine
    matrices do not pickle), which the receiver rebuilds from the arm."""

    arm: Arm
    mode: Mode
    params: ArmParameters
    D_ij: dict[tuple[int, int], se.Basic]  # i ≤ j
    D_ijk: dict[tuple[int, int, int], se.Basic]  # j ≤ k
    D_i: dict[int, se.Basic]
    seconds: float
    timings: dict[str, float] = field(default_factory=dict)
    origin: DerivedModel | None = field(default=None, repr=False)
    """The model whose expressions this one shares (``with_arm``), None when they are its own."""
    exact: bool = True
    """The functions are the arm's own derivation (False once edited, e.g. simplified): only
    then may another method (recursive Newton–Euler) compute the same forces from the arm."""
    representation: Representation = "expanded"
    """``expanded`` (the canonical expanded form) or ``factored`` (a shared expression graph:
    D_ij, D_ijk, D_i are then mappings that expand one function on first use, within a
    budget); see :mod:`app.dynamics.representation`."""
    representation_reason: str = ""
    factored: Factored | None = field(default=None, repr=False)
    """The factored functions (graph, zero tests) of a ``factored`` model, else None."""

    @property
    def n(self) -> int:
        return self.arm.n

    @property
    def owner(self) -> DerivedModel:
        """The model that owns these expressions: ``origin`` while they are still the very
        dictionaries it holds (``dataclasses.replace`` with new ones makes this model their
        owner), else this model. Caches of compiled code key on it: once per structure."""
        origin = self.origin
        if (origin is not None and origin.D_ij is self.D_ij and origin.D_ijk is self.D_ijk
                and origin.D_i is self.D_i):
            return origin
        return self

    @property
    def factored_graph(self) -> Factored | None:
        """The factored functions while D_ij, D_ijk, D_i are still the factored ones (None for
        an expanded model or one whose functions were replaced, e.g. simplified)."""
        factored = self.factored
        if factored is None or not all(getattr(d, "factored", None) is factored
                                       for d in (self.D_ij, self.D_ijk, self.D_i)):
            return None
        return factored

    @cached_property
    def input_values(self) -> dict[se.Symbol, float]:
        """The values of the parameter inputs of the compiled routine: the parameter table's
        (symbolic mode; none in expanded numeric mode); for a factored model, whose graph has
        the symbolic table's symbols as inputs in both modes, the arm's symbolic values."""
        if self.factored_graph is not None:
            return dict(arm_parameters(self.arm, "symbolic").values)
        return dict(self.params.values)

    def __reduce__(self) -> tuple[Any, ...]:
        # the parameter table does not pickle (symengine matrices): the receiver rebuilds it
        # from the arm; the origin stays behind (the copy owns the expressions it receives).
        # A factored model's graph is rebuilt from the arm (milliseconds).
        if self.factored_graph is not None:
            return (_unpickled_factored, (self.arm, self.mode, self.seconds, dict(self.timings),
                                          self.representation_reason))
        return (_unpickled, (self.arm, self.mode, dict(self.D_ij), dict(self.D_ijk),
                             dict(self.D_i), self.seconds, dict(self.timings), self.exact))

    def is_zero(self, name: str) -> bool:
        """Whether a function is zero, without expanding it (factored models: the exact
        random-point test, ``identity.py``)."""
        indices = parse_function_name(name, self.n)
        factored = self.factored_graph
        if factored is None:
            return self.function(name) == 0
        return self.D_ij.zeros.zero(canonical_indices(indices))

    @property
    def variables(self) -> list[se.Symbol]:
        """The canonical joint variables S_i, C_i, d_i in joint order."""
        return [s for v in self.params.variables for s in v.symbols]

    @cached_property
    def as_numeric(self) -> DerivedModel:
        """This model in numeric mode (itself, or its values substituted; built once)."""
        return self if self.mode == "numeric" else numeric_model(self)

    def inertia(self, i: int, j: int) -> se.Basic:
        """D_ij for any order of i, j."""
        return self.D_ij[(min(i, j), max(i, j))]

    def coriolis(self, i: int, j: int, k: int) -> se.Basic:
        """D_ijk for any order of j, k."""
        return self.D_ijk[(i, min(j, k), max(j, k))]

    def functions(self) -> Iterator[tuple[tuple[int, ...], se.Basic]]:
        """Every function of the paper, both orders of symmetric pairs, in the paper's order:
        D_ij (all i, j), D_ijk (all i, j, k), D_i."""
        n = self.n
        for i in range(1, n + 1):
            for j in range(1, n + 1):
                yield (i, j), self.inertia(i, j)
        for i in range(1, n + 1):
            for j in range(1, n + 1):
                for k in range(1, n + 1):
                    yield (i, j, k), self.coriolis(i, j, k)
        for i in range(1, n + 1):
            yield (i,), self.D_i[i]

    def function(self, name: str) -> se.Basic:
        """A function by its paper name, e.g. ``"D455"``; KeyError names what is valid."""
        indices = parse_function_name(name, self.n)
        if len(indices) == 2:
            return self.inertia(*indices)
        if len(indices) == 3:
            return self.coriolis(*indices)
        return self.D_i[indices[0]]


def _unpickled(arm: Arm, mode: Mode, D_ij: dict, D_ijk: dict, D_i: dict, seconds: float,
               timings: dict[str, float], exact: bool = True) -> DerivedModel:
    return DerivedModel(arm, mode, arm_parameters(arm, mode), D_ij, D_ijk, D_i, seconds, timings,
                        exact=exact)


def _unpickled_factored(arm: Arm, mode: Mode, seconds: float, timings: dict[str, float],
                        reason: str) -> DerivedModel:
    return _factored_model(arm, mode, Factored(arm), seconds, timings, reason)


def canonical_indices(indices: tuple[int, ...]) -> tuple[int, ...]:
    """The indices of a function's one name (its symmetric twins share it): the pair of D_ij
    sorted (Eq. 2), j and k of D_ijk sorted (Eq. 3), D_i as it is."""
    if len(indices) == 2:
        return (min(indices), max(indices))
    if len(indices) == 3:
        return (indices[0], min(indices[1:]), max(indices[1:]))
    return indices


def _factored_model(arm: Arm, mode: Mode, factored: Factored, seconds: float,
                    timings: dict[str, float], reason: str) -> DerivedModel:
    D_ij, D_ijk, D_i, _ = factored_functions_of(factored, mode, arm)
    return DerivedModel(arm, mode, arm_parameters(arm, mode), D_ij, D_ijk, D_i,  # type: ignore[arg-type]
                        seconds, timings, representation="factored",
                        representation_reason=reason, factored=factored)


_MISSING = object()


class PerModel(Generic[T]):
    """``compute(model, *key)`` memoised for as long as ``model`` lives.

    A weak map keyed by the model (hashed by identity): a model dropped by its holders is
    freed, and what was computed from it with it, so a computed value must not refer to its
    model (it would keep it alive). At most ``size`` keys per model, least recently used
    dropped. Each (model, key) is computed once even under concurrent first use: compiling
    or factoring takes seconds, and doing it twice at once would only double the wait.
    """

    def __init__(self, compute: Callable[..., T], *, size: int = 64) -> None:
        self._compute = compute
        self.size = size
        self._values: weakref.WeakKeyDictionary[DerivedModel, OrderedDict[Hashable, T]] = \
            weakref.WeakKeyDictionary()
        self._lock = threading.Lock()
        self._pending: dict[tuple[int, Hashable], threading.Lock] = {}

    def _get(self, model: DerivedModel, key: Hashable) -> Any:
        values = self._values.get(model)
        if values is None or key not in values:
            return _MISSING
        values.move_to_end(key)
        return values[key]

    def __call__(self, model: DerivedModel, *key: Hashable) -> T:
        with self._lock:
            value = self._get(model, key)
            if value is not _MISSING:
                return value
            # id(model) is safe as a key here: the caller holds the model until we return
            pending = self._pending.setdefault((id(model), key), threading.Lock())
        with pending:
            with self._lock:
                value = self._get(model, key)
            if value is not _MISSING:
                return value
            try:
                value = self._compute(model, *key)
                with self._lock:
                    values = self._values.setdefault(model, OrderedDict())
                    values[key] = value
                    while len(values) > self.size:
                        values.popitem(last=False)
            finally:
                with self._lock:
                    self._pending.pop((id(model), key), None)
        return value


_FUNCTION_NAME = re.compile(r"D[0-9]{1,3}", re.ASCII)
"""ASCII digits only: str.isdigit() and int() also take "D١١" or "D１１"."""


def _name_indices(name: str) -> tuple[int, ...]:
    """(i, j, ...) from a "D12"-style name, indices unchecked; ValueError if not such a name."""
    if not (isinstance(name, str) and _FUNCTION_NAME.fullmatch(name)):
        raise ValueError(f"function {name!r}: expected a name such as D11, D123 or D2")
    return tuple(int(c) for c in name[1:])


def parse_function_name(name: str, n: int) -> tuple[int, ...]:
    """(i, j, ...) from "D12"-style names; ValueError naming the problem."""
    indices = _name_indices(name)
    if any(not 1 <= i <= n for i in indices):
        raise ValueError(f"function {name!r}: indices must lie in 1..{n}")
    return indices


def canonical_function_name(name_or_indices: str | tuple[int, ...]) -> str:
    """The one name of a function and its symmetric twins: D_ij = D_ji (Eq. 2), so the pair is
    sorted, D21 → D12; D_ijk = D_ikj (Eq. 3), so j, k are sorted, D132 → D123; D6 stays D6.

    Takes a name or its indices; the indices are not checked against an arm
    (:func:`parse_function_name` does that)."""
    indices = (_name_indices(name_or_indices) if isinstance(name_or_indices, str)
               else tuple(name_or_indices))
    return function_name(canonical_indices(indices))


def derive(arm: Arm, mode: Mode = "numeric", *, progress: Progress | None = None,
           representation: Representation | None = None) -> DerivedModel:
    """Derive D_ij (Eq. 2), D_ijk (Eq. 3) and D_i (Eq. 4) of ``arm`` in canonical form.

    ``mode="symbolic"``: every nonzero constant a symbol, zeros exact, declared symmetries
    applied; ``mode="numeric"``: the arm's values. ``progress(fraction, stage)`` is called
    between stages. ``representation`` (default: chosen by the structure,
    ``representation.choose_representation``): ``expanded`` or ``factored``.
    """
    report = progress or (lambda fraction, stage: None)
    start = time.perf_counter()
    timings: dict[str, float] = {}
    chosen, reason = choose_representation(arm)
    if representation is not None and representation != chosen:
        chosen, reason = representation, f"{representation} (asked for)"
    if chosen == "factored":
        report(0.0, "factored graph (Eqs. 2–4)")
        factored = Factored(arm)
        timings["factored graph (Eqs. 2–4)"] = time.perf_counter() - start
        report(1.0, "done")
        return _factored_model(arm, mode, factored, time.perf_counter() - start, timings,
                               reason)

    def stage(name: str, fraction: float, work: Callable):
        report(fraction, name)
        begin = time.perf_counter()
        value = work()
        timings[name] = time.perf_counter() - begin
        return value

    params = arm_parameters(arm, mode)
    kin = Kinematics(params)
    D_ij = stage("inertia D_ij (Eq. 2)", 0.0, lambda: inertia_functions(kin))
    D_ijk = stage("coriolis D_ijk (Eq. 3)", 0.45, lambda: coriolis_functions(kin, D_ij))
    D_i = stage("gravity D_i (Eq. 4)", 0.9, lambda: gravity_functions(kin))
    report(1.0, "done")
    return DerivedModel(arm, mode, params, D_ij, D_ijk, D_i, time.perf_counter() - start, timings,
                        representation="expanded", representation_reason=reason)


def with_arm(model: DerivedModel, arm: Arm) -> DerivedModel:
    """``model`` re-based on ``arm``: the same expressions (shared, not copied: their compiled
    code too), ``arm``'s parameter table and so its values. A symbolic model serves every arm
    of its structure; a numeric one only arms with the same joints and gravity (its numbers
    are in the expressions). ValueError otherwise. Cheap: no derivation, no compilation."""
    if arm == model.arm:
        return model
    if model.mode == "numeric":
        values = lambda a: (a.convention, a.joints, a.gravity, a.base, a.tool)
        if values(arm) != values(model.arm):
            raise ValueError("arm: its values differ from the numeric model's; use "
                             "numeric_model(symbolic, arm)")
    elif structure_key(arm) != structure_key(model.arm):
        raise ValueError("arm: its structure differs from the symbolic model's; derive it")
    return dataclasses.replace(model, arm=arm, params=arm_parameters(arm, model.mode),
                               origin=model.owner)


def numeric_model(symbolic: DerivedModel, arm: Arm | None = None) -> DerivedModel:
    """The numeric model of ``arm`` (default: the symbolic model's arm) from a symbolic one of
    the same structure, by substituting the values: no re-derivation."""
    arm = arm or symbolic.arm
    if symbolic.mode != "symbolic":
        raise ValueError("numeric_model needs a symbolic model")
    if structure_key(arm) != structure_key(symbolic.arm):
        raise ValueError("arm: its structure differs from the symbolic model's; derive it")
    start = time.perf_counter()
    factored = symbolic.factored_graph
    if factored is not None:  # the same graph, the arm's values: nothing to substitute
        return _factored_model(arm, "numeric", factored, time.perf_counter() - start,
                               {"substitution": 0.0}, symbolic.representation_reason)
    numeric = arm_parameters(arm, "numeric")
    values = {s: se.RealDouble(v) for s, v in arm_parameters(arm, "symbolic").values.items()}

    def substitute(expr: se.Basic) -> se.Basic:
        return chop(se.expand(expr.xreplace(values))) if expr != 0 else expr

    return DerivedModel(
        arm, "numeric", numeric,
        {k: substitute(v) for k, v in symbolic.D_ij.items()},
        {k: substitute(v) for k, v in symbolic.D_ijk.items()},
        {k: substitute(v) for k, v in symbolic.D_i.items()},
        time.perf_counter() - start, {"substitution": time.perf_counter() - start},
    )
