"""Forward dynamics of the exact model (app/dynamics/forward.py) against Pinocchio's ``aba``.

The oracle is tests/oracle.py's independent Pinocchio model of the same arm, with the rotors'
G² J_m as its armature (Pinocchio's aba solves (M + diag(armature)) q̈ = τ − nle); its aba
knows no friction, so the friction torques (written from the arm file's fields) are taken off
τ first. Random arms of every joint form, with and without a base, a tool and drives, 1–8
joints, generic and right-angle twists; the vectorised path (N samples) and the one-state
path the integrator calls (a dense arm's graph compiled to LLVM code, forward.compiled_graph)
must both agree to 1e-9.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from oracle import friction_torques, pinocchio_model
from random_arms import FORMS, random_arm, random_samples

from app.arm_files import load_arm
from app.cli import main
from app.dynamics.arm import Arm
from app.dynamics.evaluate import SampleError, evaluate
from app.dynamics.forward import (
    SingularMassError,
    StateDynamics,
    forward_dynamics,
    mass_and_bias,
)
from app.dynamics.model import derive

TOLERANCE = 1e-9

# (form, base, tool, drives, n, right-angle twists): every form with each extra, 1–8 joints
CASES = [
    ("standard", False, False, False, 1, False),
    ("standard", True, True, True, 6, True),
    ("standard", True, False, True, 8, False),
    ("modified", False, True, True, 3, False),
    ("modified", True, True, True, 6, True),
    ("modified", False, False, False, 7, False),
    ("transform", True, True, True, 2, False),
    ("transform", False, False, True, 5, True),
    ("transform", True, True, False, 8, False),
    ("standard", False, True, False, 4, False),
]


def _aba(arm: Arm, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    model = pinocchio_model(arm)
    data = model.createData()
    rigid = tau - friction_torques(arm, qd)  # aba has no friction: off τ first
    return np.array([pin.aba(model, data, qi, vi, ti).copy()
                     for qi, vi, ti in zip(q, qd, rigid)])


def _check_against_aba(arm: Arm, rng: np.random.Generator) -> None:
    n = arm.n
    model = derive(arm, "numeric")
    q, qd, _ = random_samples(rng, n, 6)
    tau = rng.normal(scale=5.0, size=(6, n))
    expected = _aba(arm, q, qd, tau)
    scale = max(1.0, float(np.abs(expected).max()))
    qdd = forward_dynamics(model, q, qd, tau)
    assert np.abs(qdd - expected).max() <= TOLERANCE * scale
    one = StateDynamics(model)
    for qi, vi, ti, ei in zip(q, qd, tau, expected):
        assert np.abs(one.acceleration(qi, vi, ti) - ei).max() <= TOLERANCE * scale


def _case(seed: int, case: tuple) -> object:
    """A case as a parameter; 8 dense joints compile a one-state routine of ~2 s: slow."""
    dense_eight = case[4] == 8 and not case[5]
    return pytest.param(seed, case, marks=[pytest.mark.slow] if dense_eight else [])


@pytest.mark.parametrize(("seed", "case"), [_case(s, c) for s, c in enumerate(CASES)])
def test_forward_dynamics_matches_pinocchio_aba(seed, case) -> None:
    form, base, tool, drives, n, nice = case
    assert form in FORMS
    rng = np.random.default_rng(100 + seed)
    _check_against_aba(random_arm(rng, n, form=form, base=base, tool=tool, rotors=drives,
                                  friction=drives, nice_angles=nice), rng)


@pytest.mark.slow  # ~30 one-state routines compiled (LLVM), ~3 s
def test_forward_dynamics_on_many_random_arms() -> None:
    """30 more arms, every option drawn: form, base, tool, drives, twists, 1–8 joints."""
    rng = np.random.default_rng(2024)
    for _ in range(30):
        arm = random_arm(rng, form=FORMS[int(rng.integers(0, 3))],
                         base=bool(rng.random() < 0.5), tool=bool(rng.random() < 0.5),
                         rotors=bool(rng.random() < 0.5), friction=bool(rng.random() < 0.5),
                         nice_angles=bool(rng.random() < 0.3))
        _check_against_aba(arm, rng)


def test_forward_inverts_inverse_dynamics() -> None:
    """τ = F(q, q̇, q̈) (evaluate.py, Eq. 1 with the drive) → forward gives q̈ back, on the
    PUMA with its rotors and friction (Coulomb sign changes included)."""
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    rng = np.random.default_rng(3)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    qd[0] = 0.0  # at rest: sign(0) = 0, no Coulomb force
    tau = evaluate(model, q, qd, qdd).F
    assert np.abs(forward_dynamics(model, q, qd, tau) - qdd).max() < 1e-9
    one = StateDynamics(model)
    assert np.abs(one.forces(q[1], qd[1], qdd[1]) - tau[1]).max() < 1e-9


def test_mass_matrix_has_the_rotors_on_its_diagonal() -> None:
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    q = np.array([[0.1, 0.7, -0.4, 0.2, 0.9, -0.3]])
    M, _, _ = mass_and_bias(model, q, np.zeros_like(q))
    pm = pinocchio_model(arm)
    expected = pin.crba(pm, pm.createData(), q[0])
    expected = np.triu(expected) + np.triu(expected, 1).T
    assert np.abs(M[0] - expected).max() < 1e-12
    assert np.allclose(M[0], M[0].T) and np.linalg.eigvalsh(M[0]).min() > 0


@pytest.mark.parametrize(("field", "value", "message"), [
    ("tau", [["1", 0]], "not text or booleans"),
    ("tau", [[0.0, 0.0, 0.0]], "expected N rows of 2 values"),
    ("qd", [[float("nan"), 0.0]], "finite"),
    ("q", [[True, 0.0]], "not text or booleans"),
])
def test_bad_samples_name_the_field(field, value, message) -> None:
    model = derive(load_arm("planar_2r"), "numeric")
    samples = {"q": [[0.0, 0.0]], "qd": [[0.0, 0.0]], "tau": [[0.0, 0.0]], field: value}
    with pytest.raises(SampleError) as caught:
        forward_dynamics(model, samples["q"], samples["qd"], samples["tau"])
    assert caught.value.loc == ("samples", field)
    assert message in str(caught.value)


def test_rows_must_agree() -> None:
    model = derive(load_arm("planar_2r"), "numeric")
    with pytest.raises(SampleError, match="q, qd and tau must have the same number of rows"):
        forward_dynamics(model, [[0, 0]], [[0, 0]], [[0, 0], [1, 1]])


def test_singular_mass_matrix_is_an_input_error() -> None:
    """A joint that moves no mass and no inertia (a point mass on its axis, no rotor):
    M is singular, said at the arm."""
    arm = Arm.model_validate({"name": "massless turn", "joints": [
        {"type": "R", "mass": 1.0, "com": [0, 0, 0], "inertia": {"xx": 0, "yy": 0, "zz": 0}}]})
    model = derive(arm, "numeric")
    with pytest.raises(SingularMassError) as caught:
        forward_dynamics(model, [[0.0]], [[0.0]], [[1.0]])
    assert caught.value.loc == ("arm",)


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_cli_forward(capsys, tmp_path: Path) -> None:
    arm = load_arm("puma560")
    rng = np.random.default_rng(5)
    q, qd, _ = random_samples(rng, arm.n, 4)
    tau = rng.normal(scale=10, size=q.shape)
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"q": q.tolist(), "qd": qd.tolist(), "tau": tau.tolist()}))
    status, out, _ = _run(capsys, "forward", "puma560", "--samples", str(path), "--json")
    assert status == 0
    qdd = np.array(json.loads(out)["qdd"])
    assert qdd.shape == (4, 6)
    assert np.abs(qdd - _aba(arm, q, qd, tau)).max() < 1e-9


@pytest.mark.parametrize(("document", "field"), [
    ({"q": [[0, 0]], "qd": [[0, 0]]}, "samples.tau: missing"),
    ({"q": [[0, 0]], "qd": [[0, 0]], "tau": [[0, 0]], "qdd": [[0, 0]]}, "samples.qdd: unknown"),
    ({"q": [[0, 0]], "qd": [[0, 0]], "tau": "x"}, "samples.tau:"),
    ([1, 2], "samples: expected an object"),
])
def test_cli_forward_bad_input_exits_2(capsys, tmp_path: Path, document, field) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps(document))
    status, out, err = _run(capsys, "forward", "planar_2r", "--samples", str(path))
    assert status == 2 and out == ""
    assert err.startswith(f"termscope: {field}") and len(err.strip().splitlines()) == 1
