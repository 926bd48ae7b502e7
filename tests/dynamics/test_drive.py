"""A joint's drive: ``rotor`` and ``friction`` fields, and their terms in F.

* The fields are validated with errors naming the field (docs/arm-files.md, "Validation").
* Actuator inertia J_a,i = G² J_m is checked against Pinocchio's ``model.armature``: the
  paper's D_ij stay the links' (Pinocchio's mass matrix of the bare links), D_ij + diag(J_a)
  is its mass matrix with the armature, F its rnea (which adds armature · q̈).
* Friction: Pinocchio's ``model.damping`` / ``model.friction`` are not applied by its rnea, so
  b_i q̇_i + f_i sign(q̇_i) is checked against the formula computed here, in the test, from
  the arm's fields (F − Pinocchio's rnea must equal it), with sign(0) = 0 at rest.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracle import model_terms, pinocchio_model
from random_arms import FORMS, random_arm, random_samples

from app.arm_files import load_arm
from app.dynamics.actuators import coefficients
from app.dynamics.arm import ArmError, arm_from_data
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive, numeric_model, with_arm
from app.dynamics.parameters import structure_key

TOLERANCE = 1e-9


def _planar() -> dict:
    arm = load_arm("planar_2r").model_dump(mode="json")
    arm["joints"][0]["rotor"] = {"inertia": 2.0e-4, "gear_ratio": 100}
    arm["joints"][1]["friction"] = {"viscous": 0.5, "coulomb": 1.2}
    return arm


@pytest.mark.parametrize(("edit", "loc", "words"), [
    (lambda j: j.update(friction={"viscous": -1}), ("friction", "viscous"),
     "viscous friction must be >= 0"),
    (lambda j: j.update(friction={"coulomb": -0.1}), ("friction", "coulomb"),
     "Coulomb friction must be >= 0"),
    (lambda j: j.update(friction={"coulomb": "high"}), ("friction", "coulomb"),
     "expected a number"),
    (lambda j: j.update(friction={"viscous": float("inf")}), ("friction", "viscous"),
     "finite"),
    (lambda j: j.update(friction={"static": 1}), ("friction", "static"), "not permitted"),
    (lambda j: j.update(friction=[1, 2]), ("friction",), "valid dictionary"),
    (lambda j: j.update(rotor={"inertia": -1e-4}), ("rotor", "inertia"), ">= 0"),
    (lambda j: j.update(rotor={"inertia": 1e-4, "gear_ratio": 0}), ("rotor", "gear_ratio"),
     "must not be 0"),
])
def test_bad_drive_fields_name_the_field(edit, loc, words) -> None:
    arm = _planar()
    edit(arm["joints"][1])
    with pytest.raises(ArmError) as caught:
        arm_from_data(arm)
    assert caught.value.loc == ("arm", "joints", 1, *loc)
    assert words in caught.value.message
    assert str(caught.value).startswith("joints[2]." + ".".join(loc) + ":")  # joints from 1


def test_drive_fields_default_and_change_the_structure() -> None:
    arm = arm_from_data(_planar())
    assert arm.joints[1].friction.viscous == 0.5 and arm.joints[1].friction.coulomb == 1.2
    assert arm.joints[0].rotor.reflected == pytest.approx(100 ** 2 * 2.0e-4)
    data = _planar()
    data["joints"][1]["friction"] = {"coulomb": 1.0}
    only_coulomb = arm_from_data(data)
    assert only_coulomb.joints[1].friction.viscous == 0.0
    # a friction that becomes zero or nonzero changes the symbolic structure (its symbol)
    assert structure_key(only_coulomb) != structure_key(arm)
    bigger = arm.model_copy(update={"joints": (arm.joints[0], arm.joints[1].model_copy(
        update={"friction": arm.joints[1].friction.model_copy(update={"viscous": 2.0})}))})
    assert structure_key(bigger) == structure_key(arm)


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
def test_drive_matches_pinocchio_armature_and_the_friction_formula(form: str, mode: str) -> None:
    rng = np.random.default_rng([20_260_013, FORMS.index(form)])
    arm = random_arm(rng, 4, form=form, rotors=True, friction=True,
                     nice_angles=form == "transform")
    assert arm.joints[0].rotor and arm.joints[1].friction
    q, qd, qdd = random_samples(rng, arm.n, 6)
    qd[0] = 0.0  # at rest: sign(0) = 0, no Coulomb force
    qd[1, 1] = 0.0
    model = derive(arm, mode)
    ours = evaluate(model, q, qd, qdd)
    reference = model_terms(pinocchio_model(arm), q, qd, qdd)  # rnea: armature, no friction
    bare = arm.model_copy(update={"joints": tuple(
        j.model_copy(update={"rotor": None, "friction": None}) for j in arm.joints)})
    links = model_terms(pinocchio_model(bare), q, qd, qdd)
    scale = max(1.0, float(np.abs(reference["tau"]).max()))

    # actuator inertia: outside D_ij, on M's diagonal with the armature
    np.testing.assert_allclose(ours.D_ij, links["M"], atol=TOLERANCE * scale)
    armature = np.array([j.rotor.reflected if j.rotor else 0.0 for j in arm.joints])
    np.testing.assert_allclose(coefficients(model.params)[0], armature, rtol=1e-12)
    np.testing.assert_allclose(ours.D_ij + np.diag(armature), reference["M"],
                               atol=TOLERANCE * scale)
    assert np.abs(reference["M"] - links["M"]).max() > 0.01  # the armature is there

    # friction: F − rnea (armature included) is b q̇ + f sign(q̇), written out here
    viscous = np.array([j.friction.viscous if j.friction else 0.0 for j in arm.joints])
    coulomb = np.array([j.friction.coulomb if j.friction else 0.0 for j in arm.joints])
    direction = np.where(qd > 0, 1.0, np.where(qd < 0, -1.0, 0.0))
    friction = viscous * qd + coulomb * direction
    assert np.abs(friction).max() > 0.1
    np.testing.assert_allclose(ours.F - reference["tau"], friction, atol=TOLERANCE * scale)
    # at rest (row 0) the friction is exactly zero: sign(0) = 0
    np.testing.assert_allclose(ours.F[0], reference["tau"][0], atol=TOLERANCE * scale)


def test_a_numeric_edit_of_the_drive_reuses_the_symbolic_model() -> None:
    """with_arm / numeric_model take the drive's values from the new arm."""
    arm = arm_from_data(_planar())
    symbolic = derive(arm, "symbolic")
    joints = list(arm.joints)
    joints[0] = joints[0].model_copy(update={"rotor": joints[0].rotor.model_copy(
        update={"gear_ratio": 50.0})})
    joints[1] = joints[1].model_copy(update={"friction": joints[1].friction.model_copy(
        update={"coulomb": 3.0})})
    edited = arm.model_copy(update={"joints": tuple(joints)})
    q, qd, qdd = random_samples(np.random.default_rng(3), 2, 5)
    expected = evaluate(derive(edited, "numeric"), q, qd, qdd).F
    for model in (with_arm(symbolic, edited), numeric_model(symbolic, edited)):
        np.testing.assert_allclose(evaluate(model, q, qd, qdd).F, expected, atol=1e-12)
    assert np.abs(expected - evaluate(symbolic, q, qd, qdd).F).max() > 0.1


def test_puma_carries_the_published_drives() -> None:
    """arms/puma560.yaml: AKB 1986's rotor inertias with RTB's gear ratios (J_a,2 ≈ 4.75 kg m²,
    more than the links' D22), RTB's friction referred to the joints."""
    arm = load_arm("puma560")
    rotor = arm.joints[1].rotor
    assert (rotor.inertia, rotor.gear_ratio) == (409e-6, 107.815)
    assert rotor.reflected == pytest.approx(4.754, abs=1e-3)
    model = derive(arm)
    zeros = np.zeros((1, 6))
    D22 = evaluate(model, zeros, zeros, zeros).D_ij[0, 1, 1]
    assert rotor.reflected > D22
    assert arm.joints[1].friction.viscous == pytest.approx(107.815 ** 2 * 0.817e-3, rel=1e-3)
    assert arm.joints[1].friction.coulomb == pytest.approx(107.815 * (0.126 + 0.071) / 2,
                                                           rel=1e-3)


def test_the_summary_lists_the_drive_apart_from_the_paper_functions() -> None:
    """describe_model: the D functions are the paper's; the drive's nonzero coefficients are
    listed under ``actuators`` with their kinds (symbols in symbolic mode)."""
    from app.dynamics.summary import describe_model

    arm = arm_from_data(_planar())
    numeric = describe_model(derive(arm, "numeric"), ops=False)
    assert set(numeric["actuators"]) == {"Ja1", "Bv2", "Fc2"}
    assert numeric["actuators"]["Ja1"]["kind"] == "actuator_inertia"
    assert float(numeric["actuators"]["Fc2"]["expression"]) == pytest.approx(1.2)
    symbolic = describe_model(derive(arm, "symbolic"), ops=False)
    assert symbolic["actuators"]["Bv2"] == {"expression": "Bv2", "kind": "viscous_friction"}
    assert symbolic["parameters"]["Ja1"]["value"] == pytest.approx(2.0)
    assert "Ja1" not in symbolic["functions"]["D11"]["expression"]


def test_locking_keeps_the_drives_of_the_moving_joints() -> None:
    """A locked joint's drive goes with it (it no longer moves); the moving joints keep
    theirs, and the locked arm's F is the full arm's at the locked value."""
    from app.analysis.lock import lock_joints

    rng = np.random.default_rng(17)
    arm = random_arm(rng, 3, rotors=True, friction=True, nice_angles=True)
    joints = list(arm.joints)  # friction on joint 2 (to lock) and on joint 3 (moving) too
    joints[2] = joints[2].model_copy(update={"friction": joints[1].friction.model_copy(
        update={"coulomb": 2.5})})
    arm = arm.model_copy(update={"joints": tuple(joints)})
    assert arm.joints[0].rotor and arm.joints[1].friction and arm.joints[2].friction
    small = lock_joints(arm, {2: 0.3})
    assert [j.friction for j in small.joints] == [arm.joints[0].friction, arm.joints[2].friction]
    assert [j.rotor for j in small.joints] == [arm.joints[0].rotor, arm.joints[2].rotor]
    q, qd, qdd = random_samples(rng, 3, 5)
    q[:, 1], qd[:, 1], qdd[:, 1] = 0.3, 0.0, 0.0
    full = evaluate(derive(arm), q, qd, qdd).F[:, [0, 2]]
    locked = evaluate(derive(small), q[:, [0, 2]], qd[:, [0, 2]], qdd[:, [0, 2]]).F
    np.testing.assert_allclose(locked, full, atol=1e-9 * max(1.0, np.abs(full).max()))
