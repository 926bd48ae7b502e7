"""Exciting trajectories (``app/dynamics/excitation.py``): the optimised Fourier series keeps
the joint limits and the velocity and acceleration bounds, is periodic, excites every base
parameter better than the best random start, and identifies the arm's base parameters from
Pinocchio's noisy torques; through the CLI, its samples file is the one ``evaluate`` reads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from oracle import oracle_terms

from app.arm_files import load_arm
from app.cli import main
from app.dynamics.errors import FieldError
from app.dynamics.excitation import excite, fourier
from app.dynamics.identification import identify


def test_series_derivatives_are_consistent() -> None:
    rng = np.random.default_rng(1)
    a, b, center = rng.normal(size=(2, 3)), rng.normal(size=(2, 3)), rng.normal(size=2)
    t = np.linspace(0.0, 4.0, 4001)
    q, qd, qdd = fourier(center, a, b, 4.0, t)
    assert np.allclose(np.gradient(q, t, axis=0)[5:-5], qd[5:-5], atol=1e-4)
    assert np.allclose(np.gradient(qd, t, axis=0)[5:-5], qdd[5:-5], atol=1e-3)
    end = fourier(center, a, b, 4.0, np.array([0.0, 4.0]))
    assert all(np.allclose(x[0], x[1]) for x in end)  # periodic


def test_bounds_kept_and_condition_improved() -> None:
    arm = load_arm("planar_3r")
    result = excite(arm, period=5.0, harmonics=3, velocity=0.8, acceleration=[1.0, 2.0, 3.0],
                    evaluations=150)
    _, q, qd, qdd = result.samples(2000)
    assert (np.abs(qd) <= 0.8 * (1 + 1e-3)).all()
    assert (np.abs(qdd) <= np.array([1.0, 2.0, 3.0]) * (1 + 1e-3)).all()
    for i, joint in enumerate(arm.joints):
        low, high = joint.limits or (-np.pi, np.pi)
        assert (q[:, i] >= low).all() and (q[:, i] <= high).all()
    assert result.condition <= result.initial_condition
    answer = result.as_dict(50)
    assert len(answer["q"]) == 50 and answer["base_count"] == result.base.count


@pytest.mark.slow
def test_the_exciting_trajectory_identifies_the_stanford_arm() -> None:
    arm = load_arm("stanford")
    result = excite(arm, evaluations=150)
    _, q, qd, qdd = result.samples(400)
    rng = np.random.default_rng(3)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    found = identify(arm, q, qd, qdd, tau + rng.normal(scale=0.01, size=tau.shape))
    assert found.condition == pytest.approx(result.condition, rel=0.3)
    error = np.abs(found.estimate - found.base.values)
    assert (error <= 5 * found.deviation + 1e-9).all()


def test_bad_options_name_the_field() -> None:
    arm = load_arm("planar_2r")
    for options, loc in (({"period": 0.0}, ("duration",)), ({"harmonics": 30}, ("harmonics",)),
                         ({"velocity": -1.0}, ("velocity",)),
                         ({"acceleration": [1.0]}, ("acceleration",))):
        with pytest.raises(FieldError) as error:
            excite(arm, **options)  # type: ignore[arg-type]
        assert error.value.loc == loc


def test_excite_command_writes_evaluates_samples(capsys, tmp_path: Path) -> None:
    path = tmp_path / "exciting.json"
    assert main(["excite", "planar_2r", "--harmonics", "2", "--samples", "40", "--write",
                 str(path), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["condition_number"] > 1 and len(answer["t"]) == 40
    assert set(json.loads(path.read_text())) == {"q", "qd", "qdd"}
    assert main(["evaluate", "planar_2r", "--samples", str(path)]) == 0
    assert len(json.loads(capsys.readouterr().out)["F"]) == 40
    assert main(["excite", "planar_2r", "--samples", "1"]) == 2
    assert capsys.readouterr().err.startswith("termscope: samples:")


@pytest.mark.slow
def test_the_batched_search_keeps_what_the_trajectory_promises() -> None:
    """The search with its defaults (batched line searches, 1000 candidates) on the Stanford
    arm: a lower cond(W_B) than the best random start and than the 91.5 Powell's 300
    evaluations reached (docs/identification.md, "Time"); on its trajectory Pinocchio's exact
    torques give β to 1e-8 of max |β|, and over 100 seeded noisy trials the errors lie within
    2 reported σ in ≥ 90 % of the (trial, parameter) pairs and within 1 σ in ≤ 76 %."""
    arm = load_arm("stanford")
    result = excite(arm)
    assert result.condition < min(result.initial_condition, 91.5)
    _, q, qd, qdd = result.samples(300)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    exact = identify(arm, q, qd, qdd, tau, base=result.base)
    scale = np.abs(result.base.values).max()
    assert np.abs(exact.estimate - result.base.values).max() <= 1e-8 * scale
    within1 = within2 = pairs = 0
    for trial in range(100):
        noise = np.random.default_rng([11, trial]).normal(scale=0.05, size=tau.shape)
        found = identify(arm, q, qd, qdd, tau + noise, base=result.base)
        error = np.abs(found.estimate - result.base.values)
        within1 += int((error <= found.deviation).sum())
        within2 += int((error <= 2 * found.deviation).sum())
        pairs += error.size
    assert within2 / pairs >= 0.90, within2 / pairs
    assert within1 / pairs <= 0.76, within1 / pairs
