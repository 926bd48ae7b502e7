"""The worked derivation (app/dynamics/worked.py): the paper's sum of Eq. 2, 3 or 4 term by term
adds up to the engine's function, exactly in symbolic mode, on Stanford, PUMA and a random arm;
its vanishing terms say why; sizes are bounded."""

from __future__ import annotations

import numpy as np
import pytest
import symengine as se
from random_arms import random_arm

from app.arm_files import load_arm
from app.dynamics.model import derive
from app.dynamics.worked import term_values, worked_derivation

NAMES = ["D11", "D23", "D32", "D123", "D132", "D233", "D322", "D2", "D1"]


@pytest.fixture(scope="module")
def models():
    arms = {"stanford": load_arm("stanford"), "puma560": load_arm("puma560"),
            "random": random_arm(np.random.default_rng(25), 5, prismatic_probability=0.4)}
    return {name: derive(arm, "symbolic") for name, arm in arms.items()}


@pytest.mark.parametrize("arm", ["stanford", "puma560", "random"])
def test_terms_add_up_to_the_engine_function_exactly(models, arm):
    model = models[arm]
    for name in NAMES:
        values = term_values(model, name)
        assert all(v is not None for v in values)
        difference = se.expand(sum(values, se.Integer(0)) - model.function(name))
        assert difference == 0, (arm, name)
        worked = worked_derivation(model, name)
        assert worked["agrees"] is True
        # the sum starts at p = max of the indices (Eqs. 2-4), one term per link from there
        first = max(map(int, name[1:]))
        assert [t["p"] for t in worked["terms"]] == list(range(first, model.n + 1))


def test_numeric_mode_agrees_at_random_points(models):
    """Numeric mode: the terms' sum against the engine's numeric function at random joint values
    (round-off chopped per term, not hidden in the comparison)."""
    model = derive(load_arm("puma560"), "numeric")
    rng = np.random.default_rng(7)
    for name in ["D11", "D212", "D123", "D3"]:
        values = term_values(model, name)
        total = sum(values, se.Integer(0))
        engine = model.function(name)
        for _ in range(5):
            q = rng.uniform(-np.pi, np.pi, model.n)
            point = {}
            for v, angle in zip(model.params.variables, q):
                point.update({v.sin: float(np.sin(angle)), v.cos: float(np.cos(angle))}
                             if v.type == "R" else {v.length: float(angle)})
            a, b = float(total.xreplace(point)), float(engine.xreplace(point))
            assert a == pytest.approx(b, rel=1e-9, abs=1e-9), name
    # Eq. 5: D212 (= D221, i = j > k) is zero term by term, not only in sum
    worked = worked_derivation(model, "D212")
    assert all(t["zero"] for t in worked["terms"]) and worked["agrees"] is True


def test_vanishing_terms_say_why(models):
    stanford = models["stanford"]
    d12 = worked_derivation(stanford, "D21")
    assert d12["canonical"] == "D12" and d12["equation"] == 2
    assert d12["excluded"][0]["p"] == 1
    p2 = d12["terms"][0]
    assert p2["zero"] and p2["why"] == "inertia"  # link 2's entries it weighs are zero
    # the wrist symmetry (Ixx = Iyy declared) makes D45's last term cancel; geometry for D336
    assert worked_derivation(stanford, "D45")["terms"][-1]["why"] == "cancel"
    assert worked_derivation(stanford, "D336")["terms"][0]["why"] == "geometry"
    d6 = worked_derivation(stanford, "D6")
    assert d6["equation"] == 4 and d6["terms"][0]["zero"]
    # before the reduction C² → 1 − S² and after: some term of D11 loses monomials to it
    d11 = worked_derivation(models["puma560"], "D11")
    assert any(t["reduced"] > 0 for t in d11["terms"])
    assert all(t["before"]["monomials"] >= t["after"]["monomials"] for t in d11["terms"])


def test_sizes_are_bounded(models):
    model = models["puma560"]
    capped = worked_derivation(model, "D11", budget=50, max_printed=5)
    assert any(t["too_large"] for t in capped["terms"])
    assert capped["agrees"] is None and capped["total"] is None
    shown = worked_derivation(model, "D11", max_printed=5)
    big = [t for t in shown["terms"] if t["after"]["monomials"] > 5]
    assert big and all(t["after"]["mathml"] is None and not t["after"]["typeset"] for t in big)
    with pytest.raises(ValueError):
        worked_derivation(model, "D77")
