"""Identification of the base parameters by least squares (``app/dynamics/identification.py``)
from torques that Pinocchio computes (``tests/oracle.py``): exact torques give the arm's own β
to round-off; noisy torques give β within a few of the reported standard deviations, the
residual RMS near the noise's; bad measurements name their field. Also through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from oracle import oracle_terms
from random_arms import FORMS, random_arm, random_samples

from app.arm_files import load_arm
from app.cli import main
from app.dynamics.errors import FieldError
from app.dynamics.identification import identify, measurements


@pytest.mark.parametrize("form", FORMS)
def test_exact_torques_give_the_arms_base_parameters(form: str) -> None:
    rng = np.random.default_rng([20_261_227, FORMS.index(form)])
    arm = random_arm(rng, 4, form=form, tool=True, base=True, rotors=True, friction=True)
    q, qd, qdd = random_samples(rng, arm.n, 200)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    result = identify(arm, q, qd, qdd, tau)
    truth = result.base.values
    assert np.abs(result.estimate - truth).max() <= 1e-8 * max(1.0, np.abs(truth).max())
    assert result.residual_rms.max() <= 1e-9 * np.abs(tau).max()


def test_noisy_torques_give_estimates_within_their_deviations() -> None:
    arm = load_arm("puma560")
    rng = np.random.default_rng(11)
    q, qd, qdd = random_samples(rng, arm.n, 400)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    noise = 0.05
    result = identify(arm, q, qd, qdd, tau + rng.normal(scale=noise, size=tau.shape),
                      weighted=True)
    assert np.allclose(result.residual_rms, noise, rtol=0.2)
    error = np.abs(result.estimate - result.base.values)
    assert (error <= 5 * result.deviation + 1e-12).all()
    answer = result.as_dict()
    assert answer["count"] == 52 and answer["weighted"] is True
    assert {"name", "estimate", "std", "relative_std_percent", "arm_value"} <= set(
        answer["base"][0])


@pytest.mark.slow
def test_the_reported_deviations_hold_over_100_seeded_trials() -> None:
    """The standard deviations are honest, neither too small nor too large: over 100 trials
    (the same states, each with its own seeded Gaussian noise on τ), every base parameter's
    error |β̂ − β| is within 2 reported σ in at least 90 % of the (trial, parameter) pairs
    (95.4 % for a Gaussian), and within 1 σ in at most 76 % (68.3 %): a σ too large would put
    nearly all errors within 1 σ."""
    arm = load_arm("stanford")
    rng = np.random.default_rng(20_261_224)
    q, qd, qdd = random_samples(rng, arm.n, 300)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    base = None
    within1, within2, pairs = 0, 0, 0
    for trial in range(100):
        noise = np.random.default_rng([7, trial]).normal(scale=0.05, size=tau.shape)
        result = identify(arm, q, qd, qdd, tau + noise, base=base)
        base = result.base  # the same base parameters each trial: computed once
        error = np.abs(result.estimate - result.base.values)
        within1 += int((error <= result.deviation).sum())
        within2 += int((error <= 2 * result.deviation).sum())
        pairs += error.size
    assert within2 / pairs >= 0.90, within2 / pairs
    assert within1 / pairs <= 0.76, within1 / pairs


def test_bad_measurements_name_the_field() -> None:
    arm = load_arm("planar_2r")
    good = {"q": [[0.0, 0.0]], "qd": [[0.0, 0.0]], "qdd": [[0.0, 0.0]], "tau": [[0.0, 0.0]]}
    for data, loc in (([], ("samples",)), ({**good, "x": 1}, ("samples", "x")),
                      ({k: v for k, v in good.items() if k != "tau"}, ("samples", "tau")),
                      ({**good, "qd": [[0.0]]}, ("samples", "qd")),
                      ({**good, "q": [[0.0, float("inf")]]}, ("samples", "q")),
                      ({**good, "tau": [[0.0, 0.0], [1.0, 1.0]]}, ("samples", "tau"))):
        with pytest.raises(FieldError) as error:
            measurements(arm, data)
        assert error.value.loc == loc
    with pytest.raises(FieldError) as error:  # 1 state: 2 equations for 6 base parameters
        identify(arm, *measurements(arm, good))
    assert error.value.loc == ("samples", "q")


def test_identify_command(capsys, tmp_path: Path) -> None:
    arm = load_arm("planar_2r")
    rng = np.random.default_rng(2)
    q, qd, qdd = random_samples(rng, arm.n, 30)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    path = tmp_path / "measured.json"
    path.write_text(json.dumps({"q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(),
                                "tau": tau.tolist()}))
    assert main(["identify", "planar_2r", "--samples", str(path), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["count"] == 6 and answer["states"] == 30
    for entry in answer["base"]:
        assert entry["estimate"] == pytest.approx(entry["arm_value"], abs=1e-9)
    assert main(["identify", "planar_2r", "--samples", str(path)]) == 0
    assert capsys.readouterr().out.startswith("Planar 2R arm: 6 base parameters from 30 states")
    assert main(["identify", "planar_2r", "--samples", str(tmp_path / "none.json")]) == 2
    assert capsys.readouterr().err.startswith("termscope: samples: no file")
