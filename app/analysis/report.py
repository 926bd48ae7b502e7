"""The significance report: every term ranked, and the simplified model at a threshold ε.

The orchestration of the analysis, data flowing one way: the terms of Eq. 1 (``terms.py``)
are evaluated and ranked (``significance.py``), the insignificant ones dropped and, inside the
kept ones, the insignificant sub-terms (``simplify.py``), and the result counted as generated
code (``codegen.py``). None of those modules imports this one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from app.analysis.codegen import build_program, exact_force_counts, force_ops, force_polynomials
from app.analysis.error_bound import (
    Box,
    Forces,
    error_along,
    error_over_box,
    model_forces,
    peaks_over_box,
)
from app.analysis.results import ModelError, SignificanceReport, ThresholdModel
from app.analysis.significance import (
    Samples,
    TermValues,
    accuracy,
    kept_forces,
    kept_terms,
    significance_summary,
    simplified_series,
    term_values,
)
from app.analysis.simplify import (
    exact_instead,
    forces_accuracy,
    simplified_forces,
    simplify_forces,
)
from app.dynamics.model import DerivedModel

QUICK_SEARCH = {"count": 1000, "starts": 2}
"""The box search behind the significance report's errors: lighter than codegen's (the
threshold slider asks for a report per move); docs/significance.md."""


def significance_report(model: DerivedModel, trajectory: Samples, *,
                        threshold: float | None = None, workspace: Samples | None = None,
                        values: dict | None = None, ops: bool = True,
                        box: Box | None = None) -> SignificanceReport[np.ndarray, np.ndarray]:
    """Every term's contribution to every F_i along ``trajectory``, ranked (docs/api-contract.md).

    With ``threshold`` ε: the simplified model keeping terms of share ≥ ε, its accuracy along
    the motion (and over ``workspace`` samples when given) and its operation counts before
    and after (generated code, ``codegen.py``). ``values``: parameter values for a symbolic
    model (default: its arm's). ``box``: the box the simplified models' worst errors are
    searched over (``error``; error_bound.py), seeded by the workspace samples; without one
    the error is along the motion. Series are float64 arrays (``significance_summary``):
    the edge writes them. Typed: app/analysis/results.py.
    """
    tv = term_values(model, trajectory, values)
    report = significance_summary(tv, threshold, model.arm)
    if threshold is not None and model.representation == "factored":
        # the simplified model's code and counts need the expanded functions, which a dense
        # arm's factored representation does not make (docs/dense-arms.md): said, not stalled
        report["simplified"] = None
        report.setdefault("warnings", []).append(
            f"no simplified model at threshold {threshold:g}: {model.representation_reason}; "
            f"the ranking is exact, but no terms are dropped from functions that are not "
            f"expanded: code generation answers the exact model (Newton–Euler) for such arms "
            f"(docs/dense-arms.md)")
    elif threshold is not None:
        report["simplified"] = simplified_summary(model, tv, threshold, workspace, values, ops,
                                                  box)
        counts = report["simplified"].get("ops")
        if counts and _total(counts["simplified"]) >= _total(counts["exact"]):
            # as `codegen --threshold` answers it (simplify.simplified_code)
            report.setdefault("warnings", []).append(exact_instead(
                f"the simplified model at threshold {threshold:g} costs "
                f"{counts['simplified']['mul']} mul, {counts['simplified']['add']} add, no "
                f"less than the exact model", counts) + " by `termscope codegen`")
    return report


def _total(ops: dict[str, int]) -> int:
    return ops["mul"] + ops["add"]


def _errors(model: DerivedModel, values: dict | None, models: list[Forces],
            samples: Samples, box: Box | None) -> list[ModelError]:
    """The error object of each simplified model, over the box (one peak search for all)."""
    exact = model_forces(model, values)
    if box is None:
        return [error_along(exact, m, samples).as_dict() for m in models]
    peaks = peaks_over_box(exact, box, samples, **QUICK_SEARCH)
    return [error_over_box(exact, m, box, samples, peaks=peaks, **QUICK_SEARCH).as_dict()
            for m in models]


def simplified_summary(model: DerivedModel, tv: TermValues, threshold: float,
                       workspace: Samples | None, values: dict | None, ops: bool,
                       box: Box | None = None) -> ThresholdModel[np.ndarray]:
    """Kept and dropped terms at ``threshold``, accuracy, op counts exact and simplified, and
    the worst error over ``box`` (or along the motion)."""
    kept = kept_terms(tv, threshold)
    kept_labels = [t.label for terms in kept for t in terms]
    dropped = [t.label for terms, keep in zip(tv.terms, kept) for t in terms if t not in keep]
    summary: dict[str, Any] = {"kept": kept_labels, "dropped": dropped,
                               "accuracy": {"motion": accuracy(tv, kept)},
                               "F": simplified_series(tv, kept)}  # F̂_i along the motion
    # over the box (searched, seeded by the workspace samples) or along the motion's samples
    searched = workspace if box is not None and workspace is not None else tv.samples
    models: list[Forces] = [kept_forces(model, kept, values)]
    if workspace is not None:
        summary["accuracy"]["workspace"] = accuracy(term_values(model, workspace, values), kept)
    if ops:
        numeric = model.as_numeric
        numeric_kept = [list(terms) for terms in kept]
        # quick factoring keeps the threshold slider interactive; `termscope codegen` and
        # POST /api/codegen search further (typically a few percent fewer operations)
        summary["ops_method"] = "quick factoring"
        # the exact F as the cheaper of the closed form and Newton–Euler, as `codegen` writes
        # it; the closed form's own counts beside it: the simplified model is a closed form
        # with terms dropped, and can cost more than Newton–Euler (a 7-joint arm)
        summary["ops"] = {**exact_force_counts(numeric, quick=True),
                          "simplified": force_ops(numeric, numeric_kept, quick=True)}
        sub = simplify_forces(numeric, tv.samples, threshold,
                              force_polynomials(numeric, numeric_kept), quick=True)
        names = [f"F{i}" for i in range(1, model.n + 1)]
        summary["subterms"] = {
            "basis": sub.basis.name,
            "monomials": {"exact": sub.monomials_exact, "kept": sub.monomials_kept},
            "ops": build_program(numeric, sub.polynomials, names, basis=sub.basis,
                                 quick=True).ops.as_dict(),
            "accuracy": {"motion": forces_accuracy(numeric, sub, tv.samples, exact=tv.F)},
        }
        if workspace is not None:
            exact = term_values(model, workspace, values).F
            summary["subterms"]["accuracy"]["workspace"] = forces_accuracy(
                numeric, sub, workspace, exact=exact)
        models.append(simplified_forces(numeric, sub))
    errors = _errors(model, values, models, searched, box)
    summary["error"] = errors[0]
    if ops:
        summary["subterms"]["error"] = errors[1]
    return summary
