"""Identification of the base parameters from measured joint forces: β̂ by least squares.

F = Y_B(q, q̇, q̈) β (``base_parameters.py``) is linear in β, so N measured states
(q, q̇, q̈, τ) stacked give the overdetermined system W_B β = τ, solved in the least-squares
sense (Gautier & Khalil 1990; Khalil & Dombre, *Modeling, Identification and Control of
Robots*, §12.4):

    β̂ = argmin ‖W_B β − τ‖²,  ρ = τ − W_B β̂,  σ² = ‖ρ‖² / (r − N)      (r = N_states · n rows)
    cov(β̂) = σ² (W_Bᵀ W_B)⁻¹,  σ_β̂j = √cov_jj,  %σ_β̂j = 100 σ_β̂j / |β̂_j|

The relative standard deviation says which base parameters the data determine well (a few
%) and which not (large: poorly excited, or negligible); cond(W_B) says how well the motion
excites them all (the quantity an exciting trajectory minimises). Each joint's rows may be
weighted by 1/σ_i, the joint's own residual standard deviation (weighted least squares,
Gautier 1997), so joints with large torques do not dominate small ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.errors import FieldError
from app.dynamics.regressor import LINK_PARAMETERS, Drives, inertia_basis, regressor

MIN_ROWS_PER_PARAMETER = 2
"""At least this many equations per base parameter (fewer leave σ² meaningless)."""


class IdentificationError(FieldError):
    """Bad measurements at their field (``("samples", "tau")``, …)."""


@dataclass(frozen=True)
class Identified:
    """The identified base parameters: estimates, standard deviations, the residual."""

    base: BaseParameters
    estimate: np.ndarray
    deviation: np.ndarray
    residual_rms: np.ndarray  # per joint
    condition: float
    states: int
    weighted: bool

    @property
    def relative_deviation(self) -> np.ndarray:
        """%σ: 100 σ_β̂j / |β̂_j| (inf for an estimate of exactly 0)."""
        with np.errstate(divide="ignore"):
            return 100.0 * self.deviation / np.abs(self.estimate)

    def as_dict(self) -> dict[str, Any]:
        relative = self.relative_deviation
        return {
            "base": [{"name": b.name, "expression": b.expression, "estimate": float(e),
                      "std": float(s), "relative_std_percent": (float(p) if np.isfinite(p)
                                                                else None),
                      "arm_value": b.value}
                     for b, e, s, p in zip(self.base.base, self.estimate, self.deviation,
                                           relative)],
            "count": self.base.count, "states": self.states,
            "condition_number": self.condition, "weighted": self.weighted,
            "residual_rms": [float(x) for x in self.residual_rms],
        }


def measurements(arm: Arm, data: Any) -> tuple[np.ndarray, ...]:
    """(q, q̇, q̈, τ), each (N, n), from ``{"q": [[…]], "qd": …, "qdd": …, "tau": …}``, or
    IdentificationError naming the field."""
    if not isinstance(data, dict):
        raise IdentificationError(("samples",), "expected an object with q, qd, qdd and tau")
    unknown = set(data) - {"q", "qd", "qdd", "tau"}
    if unknown:
        raise IdentificationError(("samples", sorted(unknown)[0]), "unknown field")
    out = []
    for key in ("q", "qd", "qdd", "tau"):
        if key not in data:
            raise IdentificationError(("samples", key), "missing")
        try:
            array = np.asarray(data[key], dtype=float)
        except (TypeError, ValueError):
            raise IdentificationError(("samples", key), "expected rows of numbers") from None
        if array.ndim != 2 or array.shape[1] != arm.n:
            raise IdentificationError(("samples", key), f"expected rows of {arm.n} values "
                                      f"(one per joint), got shape {array.shape}")
        if not np.isfinite(array).all():
            raise IdentificationError(("samples", key), "must be finite")
        out.append(array)
    if len({a.shape[0] for a in out}) != 1:
        raise IdentificationError(("samples", "tau"), "q, qd, qdd and tau must have as many "
                                  "rows (states)")
    return tuple(out)


def identify(arm: Arm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray,
             drives: Drives = "arm", weighted: bool = False,
             base: BaseParameters | None = None, basis: str = "pseudo-inertia") -> Identified:
    """β̂ from measured (q, q̇, q̈, τ) (module docstring); ``weighted``: rows scaled by each
    joint's residual standard deviation of an ordinary first pass; ``basis``: the base
    parameters over the pseudo-inertias or Khalil's inertia tensor (``base_parameters``),
    the latter those of ``codegen --regrouped --beta-inputs``."""
    base = base or base_parameters(arm, drives, basis=basis)
    count = q.shape[0]
    rows = count * arm.n
    if rows < MIN_ROWS_PER_PARAMETER * base.count or rows <= base.count:
        raise IdentificationError(("samples", "q"), f"{count} states give {rows} equations "
                                  f"for {base.count} base parameters: give at least "
                                  f"{-(-MIN_ROWS_PER_PARAMETER * base.count // arm.n)} states")
    Y = regressor(arm, q, qd, qdd, base.drives)
    if base.standard[0].kind not in LINK_PARAMETERS:  # Khalil's basis: Y T
        Y = Y @ inertia_basis(arm, base.drives)[1]  # type: ignore[arg-type]
    Y = Y[:, :, base.independent]  # (N, n, b)
    scale = np.ones(arm.n)
    estimate, deviation, residual, condition = _solve(Y, tau, scale)
    if weighted:
        sigma = np.sqrt((residual ** 2).sum(axis=0) / max(count - base.count / arm.n, 1.0))
        scale = np.where(sigma > 0, 1.0 / np.where(sigma > 0, sigma, 1.0), 1.0)
        estimate, deviation, residual, condition = _solve(Y, tau, scale)
    rms = np.sqrt((residual ** 2).mean(axis=0))
    return Identified(base, estimate, deviation, rms, condition, count, weighted)


def _solve(Y: np.ndarray, tau: np.ndarray, scale: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Least squares of the rows scaled per joint: estimate, std, residual (N, n), cond."""
    W = (Y * scale[None, :, None]).reshape(-1, Y.shape[-1])
    t = (tau * scale[None, :]).reshape(-1)
    estimate, *_ = np.linalg.lstsq(W, t, rcond=None)
    residual_scaled = t - W @ estimate
    dof = max(W.shape[0] - W.shape[1], 1)
    variance = float(residual_scaled @ residual_scaled) / dof
    singular = np.linalg.svd(W, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else float("inf")
    inverse = np.linalg.pinv(W.T @ W)
    deviation = np.sqrt(np.clip(variance * np.diag(inverse), 0.0, None))
    residual = tau - Y @ estimate
    return estimate, deviation, residual, condition


def identified_answer(arm: Arm, data: Any, drives: Drives = "arm", weighted: bool = False,
                      basis: str = "pseudo-inertia") -> dict[str, Any]:
    """``termscope identify --json``'s answer from ``{"q", "qd", "qdd", "tau"}`` (the API's
    ``POST /api/identify``): the measurements checked (a bad one named), then least squares."""
    q, qd, qdd, tau = measurements(arm, data)
    return {"arm": arm.name, **identify(arm, q, qd, qdd, tau, drives, weighted=weighted,
                                        basis=basis).as_dict()}
