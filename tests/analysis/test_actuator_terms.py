"""The drive's terms as kinds of their own in the analysis: significance
ranks them beside the paper's kinds, a kind below threshold is dropped like any other, and
generated code includes them when kept, evaluating to the model's F, with their operations
counted."""

from __future__ import annotations

import numpy as np
import pytest
from generated_code import load_generated_python

from app.analysis.codegen import force_program, generate, rnea_program
from app.analysis.motion import parse_motion, sample_motion, workspace_samples
from app.analysis.significance import kept_terms, significance_summary, term_values
from app.analysis.simplify import simplify_at_threshold
from app.analysis.terms import KINDS, all_force_terms
from app.arm_files import load_arm
from app.dynamics.actuators import sign_symbols
from app.dynamics.arm import Arm, arm_from_data
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.dynamics.vocabulary import ACTUATOR_KINDS


def _with_drives(name: str, drives: dict[int, dict]) -> Arm:
    data = load_arm(name).model_dump(mode="json")
    for index, drive in drives.items():
        data["joints"][index - 1].update(drive)
    return arm_from_data(data)




@pytest.fixture(scope="module")
def puma_fast():
    """The PUMA from qr to qn in 0.5 s: fast, so inertia dominates."""
    arm = load_arm("puma560")
    motion = sample_motion(arm, parse_motion({"type": "quintic", "from": "qr", "to": "qn",
                                              "duration": 0.5, "samples": 200}))
    model = derive(arm)
    return arm, model, significance_summary(term_values(model, motion), 0.01, arm)


def test_the_puma_ranks_its_rotor_first_on_joint_2(puma_fast):
    """G² J_m = 4.75 kg m² on joint 2 (AKB's J_m, RTB's G) outweighs the links' D22 q̈2."""
    _, _, report = puma_fast
    joint2 = report["forces"][1]["terms"]
    assert joint2[0]["label"] == "Ja2 qdd2" and joint2[0]["kind"] == "actuator_inertia"
    effective = next(t for t in joint2 if t["kind"] == "effective_inertia")
    assert effective["function"] == "D22" and joint2[0]["share"] > effective["share"]
    assert report["ranking"][0]["joint"] == 2 and report["ranking"][0]["function"] == "Ja2"
    ranked = {entry["kind"] for entry in report["ranking"]}
    assert set(ACTUATOR_KINDS) <= ranked
    assert set(report["totals"]) == set(KINDS)
    assert report["totals"]["actuator_inertia"] > report["totals"]["effective_inertia"]
    assert report["absent_kinds"] == []  # rotors and friction on every joint


def test_an_arm_without_drives_names_their_kinds_absent():
    """Stanford's file gives no rotor nor friction: no F_i has a term of the drive's kinds
    (0 by construction, not by the motion), and every other kind has terms; giving one joint
    viscous friction brings that kind back alone."""
    arm = load_arm("stanford")
    spec = parse_motion({"type": "quintic", "from": "home", "to": "reach", "duration": 1,
                         "samples": 20})
    motion = sample_motion(arm, spec)
    report = significance_summary(term_values(derive(arm), motion), 0.01, arm)
    assert report["absent_kinds"] == list(ACTUATOR_KINDS)
    assert all(report["totals"][kind] == 0.0 for kind in ACTUATOR_KINDS)
    assert all(report["totals"][kind] > 0 for kind in KINDS if kind not in ACTUATOR_KINDS)
    damped = _with_drives("stanford", {2: {"friction": {"viscous": 3.0}}})
    motion = sample_motion(damped, spec)
    report = significance_summary(term_values(derive(damped), motion), 0.01, damped)
    assert report["absent_kinds"] == ["actuator_inertia", "coulomb_friction"]


def test_the_kinds_sum_to_the_model_force(puma_fast):
    arm, model, report = puma_fast
    motion = sample_motion(arm, parse_motion({"type": "quintic", "from": "qr", "to": "qn",
                                              "duration": 0.5, "samples": 200}))
    F = evaluate(model, motion.q, motion.qd, motion.qdd).F
    for i, force in enumerate(report["forces"]):
        summed = np.sum([force["by_kind"][k] for k in KINDS], axis=0)
        np.testing.assert_allclose(summed, F[:, i], atol=1e-8)
        # f_i sign(q̇_i): its full size while the joint moves, none for a joint at rest
        moving = np.abs(motion.qd[:, i]).max() > 0
        assert max(abs(v) for v in force["by_kind"]["coulomb_friction"]) == pytest.approx(
            arm.joints[i].friction.coulomb if moving else 0.0)
    assert np.abs(motion.qd[:, 0]).max() == 0 and np.abs(motion.qd[:, 1]).max() > 0


def test_a_drive_kind_below_threshold_is_dropped():
    """Joint 1's rotor and Coulomb friction are large, joint 2's friction tiny: at 1 % the
    tiny terms go, from the kept terms and from the generated polynomials."""
    arm = _with_drives("planar_2r", {
        1: {"rotor": {"inertia": 5.0e-4, "gear_ratio": 40.0},
            "friction": {"viscous": 0.0, "coulomb": 2.0}},
        2: {"friction": {"viscous": 1.0e-5, "coulomb": 1.0e-5}}})
    model = derive(arm)
    samples = workspace_samples(arm)
    kept = {t.name for terms in kept_terms(term_values(model, samples), 0.01) for t in terms}
    assert {"Ja1", "Fc1"} <= kept
    assert not {"Bv2", "Fc2"} & kept
    everything = {t.name for terms in kept_terms(term_values(model, samples), 0.0)
                  for t in terms}
    assert {"Ja1", "Fc1", "Bv2", "Fc2"} <= everything
    reduced = simplify_at_threshold(model, samples, 0.01)
    used = set().union(*(p.free_symbols for p in reduced.polynomials))
    sgn = sign_symbols(2)
    assert sgn[0] in used and sgn[1] not in used


@pytest.mark.parametrize("name", ["planar_3r", "puma560"])
@pytest.mark.slow
def test_generated_code_with_the_drive_is_the_model(name, tmp_path):
    """Both forms (Newton–Euler and the closed form), at rest rows included (sign(0) = 0)."""
    arm = load_arm(name)
    if name == "planar_3r":
        arm = _with_drives(name, {i: {"rotor": {"inertia": 3.0e-4, "gear_ratio": 37.0},
                                      "friction": {"viscous": 0.7, "coulomb": 1.3}}
                                  for i in (1, 2, 3)})
    model = derive(arm)
    rng = np.random.default_rng(13)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (40, arm.n)), rng.normal(size=(40, arm.n)),
                  rng.normal(size=(40, arm.n)))
    qd[:5] = 0.0
    qd[5:10, 0] = 0.0
    expected = evaluate(model, q, qd, qdd).F
    friction = np.array([j.friction.coulomb for j in arm.joints])
    assert np.abs(expected[:5] - evaluate(model, q[:5], qd[:5] + 1e-9, qdd[:5]).F).max() \
        == pytest.approx(friction.max(), rel=1e-3)  # the Coulomb step is in F
    exact = load_generated_python(generate(model, lang="python").code, tmp_path)
    closed = load_generated_python(generate(model, lang="python", kept=all_force_terms(model)).code,
                          tmp_path)
    for module in (exact, closed):
        out = module.termscope_forces(q, qd, qdd)
        assert np.abs(out - expected).max() < 1e-10 * max(1.0, np.abs(expected).max())


@pytest.mark.slow
def test_operations_count_the_drive():
    """Newton–Euler adds J_a,i qdd_i + b_i qd_i + f_i sgn_i to each F_i: 3 mul, 3 add a joint."""
    bare = load_arm("planar_3r")
    arm = _with_drives("planar_3r", {i: {"rotor": {"inertia": 3.0e-4, "gear_ratio": 37.0},
                                         "friction": {"viscous": 0.7, "coulomb": 1.3}}
                                     for i in (1, 2, 3)})
    with_drive, without = rnea_program(derive(arm)).ops, rnea_program(derive(bare)).ops
    assert (with_drive.mul - without.mul, with_drive.add - without.add) == (9, 9)
    assert with_drive.trig == without.trig  # sign(q̇) is a comparison, not counted
    closed = force_program(derive(arm), all_force_terms(derive(arm))).ops
    closed_bare = force_program(derive(bare), all_force_terms(derive(bare))).ops
    assert closed.mul > closed_bare.mul and closed.add > closed_bare.add
    code = generate(derive(arm), lang="c").code
    assert "((qd[0] > 0) - (qd[0] < 0))" in code
