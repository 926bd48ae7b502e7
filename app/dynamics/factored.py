"""D_ij, D_ijk, D_i (Eqs. 2–4) built in a shared expression graph (``dag.py``), unexpanded.

The same exact rewritings of the paper's sums as ``lagrange.py``, kept as products:

* composite pseudo-inertias W_j = A_j (J_j + W_{j+1}) A_jᵀ, W_{n+1} = 0;
* D_ij = Tr(T_{i-1}^{j-1} Q_j W_j (Q_i T_{i-1}^{j-1})ᵀ), i ≤ j (the links only: a rotor is
  its own term);
* D_ijk = Σ_{p ≥ max(i,j,k)} Tr(U_pjk J_p U_piᵀ) (Eq. 3) with the same composites: for
  j ≤ k, b = min(i, j) − 1 (trace invariance drops T_0^b) and, when k > i,
  D_ijk = Tr(T_b^{j-1} Q_j T_{j-1}^{k-1} Q_k W_k (T_b^{i-1} Q_i T_{i-1}^{k-1})ᵀ), when i > k,
  D_ijk = Tr(T_b^{j-1} Q_j T_{j-1}^{k-1} Q_k T_{k-1}^{i-1} W_i (T_b^{i-1} Q_i)ᵀ);
  D_ijk with i = max(j, k) is 0 by Eq. 5;
* D_i = −ḡ T_0^{i-1} Q_i h_i, h_i = A_i (m_i r̄_i + h_{i+1}) (Eq. 4).

The graph's inputs are the joint variables and the symbolic parameter table's symbols (one
graph per structure, evaluated with any arm's values). With ``full_inertia`` every
pseudo-inertia entry is an input of its own, zero or not: the zero tests of ``identity.py``
then set them to the arm's values, to random values of the structure, or to a probe direction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import symengine as se

from app.dynamics.dag import Graph, Matrix
from app.dynamics.kinematics import derivative_operator, link_transform
from app.dynamics.parameters import ArmParameters

ENTRY_NAMES = ("Jxx", "Jxy", "Jxz", "mx", "Jyy", "Jyz", "my", "Jzz", "mz", "m")
_ENTRY_AT = {(0, 0): "Jxx", (0, 1): "Jxy", (0, 2): "Jxz", (0, 3): "mx", (1, 1): "Jyy",
             (1, 2): "Jyz", (1, 3): "my", (2, 2): "Jzz", (2, 3): "mz", (3, 3): "m"}


def entry_name(r: int, c: int) -> str:
    """The pseudo-inertia entry at row r, column c (0-based, symmetric)."""
    return _ENTRY_AT[(min(r, c), max(r, c))]


def full_inertia_symbols(n: int) -> list[dict[str, se.Symbol]]:
    """One input symbol per pseudo-inertia entry of each link (``_Jxx1``, ...)."""
    return [{name: se.Symbol(f"_{name}{p}") for name in ENTRY_NAMES} for p in range(1, n + 1)]


@dataclass
class FactoredFunctions:
    """The functions of one arm structure as nodes of one graph."""

    graph: Graph
    variables: list[se.Symbol]
    parameters: list[se.Symbol]
    """The parameter symbols among the inputs, after the joint variables (then, with
    ``full_inertia``, the entries of ``inertia_symbols``)."""
    D_ij: dict[tuple[int, int], int] = field(default_factory=dict)
    D_ijk: dict[tuple[int, int, int], int] = field(default_factory=dict)
    D_i: dict[int, int] = field(default_factory=dict)
    inertia_symbols: list[dict[str, se.Symbol]] | None = None

    def node(self, indices: tuple[int, ...]) -> int:
        """The node of D_ij, D_ijk or D_i by (1-based) indices, any order of j, k."""
        if len(indices) == 2:
            i, j = indices
            return self.D_ij[(min(i, j), max(i, j))]
        if len(indices) == 3:
            i, j, k = indices
            return self.D_ijk[(i, min(j, k), max(j, k))]
        return self.D_i[indices[0]]

    def keys(self) -> list[tuple[int, ...]]:
        """Every distinct function (i ≤ j, j ≤ k), in the paper's order."""
        return [*self.D_ij, *self.D_ijk, *((i,) for i in self.D_i)]


class _Builder:
    def __init__(self, params: ArmParameters, full_inertia: bool) -> None:
        self.params = params
        self.n = n = params.n
        variables = [s for v in params.variables for s in v.symbols]
        parameters = list(params.values)
        self.inertia_symbols = full_inertia_symbols(n) if full_inertia else None
        extra = [s for link in self.inertia_symbols for s in link.values()] \
            if self.inertia_symbols else []
        self.graph = g = Graph(variables + parameters + extra)
        self.result = FactoredFunctions(g, variables, parameters,
                                        inertia_symbols=self.inertia_symbols)
        self.links = [self._matrix(link_transform(params, i)) for i in range(1, n + 1)]
        self.Q = [self._matrix(derivative_operator(params, j)) for j in range(1, n + 1)]
        if self.inertia_symbols:
            self.J = [[[g.from_expr(link[entry_name(r, c)]) for c in range(4)]
                       for r in range(4)] for link in self.inertia_symbols]
        else:
            self.J = [self._matrix(J) for J in params.J]
        self._T: dict[tuple[int, int], Matrix] = {}
        self._products: dict[tuple, Matrix] = {}

    def _matrix(self, matrix: se.DenseMatrix) -> Matrix:
        g = self.graph
        return [[g.from_expr(matrix[r, c]) for c in range(matrix.cols)]
                for r in range(matrix.rows)]

    def identity(self) -> Matrix:
        g = self.graph
        return [[g.const(1 if r == c else 0) for c in range(4)] for r in range(4)]

    def T(self, a: int, b: int) -> Matrix:
        """T_a^b = A_{a+1} ⋯ A_b."""
        if a == b:
            return self.identity()
        key = (a, b)
        if key not in self._T:
            self._T[key] = self.links[a] if b == a + 1 else \
                self.graph.matmul(self.T(a, b - 1), self.links[b - 1])
        return self._T[key]

    def chain(self, *parts: tuple) -> Matrix:
        """The product of named factors ("T", a, b) and ("Q", j), memoised by prefix."""
        key = tuple(parts)
        if key in self._products:
            return self._products[key]
        last = parts[-1]
        factor = self.T(last[1], last[2]) if last[0] == "T" else self.Q[last[1] - 1]
        value = factor if len(parts) == 1 else self.graph.matmul(self.chain(*parts[:-1]),
                                                                 factor)
        self._products[key] = value
        return value

    def build(self) -> FactoredFunctions:
        g, n, out = self.graph, self.n, self.result
        W: dict[int, Matrix] = {n + 1: [[g.const(0)] * 4 for _ in range(4)]}
        for j in range(n, 0, -1):
            A = self.links[j - 1]
            inner = g.matmul(A, g.matadd(self.J[j - 1], W[j + 1]))
            W[j] = g.matmul(inner, [list(col) for col in zip(*A)])
        # the paper's D_ij: the links' only; a rotor's G² J_m is a term of its own
        # (actuators.py), as in lagrange.py
        for i in range(1, n + 1):
            for j in range(i, n + 1):
                left = g.matmul(self.chain(("T", i - 1, j - 1), ("Q", j)), W[j])
                out.D_ij[(i, j)] = g.trace_product(left, self.chain(("Q", i),
                                                                    ("T", i - 1, j - 1)))
        for i in range(1, n + 1):
            for j in range(1, n + 1):
                for k in range(j, n + 1):
                    out.D_ijk[(i, j, k)] = self.coriolis(W, i, j, k)
        first_moments = [[[row[3]] for row in J] for J in self.J]
        gravity = [[g.from_expr(x) for x in self.params.gravity] + [g.const(0)]]
        h: Matrix = [[g.const(0)] for _ in range(4)]
        for i in range(n, 0, -1):
            h = g.matmul(self.links[i - 1], g.matadd(first_moments[i - 1], h))
            row = g.matmul(g.matmul(gravity, self.T(0, i - 1)), self.Q[i - 1])
            out.D_i[i] = g.neg(g.matmul(row, h)[0][0])
        out.D_i = dict(sorted(out.D_i.items()))
        return out

    def coriolis(self, W: dict[int, Matrix], i: int, j: int, k: int) -> int:
        g = self.graph
        if i == max(j, k):  # Eq. 5
            return g.const(0)
        b = min(i, j) - 1
        bend = (("T", b, j - 1), ("Q", j), ("T", j - 1, k - 1), ("Q", k))
        if k > i:
            left = g.matmul(self.chain(*bend), W[k])
            right = self.chain(("T", b, i - 1), ("Q", i), ("T", i - 1, k - 1))
        else:
            left = g.matmul(self.chain(*bend, ("T", k - 1, i - 1)), W[i])
            right = self.chain(("T", b, i - 1), ("Q", i))
        return g.trace_product(left, right)


def factored_functions(params: ArmParameters, *, full_inertia: bool = False
                       ) -> FactoredFunctions:
    """Every D_ij, D_ijk, D_i of the arm of ``params`` (a symbolic parameter table) as nodes
    of one graph; see the module docstring."""
    return _Builder(params, full_inertia).build()
