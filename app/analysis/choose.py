"""Choose the simplified model by its error: the fewest operations whose worst error over the
box is at most a target (paper §4's "about 95 percent accuracy" turned round: state the
accuracy, get the model).

The models searched are the threshold models of ``simplify.simplify_at_threshold`` (terms,
then sub-terms, of share ≥ ε on the samples). A larger ε keeps fewer terms, so fewer
operations and (nearly always) a larger error; bisection on log ε between ``LOW`` and
``HIGH`` finds the largest ε whose worst error over the box (``error_bound``) is within the
target, and the model kept is the cheapest (mul + add) of all the models tried that meet the
target. ε = 0 (the exact model, error 0) meets every target, so there is always an answer.
Every model tried is reported (threshold, worst error, operations), so the choice can be
checked. The error is a searched worst (a lower estimate of the true worst, see
error_bound.py); candidates are compared with the quick factoring and the model kept is
then generated with the full search (a few percent fewer operations).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from app.analysis.codegen import build_program, force_program
from app.analysis.error_bound import Box, ErrorBound, model_forces, peaks_over_box
from app.analysis.motion import Samples
from app.analysis.simplify import SimplifiedForces, simplified_error, simplify_at_threshold
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel

LOW, HIGH = 1e-4, 0.5
"""The range of thresholds ε searched (bisection on log ε)."""
STEPS = 7
"""Bisection steps: the interval [LOW, HIGH] shrinks to a factor (HIGH/LOW)^(1/2^7) ≈ 1.07."""


class ChoiceError(FieldError):
    """Bad target error (``("error",)``)."""


@dataclass(frozen=True)
class Candidate:
    """One threshold model tried: ε, its worst error and its (quick) operation count."""

    threshold: float
    reduced: SimplifiedForces | None  # None: the exact model of a dense arm, not reduced
    error: ErrorBound | None  # None: the exact model (error 0) not searched
    ops: dict[str, int]

    def as_dict(self) -> dict[str, Any]:
        worst, joint = (self.error.worst, self.error.joint) if self.error else (0.0, None)
        return {"threshold": self.threshold, "worst": worst, "joint": joint, "ops": self.ops}


@dataclass(frozen=True)
class Choice:
    """The cheapest model tried whose worst error is ≤ ``target``, and every model tried."""

    target: float
    chosen: Candidate
    tried: list[Candidate] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"target": self.target, "threshold": self.chosen.threshold,
                "tried": [c.as_dict() for c in sorted(self.tried, key=lambda c: c.threshold)]}


def choose_by_error(model: DerivedModel, samples: Samples, box: Box | None, target: float,
                    *, steps: int = STEPS) -> Choice:
    """The fewest-operation threshold model whose worst error over ``box`` (along
    ``samples`` without a box) is ≤ ``target`` (a fraction: 0.01 is 1 %)."""
    if not (isinstance(target, float | int) and math.isfinite(target) and 0 < target < 1):
        raise ChoiceError(("error",), "give a target error in (0, 1), e.g. 0.01 for 1 %")
    if model.representation == "factored":  # no terms to drop: the exact model (a note)
        return Choice(target, Candidate(0.0, None, None, force_program(model).ops.as_dict()))
    peaks = peaks_over_box(model_forces(model), box, samples) if box is not None else None
    names = [f"F{i}" for i in range(1, model.n + 1)]
    tried: list[Candidate] = []

    def attempt(threshold: float) -> Candidate:
        reduced = simplify_at_threshold(model, samples, threshold, quick=True)
        error = simplified_error(model, reduced, samples, box, peaks)
        ops = build_program(model, reduced.polynomials, names, basis=reduced.basis,
                            quick=True).ops.as_dict()
        tried.append(Candidate(threshold, reduced, error, ops))
        return tried[-1]

    exact = attempt(0.0)
    # the exact model in its cheapest form (Newton–Euler on most arms), not its closed form
    tried[0] = exact = dataclasses.replace(exact, ops=force_program(model).ops.as_dict())
    low, high = math.log(LOW), math.log(HIGH)
    if attempt(HIGH).error.worst > target and attempt(LOW).error.worst <= target:
        for _ in range(steps):
            middle = (low + high) / 2
            if attempt(math.exp(middle)).error.worst <= target:
                low = middle
            else:
                high = middle
    meeting = [c for c in tried if c.error.worst <= target] or [exact]
    chosen = min(meeting, key=lambda c: (c.ops["mul"] + c.ops["add"], -c.threshold))
    return Choice(target, chosen, tried)
