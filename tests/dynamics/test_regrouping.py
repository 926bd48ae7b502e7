"""Khalil's regrouping rules in closed form (``app/dynamics/regrouping.py``) against the
numerical rank test: every rule is a combination of standard parameters without effect
(in the null space of the regressor stacked over random states), on random arms of every
form; on the library's revolute arms and on random revolute arms the rules account for the
whole null space, so the closed form and the QR give the same base-parameter count (PUMA 560
36/52, Stanford 33, iiwa7 43). Negative control: a rule with its link j − 1 part left out
has an effect."""

from __future__ import annotations

import numpy as np
import pytest
from random_arms import FORMS, random_arm

from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.base_parameters import base_parameters, random_states, stacked_regressor
from app.dynamics.regressor import standard_parameters
from app.dynamics.regrouping import (
    parameter_entries,
    pseudo_inertia,
    regrouping_relations,
    relations_rank,
)

SEED = 20_261_226
CASES = [(form, n, v) for form in FORMS for n in (1, 2, 3, 5, 7) for v in (0, 1)]


def case_arm(form: str, n: int, variant: int, prismatic: float = 0.3) -> Arm:
    rng = np.random.default_rng([SEED, FORMS.index(form), n, variant])
    return random_arm(rng, n, form=form, nice_angles=variant == 1, base=n % 2 == 0,
                      tool=True, rotors=True, friction=n % 3 == 0,
                      prismatic_probability=prismatic)


def _effect(arm: Arm, vector: np.ndarray) -> float:
    """|W v| relative to |W| |v|: 0 for a combination without effect."""
    W = stacked_regressor(arm, random_states(arm, 60, seed=3))
    return float(np.linalg.norm(W @ vector)
                 / (np.linalg.norm(W, axis=0).max() * np.linalg.norm(vector)))


def test_pseudo_inertia_round_trip() -> None:
    entries = np.arange(1.0, 11.0)
    J = pseudo_inertia(entries)
    assert np.array_equal(J, J.T) and J[3, 3] == 10.0 and J[2, 3] == 9.0
    assert np.array_equal(parameter_entries(J), entries)


@pytest.mark.parametrize(("form", "n", "variant"), CASES)
def test_every_rule_has_no_effect(form: str, n: int, variant: int) -> None:
    arm = case_arm(form, n, variant)
    relations = regrouping_relations(arm)
    assert relations
    W = stacked_regressor(arm, random_states(arm, 60, seed=3))
    scale = np.linalg.norm(W, axis=0).max()
    for relation in relations:
        assert relation.vector.shape == (len(standard_parameters(arm)),)
        assert np.linalg.norm(W @ relation.vector) <= 1e-12 * scale * np.linalg.norm(
            relation.vector), relation.rule


def test_a_rule_without_its_previous_link_has_an_effect() -> None:
    arm = case_arm("modified", 3, 0, prismatic=0.0)
    general = [r for r in regrouping_relations(arm) if r.rule == "general" and r.joint == 3]
    assert general
    joints = np.array([p.joint for p in standard_parameters(arm)])
    for relation in general:
        assert _effect(arm, relation.vector) < 1e-12
        assert np.any(relation.vector[joints == 2] != 0)
        own = np.where(joints == 3, relation.vector, 0.0)  # link 3's part only
        assert _effect(arm, own) > 1e-6


@pytest.mark.parametrize(("name", "drives", "count"), [
    ("puma560", "none", 36), ("puma560", "arm", 52), ("stanford", "arm", 33),
    ("iiwa7", "arm", 43), ("planar_2r", "arm", None)])
def test_rules_account_for_the_whole_null_space_of_the_library_arms(
        name: str, drives: str, count: int | None) -> None:
    arm = load_arm(name)
    result = base_parameters(arm, drives)  # type: ignore[arg-type]
    assert count is None or result.count == count
    explained = relations_rank(regrouping_relations(arm, drives))  # type: ignore[arg-type]
    assert explained == len(result.standard) - result.count


@pytest.mark.parametrize(("form", "n"), [
    pytest.param(form, n, marks=[pytest.mark.slow] if n == 6 else [])
    for form in FORMS for n in (2, 4, 6)])
def test_rules_account_for_the_null_space_of_random_revolute_arms(form: str, n: int) -> None:
    arm = case_arm(form, n, 0, prismatic=0.0)
    result = base_parameters(arm)
    assert relations_rank(regrouping_relations(arm)) == len(result.standard) - result.count
