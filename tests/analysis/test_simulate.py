"""Closed-loop simulation (app/analysis/simulate.py): the plant, the integrator, the laws and
the controller models.

* With the exact model in computed torque the error obeys ë + K_d ė + K_p e = 0 from e = 0:
  the arm tracks to the integrator's error (≤ 1e-5 rad on the PUMA's 2 s quintic; ~1e-11 is
  found).
* With zero torque and no friction the plant conserves kinetic + potential energy, both
  computed by Pinocchio from its own model of the arm (tests/oracle.py), not by termscope:
  ≤ 1e-6 of the largest kinetic energy over 2 s, at the default step.
* A model simplified at a large threshold tracks worse than the exact one, a perturbed one
  too; PD + gravity holds a pose that PD lets sag by g/K_p; clipped torques stay within the
  limits and are counted.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from oracle import pinocchio_model, pinocchio_pd_run
from random_arms import random_arm

from app.analysis.motion import sample_motion
from app.analysis.simulate import (
    STEP,
    SimulationError,
    arm_torque_limits,
    desired_motion,
    exact_controller,
    integrate,
    perturbed_arm,
    perturbed_controller,
    simulate,
    simulate_many,
    threshold_controller,
    tradeoff,
)
from app.arm_files import load_arm
from app.cli import main
from app.dynamics.arm import Arm
from app.dynamics.evaluate import evaluate
from app.dynamics.forward import StateDynamics
from app.dynamics.model import derive

PUMA_MOTION = {"type": "quintic", "from": "zero",
               "to": ["60deg", "90deg", "-90deg", "45deg", "45deg", "90deg"], "duration": 2}
"""Every joint of the PUMA moves, rest to rest in 2 s (within the joint limits)."""


@pytest.fixture(scope="module")
def puma():
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    desired, step, steps = desired_motion(arm, PUMA_MOTION, STEP)
    return arm, model, desired, step, steps


def test_desired_motion_is_sampled_at_the_half_steps(puma) -> None:
    arm, _, desired, step, steps = puma
    assert step == pytest.approx(1e-3) and steps == 2000
    assert len(desired.t) == 2 * steps + 1
    assert np.allclose(np.diff(desired.t), step / 2)
    coarse = sample_motion(arm, PUMA_MOTION)
    assert np.allclose(desired.q[0], coarse.q[0]) and np.allclose(desired.q[-1], coarse.q[-1])


def test_exact_computed_torque_tracks_to_the_integrators_error(puma) -> None:
    arm, model, desired, step, steps = puma
    sim = simulate(model, desired, step, steps, law="computed-torque",
                   limits=arm_torque_limits(arm))
    assert max(sim.tracking_error()["max"]) <= 1e-5
    assert sim.q.shape == sim.q_desired.shape == sim.tau.shape == (steps + 1, 6)
    assert sim.run.evaluations == 4 * steps + 1 and not sim.run.clipped.any()
    # the torque applied is the inverse dynamics of the desired motion (e ≈ 0), inside the
    # motion: at the ends q̇_d = 0 while q̇ is ~1e-12, whose sign(q̇) the exact model
    # compensates with the full Coulomb force, as the plant then feels it
    points = slice(0, 2 * steps + 1, 2)
    F = evaluate(model, desired.q[points], desired.qd[points], desired.qdd[points]).F
    assert np.abs(sim.tau[1:-1] - F[1:-1]).max() < 1e-6 * np.abs(F).max()


def _energies(arm: Arm, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic (rotors' armature included) and potential energy, by Pinocchio."""
    model = pinocchio_model(arm)
    data = model.createData()
    kinetic = np.array([pin.computeKineticEnergy(model, data, qi, vi) for qi, vi in zip(q, qd)])
    potential = np.array([pin.computePotentialEnergy(model, data, qi) for qi in q])
    return kinetic, potential


@pytest.mark.parametrize(("name", "start"), [
    ("puma560", [0.3, 0.9, -0.5, 0.4, 0.7, 0.2]),
    ("stanford", [0.3, 0.9, 0.6, 0.4, 0.7, 0.2]),
])
def test_free_motion_conserves_energy(name: str, start: list[float]) -> None:
    """Zero torque, friction removed (rotors kept: their ½ J_a q̇² is kinetic energy, which
    Pinocchio's computeKineticEnergy includes through the armature): 2 s from rest."""
    arm = _frictionless(load_arm(name))
    plant = StateDynamics(derive(arm, "numeric"))
    zero = np.zeros(arm.n)
    run = integrate(plant, lambda i, q, qd, terms: zero, np.array(start), zero, STEP, 2000)
    kinetic, potential = _energies(arm, run.q, run.qd)
    total = kinetic + potential
    assert kinetic.max() > 10.0  # the arm falls: energy is exchanged
    assert np.abs(total - total[0]).max() <= 1e-6 * kinetic.max()


def test_simplified_model_at_a_large_threshold_tracks_worse(puma) -> None:
    arm, model, desired, step, steps = puma
    samples = sample_motion(arm, PUMA_MOTION)
    limits = arm_torque_limits(arm)
    exact = simulate(model, desired, step, steps, limits=limits)
    errors = {}
    for eps in (0.01, 0.2):
        controller = threshold_controller(model, samples, eps)
        sim = simulate(model, desired, step, steps, controller=controller, limits=limits)
        errors[eps] = max(sim.tracking_error()["max"])
        assert controller.ops["mul"] > 0 and controller.details["threshold"] == eps
    assert max(exact.tracking_error()["max"]) < 1e-3 * errors[0.01]
    assert errors[0.01] < errors[0.2]


def test_perturbed_arm() -> None:
    arm = load_arm("puma560")
    same = perturbed_arm(arm, 0.0)
    assert same.joints[1].mass == arm.joints[1].mass
    assert same.joints[2].inertia.matrix().tolist() == arm.joints[2].inertia.matrix().tolist()
    a, b = perturbed_arm(arm, 10.0, seed=1), perturbed_arm(arm, 10.0, seed=1)
    assert a == b and a != perturbed_arm(arm, 10.0, seed=2)
    for old, new in zip(arm.joints, a.joints):
        assert 0.9 <= new.mass / old.mass <= 1.1
        assert 0.9 <= new.rotor.inertia / old.rotor.inertia <= 1.1
        assert 0.9 <= new.friction.coulomb / old.friction.coulomb <= 1.1
        assert (new.theta, new.d, new.a, new.alpha) == (old.theta, old.d, old.a, old.alpha)
        ratio = new.inertia.matrix() / np.where(old.inertia.matrix() == 0, 1,
                                                old.inertia.matrix())
        assert np.allclose(ratio[old.inertia.matrix() != 0], ratio[0, 0])  # scaled whole
        Arm.model_validate({"name": "x", "joints": [new.model_dump()]})  # still physical
    with pytest.raises(SimulationError) as caught:
        perturbed_arm(arm, 150.0)
    assert caught.value.loc == ("perturb",)


def test_perturbed_model_tracks_worse_than_exact(puma) -> None:
    arm, model, desired, step, steps = puma
    limits = arm_torque_limits(arm)
    controller = perturbed_controller(arm, 20.0, seed=0, counts=False)
    sim = simulate(model, desired, step, steps, controller=controller, limits=limits)
    worst = max(sim.tracking_error()["max"])
    assert 1e-5 < worst < 0.05


def _frictionless(arm: Arm) -> Arm:
    return arm.model_copy(update={"joints": tuple(j.model_copy(update={"friction": None})
                                                 for j in arm.joints)})


def test_pd_gravity_holds_a_pose_pd_sags() -> None:
    """At a held pose the exact gravity term balances the load: no error; plain PD settles
    where K_p' e = g(q), e ≈ g_i / (ω_n² m̂_i) (friction removed: Coulomb friction would let
    it stick anywhere within f_i / K_p,i' of that)."""
    arm = _frictionless(load_arm("puma560"))
    model = derive(arm, "numeric")
    pose = [0.0, 0.8, -0.6, 0.0, 0.4, 0.0]
    hold = {"type": "quintic", "from": pose, "to": pose, "duration": 3}
    desired, step, steps = desired_motion(arm, hold, STEP)
    held = simulate(model, desired, step, steps, law="pd-gravity")
    assert max(held.tracking_error()["max"]) < 1e-9
    sag = simulate(model, desired, step, steps, law="pd")
    gravity = StateDynamics(model).terms(np.array(pose), np.zeros(6))[2]
    kp = np.array(sag.gains["kp"])
    assert sag.error[-1] == pytest.approx(gravity / kp, rel=0.05, abs=1e-6)  # K_p' e = g
    assert max(sag.tracking_error()["max"]) > 1e-3


def test_gains_from_the_natural_frequency(puma) -> None:
    _, model, desired, step, _ = puma
    sim = simulate(model, desired, step, 10, law="pd", omega=10.0, zeta=0.7)
    M = StateDynamics(model).terms(desired.q[0], np.zeros(6))[0]
    assert np.allclose(sim.gains["kp"], 100.0 * np.diag(M))
    assert np.allclose(sim.gains["kd"], 14.0 * np.diag(M))
    ct = simulate(model, desired, step, 10, omega=10.0, zeta=0.7)
    assert ct.gains["kp"] == 100.0 and ct.gains["kd"] == pytest.approx(14.0)
    with pytest.raises(SimulationError) as caught:
        simulate(model, desired, step, 10, zeta=0.0)
    assert caught.value.loc == ("zeta",)


def test_torques_are_clipped_and_counted(puma) -> None:
    _, model, desired, step, steps = puma
    limits = np.array([5.0, 5.0, 5.0, np.inf, np.inf, np.inf])
    sim = simulate(model, desired, step, steps, limits=limits)
    assert (np.abs(sim.tau) <= limits + 1e-12).all()
    assert sim.run.clipped[:3].all() and not sim.run.clipped[3:].any()
    assert (sim.run.peak_demand[:3] > 5.0).all()
    report = sim.as_dict(series=False)["torque_limit"]
    assert report["limits"][3] is None and report["clipped"][1] > 0
    assert max(sim.tracking_error()["max"]) > 1e-2  # clipped gravity: the arm cannot follow


@pytest.mark.slow
def test_tradeoff_rows_on_the_stanford_arm() -> None:
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 2}
    rows = tradeoff(load_arm("stanford"), motion, [0.01, 0.1])
    assert [row["threshold"] for row in rows] == [None, 0.01, 0.1]
    assert rows[0]["max"] < 1e-6 < rows[1]["max"] <= rows[2]["max"]
    assert rows[1]["mul"] + rows[1]["add"] >= rows[2]["mul"] + rows[2]["add"]


def test_a_sweep_counts_with_the_fixed_orders_and_compiles_its_models_once() -> None:
    """The sweep's rows count each model as codegen's fixed Horner orders do (the program
    simplify_forces chose the basis by; never fewer operations than codegen's full search),
    and its simplified models are compiled only together (StackedForces), not each alone."""
    from app.analysis.codegen import build_program
    from app.analysis.simplify import simplify_at_threshold

    arm = load_arm("stanford")
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 0.2}
    model = derive(arm, "numeric")
    samples = sample_motion(arm, motion)
    simulations: list = []
    rows = tradeoff(arm, motion, [0.001], model=model, simulations=simulations)
    names = [f"F{i}" for i in range(1, 7)]
    reduced = simplify_at_threshold(model, samples, 0.001)
    fixed = build_program(model, reduced.polynomials, names, basis=reduced.basis, search=0)
    full = build_program(model, reduced.polynomials, names, basis=reduced.basis)
    assert (rows[1]["mul"], rows[1]["add"]) == (fixed.ops.mul, fixed.ops.add)
    assert full.ops.mul + full.ops.add < rows[1]["mul"] + rows[1]["add"]  # 219 < 224 here
    assert all(sim.controller.forces._function is None for sim in simulations[1:])


# --------------------------------------------------------------------------- the CLI


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.fixture
def motion_file(tmp_path: Path) -> Path:
    path = tmp_path / "m.json"
    path.write_text(json.dumps(PUMA_MOTION))
    return path


@pytest.mark.slow  # ~10 threshold models tried (choose.py)
def test_cli_simulate_error_along_the_motion(capsys, motion_file: Path) -> None:
    status, out, _ = _run(capsys, "simulate", "puma560", "--motion", str(motion_file),
                          "--error", "0.01", "--json", "--summary")
    assert status == 0
    model = json.loads(out)["model"]
    assert model["kind"] == "error" and model["target"] == 0.01 and model["worst"] <= 0.01
    assert model["chosen_on"] == "the motion (500 samples)" and 0 < model["threshold"] < 1


def test_cli_simulate_json(capsys, motion_file: Path) -> None:
    status, out, _ = _run(capsys, "simulate", "puma560", "--motion", str(motion_file),
                          "--threshold", "0.05", "--json")
    assert status == 0
    result = json.loads(out)
    assert {"t", "q", "q_desired", "tau", "tracking_error", "model", "integrator"} <= set(result)
    assert len(result["t"]) == len(result["q"]) == len(result["tau"]) == 2001
    assert result["integrator"] == {"method": "rk4", "step": 0.001, "steps": 2000,
                                    "evaluations": 8001}
    assert len(result["tracking_error"]["max"]) == len(result["tracking_error"]["rms"]) == 6
    model = result["model"]
    assert model["kind"] == "threshold" and model["threshold"] == 0.05
    assert {"mul", "add", "trig"} <= set(model)
    assert result["torque_limit"]["limits"] == [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]


@pytest.mark.slow  # the perturbed model's exact code is generated for its counts
def test_cli_simulate_text(capsys, motion_file: Path) -> None:
    status, out, _ = _run(capsys, "simulate", "puma560", "--motion", str(motion_file),
                          "--controller", "pd", "--perturb", "10", "--torque-limit",
                          "inf,inf,inf,1,inf,inf")
    assert status == 0
    lines = out.splitlines()
    assert lines[0].startswith("pd with the exact model of the arm perturbed by up to 10 %")
    assert "joint 4:" in lines[-1] and "torque clipped" in lines[-1]


@pytest.mark.parametrize(("argv", "message"), [
    (["--perturb", "150"], "termscope: perturb:"),
    (["--threshold", "2"], "termscope: threshold:"),
    (["--step", "0"], "termscope: step:"),
    (["--omega", "-1"], "termscope: omega:"),
    (["--torque-limit", "1,2"], "termscope: torque_limit: give 6 limits"),
    (["--torque-limit", "1,2,3,4,5,-6"], "termscope: torque_limit[5]:"),
])
def test_cli_simulate_bad_input_exits_2(capsys, motion_file: Path, argv, message) -> None:
    status, out, err = _run(capsys, "simulate", "puma560", "--motion", str(motion_file), *argv)
    assert status == 2 and out == ""
    assert err.startswith(message) and len(err.strip().splitlines()) == 1


def test_cli_simulate_bad_motion_exits_2(capsys, tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    path.write_text(json.dumps({**PUMA_MOTION, "to": "nowhere"}))
    status, _, err = _run(capsys, "simulate", "puma560", "--motion", str(path))
    assert status == 2 and err.startswith("termscope: motion.to:")


def test_cli_simulate_one_model_option(capsys, motion_file: Path) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["simulate", "puma560", "--motion", str(motion_file), "--threshold", "0.1",
              "--perturb", "5"])
    assert caught.value.code == 2
    assert "not allowed with" in capsys.readouterr().err


def test_models_in_lockstep_equal_one_by_one(puma) -> None:
    """simulate_many (one plant call and one stacked controller call a stage for all models)
    gives each model's run as simulate does alone, for every law."""
    arm, model, desired, step, _ = puma
    samples = sample_motion(arm, PUMA_MOTION)
    controllers = [exact_controller(model, counts=False),
                   threshold_controller(model, samples, 0.01, counts=False),
                   threshold_controller(model, samples, 0.1, counts=False),
                   perturbed_controller(arm, 10.0, counts=False)]
    limits = np.array([30.0, 80.0, 30.0, 5.0, 5.0, 5.0])  # some clipping
    for law in ("computed-torque", "pd-gravity", "pd"):
        together = simulate_many(model, desired, step, 300, controllers, law=law,
                                 limits=limits)
        for controller, run in zip(controllers, together):
            alone = simulate(model, desired, step, 300, law=law, controller=controller,
                             limits=limits)
            assert np.abs(run.q - alone.q).max() < 1e-12
            assert np.abs(run.tau - alone.tau).max() < 1e-9
            assert (run.run.clipped == alone.run.clipped).all()


def test_a_joint_without_model_inertia_is_warned_of() -> None:
    """The paper's Stanford motion home → reach holds joints 4 and 6 still: the model
    simplified along it drops their q̈ terms, so computed torque (M̂ times the PD terms)
    gives them no feedback, and the result says so; the exact model has none to say."""
    arm = load_arm("stanford")
    model = derive(arm, "numeric")
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 1}
    desired, step, steps = desired_motion(arm, motion, STEP)
    controller = threshold_controller(model, sample_motion(arm, motion), 0.01, counts=False)
    sim = simulate(model, desired, step, steps, controller=controller)
    assert [w.split(":")[0] for w in sim.warnings] == ["joint 4", "joint 6"]
    assert "warnings" in sim.as_dict(series=False)
    assert not simulate(model, desired, step, steps).warnings


def test_cli_simulate_model_chosen_on_the_workspace(capsys, tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"type": "quintic", "from": "home", "to": "reach",
                                "duration": 0.5}))
    status, out, _ = _run(capsys, "simulate", "stanford", "--motion", str(path),
                          "--threshold", "0.05", "--workspace", "--json", "--summary")
    assert status == 0
    result = json.loads(out)
    assert "t" not in result  # --summary: no series
    model = result["model"]
    assert model["kind"] == "threshold" and model["chosen_on"] == "workspace"
    assert result["torque_limit"]["limits"] == [None] * 6  # the Stanford file has none


def test_a_step_beyond_rk4s_stability_is_warned_of(puma) -> None:
    _, model, desired, _, _ = puma
    coarse, step, _ = desired_motion(load_arm("puma560"), PUMA_MOTION, 0.01)
    sim = simulate(model, coarse, step, 20, omega=500.0, limits=np.full(6, 50.0))
    assert any("stability limit" in w for w in sim.warnings)
    assert not simulate(model, desired, STEP, 20).warnings  # ω_n h = 0.02


@pytest.mark.parametrize("form", ["standard", "modified", "transform"])
def test_dense_arms_of_every_form(form: str) -> None:
    """A 4-joint arm with generic twists (factored representation: its graph compiled for
    one state at a time), a base, a tool and drives: exact computed torque tracks, and
    without friction and torque its free motion conserves Pinocchio's energy."""
    rng = np.random.default_rng({"standard": 1, "modified": 2, "transform": 3}[form])
    arm = random_arm(rng, 4, form=form, base=True, tool=True, rotors=True, friction=True)
    model = derive(arm, "numeric")
    assert model.representation == "factored"
    motion = {"type": "quintic", "from": [0.0] * 4, "to": [0.4, -0.3, 0.2, 0.5],
              "duration": 1}
    desired, step, steps = desired_motion(arm, motion, STEP)
    assert max(simulate(model, desired, step, steps).tracking_error()["max"]) <= 1e-6
    free = _frictionless(arm)
    plant = StateDynamics(derive(free, "numeric"))
    zero = np.zeros(4)
    run = integrate(plant, lambda i, q, qd, terms: zero, np.full(4, 0.3), zero, STEP, 1000)
    kinetic, potential = _energies(free, run.q, run.qd)
    total = kinetic + potential
    assert kinetic.max() > 0.1
    assert np.abs(total - total[0]).max() <= 1e-6 * kinetic.max()


def test_pd_closed_loop_equals_a_pinocchio_aba_loop(puma) -> None:
    """The whole loop against an independent one: PD (gains from our M_ii at the start, the
    only model in the law) on the plant integrated by RK4 with Pinocchio's aba (friction
    taken off τ, clipped alike) gives the same trajectory."""
    arm, model, desired, step, _ = puma
    steps = 400
    limits = np.array([30.0, 80.0, 30.0, 5.0, 5.0, 5.0])  # some clipping too
    ours = simulate(model, desired, step, steps, law="pd", limits=limits)
    kp, kd = np.array(ours.gains["kp"]), np.array(ours.gains["kd"])
    q = pinocchio_pd_run(arm, desired, step, steps, kp, kd, limits)[-1]
    assert ours.run.clipped.any()
    assert np.abs(ours.q[-1] - q).max() < 1e-9


STANFORD_REACH = {"type": "quintic", "from": "home",
                  "to": ["30deg", "60deg", 1.0, "45deg", "45deg", "90deg"], "duration": 2}
"""docs/paper-reproduction.md's Stanford motion: every joint moving, joint 4's inertia
dropped at ε = 0.01."""


def test_keep_inertia_keeps_the_mass_matrix_that_pinocchio_computes() -> None:
    """With ``keep_inertia="all"`` the simplified model's M̂(q) is the arm's M(q) + diag(J_a)
    as Pinocchio's crba computes it (its armature the rotors) at random poses, every entry
    (``"diagonal"``: the diagonal), although ε = 0.05 drops inertia terms of the plain model;
    and the tracking error the plain model's lost feedback cost on joint 4 is gone."""
    arm = load_arm("stanford")
    model = derive(arm, "numeric")
    samples = sample_motion(arm, STANFORD_REACH)
    pm = pinocchio_model(arm)
    data = pm.createData()
    zero = np.zeros(arm.n)
    rng = np.random.default_rng(5)
    plain = threshold_controller(model, samples, 0.05, counts=False)
    controllers = {keep: threshold_controller(model, samples, 0.05, counts=False,
                                              keep_inertia=keep) for keep in ("diagonal", "all")}
    dropped = 0.0
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, arm.n)
        q[2] = rng.uniform(0.5, 1.2)
        exact = pin.crba(pm, data, q).copy()
        exact = np.triu(exact) + np.triu(exact, 1).T + np.diag(pm.armature)

        def mass(c, q=q):
            rest = c.forces(q, zero, zero)
            return np.array([c.forces(q, zero, unit) - rest for unit in np.eye(arm.n)]).T

        scale = np.abs(exact).max()
        assert np.abs(mass(controllers["all"]) - exact).max() < 1e-9 * scale
        assert np.abs(np.diag(mass(controllers["diagonal"])) - np.diag(exact)).max() \
            < 1e-9 * scale
        dropped = max(dropped, np.abs(mass(plain) - exact).max() / scale)
    assert dropped > 1e-3  # the plain model did drop inertia: the option is what kept it
    desired, step, steps = desired_motion(arm, STANFORD_REACH, STEP)
    lost = simulate(model, desired, step, steps, controller=threshold_controller(
        model, samples, 0.01, counts=False))
    kept = simulate(model, desired, step, steps, controller=threshold_controller(
        model, samples, 0.01, counts=False, keep_inertia="diagonal"))
    assert lost.warnings and not kept.warnings
    assert lost.tracking_error()["max"][3] > 0.1 > 0.01 > kept.tracking_error()["max"][3]


def test_keep_inertia_needs_a_threshold_model(capsys, motion_file: Path) -> None:
    status, _, err = _run(capsys, "simulate", "puma560", "--motion", str(motion_file),
                          "--perturb", "5", "--keep-inertia", "diagonal")
    assert status == 2 and "keep_inertia" in err
