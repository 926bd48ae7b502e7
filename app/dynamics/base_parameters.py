"""Base parameters: which combinations of the standard parameters F = Y π determines.

Only a few combinations of π can be identified from joint forces (Khalil & Kleinfinger 1987;
Gautier & Khalil 1990; Gautier 1991): Y's columns are linearly dependent for every motion,
because a parameter may have no effect at all (the mass of link 1 of an arm whose first axis
is vertical), or the same effect as a combination of others (link j's mass, first moment
along its axis and ∫z² dm act on the joints like a body fixed to link j − 1: Khalil's
regrouping). The *base parameters* β are a basis of what is identifiable: F = Y_B β with Y_B
the columns of a maximal independent set B of π's, β = π_B + K π_D (D the others).

The rank test is numerical (Gautier 1991): Y is stacked over ``STATES`` random states W
(q uniform over the circle, metres in [−1, 1] for a prismatic joint, q̇ and q̈ standard normal:
well-conditioned floats), its columns scaled to unit norm. The rank r is that of the QR
decomposition with column pivoting of W (|R_kk| > ``TOLERANCE`` |R_11|); the independent set
B is then chosen in the order of the columns (per joint: Jxx … m, then the drive's; joints 1
to n) by QR *without* pivoting, a column kept when its component outside the span of the
kept ones exceeds ``TOLERANCE`` of its norm — so, as in Khalil's rules, a later link's
parameters are the ones regrouped into an earlier link's (m_j into link j − 1) and a link's
later entries into its earlier ones (Jzz_j, mz_j, m_j). The two ranks must agree (they do
when the gap between kept and dropped, reported as ``gap``, is wide: ~1e-3 against ~1e-14 on
the library's arms). Floats rather than exact rationals: the arms' geometry is given as
floats (a twist's cos and sin are not a rational point of the circle), so exact arithmetic
would compute the rank of a slightly non-orthogonal arm, whose extra columns are round-off
wide; the float test separates the two by eleven orders of magnitude.

K is the least-squares solution of W_B K = W_D (exact on the stacked states to round-off);
its entries are chopped (|k| ≤ 1e-9 on scaled columns → 0) and snapped to a rational of
denominator ≤ 64 when within 1e-10 of one (1, −1, 2, ½ …), the other entries are the arm's
geometry (e.g. a_2², 2 d_3) as floats rounded to 12 significant digits.

Each standard parameter is *identifiable alone* when e_p lies in W's row space (the rows of
the null space's basis have a zero at p), *unidentifiable* when its column is zero (it has
no effect), else identifiable *only in combinations*.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.regressor import (
    Drives,
    RegressorError,
    StandardParameter,
    inertia_basis,
    regressor,
    standard_parameters,
)

STATES = 400
SEED = 20_261_224
TOLERANCE = 1e-8
"""Relative size below which a column (scaled to unit norm) is dependent on the kept ones."""
ZERO_COLUMN = 1e-10
"""A column whose norm is below this times the largest is zero (the parameter has no effect)."""
CHOP = 1e-9
DENOMINATOR = 64
DIGITS = 12


@dataclass(frozen=True)
class BaseParameter:
    """β_b = π_b + Σ_d K_bd π_d: its name (the standard name, + ``R`` when regrouped, as
    Khalil writes ZZ1R), the standard parameter it is kept as, the coefficients of the
    standard ones (``{name: coefficient}``, π_b's first), the expression as text and the
    arm's value."""

    name: str
    standard: str
    coefficients: dict[str, float]
    expression: str
    value: float


@dataclass(frozen=True)
class BaseParameters:
    """The result of the rank test on one arm: standard parameters (Y's columns), the base
    parameters, the indices B (kept) of Y's columns, β = C π (``matrix``, r × P), and the
    classification of every standard parameter."""

    standard: list[StandardParameter]
    base: list[BaseParameter]
    independent: list[int]
    matrix: np.ndarray
    alone: list[str]
    combinations: list[str]
    unidentifiable: list[str]
    rank_pivoted: int
    gap: tuple[float, float]
    states: int
    seed: int
    drives: str

    @property
    def count(self) -> int:
        return len(self.base)

    @property
    def values(self) -> np.ndarray:
        """β for the arm's own parameters."""
        return np.array([b.value for b in self.base])

    def as_dict(self) -> dict[str, Any]:
        """Plain data: the CLI's ``--json`` and the API's answer."""
        return {
            "standard": [p.name for p in self.standard],
            "standard_values": {p.name: p.value for p in self.standard},
            "base": [{"name": b.name, "expression": b.expression, "value": b.value,
                      "coefficients": b.coefficients} for b in self.base],
            "count": self.count,
            "identifiable": {"alone": self.alone, "only_in_combinations": self.combinations,
                             "unidentifiable": self.unidentifiable},
            "rank_test": {"states": self.states, "seed": self.seed, "tolerance": TOLERANCE,
                          "rank_pivoted_qr": self.rank_pivoted,
                          "smallest_kept": self.gap[0], "largest_dropped": self.gap[1],
                          "method": "Y stacked over random states, columns scaled; rank by "
                                    "QR with column pivoting, base set by QR in column order"},
            "drives": self.drives,
        }


def random_states(arm: Arm, count: int = STATES, seed: int = SEED
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈), each (count, n): angles uniform in [−π, π], prismatic joints' metres in
    [−1, 1], rates standard normal."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (count, arm.n))
    prismatic = np.array([joint.type == "P" for joint in arm.joints])
    q[:, prismatic] = rng.uniform(-1.0, 1.0, (count, int(prismatic.sum())))
    return q, rng.normal(size=(count, arm.n)), rng.normal(size=(count, arm.n))


def stacked_regressor(arm: Arm, states: tuple[np.ndarray, np.ndarray, np.ndarray],
                      drives: Drives = "arm") -> np.ndarray:
    """W: Y at every state, stacked, (N n) × P."""
    Y = regressor(arm, *states, drives=drives)
    return Y.reshape(-1, Y.shape[-1])


def pivoted_rank(scaled: np.ndarray) -> int:
    """The rank of QR with column pivoting: |R_kk| > TOLERANCE |R_11|."""
    from scipy.linalg import qr  # scipy.linalg costs 0.2 s at import; only this test needs it

    if scaled.shape[1] == 0:
        return 0
    r = qr(scaled, mode="r", pivoting=True)[0]
    diagonal = np.abs(np.diag(r))
    return int((diagonal > TOLERANCE * diagonal[0]).sum()) if diagonal[0] > 0 else 0


def ordered_independent(scaled: np.ndarray) -> tuple[list[int], tuple[float, float]]:
    """The columns kept by QR without pivoting in column order (Gram–Schmidt, orthogonalised
    twice): a column is kept when its part outside the kept ones' span exceeds TOLERANCE of
    its (unit) norm. Also (smallest kept, largest dropped) relative residual: the gap."""
    basis = np.zeros((scaled.shape[0], 0))
    kept: list[int] = []
    smallest, largest = 1.0, 0.0
    for k in range(scaled.shape[1]):
        column = scaled[:, k]
        residual = column - basis @ (basis.T @ column)
        residual = residual - basis @ (basis.T @ residual)
        size = float(np.linalg.norm(residual))
        if size > TOLERANCE:
            kept.append(k)
            basis = np.column_stack([basis, residual / size])
            smallest = min(smallest, size)
        else:
            largest = max(largest, size)
    return kept, (smallest, largest)


def snap(value: float) -> float:
    """``value`` as a rational of denominator ≤ 64 when within 1e-10 (relative) of one, else
    rounded to ``DIGITS`` significant digits (K is exact to ~1e-15 relative; the arm's
    geometry, 0.3001 = 2 d_3, prints as written, not as 0.3000999999999997)."""
    fraction = Fraction(value).limit_denominator(DENOMINATOR)
    if abs(float(fraction) - value) <= 1e-10 * max(1.0, abs(value)):
        return float(fraction)
    return float(f"{value:.{DIGITS}g}")


def _term(coefficient: float, name: str, first: bool) -> str:
    sign = "-" if coefficient < 0 else "+"
    size = abs(coefficient)
    factor = "" if size == 1 else f"{size:.10g} "
    if first:
        return f"{'-' if sign == '-' else ''}{factor}{name}"
    return f" {sign} {factor}{name}"


def expression_text(coefficients: dict[str, float]) -> str:
    """Σ k π as text: ``Jxx2 + 0.1864512 m3 - Jyy3``."""
    return "".join(_term(k, name, index == 0)
                   for index, (name, k) in enumerate(coefficients.items())) or "0"


def base_parameters(arm: Arm, drives: Drives = "arm", states: int = STATES,
                    seed: int = SEED, basis: str = "pseudo-inertia") -> BaseParameters:
    """The rank test (module docstring) on ``arm``: base parameters, their expressions in the
    standard ones and values, and which standard parameters are identifiable how.

    ``basis``: the standard parameters are the paper's pseudo-inertia entries (Jxx1 … m1,
    the default) or Khalil's ``inertia`` tensor entries (XX1 … M1, ``regressor.inertia_basis``),
    in which the regrouping zeroes whole inertia-tensor entries (YY_j), the cheaper constants
    of the regrouped Newton–Euler."""
    W = stacked_regressor(arm, random_states(arm, states, seed), drives)
    if basis == "inertia":
        standard, T = inertia_basis(arm, drives)
        W = W @ T
    elif basis == "pseudo-inertia":
        standard = standard_parameters(arm, drives)
    else:
        raise RegressorError(("basis",), f"{basis!r} is not pseudo-inertia or inertia")
    norms = np.linalg.norm(W, axis=0)
    largest_norm = float(norms.max()) if norms.size else 0.0
    effective = [k for k in range(len(standard)) if norms[k] > ZERO_COLUMN * largest_norm]
    # W = Q R: R has W's column dependencies and norms, and is only P × P
    scaled = np.linalg.qr(np.asfortranarray(W[:, effective] / norms[effective]), mode="r")
    rank = pivoted_rank(scaled)
    kept_local, gap = ordered_independent(scaled)
    if len(kept_local) != rank:  # a geometry within round-off of a special one
        raise RegressorError(("arm",), f"the rank test is ambiguous: pivoted QR finds "
                             f"{rank} base parameters, QR in column order {len(kept_local)} "
                             f"(kept ≥ {gap[0]:.2g}, dropped ≤ {gap[1]:.2g}); an angle or "
                             "length within round-off of a special value?")
    independent = [effective[k] for k in kept_local]
    dependent_local = [k for k in range(len(effective)) if k not in set(kept_local)]
    dependent = [effective[k] for k in dependent_local]
    K_scaled = np.linalg.lstsq(scaled[:, kept_local], scaled[:, dependent_local],
                               rcond=None)[0] if dependent_local else np.zeros((rank, 0))
    K_scaled[np.abs(K_scaled) <= CHOP] = 0.0
    matrix = np.zeros((rank, len(standard)))
    for row, b in enumerate(independent):
        matrix[row, b] = 1.0
        for column, d in enumerate(dependent):
            if K_scaled[row, column] != 0:
                matrix[row, d] = snap(float(K_scaled[row, column] * norms[d] / norms[b]))
    pi = np.array([p.value for p in standard])
    base = []
    for row, b in enumerate(independent):
        coefficients = {standard[k].name: float(matrix[row, k])
                        for k in [b, *dependent] if matrix[row, k] != 0}
        name = standard[b].name + ("R" if len(coefficients) > 1 else "")
        base.append(BaseParameter(name, standard[b].name, coefficients,
                                  expression_text(coefficients), float(matrix[row] @ pi)))
    # identifiable alone: e_p in W's row space, i.e. row p of a null-space basis is zero
    alone: list[str] = []
    combinations: list[str] = []
    if effective:
        vt = np.linalg.svd(scaled, full_matrices=False)[2]
        null = vt[rank:].T
        for local, k in enumerate(effective):
            target = alone if np.linalg.norm(null[local]) <= 1e-6 else combinations
            target.append(standard[k].name)
    unidentifiable = [standard[k].name for k in range(len(standard)) if k not in set(effective)]
    return BaseParameters(standard, base, independent, matrix, alone, combinations,
                          unidentifiable, rank, gap, states, seed, drives)
