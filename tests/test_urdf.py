"""URDF robots: converted arms against Pinocchio's own URDF parser.

``pinocchio.buildModelFromUrdf`` reads the same files independently (it merges fixed joints
itself); our conversion (yourdfpy, app/urdf.py) → arm file → derivation must give its mass
matrix, C(q, q̇)q̇, gravity and inverse dynamics to 1e-9 relative, as the DH oracle tests do.
The files' right angles are written to 11 digits (1.57079632679) and snapped to exact ones, so
agreement is ~1e-11, not 1e-16. The Panda's fingers branch below the hand: with ``tip`` the hand
they are held at 0, as ``buildReducedModel`` locks them at 0. A joint's ``<dynamics>`` becomes
its friction, read by Pinocchio into ``model.damping`` and ``model.friction``; rnea applies no
friction, so the reference torque adds damping q̇ + friction sign(q̇) from those vectors.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from oracle import model_terms
from random_arms import random_samples

from app.arm_files import arm_document, load_arm
from app.dynamics.arm import ArmError, Friction, arm_from_data
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.urdf import urdf_arm, urdf_arm_data

DATA = Path(__file__).resolve().parent / "data" / "urdf"
TOLERANCE = 1e-9
ROBOTS = {"ur5": None, "iiwa14": None, "panda": "panda_hand"}


def reference_model(path: Path, locked: tuple[str, ...] = ()) -> pin.Model:
    model = pin.buildModelFromUrdf(str(path))
    if locked:
        model = pin.buildReducedModel(model, [model.getJointId(name) for name in locked],
                                      pin.neutral(model))
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    return model


def torque_errors(arm, model: pin.Model, seed: int = 0) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    q, qd, qdd = random_samples(rng, arm.n, 4)
    ours = evaluate(derive(arm, "numeric"), q, qd, qdd)
    reference = model_terms(model, q, qd, qdd)
    reference["tau"] = reference["tau"] + model.damping * qd + model.friction * np.sign(qd)
    velocity = np.einsum("nijk,nj,nk->ni", ours.D_ijk, qd, qd)
    pairs = {"M": ours.D_ij, "Cqd": velocity, "g": ours.D_i, "tau": ours.F}
    return {key: float(np.abs(value - reference[key]).max()
                       / max(1.0, float(np.abs(reference[key]).max())))
            for key, value in pairs.items()}


@pytest.mark.parametrize("robot", list(ROBOTS))
@pytest.mark.slow
def test_urdf_robot_matches_pinocchio(robot: str) -> None:
    path = DATA / f"{robot}.urdf"
    arm = load_arm(path, tip=ROBOTS[robot])
    assert arm.n == (6 if robot == "ur5" else 7)
    assert all(joint.form == "transform" for joint in arm.joints)
    locked = ("panda_finger_joint1", "panda_finger_joint2") if robot == "panda" else ()
    errors = torque_errors(arm, reference_model(path, locked))
    assert max(errors.values()) < TOLERANCE, errors


@pytest.mark.slow
def test_urdf_oracle_catches_a_wrong_merge() -> None:
    """Negative control: the Panda with the hand left off its last link (the fixed joints not
    merged) disagrees with Pinocchio's model far beyond the tolerance."""
    path = DATA / "panda.urdf"
    arm = load_arm(path, tip="panda_hand")
    text = path.read_text()
    start = text.index('<link name="panda_hand">')
    end = text.index("</link>", start) + len("</link>")
    bare = urdf_arm(text[:start] + '<link name="panda_hand"/>' + text[end:], tip="panda_hand")
    assert bare.joints[-1].mass < arm.joints[-1].mass
    model = reference_model(path, ("panda_finger_joint1", "panda_finger_joint2"))
    assert max(torque_errors(arm, model).values()) < TOLERANCE
    assert torque_errors(bare, model)["tau"] > 1e3 * TOLERANCE


def test_fixed_joints_and_held_branches_are_merged_exactly() -> None:
    """The Panda's link 7 carries link 8, the hand and both fingers (held at 0): its mass is
    the sum, and the source says what was merged and held."""
    arm = load_arm(DATA / "panda.urdf", tip="panda_hand")
    assert arm.joints[-1].mass == pytest.approx(0.735522 + 0.73 + 2 * 0.015, abs=1e-12)
    assert "panda_finger_joint1" in arm.source and "held at 0" in arm.source
    assert "panda_hand" in arm.source
    ur5 = load_arm(DATA / "ur5.urdf")
    assert ur5.joints[-1].mass == 0.1879  # ee_link and tool0 have no inertial
    assert "pitch" in " ".join(ur5.snapped)  # 1.57079632679 snapped to π/2


@pytest.mark.slow
def test_urdf_friction_is_what_pinocchio_reads(tmp_path: Path) -> None:
    """The iiwa 14's ``<dynamics damping>``, and a copy with a different damping and friction on
    each joint (so their order is checked too), give the arm's friction as Pinocchio reads it."""
    path = DATA / "iiwa14.urdf"
    text = path.read_text()
    assert "<dynamics" in text
    varied = tmp_path / "iiwa14_friction.urdf"
    joint_numbers = iter(range(1, 8))

    def dynamics(_: re.Match) -> str:
        k = next(joint_numbers)
        return f'<dynamics damping="{k / 10}" friction="{k / 4 + 1}"/>'

    varied.write_text(re.sub(r'<dynamics damping="[^"]*"/>', dynamics, text))
    for urdf_path in (path, varied):
        arm = load_arm(urdf_path)
        model = reference_model(urdf_path)
        assert arm.n == model.nv == 7
        viscous = [joint.friction.viscous for joint in arm.joints]
        coulomb = [joint.friction.coulomb for joint in arm.joints]
        np.testing.assert_array_equal(viscous, model.damping)
        np.testing.assert_array_equal(coulomb, model.friction)
        assert max(torque_errors(arm, model).values()) < TOLERANCE
    assert load_arm(path).joints[0].friction == Friction(viscous=0.5, coulomb=0.0)
    assert load_arm(varied).joints[6].friction == Friction(viscous=0.7, coulomb=2.75)
    assert "damping/friction from <dynamics> on joints 'iiwa_joint_1'" in load_arm(path).source


def test_urdf_dynamics_become_friction_and_the_source_says_so() -> None:
    """``<dynamics damping friction>`` is the joint's friction (viscous, Coulomb), 0 where an
    attribute is missing, omitted when both are 0."""
    text = _urdf(_joint("j1", "revolute", "base", "l1", '<dynamics damping="0.3" friction="1.5"/>')
                 + _joint("j2", "revolute", "l1", "l2")
                 + _joint("j3", "prismatic", "l2", "l3", '<dynamics damping="0" friction="0"/>')
                 + _joint("j4", "revolute", "l3", "l4", '<dynamics friction="2"/>'))
    arm = urdf_arm(text)
    assert [joint.friction for joint in arm.joints] == [
        Friction(viscous=0.3, coulomb=1.5), None, None, Friction(viscous=0.0, coulomb=2.0)]
    assert "damping/friction from <dynamics> on joints 'j1', 'j4'" in arm.source
    data = urdf_arm_data(text)
    assert data["joints"][0]["friction"] == {"viscous": 0.3, "coulomb": 1.5}
    assert "friction" not in data["joints"][2]


def test_a_tip_must_be_below_the_base() -> None:
    """The tip is found by its path from the root: a link above the base, or on a branch
    beside it, is refused naming both; the tip on the other branch picks that branch."""
    text = _urdf(_joint("j1", "revolute", "base", "l1") + _joint("j2", "revolute", "l1", "l2")
                 + _joint("j3", "revolute", "l1", "l3") + _joint("j4", "revolute", "l3", "l4"))
    for base, tip in (("l2", "l1"), ("l2", "l4"), ("l3", "l2")):
        with pytest.raises(ArmError, match=f"link '{tip}' is not below link '{base}'"):
            urdf_arm(text, base=base, tip=tip)
    assert urdf_arm(text, tip="l4").n == 3
    assert "'j4'" in urdf_arm(text, tip="l4").source
    assert urdf_arm(text, base="l3", tip="l4").n == 1


def test_cli_convert_prints_the_friction(tmp_path: Path, capsys) -> None:
    from app.cli import main

    path = tmp_path / "r.urdf"
    path.write_text(_urdf(_joint("j1", "revolute", "base", "l1",
                                 '<dynamics damping="0.3" friction="1.5"/>')))
    assert main(["convert", str(path)]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert printed["joints"][0]["friction"] == {"viscous": 0.3, "coulomb": 1.5}
    assert "<dynamics> on joints 'j1'" in printed["source"]


def test_convert_round_trips() -> None:
    """The arm file printed for a URDF (YAML) reads back as the same arm."""
    arm = load_arm(DATA / "iiwa14.urdf")
    again = arm_from_data(yaml.safe_load(yaml.safe_dump(arm_document(arm))))
    assert again == arm


def _urdf(joints: str, links: str = "") -> str:
    inertial = ('<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" '
                'ixz="0" iyz="0"/></inertial>')
    names = ["base", *dict.fromkeys(re.findall(r'child link="(\w+)"', joints))]
    body = "".join(f'<link name="{n}">{inertial if n != "base" else ""}</link>' for n in names)
    return f'<robot name="t">{body}{links}{joints}</robot>'


def _joint(name: str, kind: str, parent: str, child: str, extra: str = "") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0.1 0 0.2" rpy="0.3 0 0"/>'
            f'<axis xyz="0 1 0"/>{extra}</joint>')


def test_continuous_joints_get_pi_limits_and_a_base_link_places_the_arm() -> None:
    text = _urdf(_joint("j0", "fixed", "base", "l1") + _joint("j1", "continuous", "l1", "l2")
                 + _joint("j2", "prismatic", "l2", "l3",
                          '<limit lower="-0.1" upper="0.2" effort="1" velocity="1"/>'))
    arm = urdf_arm(text)
    assert arm.joint_types == "RP" and arm.joints[0].limits == (-np.pi, np.pi)
    assert arm.joints[1].limits == (-0.1, 0.2)
    assert arm.base is None  # the root is the base; l1 is fixed to it, so dropped
    based = urdf_arm(text, base="l1")
    assert based.base is not None and based.base.xyz == (0.1, 0.0, 0.2)
    # the same dynamics: l1 is fixed in the world either way
    q = np.array([[0.4, 0.05]])
    first = evaluate(derive(arm, "numeric"), q, q, q).F
    second = evaluate(derive(based, "numeric"), q, q, q).F
    np.testing.assert_allclose(first, second, atol=1e-12)


@pytest.mark.parametrize(("text", "tip", "message"), [
    (_urdf(_joint("free", "floating", "base", "l1")), None, "'free' is floating"),
    (_urdf(_joint("flat", "planar", "base", "l1")), None, "'flat' is planar"),
    (_urdf(_joint("j1", "revolute", "base", "l1") + _joint("j2", "revolute", "l1", "l2")
           + _joint("j3", "revolute", "l1", "l3")), None, "branch at link 'l1'"),
    (_urdf(_joint("j1", "revolute", "base", "l1") + _joint(
        "m", "revolute", "l1", "l2", '<mimic joint="j1"/>')), None, "'m' mimics 'j1'"),
    (_urdf(_joint("j1", "revolute", "base", "l1")), "nowhere", "no link 'nowhere'"),
    (_urdf(_joint("j1", "fixed", "base", "l1")), None, "no movable joint"),
    (_urdf(_joint("j1", "revolute", "base", "l1", '<dynamics damping="lots"/>')), None,
     "joint 'j1': <dynamics damping='lots'> is not a number"),
    (_urdf(_joint("j1", "revolute", "base", "l1", '<dynamics friction="-1"/>')), None,
     "joint 'j1': <dynamics friction> must be >= 0"),
    (_urdf(_joint("j1", "revolute", "base", "l1", '<dynamics damping="1e400"/>')), None,
     "joint 'j1': <dynamics damping> is not finite"),
    (_urdf(_joint("j1", "revolute", "base", "l1", '<dynamics damping="nan"/>')), None,
     "joint 'j1': <dynamics damping='nan'> is not a number"),
    ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY e "x">]><robot name="&e;"/>', None,
     "not plain XML"),
    ("<robot", None, "not plain XML"),
])
def test_bad_urdf_is_refused_naming_it(text: str, tip: str | None, message: str) -> None:
    with pytest.raises(ArmError) as caught:
        urdf_arm(text, tip=tip)
    assert message in str(caught.value)
    assert caught.value.loc[0] == "arm"


@pytest.mark.slow
def test_cli_takes_urdf_files(tmp_path: Path, capsys) -> None:
    from app.cli import main

    path = DATA / "ur5.urdf"
    assert main(["convert", str(path)]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert arm_from_data(printed) == load_arm(path)
    rng = np.random.default_rng(3)
    q, qd, qdd = random_samples(rng, 6, 2)
    samples = tmp_path / "s.json"
    samples.write_text(json.dumps({"q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist()}))
    assert main(["evaluate", str(path), "--samples", str(samples)]) == 0
    result = json.loads(capsys.readouterr().out)
    reference = model_terms(reference_model(path), q, qd, qdd)["tau"]
    np.testing.assert_allclose(result["F"], reference, atol=1e-9 * np.abs(reference).max())
    assert main(["zeros", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["zero"]
    assert main(["zeros", str(DATA / "panda.urdf")]) == 2
    assert "--tip" in capsys.readouterr().err
