"""The derived model against Pinocchio, an independent rigid-body library .

For each arm, at a few random states (q, q̇, q̈):

* D_ij (Eq. 2) equals Pinocchio's mass matrix (crba),
* Σ_jk D_ijk q̇_j q̇_k (Eq. 3) equals C(q, q̇) q̇ (computeCoriolisMatrix),
* D_i (Eq. 4) equals the generalised gravity (computeGeneralizedGravity),
* F_i (Eq. 1) equals the inverse dynamics (rnea),

to 1e-9 relative, with relative meaning max |ours − reference| / max(1, max |reference|) over
the samples and entries of one quantity (the scale is N m, kg m², ..., and 1 guards entries
that are near zero).

The 200 random arms (seeded, deterministic: case c uses ``default_rng(SEED + c)``) have 1–8
joints, random R/P mixes (every fourth arm has a prismatic first joint), random theta and d
offsets, full inertia tensors and gravity in a random direction. Twists alpha are arbitrary
angles for every joint count, except on every third arm of 6 or more joints, whose twists are
multiples of 90° (as on real arms). Arms with a generic angle are derived in the factored
representation (``representation.py``: a shared expression graph, milliseconds to derive and
compile even for 8 joints), arms with right angles only in the expanded one, whose 7- and
8-joint evaluators take seconds to compile (common-subexpression elimination over up to ~10^5
terms); both are checked here. ``time pytest tests/dynamics/test_oracle.py`` times the whole
file.

Symbolic mode is checked on a subset (every parameter a symbol, evaluated with the parameter
values as inputs), and a negative control shows the comparison fails for a wrong model.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from oracle import oracle_terms
from random_arms import FORMS, random_arm, random_samples

from app.arm_files import library_arms, load_arm
from app.dynamics.actuators import coefficients
from app.dynamics.arm import Arm
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.dynamics.parameters import exact_trig
from app.dynamics.representation import choose_representation

TOLERANCE = 1e-9
SEED = 20_260_000
SAMPLES = 4

# Joint counts of the 200 random arms: many small ones, fewer large ones (compile time).
# Largest first, so that pytest-xdist starts the slow cases while the quick ones fill in.
COUNTS = {8: 16, 7: 20, 6: 30, 5: 30, 4: 30, 3: 30, 2: 24, 1: 20}
CASES = [n for n, count in COUNTS.items() for _ in range(count)]
assert len(CASES) >= 200


def relative_errors(arm: Arm, model, q, qd, qdd, *, move_inertia: bool = True
                    ) -> dict[str, float]:
    """Relative error of each quantity against Pinocchio (see the module docstring)."""
    ours = evaluate(model, q, qd, qdd)
    reference = oracle_terms(arm, q, qd, qdd, move_inertia=move_inertia)
    velocity_terms = np.einsum("nijk,nj,nk->ni", ours.D_ijk, qd, qd)
    # the paper's D_ij are the links' only; the rotors' J_a,i = G² J_m (a term of their own)
    # join them on the diagonal in Pinocchio's mass matrix (model.armature)
    armature = np.diag(coefficients(model.params)[0])
    pairs = {"M": ours.D_ij + armature, "Cqd": velocity_terms, "g": ours.D_i, "tau": ours.F}
    return {key: float(np.abs(value - reference[key]).max()
                       / max(1.0, float(np.abs(reference[key]).max())))
            for key, value in pairs.items()}


def case_arm(case: int) -> tuple[Arm, np.random.Generator]:
    """The random arm of one case, and the generator its samples continue from."""
    n = CASES[case]
    rng = np.random.default_rng(SEED + case)
    arm = random_arm(rng, n, prismatic_first=case % 4 == 0, nice_angles=n >= 6 and case % 3 == 0)
    return arm, rng


def test_cases_cover_the_issue() -> None:
    """1–8 joints, prismatic first joints, both twist kinds, R/P mixes: the draw is as claimed."""
    arms = [case_arm(case)[0] for case in range(len(CASES))]
    assert {arm.n for arm in arms} == set(range(1, 9))
    assert sum(arm.joints[0].type == "P" for arm in arms) >= 50
    mixed = [arm for arm in arms if "R" in arm.joint_types and "P" in arm.joint_types]
    assert len(mixed) >= 80
    for n in range(1, 9):  # arbitrary angles at every joint count
        twists = [joint.alpha for arm in arms if arm.n == n for joint in arm.joints]
        assert sum(abs(np.sin(2 * t)) > 0.1 for t in twists) >= n
    factored = {arm.n for arm in arms if choose_representation(arm)[0] == "factored"}
    assert factored == set(range(1, 9))
    assert any(arm.n == 8 and all(exact_trig(j.alpha) for j in arm.joints) for arm in arms)
    for arm in arms:
        assert np.isclose(np.linalg.norm(arm.gravity), 9.81)
        assert all(joint.inertia.xy != 0 for joint in arm.joints)


@pytest.mark.parametrize("case", range(len(CASES)))
def test_random_arm_matches_pinocchio(case: int) -> None:
    arm, rng = case_arm(case)
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    errors = relative_errors(arm, derive(arm, "numeric"), q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, (arm.joint_types, errors)


SYMBOLIC_CASES = 24


@pytest.mark.parametrize("case", range(SYMBOLIC_CASES))
def test_symbolic_mode_matches_pinocchio(case: int) -> None:
    """Every nonzero parameter a symbol; evaluated with the arm's values as inputs.

    1–8 joints with arbitrary twists (symbolic twist pairs ca_i, sa_i: the factored graph),
    every fourth arm with multiples of 90° (the expanded form) up to 5 joints.
    """
    nice = case % 4 == 3
    n = 1 + case % 5 if nice else 1 + case % 8
    rng = np.random.default_rng(SEED + 10_000 + case)
    arm = random_arm(rng, n, prismatic_first=case % 3 == 0, nice_angles=nice)
    q, qd, qdd = random_samples(rng, n, SAMPLES)
    model = derive(arm, "symbolic")
    assert model.params.values, "symbolic mode should have parameter symbols"
    errors = relative_errors(arm, model, q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, (arm.joint_types, errors)
    # The same compiled function with the values given explicitly
    explicit = evaluate(model, q, qd, qdd, values=dict(model.params.values))
    np.testing.assert_array_equal(explicit.F, evaluate(model, q, qd, qdd).F)


LIBRARY = library_arms()


@pytest.mark.parametrize("name", LIBRARY)
@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
@pytest.mark.slow
def test_library_arm_matches_pinocchio(name: str, mode: str) -> None:
    """Every shipped arm, at its named poses and random states, in both modes."""
    arm = load_arm(name)
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    if arm.poses:
        q = np.vstack([q, np.array(list(arm.poses.values()))])
        qd = np.vstack([qd, rng.normal(size=(len(arm.poses), arm.n))])
        qdd = np.vstack([qdd, rng.normal(size=(len(arm.poses), arm.n))])
    errors = relative_errors(arm, derive(arm, mode), q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, errors


def test_oracle_catches_a_wrong_reference_model() -> None:
    """Negative control: the classic mistake in the reference (link inertia left in frame i
    rather than moved into joint i's frame) gives torque errors of tens of N m on the PUMA."""
    arm = load_arm("puma560")
    rng = np.random.default_rng(7)
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    model = derive(arm, "numeric")
    wrong = relative_errors(arm, model, q, qd, qdd, move_inertia=False)
    right = relative_errors(arm, model, q, qd, qdd)
    assert max(right.values()) < TOLERANCE
    assert wrong["tau"] > 1.0  # relative to max(1, |tau|): at least as large as the torques
    ours = evaluate(model, q, qd, qdd).F
    bad = oracle_terms(arm, q, qd, qdd, move_inertia=False)["tau"]
    assert np.abs(ours - bad).max() > 10.0  # N m


@pytest.mark.parametrize("field", ["mass", "com", "inertia", "d"])
def test_oracle_catches_a_perturbed_parameter(field: str) -> None:
    """Negative control: a model derived from an arm with one parameter changed by 1 % (or
    1 cm) disagrees with the oracle of the unchanged arm far beyond the tolerance."""
    arm, rng = case_arm(CASES.index(3))  # a 3-joint arm
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    joint = arm.joints[-1]
    change = {
        "mass": {"mass": joint.mass * 1.01},
        "com": {"com": (joint.com[0] + 0.01, joint.com[1], joint.com[2])},
        "inertia": {"inertia": joint.inertia.model_copy(update={"zz": joint.inertia.zz * 1.01})},
        "d": {"d": joint.d + 0.01},
    }[field]
    if field == "d" and joint.type == "P":
        joint = arm.joints[0]
        change = {"a": joint.a + 0.01}
        index = 0
    else:
        index = arm.n - 1
    joints = list(arm.joints)
    joints[index] = joints[index].model_copy(update=change)
    perturbed = arm.model_copy(update={"joints": tuple(joints)})
    model = derive(perturbed, "numeric")
    ours = evaluate(model, q, qd, qdd)
    reference = oracle_terms(arm, q, qd, qdd)
    error = np.abs(ours.F - reference["tau"]).max() / max(1.0, np.abs(reference["tau"]).max())
    assert error > 1e3 * TOLERANCE, error


# ------------------------------------------------------------------------ every joint form
# Held-out random arms of each form, seeded apart from the cases above: modified DH (Craig)
# and origin + axis (URDF-style) joints, and standard DH again with a base and a tool. Twists
# (or origins' rpy and axes) are arbitrary at every joint count, 6–8 included, except on
# every third case, which has right angles
# and principal axes. Every other arm has a random base placement (gravity in world axes) and
# a random tool on its last link.

FORM_COUNTS = {8: 3, 7: 3, 6: 4, 5: 5, 4: 6, 3: 6, 2: 6, 1: 6}
FORM_CASES = [(form, n, c) for form in ("modified", "transform", "standard")
              for n, count in FORM_COUNTS.items() for c in range(count)]


def form_case_arm(form: str, n: int, c: int) -> tuple[Arm, np.random.Generator]:
    """The random arm of one form case (seeded by form, joint count and case)."""
    rng = np.random.default_rng([SEED, 13, FORMS.index(form), n, c])
    extras = c % 2 == 0 or form == "standard"
    arm = random_arm(rng, n, prismatic_first=c % 4 == 1, nice_angles=c % 3 == 2, form=form,
                     base=extras, tool=extras)
    return arm, rng


def test_form_cases_cover_the_issue() -> None:
    """Each form with 1–8 joints, bases and tools, arbitrary angles and axes among them."""
    arms = [(form, form_case_arm(form, n, c)[0]) for form, n, c in FORM_CASES]
    for form in FORMS:
        mine = [arm for f, arm in arms if f == form]
        assert {arm.n for arm in mine} == set(range(1, 9))
        assert sum(arm.base is not None for arm in mine) >= 10
        assert sum(arm.tool is not None for arm in mine) >= 10
        assert any("P" in arm.joint_types for arm in mine)
    transform = [joint for f, arm in arms if f == "transform" for joint in arm.joints]
    assert all(joint.form == "transform" for joint in transform)
    assert any(max(abs(x) for x in joint.axis) < 0.99 for joint in transform)  # oblique axes
    assert all(arm.convention == "modified" for f, arm in arms if f == "modified")
    for form in FORMS:  # arbitrary angles at 6–8 joints too
        assert {arm.n for f, arm in arms if f == form and arm.n >= 6
                and choose_representation(arm)[0] == "factored"} == {6, 7, 8}


@pytest.mark.parametrize(("form", "n", "c"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 7 else []) for case in FORM_CASES])
def test_every_form_matches_pinocchio(form: str, n: int, c: int) -> None:
    arm, rng = form_case_arm(form, n, c)
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    errors = relative_errors(arm, derive(arm, "numeric"), q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, (form, arm.joint_types, errors)


@pytest.mark.parametrize("form", ["modified", "transform"])
@pytest.mark.parametrize("n", [1, 2, 3, 6, 8])
def test_every_form_symbolic_matches_pinocchio(form: str, n: int) -> None:
    """Symbolic mode: modified DH and the URDF form with arbitrary angles (every generic rpy
    angle another symbol pair: the factored graph), and with right angles for n = 2."""
    rng = np.random.default_rng([SEED, 14, FORMS.index(form), n])
    arm = random_arm(rng, n, nice_angles=n == 2, form=form, base=True, tool=True)
    q, qd, qdd = random_samples(rng, n, SAMPLES)
    model = derive(arm, "symbolic")
    assert model.params.values
    errors = relative_errors(arm, model, q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, (form, arm.joint_types, errors)


def _torque_error(model, arm: Arm, q, qd, qdd) -> float:
    ours = evaluate(model, q, qd, qdd).F
    reference = oracle_terms(arm, q, qd, qdd)["tau"]
    return float(np.abs(ours - reference).max() / max(1.0, np.abs(reference).max()))


@pytest.mark.parametrize("change", ["convention", "tool", "base", "axis"])
def test_oracle_catches_a_wrong_form(change: str) -> None:
    """Negative controls: the model of the arm read in the other convention, without its
    tool, without its base's rotation (gravity not re-expressed) or with one axis flipped
    disagrees with the oracle of the arm far beyond the tolerance."""
    form = "transform" if change == "axis" else "modified"
    arm, rng = form_case_arm(form, 3, 0)
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    match change:
        case "convention":
            wrong = arm.model_copy(update={"convention": "standard"})
        case "tool":
            wrong = arm.model_copy(update={"tool": None})
        case "base":
            wrong = arm.model_copy(update={"base": None})
        case _:
            joints = list(arm.joints)
            joints[1] = joints[1].model_copy(update={"axis": tuple(-x for x in joints[1].axis)})
            wrong = arm.model_copy(update={"joints": tuple(joints)})
    assert _torque_error(derive(arm, "numeric"), arm, q, qd, qdd) < TOLERANCE
    assert _torque_error(derive(wrong, "numeric"), arm, q, qd, qdd) > 1e3 * TOLERANCE


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
def test_rotor_inertia_matches_pinocchio_armature(form: str, mode: str) -> None:
    """Rotors: the actuator inertia J_a,i = G² J_m is a function of its
    own, outside the paper's D_ii: D_ij equals Pinocchio's mass matrix of the bare links,
    D_ij + diag(J_a) the one with ``model.armature`` = J_a, and F (with J_a,i q̈_i) its
    inverse dynamics (Pinocchio's rnea adds armature · q̈); the oracle without the armature
    disagrees on F (negative control)."""
    rng = np.random.default_rng([SEED, 15, FORMS.index(form)])
    arm = random_arm(rng, 3, form=form, rotors=True, nice_angles=form == "transform")
    assert arm.joints[0].rotor is not None and arm.joints[0].rotor.reflected > 0.01
    q, qd, qdd = random_samples(rng, arm.n, SAMPLES)
    model = derive(arm, mode)
    errors = relative_errors(arm, model, q, qd, qdd)
    assert max(errors.values()) < TOLERANCE, errors
    bare = arm.model_copy(update={"joints": tuple(j.model_copy(update={"rotor": None})
                                                  for j in arm.joints)})
    ours = evaluate(model, q, qd, qdd)
    without = oracle_terms(bare, q, qd, qdd)
    np.testing.assert_allclose(ours.D_ij, without["M"], atol=1e-9)  # the paper's D_ij
    assert np.abs(ours.F - without["tau"]).max() > 0.01  # J_a,i q̈_i, N·m
