"""Forward dynamics of the exact model: q̈ from (q, q̇, τ), for every arm form.

Eq. 1 with the drive's terms (``actuators.py``) is

    τ_i = Σ_j (D_ij + δ_ij J_a,i) q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i + b_i q̇_i + f_i sign(q̇_i),

so M(q) q̈ = τ − h(q, q̇) with the mass matrix M = D + diag(J_a) (the actuator inertia on the
diagonal, as Pinocchio's ``armature``) and the bias h = Σ D_ijk q̇_j q̇_k + D_i + b q̇ + f sign(q̇)
(friction on the right-hand side: sign(0) = 0, so an arm at rest feels no Coulomb force).
M is symmetric positive definite for a physical arm; it is solved by LU (``numpy.linalg``),
which for n ≤ 8 costs less than the Python around it.

Two ways in, both over the model's compiled D_ij, D_ijk, D_i (``evaluate.py``: LLVM code of
the expanded functions, or the factored model's graph), so every joint form, base, tool and
drive the model describes is covered:

* :func:`forward_dynamics`: N samples at once, vectorised (the CLI's ``termscope forward``);
* :class:`StateDynamics`: one state at a time, for an integrator's thousands of sequential
  calls: the inputs written into a buffer kept between calls, the outputs scattered into M
  and h by matrix products (a few microseconds of numpy around the compiled routine). A
  factored model's graph, evaluated by numpy group by group (~0.5–0.9 ms a state for 3–8
  joints: numpy's per-call cost times the graph's depth), is compiled here once into LLVM
  code like an expanded model's (:func:`compiled_graph`: ~5–20 µs a state, 0.4–2 s to
  compile for 6–8 joints).
"""

from __future__ import annotations

import numpy as np
import symengine as se

from app.dynamics.actuators import coefficients
from app.dynamics.dag import ADD, MUL, SUB, Schedule
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import GraphRoutine, check_samples, evaluator, output_keys
from app.dynamics.model import DerivedModel, PerModel

FIELDS = ("q", "qd", "tau")
"""The fields of forward-dynamics samples (the CLI's S.json: lists of rows)."""


class SingularMassError(FieldError):
    """M(q) cannot be solved (a joint that moves no mass and no rotor): at ``("arm",)``."""


def _drive(model: DerivedModel) -> np.ndarray:
    """(3, n): J_a, b, f per joint (numbers, the parameter table's values)."""
    return coefficients(model.params)


def mass_and_bias(model: DerivedModel, q: np.ndarray, qd: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M (N,n,n) with J_a on the diagonal, h (N,n) = Σ D_ijk q̇_j q̇_k + D_i + b q̇ + f sign(q̇),
    gravity D_i (N,n)) along N samples."""
    D_ij, D_ijk, D_i = evaluator(model).functions(q)
    inertia, viscous, coulomb = _drive(model)
    M = D_ij.copy()
    index = np.arange(model.n)
    M[:, index, index] += inertia
    h = (np.einsum("nijk,nj,nk->ni", D_ijk, qd, qd) + D_i + viscous * qd
         + coulomb * np.sign(qd))
    return M, h, D_i


def _solve(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(M, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise SingularMassError(("arm",), "the mass matrix is singular: some joint moves no "
                                           "mass or inertia (give its link, or a rotor, "
                                           "some)") from None


def forward_dynamics(model: DerivedModel, q, qd, tau) -> np.ndarray:
    """q̈ (N, n) = M(q)⁻¹ (τ − h(q, q̇)) along N samples (q, q̇, τ each (N, n) or one row of
    n); bad samples are a SampleError naming the field (``samples.tau``, ...)."""
    q, qd, tau = check_samples(model.n, q, qd, tau, names=FIELDS)
    M, h, _ = mass_and_bias(model, q, qd)
    qdd = _solve(M, tau - h)
    if not np.isfinite(qdd).all():  # M nearly singular: a solution of no meaning
        raise SingularMassError(("arm",), "the mass matrix is (nearly) singular along the "
                                           "samples: q̈ is not finite")
    return qdd


GRAPH_COMPILE_LIMIT = 60_000
"""Graph nodes up to which a factored model is compiled for one-state evaluation (8 dense
joints: ~13,000); past it the graph is evaluated by numpy, as ``evaluate.py`` does."""


def compiled_graph(schedule: Schedule, width: int):
    """A factored model's schedule (binary +, −, × over its inputs) as one LLVM routine of
    the same inputs and outputs: every node an expression built on its operands' (shared,
    not copied), symengine's common-subexpression elimination recovering the sharing. The
    inputs are named ``graph_input_<i>``: no clash with the ``x0, x1, ...`` the elimination
    names its subexpressions (which would give wrong values). ``width``: the graph's inputs
    (some may be unused by these outputs)."""
    symbols = [se.Symbol(f"graph_input_{i}") for i in range(width)]
    values: list[se.Basic | None] = [None] * schedule.size
    for node, value in zip(schedule.constant_ids.tolist(), schedule.constant_values):
        values[node] = se.Rational(value.numerator, value.denominator)
    for node, index in zip(schedule.input_ids.tolist(), schedule.input_index.tolist()):
        values[node] = symbols[index]
    for kind, nodes, a, b in schedule.steps:
        for node, x, y in zip(nodes.tolist(), a.tolist(), b.tolist()):
            if kind == MUL:
                values[node] = se.Mul(values[x], values[y])
            elif kind == ADD:
                values[node] = se.Add(values[x], values[y])
            else:
                assert kind == SUB
                values[node] = se.Add(values[x], -values[y])
    outputs = [values[node] for node in schedule.outputs.tolist()]
    try:
        return se.Lambdify(symbols, outputs, cse=True, backend="llvm", opt_level=0)
    except (RuntimeError, ValueError, TypeError):  # a symengine build without LLVM
        return se.Lambdify(symbols, outputs, cse=True)


def _one_state_routine(model: DerivedModel):
    """The owner's routine for one state at a time: an expanded model's compiled one, a
    factored model's graph compiled by :func:`compiled_graph` (within the limit)."""
    ev = evaluator(model)
    function = ev.routine.function
    if isinstance(function, GraphRoutine) and function.schedule.nodes <= GRAPH_COMPILE_LIMIT:
        width = ev.joint_variables(np.zeros((1, model.n))).shape[1]
        return compiled_graph(function.schedule, width + len(ev.routine.parameter_symbols))
    return function


_one_state: PerModel = PerModel(_one_state_routine)
"""Per structure (keyed by ``DerivedModel.owner``, as ``evaluate``'s routines)."""


class StateDynamics:
    """M(q), h(q, q̇) and gravity of one model at one state at a time (1-D arrays of n).

    Built once per model (compiles the model's functions on first use, ``evaluate.py``);
    each call writes the joint variables into a kept input buffer, calls the compiled
    routine once and scatters its outputs. Not thread-safe (the buffer is shared)."""

    def __init__(self, model: DerivedModel) -> None:
        self.model = model
        n = self.n = model.n
        ev = evaluator(model)
        routine = ev.routine
        self._function = _one_state(model.owner)
        width = ev.joint_variables(np.zeros((1, n))).shape[1]
        table = model.input_values
        parameters = np.array([table[s] for s in routine.parameter_symbols], dtype=float)
        self._inputs = np.empty((1, width + len(parameters)))
        self._inputs[0, width:] = parameters
        variables = model.params.variables
        self._offsets = np.array([v.offset for v in variables], dtype=float)
        # each input column from [sin(θ) | cos(θ) | θ] of the n joint values θ = q + offset:
        # S_i, C_i for a revolute joint, d_i for a prismatic one (evaluate.joint_variables)
        source = []
        for index, v in enumerate(variables):
            source += [index, n + index] if v.type == "R" else [2 * n + index]
        self._source = np.array(source, dtype=int)
        self._width = width
        keys_ij, keys_ijk = output_keys(n)
        self._count_ij = len(keys_ij)
        self._count_ijk = len(keys_ijk)
        # M (flat, n²) = D_ij (i ≤ j) @ scatter + diag(J_a): each D_ij to (i, j) and (j, i)
        self._scatter = np.zeros((len(keys_ij), n * n))
        for row, (i, j) in enumerate(keys_ij):
            self._scatter[row, (i - 1) * n + (j - 1)] = 1.0
            self._scatter[row, (j - 1) * n + (i - 1)] = 1.0
        inertia, self._viscous, self._coulomb = _drive(model)
        self._armature = np.zeros(n * n)
        self._armature[np.arange(n) * (n + 1)] = inertia
        # the rates of each i's D_ijk (j ≤ k, in output_keys' order): q̇_j q̇_k, twice j < k
        pairs = [(j, k) for j in range(n) for k in range(j, n)]
        self._pairs = len(pairs)
        self._pair_matrix = np.zeros((n * n, len(pairs)))
        for column, (j, k) in enumerate(pairs):
            self._pair_matrix[j * n + k, column] = 1.0 if j == k else 2.0
        self._many: dict[int, np.ndarray] = {}  # input buffers of terms_many, by K

    def _terms(self, inputs: np.ndarray, q: np.ndarray, qd: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M (..., n, n), h (..., n), gravity (..., n) at q, q̇ (..., n): one state (1-D) or
        K states ((K, n), ``inputs`` (K, columns))."""
        n = self.n
        angles = q + self._offsets
        values = np.concatenate((np.sin(angles), np.cos(angles), angles), axis=-1)
        inputs[:, : self._width] = values[..., self._source]
        flat = np.asarray(self._function(inputs)).reshape(*q.shape[:-1], -1)
        M = flat[..., : self._count_ij] @ self._scatter + self._armature
        end = self._count_ij + self._count_ijk
        gravity = flat[..., end:]
        outer = (qd[..., :, None] * qd[..., None, :]).reshape(*q.shape[:-1], n * n)
        rates = outer @ self._pair_matrix
        coriolis = np.matmul(flat[..., self._count_ij: end].reshape(
            *q.shape[:-1], n, self._pairs), rates[..., None])[..., 0]
        h = coriolis + gravity + self._viscous * qd + self._coulomb * np.sign(qd)
        return M.reshape(*q.shape[:-1], n, n), h, gravity

    def terms(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M (n, n) with J_a, h (n,) with friction, gravity D_i (n,)) at one state."""
        return self._terms(self._inputs, q, qd)

    def terms_many(self, q: np.ndarray, qd: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`terms` at K states at once (q, q̇ (K, n)): M (K, n, n), h (K, n), gravity
        (K, n); one call of the compiled routine for all K (a sweep of models in lockstep)."""
        count = len(q)
        inputs = self._many.get(count)
        if inputs is None:
            inputs = self._many[count] = np.repeat(self._inputs, count, axis=0)
        return self._terms(inputs, q, qd)

    def acceleration(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ (n,) at one state under joint forces τ (n,)."""
        M, h, _ = self.terms(q, qd)
        return np.linalg.solve(M, tau - h)

    def forces(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """The inverse dynamics F (n,) = M q̈ + h at one state (Eq. 1 with the drive)."""
        M, h, _ = self.terms(q, qd)
        return M @ qdd + h

