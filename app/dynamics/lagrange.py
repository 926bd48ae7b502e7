"""The dynamic projection functions D_ij, D_ijk, D_i (paper, Eqs. 2–4), in canonical form.

Indices are 1-based as in the paper. Each function here computes one quantity of the paper;
the faster routes used by default are exact rewritings of the paper's sums, and the tests
check them against the literal sums.

Two facts make the default routes fast:

* Trace invariance. U_pj and U_pi share the left factor T_0^{m-1}, m = min(i, j), and the
  products under the trace have a zero last row and column, where (T^T T) is the identity.
  So Tr(U_pj J_p U_pi^T) can be computed with T_{m-1}^p in place of T_0^p.
* Composite links. Σ_{p≥j} T_{j-1}^p J_p (T_{j-1}^p)^T = A_j (J_j + W_{j+1}) A_j^T =: W_j,
  the pseudo-inertia of links j..n seen from frame j-1, so Eq. 2 becomes one trace per (i, j).
"""

from __future__ import annotations

import symengine as se

from app.dynamics.canonical import canonical, chop, diff_joint, largest_coefficient
from app.dynamics.kinematics import Kinematics, derivative_operator
from app.dynamics.parameters import ArmParameters


def trace(matrix: se.DenseMatrix) -> se.Basic:
    """Tr(M)."""
    return sum((matrix[r, r] for r in range(matrix.rows)), se.Integer(0))


def composite_pseudo_inertias(kin: Kinematics) -> dict[int, se.DenseMatrix]:
    """W_j = Σ_{p=j}^{n} T_{j-1}^p J_p (T_{j-1}^p)^T for j = 1..n (and W_{n+1} = 0), canonical."""
    W = {kin.n + 1: se.zeros(4, 4)}
    for j in range(kin.n, 0, -1):
        W[j] = composite_step(kin, j, W[j + 1])
    return W


def composite_step(kin: Kinematics, j: int, W_next: se.DenseMatrix) -> se.DenseMatrix:
    """W_j = A_j (J_j + W_{j+1}) A_jᵀ, canonical."""
    A, pairs = kin.links[j - 1], kin.params.unit_pairs
    return (A * (kin.params.J[j - 1] + W_next) * A.T).applyfunc(lambda e: canonical(e, pairs))


def inertia_functions(kin: Kinematics) -> dict[tuple[int, int], se.Basic]:
    """D_ij = Σ_{p=max(i,j)}^{n} Tr(U_pj J_p U_pi^T) (Eq. 2), for i ≤ j (D_ji = D_ij): the
    links' inertia only, as the paper's; a rotor's G_i² J_m,i is a term of its own
    (``app/dynamics/actuators.py``).

    Computed as Tr(T_{i-1}^{j-1} Q_j W_j (T_{i-1}^{j-1})^T Q_i^T), see the module docstring.
    """
    W = composite_pseudo_inertias(kin)
    return {(i, j): inertia_function(kin, W, i, j)
            for i in range(1, kin.n + 1) for j in range(i, kin.n + 1)}


def inertia_function(kin: Kinematics, W: dict[int, se.DenseMatrix], i: int, j: int
                     ) -> se.Basic:
    """One D_ij, i ≤ j (Eq. 2), from the composite pseudo-inertias ``W``."""
    T = kin.transform(i - 1, j - 1)
    Qi, Qj = derivative_operator(kin.params, i), derivative_operator(kin.params, j)
    return canonical(trace(T * Qj * W[j] * T.T * Qi.T), kin.params.unit_pairs)


def inertia_functions_literal(kin: Kinematics) -> dict[tuple[int, int], se.Basic]:
    """D_ij by Eq. 2 term by term, with T_0^p: a reference for the tests."""
    params = kin.params
    result = {}
    for i in range(1, kin.n + 1):
        for j in range(i, kin.n + 1):
            total = se.Integer(0)
            for p in range(max(i, j), kin.n + 1):
                total += trace(kin.U(p, j) * params.J[p - 1] * kin.U(p, i).T)
            result[(i, j)] = canonical(total, params.unit_pairs)
    return result


def coriolis_functions(
    kin: Kinematics, D_ij: dict[tuple[int, int], se.Basic]
) -> dict[tuple[int, int, int], se.Basic]:
    """D_ijk (Eq. 3) for all i and j ≤ k (D_ikj = D_ijk), from the D_ij.

    Σ_p Tr(U_pjk J_p U_pi^T) is the Christoffel symbol of the first kind of the inertia
    matrix, ½ (∂D_ij/∂q_k + ∂D_ik/∂q_j − ∂D_jk/∂q_i): the derivatives of the canonical D_ij
    are cheaper than the traces (tests check the two agree).
    """
    n = kin.n
    derivative: dict[tuple[int, int, int], se.Basic] = {}
    return {(i, j, k): coriolis_function(kin, D_ij, i, j, k, derivative)
            for i in range(1, n + 1) for j in range(1, n + 1) for k in range(j, n + 1)}


def coriolis_function(kin: Kinematics, D_ij, i: int, j: int, k: int,
                      derivative: dict[tuple[int, int, int], se.Basic]) -> se.Basic:
    """One D_ijk (Eq. 3) as the Christoffel symbol ½ (∂D_ij/∂q_k + ∂D_ik/∂q_j − ∂D_jk/∂q_i);
    ``D_ij(a, b)`` is a mapping {(a, b), a ≤ b: D_ab}, ``derivative`` a cache of ∂D_ab/∂q_c
    (keys (a, b, c), a ≤ b)."""
    pairs, variables = kin.params.unit_pairs, kin.params.variables

    def dD(a: int, b: int, c: int) -> se.Basic:
        key = (min(a, b), max(a, b), c)
        if key not in derivative:
            derivative[key] = diff_joint(D_ij[key[:2]], variables[c - 1], pairs)
        return derivative[key]

    terms = (dD(i, j, k), dD(i, k, j), dD(j, k, i))
    value = se.expand(se.Rational(1, 2) * (terms[0] + terms[1] - terms[2]))
    scale = max(largest_coefficient(term) for term in terms)  # round-off reference
    # the derivatives are canonical (each C_i at most to the first power), so is their sum:
    # only round-off is left to drop
    return chop(value, scale=scale)


def coriolis_functions_literal(kin: Kinematics) -> dict[tuple[int, int, int], se.Basic]:
    """D_ijk = Σ_{p=max(i,j,k)}^{n} Tr(U_pjk J_p U_pi^T) by Eq. 3 term by term (j ≤ k).

    The left factor T_0^{m-1}, m = min(i, j, k), is dropped (trace invariance).
    """
    params = kin.params
    result = {}
    for i in range(1, kin.n + 1):
        for j in range(1, kin.n + 1):
            for k in range(j, kin.n + 1):
                base = min(i, j, k) - 1
                total = se.Integer(0)
                for p in range(max(i, j, k), kin.n + 1):
                    total += trace(kin.U2(p, j, k, base=base) * params.J[p - 1]
                                   * kin.U(p, i, base=base).T)
                result[(i, j, k)] = canonical(total, params.unit_pairs)
    return result


def gravity_functions(kin: Kinematics) -> dict[int, se.Basic]:
    """D_i = Σ_{p=i}^{n} −m_p ḡ U_pi r̄_p (Eq. 4).

    With m_p r̄_p the last column of J_p and h_i = Σ_{p≥i} T_{i-1}^p m_p r̄_p
    = A_i (m_i r̄_i + h_{i+1}): D_i = −ḡ T_0^{i-1} Q_i h_i.
    """
    params: ArmParameters = kin.params
    g = se.DenseMatrix(1, 4, [*params.gravity, 0])
    h = se.zeros(4, 1)
    result = {}
    for i in range(kin.n, 0, -1):
        first_moment = params.J[i - 1][:, 3]
        h = (kin.links[i - 1] * (first_moment + h)).applyfunc(se.expand)
        Qi = derivative_operator(params, i)
        value = -(g * kin.transform(0, i - 1) * Qi * h)[0, 0]
        result[i] = canonical(value, params.unit_pairs)
    return dict(sorted(result.items()))


def generalized_force(model_D_ij, model_D_ijk, model_D_i, n: int,
                      qd: list[se.Basic], qdd: list[se.Basic]) -> list[se.Basic]:
    """F_i = Σ_j D_ij q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i (Eq. 1), as expressions."""
    forces = []
    for i in range(1, n + 1):
        total = model_D_i[i]
        for j in range(1, n + 1):
            total += model_D_ij[(min(i, j), max(i, j))] * qdd[j - 1]
            for k in range(1, n + 1):
                total += model_D_ijk[(i, min(j, k), max(j, k))] * qd[j - 1] * qd[k - 1]
        forces.append(total)
    return forces
