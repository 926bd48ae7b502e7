"""Significance of an arm with generic twists (the factored representation, docs/dense-arms.md):
the terms are ranked without expanding a function, their kinds add up to F, F is Pinocchio's
inverse dynamics, and a threshold says why no simplified model is built instead of stalling."""

from __future__ import annotations

import numpy as np
from oracle import oracle_terms
from random_arms import random_arm

from app.analysis.motion import workspace_samples
from app.analysis.report import significance_report
from app.dynamics.model import derive


def test_a_generic_six_joint_arm_is_ranked_and_its_forces_are_pinocchios() -> None:
    arm = random_arm(np.random.default_rng(61), 6, nice_angles=False, friction=True)
    model = derive(arm, "numeric")
    assert model.representation == "factored"
    samples = workspace_samples(arm, {"samples": 40, "seed": 3})
    report = significance_report(model, samples, threshold=0.05)
    expected = oracle_terms(arm, samples.q, samples.qd, samples.qdd)["tau"]
    for force in report["forces"]:
        F = np.asarray(force["F"])
        np.testing.assert_allclose(F, expected[:, force["joint"] - 1], rtol=1e-8,
                                   atol=1e-9 * np.abs(expected).max())
        summed = np.sum([np.asarray(series) for series in force["by_kind"].values()], axis=0)
        np.testing.assert_allclose(summed, F, rtol=1e-9, atol=1e-9 * np.abs(F).max())
    assert report["ranking"] and report["ranking"][0]["share"] > 0
    assert report["simplified"] is None
    assert any("no simplified model at threshold 0.05" in w for w in report["warnings"])
