"""A shared expression graph: the functions of the paper kept factored, never expanded.

A :class:`Graph` is a straight-line program of additions, subtractions and multiplications
over inputs (the joint variables S_i, C_i, d_i and the parameter symbols) and exact rational
constants. Every node is made once (hash-consing: building ``a * b`` twice gives the same
node, so common subexpressions are shared as they are built), and constants fold exactly
(x·0 = 0, x·1 = x, x + 0 = x, x − x = 0, products and sums of constants), so the exact zeros
of an arm with right-angle twists prune the graph as they prune the expanded form.

The recursive products of the derivation (T_a^b, the composite pseudo-inertias W_j, the
traces of Eqs. 2–4, ``factored.py``) are built in the graph. Its size grows polynomially with
the number of joints whatever the twists, where the expanded canonical form of an arm with
generic twists grows exponentially (docs/dense-arms.md).

The graph is evaluated level by level: nodes of equal depth and operation form one
vectorised numpy operation, over floating-point samples (:meth:`Graph.evaluate`, the
compiled evaluator) or over exact rationals in numpy object arrays (:meth:`Graph.evaluate`
with ``exact=True``, the zero test of ``identity.py``). :meth:`Graph.degrees` bounds each
node's degree in each group of inputs (Schwartz–Zippel); :func:`expand` turns one output
into a canonical symengine polynomial within a size budget.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import symengine as se

from app.dynamics.errors import FieldError

try:  # FLINT's rationals: the same exact arithmetic as Fraction, an order of magnitude faster
    from flint import fmpq as _fmpq
except ImportError:  # pragma: no cover - python-flint is a dependency; Fraction still works
    _fmpq = None

INPUT, CONST, ADD, SUB, MUL = range(5)
ZERO, ONE = 0, 1

Matrix = list[list[int]]
"""A matrix of node ids (rows of columns)."""


class ExpansionTooLargeError(FieldError):
    """The expanded form of a function passes the size budget (see :func:`expand`): bad
    input for what was asked (a whole expanded function of a dense arm), at ``loc``
    ("function" by default), so the CLI exits 2 with its line and the API answers 422."""

    def __init__(self, loc: Sequence[str | int] | str = ("function",),
                 message: str | None = None) -> None:
        if isinstance(loc, str):  # ExpansionTooLargeError("message")
            loc, message = ("function",), loc
        super().__init__(loc, message or "its expanded form is too large")


def to_fraction(value: float | int | Fraction) -> Fraction:
    """A number as an exact rational (a float's exact binary value)."""
    return value if isinstance(value, Fraction) else Fraction(value)


def exact_number(value: Fraction):
    """``value`` in the exact type the evaluation uses: FLINT's ``fmpq`` when installed
    (python-flint), else the Fraction itself; both are exact rationals."""
    return _fmpq(value.numerator, value.denominator) if _fmpq is not None else value


class Graph:
    """A hash-consed straight-line program; node ids are in topological order."""

    def __init__(self, inputs: Sequence[se.Symbol]) -> None:
        self.op: list[int] = []
        self.a: list[int] = []
        self.b: list[int] = []
        self.constants: dict[int, Fraction] = {}
        self._const_ids: dict[Fraction, int] = {}
        self._keys: dict[tuple[int, int, int], int] = {}
        self.inputs: list[se.Symbol] = list(inputs)
        self.input_ids: dict[se.Symbol, int] = {}
        assert self.const(0) == ZERO and self.const(1) == ONE
        for index, symbol in enumerate(self.inputs):
            self.input_ids[symbol] = self._node(INPUT, index, -1)

    def __len__(self) -> int:
        return len(self.op)

    def _node(self, op: int, a: int, b: int) -> int:
        self.op.append(op)
        self.a.append(a)
        self.b.append(b)
        return len(self.op) - 1

    def const(self, value: float | int | Fraction) -> int:
        value = to_fraction(value)
        found = self._const_ids.get(value)
        if found is None:
            found = self._const_ids[value] = self._node(CONST, -1, -1)
            self.constants[found] = value
        return found

    def _binary(self, op: int, x: int, y: int) -> int:
        if op != SUB and x > y:
            x, y = y, x
        key = (op, x, y)
        found = self._keys.get(key)
        if found is None:
            found = self._keys[key] = self._node(op, x, y)
        return found

    def add(self, x: int, y: int) -> int:
        if x == ZERO:
            return y
        if y == ZERO:
            return x
        cx, cy = self.constants.get(x), self.constants.get(y)
        if cx is not None and cy is not None:
            return self.const(cx + cy)
        return self._binary(ADD, x, y)

    def sub(self, x: int, y: int) -> int:
        if y == ZERO:
            return x
        if x == y:
            return ZERO
        cx, cy = self.constants.get(x), self.constants.get(y)
        if cx is not None and cy is not None:
            return self.const(cx - cy)
        return self._binary(SUB, x, y)

    def neg(self, x: int) -> int:
        return self.sub(ZERO, x)

    def mul(self, x: int, y: int) -> int:
        if x == ZERO or y == ZERO:
            return ZERO
        if x == ONE:
            return y
        if y == ONE:
            return x
        cx, cy = self.constants.get(x), self.constants.get(y)
        if cx is not None and cy is not None:
            return self.const(cx * cy)
        if cx == -1:
            return self.neg(y)
        if cy == -1:
            return self.neg(x)
        return self._binary(MUL, x, y)

    def total(self, nodes: Sequence[int]) -> int:
        out = ZERO
        for node in nodes:
            out = self.add(out, node)
        return out

    # ------------------------------------------------------------------ symengine in
    def from_expr(self, expr: se.Basic) -> int:
        """A node for a symengine expression of inputs and numbers (a parameter table's
        entries: symbols, numbers, −symbol, sums and products of them)."""
        if isinstance(expr, se.Symbol):
            try:
                return self.input_ids[expr]
            except KeyError:
                raise ValueError(f"graph: {expr} is not an input") from None
        if isinstance(expr, se.Integer):
            return self.const(int(expr))
        if isinstance(expr, se.Rational):
            return self.const(Fraction(int(expr.get_num()), int(expr.get_den())))
        if isinstance(expr, se.Number):
            return self.const(float(expr))
        if isinstance(expr, se.Add):
            return self.total([self.from_expr(arg) for arg in expr.args])
        if isinstance(expr, se.Mul):
            out = ONE
            for arg in expr.args:
                out = self.mul(out, self.from_expr(arg))
            return out
        if isinstance(expr, se.Pow) and isinstance(expr.args[1], se.Integer) and \
                int(expr.args[1]) > 0:
            base, out = self.from_expr(expr.args[0]), ONE
            for _ in range(int(expr.args[1])):
                out = self.mul(out, base)
            return out
        raise ValueError(f"graph: cannot represent {expr}")

    # ------------------------------------------------------------------ matrices
    def matmul(self, A: Matrix, B: Matrix) -> Matrix:
        inner, cols = len(B), len(B[0])
        return [[self.total([self.mul(row[k], B[k][c]) for k in range(inner)])
                 for c in range(cols)] for row in A]

    def matadd(self, A: Matrix, B: Matrix) -> Matrix:
        return [[self.add(x, y) for x, y in zip(ra, rb)] for ra, rb in zip(A, B)]

    def trace_product(self, A: Matrix, B: Matrix) -> int:
        """Tr(A Bᵀ) = Σ_rc A_rc B_rc."""
        return self.total([self.mul(A[r][c], B[r][c]) for r in range(len(A))
                           for c in range(len(A[0]))])

    # ------------------------------------------------------------------ structure
    def needed(self, outputs: Sequence[int]) -> np.ndarray:
        """Mask of the nodes the ``outputs`` depend on."""
        mask = np.zeros(len(self.op), dtype=bool)
        mask[list(outputs)] = True
        op, a, b = self.op, self.a, self.b
        for node in range(len(op) - 1, -1, -1):
            if mask[node] and op[node] >= ADD:
                mask[a[node]] = True
                mask[b[node]] = True
        return mask

    def cone(self, outputs: Sequence[int]) -> set[int]:
        """The nodes ``outputs`` depend on (a depth-first walk of their subgraph only)."""
        seen: set[int] = set()
        stack = list(outputs)
        op, a, b = self.op, self.a, self.b
        while stack:
            node = stack.pop()
            if node in seen:
                continue
            seen.add(node)
            if op[node] >= ADD:
                stack.append(a[node])
                stack.append(b[node])
        return seen

    def variable_nodes(self, variables: Sequence[int]) -> np.ndarray:
        """Mask of the nodes that depend on the inputs ``variables`` (indices into inputs):
        the others are constants of the parameters, computed once ahead."""
        depends = np.zeros(len(self.op), dtype=bool)
        wanted = set(variables)
        op, a, b = self.op, self.a, self.b
        for node in range(len(op)):
            kind = op[node]
            if kind == INPUT:
                depends[node] = a[node] in wanted
            elif kind >= ADD:
                depends[node] = depends[a[node]] or depends[b[node]]
        return depends

    def operations(self, outputs: Sequence[int], depends: np.ndarray) -> tuple[int, int, set[int]]:
        """(multiplications, additions, inputs used) to evaluate ``outputs`` from the graph,
        each shared node once, the nodes not in ``depends`` (constants) free, a negation free
        (a sign, docs/operation-counts.md)."""
        mul = add = 0
        used: set[int] = set()
        for node in self.cone(outputs):
            kind = self.op[node]
            if kind == INPUT:
                used.add(self.a[node])
            elif depends[node]:
                if kind == MUL:
                    mul += 1
                elif not (kind == SUB and self.a[node] == ZERO):
                    add += 1
        return mul, add, used

    def schedule(self, outputs: Sequence[int]) -> Schedule:
        """The evaluation plan of ``outputs``: their nodes grouped by depth and operation."""
        mask = self.needed(outputs)
        ops = np.array(self.op, dtype=np.int8)
        a = np.array(self.a, dtype=np.int64)
        b = np.array(self.b, dtype=np.int64)
        level = np.zeros(len(ops), dtype=np.int64)
        op_list, a_list, b_list = self.op, self.a, self.b
        lv = [0] * len(op_list)
        for node in np.flatnonzero(mask & (ops >= ADD)).tolist():
            x, y = lv[a_list[node]], lv[b_list[node]]
            lv[node] = (x if x > y else y) + 1
        level[:] = lv
        steps = []
        for depth in range(1, int(level.max(initial=0)) + 1):
            at = mask & (level == depth)
            for kind in (ADD, SUB, MUL):
                nodes = np.flatnonzero(at & (ops == kind))
                if len(nodes):
                    steps.append((kind, nodes, a[nodes], b[nodes]))
        constants = np.flatnonzero(mask & (ops == CONST))
        inputs = np.flatnonzero(mask & (ops == INPUT))
        return Schedule(len(ops), steps, constants,
                        [self.constants[int(c)] for c in constants], inputs, a[inputs],
                        np.asarray(outputs, dtype=np.int64), int(mask.sum()))

    def degrees(self, groups: Sequence[int]) -> np.ndarray:
        """(nodes, G) upper bounds of each node's degree in each input group (``groups[i]``:
        the group of input i; a (cos, sin) pair is one group)."""
        count = max(groups, default=-1) + 1
        degree = np.zeros((len(self.op), count), dtype=np.int32)
        ops, a, b = self.op, self.a, self.b
        for node, op in enumerate(ops):
            if op == INPUT:
                degree[node, groups[a[node]]] = 1
            elif op == MUL:
                degree[node] = degree[a[node]] + degree[b[node]]
            elif op >= ADD:
                np.maximum(degree[a[node]], degree[b[node]], out=degree[node])
        return degree


@dataclass(frozen=True)
class Schedule:
    """Nodes of some outputs in evaluation order (see :meth:`Graph.schedule`)."""

    size: int
    steps: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]
    constant_ids: np.ndarray
    constant_values: list[Fraction]
    input_ids: np.ndarray
    input_index: np.ndarray
    outputs: np.ndarray
    nodes: int
    """Nodes evaluated (the outputs' subgraph)."""

    @property
    def operations(self) -> int:
        return sum(len(nodes) for _, nodes, _, _ in self.steps)

    def run(self, inputs: np.ndarray, exact: bool = False) -> np.ndarray:
        """The outputs (P, outputs) at P points ``inputs`` (P, graph inputs): floats, or
        with ``exact`` exact rationals (``inputs`` Fractions; object arrays of
        :func:`exact_number`)."""
        points = len(inputs)
        dtype = object if exact else float
        values = np.empty((self.size, points), dtype=dtype)
        if len(self.constant_ids):
            constants = ([exact_number(c) for c in self.constant_values] if exact
                         else [float(c) for c in self.constant_values])
            column = np.empty(len(constants), dtype=dtype)
            column[:] = constants
            values[self.constant_ids] = column[:, None]
        if exact:
            cells = np.empty(np.shape(inputs), dtype=object)
            cells[...] = [[exact_number(x) for x in row] for row in inputs]
            inputs = cells
        values[self.input_ids] = np.asarray(inputs, dtype=dtype).T[self.input_index]
        for kind, nodes, a, b in self.steps:
            if kind == MUL:
                values[nodes] = values[a] * values[b]
            elif kind == ADD:
                values[nodes] = values[a] + values[b]
            else:
                values[nodes] = values[a] - values[b]
        return values[self.outputs].T


PRIME = 2_147_483_647
"""2^31 − 1: residues below it multiply within int64."""


def residue(value: Fraction, prime: int = PRIME) -> int | None:
    """``value`` mod ``prime`` (None when its denominator is a multiple of it)."""
    if value.denominator % prime == 0:
        return None
    return value.numerator % prime * pow(value.denominator, -1, prime) % prime


def run_modular(schedule: Schedule, inputs: Sequence[Sequence[Fraction]],
                prime: int = PRIME) -> np.ndarray | None:
    """The outputs (P, outputs) mod ``prime`` at exact rational points (None if a
    denominator is a multiple of ``prime``).

    The map Z_(p) → Z/p is a ring homomorphism, so a nonzero residue proves the rational value
    nonzero (its numerator is then not 0); a zero residue proves nothing (the exact
    evaluation decides). Vectorised in int64: residues < 2^31 multiply without overflow."""
    rows = [[residue(x, prime) for x in row] for row in inputs]
    constants = [residue(c, prime) for c in schedule.constant_values]
    if any(x is None for row in rows for x in row) or any(c is None for c in constants):
        return None
    values = np.zeros((schedule.size, len(rows)), dtype=np.int64)
    if len(schedule.constant_ids):
        values[schedule.constant_ids] = np.array(constants, dtype=np.int64)[:, None]
    values[schedule.input_ids] = np.array(rows, dtype=np.int64).reshape(
        len(rows), -1).T[schedule.input_index]
    for kind, nodes, a, b in schedule.steps:
        if kind == MUL:
            values[nodes] = values[a] * values[b] % prime
        elif kind == ADD:
            values[nodes] = (values[a] + values[b]) % prime
        else:
            values[nodes] = (values[a] - values[b]) % prime
    return values[schedule.outputs].T


CHUNK_CELLS = 4_000_000
"""Node values held at once by a float evaluation (32 MB): samples are taken in chunks."""


def evaluate_chunked(schedule: Schedule, inputs: np.ndarray) -> np.ndarray:
    """:meth:`Schedule.run` over many samples in chunks (memory bounded)."""
    inputs = np.asarray(inputs, dtype=float)
    chunk = max(1, CHUNK_CELLS // max(schedule.size, 1))
    if len(inputs) <= chunk:
        return schedule.run(inputs)
    return np.concatenate([schedule.run(inputs[start:start + chunk])
                           for start in range(0, len(inputs), chunk)])


REDUCE_ABOVE = 64
"""Terms above which an intermediate product of :func:`expand` is reduced at once (the
reduction's substitution costs more than it saves on small products; the result is always
reduced)."""


def expand(graph: Graph, node: int, symbols: Sequence[se.Basic],
           reduce: Callable[[se.Basic], se.Basic], budget: int,
           work: int | None = None) -> se.Basic:
    """The expanded form of ``node``, inputs replaced by ``symbols`` (symbols or numbers),
    each product reduced by ``reduce`` (the canonical C² → 1 − S²); ExpansionTooLargeError when a
    node's expansion passes ``budget`` terms, or all of them together ``work`` terms
    (default 20 × budget)."""
    mask = graph.needed([node])
    values: dict[int, se.Basic] = {}
    work = 20 * budget if work is None else work
    done = 0
    for index in np.flatnonzero(mask).tolist():
        op = graph.op[index]
        if op == INPUT:
            values[index] = symbols[graph.a[index]]
        elif op == CONST:
            c = graph.constants[index]
            values[index] = se.Rational(c.numerator, c.denominator)
        else:
            x, y = values[graph.a[index]], values[graph.b[index]]
            if op == ADD:
                out = x + y
            elif op == SUB:
                out = x - y
            else:
                out = se.expand(x * y)
                if isinstance(out, se.Add) and len(out.args) > REDUCE_ABOVE:
                    out = reduce(out)  # C² → 1 − S² once a product grows
            if isinstance(out, se.Add):
                size = len(out.args)
                done += size
                if size > budget or done > work:
                    raise ExpansionTooLargeError(f"more than {budget} terms")
            values[index] = out
    return reduce(values[node])
