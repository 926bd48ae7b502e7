"""Simplification inside functions: accuracy is met, measured honestly, and pays off."""

from __future__ import annotations

import numpy as np
import pytest

from app.analysis.motion import workspace_samples
from app.analysis.simplify import (
    SimplifyError,
    greedy_dropping,
    monomial_values,
    simplify_function,
    simplify_report,
)
from app.arm_files import load_arm
from app.dynamics.evaluate import evaluator
from app.dynamics.model import derive


@pytest.fixture(scope="module")
def stanford():
    arm = load_arm("stanford")
    return arm, derive(arm, "numeric"), workspace_samples(arm, {"samples": 1500})


@pytest.mark.parametrize("target", [0.9, 0.95, 0.99])
def test_each_function_meets_its_target(stanford, target):
    _, model, samples = stanford
    for name in ("D11", "D22", "D12", "D2", "D112"):
        result = simplify_function(model, name, samples, target)
        assert result.accuracy >= target - 1e-12
        assert result.monomials_kept <= result.monomials_exact
        _, values = monomial_values(model, result.simplified, samples.q)
        exact = evaluator(model).functions(samples.q)
        full = {"D11": exact[0][:, 0, 0], "D22": exact[0][:, 1, 1], "D12": exact[0][:, 0, 1],
                "D2": exact[2][:, 1], "D112": exact[1][:, 0, 0, 1]}[name]
        kept = values.sum(axis=1)
        measured = 1 - np.abs(full - kept).max() / np.abs(full).max()
        assert abs(measured - result.accuracy) < 1e-9  # the reported figure is the true one


def test_dropping_keeps_cancelling_groups_together():
    """Two large monomials that cancel must be kept or dropped together."""
    x = np.linspace(0, 1, 200)
    values = np.stack([100 * x, -100 * x + 1, 0.001 * x], axis=1)  # sum ≈ 1
    kept = greedy_dropping(values, 0.99)
    assert 0 in kept and 1 in kept and 2 not in kept


def test_S2_representation_needs_fewer_monomials_for_D11(stanford):
    """Written with S2² the Stanford D11 needs fewer monomials."""
    from app.analysis.simplify import _alternative, greedy_selection

    _, model, samples = stanford
    counts = {}
    for label, expr in (("S^2", model.function("D11")),
                        ("C^2", _alternative(model.function("D11"), model))):
        _, values = monomial_values(model, expr, samples.q)
        counts[label] = len(greedy_selection(values, 0.95))
    assert counts["S^2"] < counts["C^2"]


@pytest.mark.slow
def test_report_for_all_functions(stanford):
    _, model, samples = stanford
    report = simplify_report(model, None, samples, 0.95)
    # simplified: fewer than the exact closed form it simplifies; the exact code itself is
    # the cheaper of that and the recursive Newton–Euler (212 mult for the Stanford arm)
    assert report["ops"]["simplified"]["mul"] < report["ops"]["exact_closed_form"]["mul"]
    assert report["ops"]["exact_form"] == "rnea"
    assert report["ops"]["exact"]["mul"] <= report["ops"]["exact_closed_form"]["mul"]
    assert all(f["accuracy"] >= 0.9 for f in report["forces"].values())


def test_bad_input_names_the_field(stanford):
    _, model, samples = stanford
    with pytest.raises(SimplifyError, match="function"):
        simplify_function(model, "D19", samples)
    with pytest.raises(SimplifyError, match="accuracy"):
        simplify_function(model, "D11", samples, 1.5)
