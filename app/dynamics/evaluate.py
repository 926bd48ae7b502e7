"""Numeric evaluation of D_ij, D_ijk, D_i and F (Eq. 1), vectorised over N samples.

The canonical functions are compiled once per set of expressions into one machine-code routine
(symengine's ``Lambdify`` with common-subexpression elimination, LLVM backend when present)
that takes the joint variables and, in symbolic mode, the parameter values as inputs: a
numeric edit of a symbolic model (``model.with_arm``, or ``values``) costs no recompilation.
No per-sample symbolic work. A ``factored`` model (``representation.py``) is compiled from
its expression graph instead, never expanded: the graph's nodes grouped by depth and
operation, one vectorised numpy operation per group, samples taken in chunks so that memory
stays bounded (``dag.evaluate_chunked``).

:func:`evaluator` is the way in. The routine is cached weakly by the model that owns the
expressions (``DerivedModel.owner``): compiled once per structure, even under concurrent
first use, and freed with the model. An :class:`Evaluator` binds it to one model's joint
offsets and parameter values; it is cheap and not cached.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import symengine as se

from app.dynamics.actuators import actuator_forces
from app.dynamics.dag import Schedule, evaluate_chunked
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, PerModel


class SampleError(FieldError):
    """Bad samples at ``("samples", "q")`` (etc.): ``samples.q: ...``."""


@dataclass(frozen=True)
class Evaluation:
    """Values along N samples: D_ij (N,n,n), D_ijk (N,n,n,n), D_i (N,n), F (N,n); F includes
    the drive's terms J_a,i q̈_i + b_i q̇_i + f_i sign(q̇_i) (``actuators.py``), D_ij does not
    (the paper's, the links' only)."""

    D_ij: np.ndarray
    D_ijk: np.ndarray
    D_i: np.ndarray
    F: np.ndarray

    def as_lists(self) -> dict[str, list]:
        return {"F": self.F.tolist(), "D_ij": self.D_ij.tolist(), "D_ijk": self.D_ijk.tolist(),
                "D_i": self.D_i.tolist()}


LARGE = 5000
"""Monomials above which LLVM's optimiser is skipped: for the 21,000 of a symbolic 7-joint
arm it triples the compile time (9 s against 3.7 s here) to evaluate 1000 samples in 11 ms
instead of 55 ms; below it, optimised code costs well under a second to build."""


def _compile(inputs: list[se.Symbol], outputs: list[se.Basic]):
    size = sum(len(se.Add.make_args(o)) for o in outputs)
    options = {"opt_level": 0} if size > LARGE else {}
    try:
        return se.Lambdify(inputs, outputs, cse=True, backend="llvm", **options)
    except (RuntimeError, ValueError, TypeError):  # a symengine build without LLVM
        return se.Lambdify(inputs, outputs, cse=True)


@dataclass(frozen=True)
class Routine:
    """The compiled D_ij (i ≤ j), D_ijk (j ≤ k) and D_i of one set of expressions, with where
    each output goes. Holds no model: it lives in a cache keyed weakly by the model."""

    function: Callable[[np.ndarray], np.ndarray]
    parameter_symbols: list[se.Symbol]
    ij: np.ndarray  # (distinct D_ij, 2), 0-based
    ijk: np.ndarray  # (distinct D_ijk, 3), 0-based


@dataclass(frozen=True)
class GraphRoutine:
    """A factored model's outputs evaluated from its graph (inputs (N, m) → (N, outputs))."""

    schedule: Schedule

    def __call__(self, inputs: np.ndarray) -> np.ndarray:
        return evaluate_chunked(self.schedule, inputs)


def output_keys(n: int) -> tuple[list[tuple[int, int]], list[tuple[int, int, int]]]:
    """The 1-based keys of the compiled outputs, in their order: the D_ij with i ≤ j, then the
    D_ijk with j ≤ k (then the n D_i)."""
    keys_ij = [(i, j) for i in range(1, n + 1) for j in range(i, n + 1)]
    keys_ijk = [(i, j, k) for i in range(1, n + 1) for j in range(1, n + 1)
                for k in range(j, n + 1)]
    return keys_ij, keys_ijk


def compile_model(model: DerivedModel) -> Routine:
    """Compile ``model``'s functions: inputs the joint variables, then the parameter symbols
    (a factored model: its graph's, the symbolic table's symbols in either mode)."""
    n = model.n
    keys_ij, keys_ijk = output_keys(n)
    factored = model.factored_graph
    if factored is not None:
        functions = factored.functions
        nodes = ([functions.D_ij[k] for k in keys_ij] + [functions.D_ijk[k] for k in keys_ijk]
                 + [functions.D_i[i] for i in range(1, n + 1)])
        return Routine(GraphRoutine(functions.graph.schedule(nodes)),
                       list(functions.parameters),
                       np.array(keys_ij, dtype=int).reshape(-1, 2) - 1,
                       np.array(keys_ijk, dtype=int).reshape(-1, 3) - 1)
    outputs = ([model.D_ij[k] for k in keys_ij] + [model.D_ijk[k] for k in keys_ijk]
               + [model.D_i[i] for i in range(1, n + 1)])
    parameter_symbols = list(model.params.values)
    return Routine(_compile(model.variables + parameter_symbols, outputs), parameter_symbols,
                   np.array(keys_ij, dtype=int).reshape(-1, 2) - 1,
                   np.array(keys_ijk, dtype=int).reshape(-1, 3) - 1)


_routines: PerModel[Routine] = PerModel(compile_model)


def joint_variables(model: DerivedModel, q: np.ndarray) -> np.ndarray:
    """The canonical inputs (N, m): S_i, C_i of theta_i = q_i + offset, d_i = q_i + offset."""
    return _write_joint_variables(model, q, np.empty((len(q), _variable_columns(model))))


def _variable_columns(model: DerivedModel) -> int:
    """m: two inputs (S_i, C_i) per revolute joint, one (d_i) per prismatic joint."""
    return sum(2 if variable.type == "R" else 1 for variable in model.params.variables)


def _write_joint_variables(model: DerivedModel, q: np.ndarray, out: np.ndarray) -> np.ndarray:
    """:func:`joint_variables` written into the first columns of ``out`` (N, ≥ m), each
    column computed as a lone column (the same bits whatever ``out`` is)."""
    column = 0
    for index, variable in enumerate(model.params.variables):
        value = q[:, index] + variable.offset if variable.offset else q[:, index]
        if variable.type == "R":
            out[:, column] = np.sin(value)
            out[:, column + 1] = np.cos(value)
            column += 2
        else:
            out[:, column] = value
            column += 1
    return out


def _parameter_vector(model: DerivedModel, routine: Routine,
                      values: dict[se.Symbol, float] | None = None) -> np.ndarray:
    """The routine's parameter inputs: ``model``'s values (``input_values``), or ``values``
    where given."""
    table = {**model.input_values, **(values or {})}
    return np.array([table[s] for s in routine.parameter_symbols], dtype=float)


def _model_parameters(model: DerivedModel) -> np.ndarray:
    vector = _parameter_vector(model, _routines(model.owner))
    vector.setflags(write=False)
    return vector


_parameters: PerModel[np.ndarray] = PerModel(_model_parameters)
"""The parameter inputs of a model's own values, once per model (not per evaluation)."""


class Evaluator:
    """The compiled functions of one derived model, evaluated with its arm's joint offsets
    and parameter values (or ``values`` given per call)."""

    def __init__(self, model: DerivedModel, routine: Routine) -> None:
        self.model = model
        self.routine = routine

    def joint_variables(self, q: np.ndarray) -> np.ndarray:
        """The canonical inputs (N, m) at q (N, n); see :func:`joint_variables`."""
        return joint_variables(self.model, q)

    def outputs(self, q: np.ndarray, values: dict[se.Symbol, float] | None = None
                ) -> np.ndarray:
        """The compiled outputs at joint positions q (N,n), as computed: (N, outputs), the
        distinct D_ij (i ≤ j), then the distinct D_ijk (j ≤ k), then D_i, each in the order of
        :func:`output_keys` (what :meth:`functions` scatters into full arrays)."""
        n = self.model.n
        q = np.asarray(q, dtype=float).reshape(-1, n)
        N = len(q)
        routine = self.routine
        parameters = _parameters(self.model) if not values else _parameter_vector(
            self.model, routine, values)
        width = _variable_columns(self.model)
        inputs = np.empty((N, width + len(parameters)))  # [joint variables | parameters]
        _write_joint_variables(self.model, q, inputs)
        inputs[:, width:] = parameters
        return np.asarray(routine.function(inputs)).reshape(N, -1)

    def functions(self, q: np.ndarray, values: dict[se.Symbol, float] | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """D_ij (N,n,n), D_ijk (N,n,n,n), D_i (N,n) at joint positions q (N,n)."""
        n = self.model.n
        flat = self.outputs(q, values)
        N = len(flat)
        routine = self.routine
        ij, ijk = routine.ij, routine.ijk
        D_ij = np.empty((N, n, n))
        values_ij = flat[:, : len(ij)]
        D_ij[:, ij[:, 0], ij[:, 1]] = values_ij
        D_ij[:, ij[:, 1], ij[:, 0]] = values_ij
        D_ijk = np.empty((N, n, n, n))
        values_ijk = flat[:, len(ij): len(ij) + len(ijk)]
        D_ijk[:, ijk[:, 0], ijk[:, 1], ijk[:, 2]] = values_ijk
        D_ijk[:, ijk[:, 0], ijk[:, 2], ijk[:, 1]] = values_ijk
        D_i = flat[:, len(ij) + len(ijk):]
        return D_ij, D_ijk, D_i

    def __call__(self, q, qd, qdd, values: dict[se.Symbol, float] | None = None) -> Evaluation:
        q, qd, qdd = check_samples(self.model.n, q, qd, qdd)
        D_ij, D_ijk, D_i = self.functions(q, values)
        F = generalized_forces(D_ij, D_ijk, D_i, qd, qdd)
        F = F + actuator_forces(self.model.params, qd, qdd, values)  # the drive's terms
        return Evaluation(D_ij, D_ijk, D_i, F)


def generalized_forces(D_ij: np.ndarray, D_ijk: np.ndarray, D_i: np.ndarray,
                       qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """F_i = Σ_j D_ij q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i (Eq. 1), (N, n)."""
    return (np.einsum("nij,nj->ni", D_ij, qdd) + np.einsum("nijk,nj,nk->ni", D_ijk, qd, qd)
            + D_i)


def _has_text_or_bool(value: Any) -> bool:
    """Whether nested lists hold text or booleans, which np.asarray(dtype=float) would read
    as numbers ("0.1" → 0.1, True → 1.0): numbers must be numbers."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, (str, bytes, bool, np.bool_)):
            return True
    return False


def check_samples(n: int, q, qd, qdd, *, names: tuple[str, str, str] = ("q", "qd", "qdd")
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples as float arrays (N, n); SampleError names the bad field (``names``: the
    fields' names, e.g. ("q", "qd", "tau") for forward dynamics)."""
    arrays = []
    for name, value in zip(names, (q, qd, qdd)):
        if (isinstance(value, np.ndarray) and value.dtype.kind not in "iuf") or (
                not isinstance(value, np.ndarray) and _has_text_or_bool(value)):
            raise SampleError(("samples", name), "expected a list of rows of numbers (not "
                                                 "text or booleans)")
        try:
            array = np.asarray(value, dtype=float)
        except OverflowError:  # an integer past the float range (JSON's 1 and 400 zeros)
            raise SampleError(("samples", name), "values must be finite: a number is out of "
                                                 "range") from None
        except (TypeError, ValueError):
            raise SampleError(("samples", name), "expected a list of rows of numbers") from None
        if array.ndim == 1 and array.size == n:
            array = array.reshape(1, n)
        if array.ndim != 2 or array.shape[1] != n:
            raise SampleError(("samples", name), f"expected N rows of {n} values, got shape "
                                                 f"{list(array.shape)}")
        if not np.isfinite(array).all():
            raise SampleError(("samples", name), "values must be finite")
        arrays.append(array)
    if not arrays[0].shape == arrays[1].shape == arrays[2].shape:
        raise SampleError(("samples",), f"{names[0]}, {names[1]} and {names[2]} must have the "
                                        "same number of rows")
    return arrays[0], arrays[1], arrays[2]


def evaluate(model: DerivedModel, q, qd, qdd, values: dict[se.Symbol, float] | None = None
             ) -> Evaluation:
    """Evaluate every function and F along N samples (q, qd, qdd each (N, n))."""
    return evaluator(model)(q, qd, qdd, values)


def evaluator(model: DerivedModel) -> Evaluator:
    """The compiled evaluator of ``model``: its expressions compiled once per owner
    (``DerivedModel.owner``, so every ``with_arm`` model of a structure shares one routine),
    kept while the owner lives, with ``model``'s joint offsets and parameter values."""
    return Evaluator(model, _routines(model.owner))
