"""Choosing the model by its error (app/analysis/choose.py): the fewest operations within a
target worst error over the box."""

from __future__ import annotations

import pytest

from app.analysis.choose import ChoiceError, choose_by_error
from app.analysis.error_bound import error_over_box, model_forces, workspace_box
from app.analysis.lock import lock_joints
from app.analysis.motion import workspace_samples
from app.analysis.simplify import simplified_forces
from app.arm_files import load_arm
from app.dynamics.model import derive


@pytest.fixture(scope="module")
def wrist_fixed():
    arm = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    model = derive(arm, "numeric")
    samples = workspace_samples(arm, {"samples": 300})
    box = workspace_box(arm)
    return model, samples, box, choose_by_error(model, samples, box, 0.02)


@pytest.mark.slow
def test_the_choice_meets_the_target_and_is_the_cheapest_tried(wrist_fixed):
    _, _, _, choice = wrist_fixed
    chosen = choice.chosen
    assert chosen.error.worst <= 0.02
    cost = lambda c: c.ops["mul"] + c.ops["add"]
    assert all(cost(c) >= cost(chosen) for c in choice.tried if c.error.worst <= 0.02)
    # something cheaper was tried and missed the target: the target did bind
    assert any(cost(c) < cost(chosen) and c.error.worst > 0.02 for c in choice.tried)
    assert chosen.threshold > 0  # better than the exact model
    assert choice.as_dict()["tried"][0]["threshold"] == 0.0


def test_the_chosen_error_holds_on_a_fresh_search(wrist_fixed):
    """The reported worst, re-searched from other seeds and more samples, stays within the
    target (up to the search's tolerance, test_error_bound.TOLERANCE)."""
    model, _, box, choice = wrist_fixed
    again = error_over_box(model_forces(model), simplified_forces(model, choice.chosen.reduced),
                           box, count=20_000, starts=8, seed=99)
    assert again.worst <= choice.chosen.error.worst * (1 + 5e-3)
    assert again.worst <= 0.02 * (1 + 5e-3)


@pytest.mark.parametrize("target", [0.0, 1.0, -0.1, float("nan")])
def test_a_bad_target_is_a_field_error(wrist_fixed, target):
    model, samples, box, _ = wrist_fixed
    with pytest.raises(ChoiceError) as error:
        choose_by_error(model, samples, box, target)
    assert error.value.loc == ("error",)
