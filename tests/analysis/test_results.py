"""The analyses return what app.analysis.results declares: ``significance_report``,
``speed_sweep`` and ``simplify_report`` on every library arm and on random arms of every form
(DH, MDH, transforms; base, tool, drives, friction; a dense arm's factored representation),
with and without a threshold, a workspace and a box, validated against the TypedDicts with
their series float64 arrays; a key missing, one too many or a series that is a list is
refused (the check can fail)."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
import pytest
from pydantic import PlainValidator, TypeAdapter, ValidationError
from random_arms import FORMS, random_arm

from app.analysis.error_bound import workspace_box
from app.analysis.motion import workspace_samples
from app.analysis.report import significance_report
from app.analysis.results import SignificanceReport, SimplifyReport, SpeedSweep
from app.analysis.significance import speed_sweep
from app.analysis.simplify import simplify_report
from app.arm_files import library_arms, load_arm
from app.dynamics.arm import Arm
from app.dynamics.model import derive, numeric_model

WORKSPACE = {"samples": 20, "seed": 5}


def _float64_array(value: Any) -> np.ndarray:
    if not (isinstance(value, np.ndarray) and value.dtype == np.float64):
        raise ValueError(f"not a float64 array: {type(value).__name__}")
    return value


Array = Annotated[Any, PlainValidator(_float64_array)]
SIGNIFICANCE = TypeAdapter(SignificanceReport[Array, Array])
SPEEDS = TypeAdapter(SpeedSweep)
SIMPLIFIED = TypeAdapter(SimplifyReport)


def _random_arms() -> list[Arm]:
    rng = np.random.default_rng(404)
    arms = [random_arm(rng, 3, form=form, nice_angles=True, base=True, tool=True,
                       rotors=True, friction=True) for form in FORMS]
    return [*arms, random_arm(rng, 4, nice_angles=False)]  # generic twists: factored


ARMS = [*library_arms(), *range(4)]


def _arm(which: str | int) -> Arm:
    return load_arm(which) if isinstance(which, str) else _random_arms()[which]


@pytest.mark.parametrize("which", ARMS, ids=[str(a) for a in ARMS])
def test_the_significance_report_and_speed_sweep_are_as_declared(which: str | int) -> None:
    arm = _arm(which)
    model = derive(arm, "symbolic" if arm.n <= 3 else "numeric")
    samples = workspace_samples(arm, WORKSPACE)
    SIGNIFICANCE.validate_python(significance_report(model, samples))
    SIGNIFICANCE.validate_python(significance_report(model, samples, threshold=0.05,
                                                     workspace=samples))
    SPEEDS.validate_python(speed_sweep(model, {0.5: samples, 2.0: samples}))


def test_the_report_with_a_box_and_the_simplifications_are_as_declared() -> None:
    arm = load_arm("planar_2r")
    symbolic = derive(arm, "symbolic")
    numeric = numeric_model(symbolic, arm)
    samples = workspace_samples(arm, WORKSPACE)
    box = workspace_box(arm, WORKSPACE)
    report = significance_report(symbolic, samples, threshold=0.02, workspace=samples, box=box)
    SIGNIFICANCE.validate_python(report)
    assert report["simplified"]["error"]["box"]["along"] == "box"
    SIGNIFICANCE.validate_python(significance_report(symbolic, samples, threshold=0.02,
                                                     ops=False))
    for function in ("D11", None):
        SIMPLIFIED.validate_python(simplify_report(numeric, function, samples, 0.95, box))
        SIMPLIFIED.validate_python(simplify_report(numeric, function, samples, 0.95))


def test_a_result_unlike_its_declaration_is_refused() -> None:
    arm = load_arm("planar_2r")
    model = derive(arm, "symbolic")
    report = significance_report(model, workspace_samples(arm, WORKSPACE), threshold=0.02)
    SIGNIFICANCE.validate_python(report)
    force = report["forces"][0]
    for damaged in ({**report, "n": "two"},
                    {key: value for key, value in report.items() if key != "ranking"},
                    {**report, "forces": [{**force, "unasked": 1}]},
                    {**report, "forces": [{**force, "F": list(force["F"])}]},
                    {**report, "simplified": {**report["simplified"], "error": None}}):
        with pytest.raises(ValidationError):
            SIGNIFICANCE.validate_python(damaged)
