"""Properties every derived model must have, on random arms (hypothesis draws the seeds).

* Eq. 5 and Eq. 6: the functions zeros.py classes ``eq5`` / ``eq6`` are exactly 0.
* D_ij (Eq. 2) is symmetric positive definite at any q.
* The fast routes equal the paper's literal sums exactly (same canonical form): D_ij by
  composite links equals Eq. 2 term by term, D_ijk by Christoffel symbols equals Eq. 3's traces.
* Ḋ − 2C is skew-symmetric, C_ij = Σ_k D_ijk q̇_k (finite differences along q̇).
* D_i (Eq. 4) is the gradient of the potential energy (finite differences).
* The planar 2R arm matches the textbook closed form.
* ``numeric_model(symbolic)`` agrees with ``derive(arm, "numeric")``.
* ``with_arm(symbolic, edited)`` evaluates the edited arm with the structure's one compiled
  routine, compiled once even under concurrent first use; a model pickles and comes back whole.

Twists are arbitrary angles on arms of up to 4 joints and multiples of 90° beyond (see
test_oracle.py for why).
"""

from __future__ import annotations

import pickle
import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_arms import random_arm, random_samples

from app.arm_files import load_arm
from app.dynamics import evaluate as evaluate_module
from app.dynamics.arm import Arm
from app.dynamics.evaluate import evaluate, evaluator
from app.dynamics.kinematics import Kinematics
from app.dynamics.lagrange import (
    coriolis_functions,
    coriolis_functions_literal,
    inertia_functions,
    inertia_functions_literal,
)
from app.dynamics.model import derive, numeric_model, with_arm
from app.dynamics.parameters import arm_parameters, parameter_values, structure_key
from app.dynamics.zeros import classify_zeros, zero_by_equation_5, zero_by_equation_6

SEEDS = st.integers(min_value=0, max_value=2**32 - 1)
FAST = settings(max_examples=12, deadline=None, derandomize=True)


def arm_from_seed(seed: int, max_joints: int = 6) -> tuple[Arm, np.random.Generator]:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, max_joints + 1))
    arm = random_arm(rng, n, prismatic_first=bool(rng.random() < 0.3), nice_angles=n > 4,
                     prismatic_probability=0.4)
    return arm, rng


# -- Eqs. 5 and 6 ---------------------------------------------------------------------------

@FAST
@given(seed=SEEDS)
def test_equations_5_and_6_hold(seed: int) -> None:
    arm, _ = arm_from_seed(seed)
    model = derive(arm, "numeric")
    n = arm.n
    counted = 0
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            for k in range(1, n + 1):
                if zero_by_equation_5(i, j, k) or zero_by_equation_6(arm, j, k):
                    assert model.coriolis(i, j, k) == 0, (arm.joint_types, i, j, k)
                    counted += 1
    assert counted >= n  # at least the D_iii


@settings(max_examples=6, deadline=None, derandomize=True)
@given(seed=SEEDS)
def test_zero_classes_match_the_expressions(seed: int) -> None:
    """Every function classed zero is exactly 0 and vice versa (symbolic mode, small arms)."""
    arm, _ = arm_from_seed(seed, max_joints=3)
    model = derive(arm, "symbolic")
    info = classify_zeros(model)
    for indices, expr in model.functions():
        name = "D" + "".join(map(str, indices))
        assert (expr == 0) == info[name].zero, name
        if len(indices) == 3 and zero_by_equation_5(*indices):
            assert info[name].kind == "eq5"


def test_equation_6_is_not_claimed_for_revolute_joints() -> None:
    """Control: with a revolute joint j ≤ k, D_ijk (i < min) is generally nonzero."""
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    assert model.coriolis(1, 2, 2) != 0 and model.coriolis(1, 2, 3) != 0


# -- D_ij symmetric positive definite --------------------------------------------------------

@FAST
@given(seed=SEEDS)
def test_inertia_matrix_is_symmetric_positive_definite(seed: int) -> None:
    arm, rng = arm_from_seed(seed)
    q, qd, qdd = random_samples(rng, arm.n, 8)
    D = evaluate(derive(arm, "numeric"), q, qd, qdd).D_ij
    np.testing.assert_array_equal(D, np.swapaxes(D, 1, 2))
    for matrix in D:
        assert np.linalg.eigvalsh(matrix).min() > 1e-9 * np.abs(matrix).max()


# -- Fast routes equal the literal sums of Eqs. 2 and 3 ---------------------------------------

def assert_routes_agree(arm: Arm) -> dict:
    kin = Kinematics(arm_parameters(arm, "symbolic"))
    D_ij = inertia_functions(kin)
    literal_ij = inertia_functions_literal(kin)
    assert D_ij.keys() == literal_ij.keys()
    for key in D_ij:
        assert D_ij[key] == literal_ij[key], ("D_ij", key)
    fast = coriolis_functions(kin, D_ij)
    literal = coriolis_functions_literal(kin)
    assert fast.keys() == literal.keys()
    for key in fast:
        assert fast[key] == literal[key], ("D_ijk", key)
    return fast


@settings(max_examples=8, deadline=None, derandomize=True)
@given(seed=SEEDS)
def test_christoffel_route_equals_eq3_traces(seed: int) -> None:
    """Symbolic mode, up to 3 joints with arbitrary twists: identical canonical forms."""
    arm, _ = arm_from_seed(seed, max_joints=3)
    assert_routes_agree(arm)


@pytest.mark.parametrize("name", ["stanford", "scara", "cylindrical", "planar_3r"])
def test_routes_agree_on_library_arms(name: str) -> None:
    assert any(value != 0 for value in assert_routes_agree(load_arm(name)).values())


# -- Ḋ − 2C skew-symmetric; D_i the gradient of potential energy -----------------------------

@FAST
@given(seed=SEEDS)
def test_D_dot_minus_2C_is_skew_symmetric(seed: int) -> None:
    arm, rng = arm_from_seed(seed)
    model = derive(arm, "numeric")
    q, qd, _ = random_samples(rng, arm.n, 3)
    h = 1e-5
    zeros = np.zeros_like(q)
    D_plus = evaluate(model, q + h * qd, zeros, zeros).D_ij
    D_minus = evaluate(model, q - h * qd, zeros, zeros).D_ij
    D_dot = (D_plus - D_minus) / (2 * h)
    C = np.einsum("nijk,nk->nij", evaluate(model, q, qd, zeros).D_ijk, qd)
    N = D_dot - 2 * C
    scale = max(1.0, np.abs(D_dot).max(), np.abs(C).max())
    assert np.abs(N + np.swapaxes(N, 1, 2)).max() < 1e-6 * scale
    # control: C alone is not skew (the property is not vacuous)
    if arm.n >= 2 and np.abs(C).max() > 1e-3:
        assert np.abs(C + np.swapaxes(C, 1, 2)).max() > 1e-6


def _rot_z(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rot_x(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _trans(x: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def potential_energy(arm: Arm, q: np.ndarray) -> float:
    """P = −Σ_p m_p ḡ·(T_0^p r̄_p), by plain DH forward kinematics (independent of the core)."""
    T = np.eye(4)
    energy = 0.0
    for joint, value in zip(arm.joints, q):
        theta = joint.theta + (value if joint.type == "R" else 0.0)
        d = joint.d + (value if joint.type == "P" else 0.0)
        T = T @ _rot_z(theta) @ _trans(0.0, d) @ _trans(joint.a, 0.0) @ _rot_x(joint.alpha)
        position = T @ np.array([*joint.com, 1.0])
        energy -= joint.mass * float(np.dot(arm.gravity, position[:3]))
    return energy


@FAST
@given(seed=SEEDS)
def test_gravity_terms_are_the_gradient_of_potential_energy(seed: int) -> None:
    arm, rng = arm_from_seed(seed)
    model = derive(arm, "numeric")
    q, qd, qdd = random_samples(rng, arm.n, 2)
    D_i = evaluate(model, q, qd, qdd).D_i
    h = 1e-6
    for sample, values in zip(q, D_i):
        gradient = [(potential_energy(arm, sample + h * e) - potential_energy(arm, sample - h * e))
                    / (2 * h) for e in np.eye(arm.n)]
        np.testing.assert_allclose(values, gradient, rtol=1e-6, atol=1e-6)


# -- Closed form: planar 2R ------------------------------------------------------------------

def planar_2r(l1: float, l2: float, m1: float, m2: float, I1: float, I2: float) -> Arm:
    """Links along x of their frames, centre of mass mid-link, gravity along −y (vertical plane)."""
    return Arm.model_validate({"name": "2R", "gravity": [0, -9.81, 0], "joints": [
        {"type": "R", "a": l1, "mass": m1, "com": [-l1 / 2, 0, 0],
         "inertia": {"xx": I1 / 100, "yy": I1, "zz": I1}},
        {"type": "R", "a": l2, "mass": m2, "com": [-l2 / 2, 0, 0],
         "inertia": {"xx": I2 / 100, "yy": I2, "zz": I2}}]})


def textbook_2r(l1, l2, m1, m2, I1, I2, q, qd, g=9.81):
    """Spong, Hutchinson & Vidyasagar (2006) §7.4.1, lc_i = l_i / 2: M, C q̇, gravity."""
    lc1, lc2 = l1 / 2, l2 / 2
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    M = np.array([
        [m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2,
         m2 * (lc2**2 + l1 * lc2 * c2) + I2],
        [m2 * (lc2**2 + l1 * lc2 * c2) + I2, m2 * lc2**2 + I2]])
    h = -m2 * l1 * lc2 * s2
    Cqd = np.array([h * (2 * qd[0] * qd[1] + qd[1] ** 2), -h * qd[0] ** 2])
    gravity = np.array([(m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12, m2 * lc2 * g * c12])
    return M, Cqd, gravity


def test_library_planar_2r_is_the_textbook_arm() -> None:
    """arms/planar_2r.yaml is the arm of the closed form: its derived dynamics equal
    textbook_2r with its own lengths, masses and I_zz (about the centre of mass, which the
    file puts mid-link), at random states; and its structure is the rebuilt arm's."""
    arm = load_arm("planar_2r")
    j1, j2 = arm.joints
    values = (j1.a, j2.a, j1.mass, j2.mass, j1.inertia.zz, j2.inertia.zz)
    assert structure_key(planar_2r(*values)) == structure_key(arm)
    rng = np.random.default_rng(222)
    q, qd = rng.uniform(-np.pi, np.pi, (8, 2)), rng.normal(size=(8, 2))
    result = evaluate(derive(arm, "numeric"), q, qd, np.zeros((8, 2)))
    for k in range(8):
        M, Cqd, gravity = textbook_2r(*values, q[k], qd[k], g=-arm.gravity[1])
        np.testing.assert_allclose(result.D_ij[k], M, rtol=1e-9, atol=1e-12)
        velocity = np.einsum("ijk,j,k->i", result.D_ijk[k], qd[k], qd[k])
        np.testing.assert_allclose(velocity, Cqd, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(result.D_i[k], gravity, rtol=1e-9, atol=1e-9)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(
    lengths=st.tuples(st.floats(0.1, 2.0), st.floats(0.1, 2.0)),
    masses=st.tuples(st.floats(0.1, 20.0), st.floats(0.1, 20.0)),
    inertias=st.tuples(st.floats(1e-3, 1.0), st.floats(1e-3, 1.0)),
    q=st.tuples(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi)),
    qd=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
)
def test_planar_2r_matches_the_textbook(lengths, masses, inertias, q, qd) -> None:
    (l1, l2), (m1, m2), (I1, I2) = lengths, masses, inertias
    arm = planar_2r(l1, l2, m1, m2, I1, I2)
    result = evaluate(derive(arm, "numeric"), [q], [qd], [[0.0, 0.0]])
    M, Cqd, gravity = textbook_2r(l1, l2, m1, m2, I1, I2, np.array(q), np.array(qd))
    np.testing.assert_allclose(result.D_ij[0], M, rtol=1e-9, atol=1e-12)
    velocity = np.einsum("ijk,j,k->i", result.D_ijk[0], qd, qd)
    np.testing.assert_allclose(velocity, Cqd, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(result.D_i[0], gravity, rtol=1e-9, atol=1e-9)


# -- numeric_model(symbolic) = derive(arm, "numeric") -----------------------------------------

def assert_models_agree(first, second, rng: np.random.Generator) -> None:
    q, qd, qdd = random_samples(rng, first.n, 5)
    a, b = evaluate(first, q, qd, qdd), evaluate(second, q, qd, qdd)
    for name in ("D_ij", "D_ijk", "D_i", "F"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.abs(x - y).max() <= 1e-10 * max(1.0, np.abs(y).max()), name


@settings(max_examples=8, deadline=None, derandomize=True)
@given(seed=SEEDS)
def test_numeric_model_from_symbolic_agrees_with_numeric_derivation(seed: int) -> None:
    arm, rng = arm_from_seed(seed, max_joints=3)
    numeric = derive(arm, "numeric")
    from_symbolic = numeric_model(derive(arm, "symbolic"))
    assert from_symbolic.mode == "numeric"
    # the same functions are zero
    for (indices, x), (_, y) in zip(numeric.functions(), from_symbolic.functions()):
        assert (x == 0) == (y == 0), indices
    assert_models_agree(from_symbolic, numeric, rng)


def test_numeric_model_of_an_edited_arm() -> None:
    """A numeric edit that keeps the structure reuses the symbolic model, with new values."""
    arm = load_arm("stanford")
    symbolic = derive(arm, "symbolic")
    joints = list(arm.joints)
    joints[1] = joints[1].model_copy(update={"mass": 7.5})
    joints[4] = joints[4].model_copy(update={"com": (0.0, 0.0, 0.08)})
    edited = arm.model_copy(update={"joints": tuple(joints)})
    assert structure_key(edited) == structure_key(arm)
    rng = np.random.default_rng(3)
    assert_models_agree(numeric_model(symbolic, edited), derive(edited, "numeric"), rng)
    # a structural change (a zero becomes nonzero) is refused
    joints[4] = joints[4].model_copy(update={"symmetry": (), "com": (0.01, 0.0, 0.08)})
    with pytest.raises(ValueError, match="structure"):
        numeric_model(symbolic, arm.model_copy(update={"joints": tuple(joints)}))


def test_with_arm_evaluates_an_edited_arm_with_the_structures_routine() -> None:
    """A symbolic model serves every arm of its structure: with_arm shares the expressions and
    their compiled routine, and evaluates with the edited arm's values and joint offsets."""
    arm = load_arm("stanford")
    symbolic = derive(arm, "symbolic")
    joints = list(arm.joints)
    joints[1] = joints[1].model_copy(update={"mass": 7.5})
    joints[0] = joints[0].model_copy(update={"theta": 0.3})  # an offset: not in the expressions
    edited = arm.model_copy(update={"joints": tuple(joints), "name": "edited"})
    rebased = with_arm(symbolic, edited)
    assert rebased.arm == edited and rebased.D_ijk is symbolic.D_ijk
    assert rebased.owner is symbolic and with_arm(rebased, arm).owner is symbolic
    assert evaluator(rebased).routine is evaluator(symbolic).routine
    rng = np.random.default_rng(4)
    assert_models_agree(rebased, derive(edited, "numeric"), rng)
    # the values may be passed instead (same offsets here)
    mass_only = arm.model_copy(update={"joints": (arm.joints[0], *joints[1:])})
    q, qd, qdd = random_samples(rng, arm.n, 5)
    np.testing.assert_allclose(
        evaluate(symbolic, q, qd, qdd, parameter_values(mass_only)).F,
        evaluate(derive(mass_only, "numeric"), q, qd, qdd).F, rtol=1e-10, atol=1e-10)
    # a structural change is refused; a numeric model re-bases only onto the same numbers
    joints[4] = joints[4].model_copy(update={"symmetry": (), "com": (0.01, 0.0, 0.08)})
    with pytest.raises(ValueError, match="structure"):
        with_arm(symbolic, arm.model_copy(update={"joints": tuple(joints)}))
    numeric = derive(arm, "numeric")
    assert with_arm(numeric, arm.model_copy(update={"name": "renamed"})).owner is numeric
    with pytest.raises(ValueError, match="values"):
        with_arm(numeric, edited)


def test_a_model_pickles_without_its_parameter_table() -> None:
    """Models cross process boundaries whole: the parameter table is rebuilt from the arm."""
    arm = load_arm("stanford")
    rebased = with_arm(derive(arm, "symbolic"), arm.model_copy(update={"name": "other"}))
    copy = pickle.loads(pickle.dumps(rebased))
    assert copy.arm == rebased.arm and copy.mode == "symbolic" and copy.owner is copy
    assert copy.params.values == rebased.params.values
    assert all(copy.D_ij[k] == v for k, v in rebased.D_ij.items())
    assert_models_agree(copy, rebased, np.random.default_rng(5))


def test_one_compilation_under_concurrent_first_use(monkeypatch) -> None:
    """Threads asking for the evaluators of one structure at once wait for one compilation."""
    compiled = []
    original = evaluate_module._compile

    def slow_compile(inputs, outputs):
        compiled.append(1)
        time.sleep(0.2)  # long enough for every thread to ask meanwhile
        return original(inputs, outputs)

    monkeypatch.setattr(evaluate_module, "_compile", slow_compile)
    arm = load_arm("stanford")
    symbolic = derive(arm, "symbolic")
    models = [with_arm(symbolic, arm.model_copy(update={"name": f"arm {i}"})) for i in range(6)]
    routines = [None] * len(models)

    def first_use(index: int) -> None:
        routines[index] = evaluator(models[index]).routine

    threads = [threading.Thread(target=first_use, args=(i,)) for i in range(len(models))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(compiled) == 1
    assert all(routine is routines[0] for routine in routines)


@pytest.mark.slow
def test_eq6_functions_are_exactly_zero_in_numeric_mode() -> None:
    """Regression: in numeric mode the Christoffel sum of an Eq. 6 function cancels only to
    round-off (e.g. D315 = -6.9e-18 S3 S5 C6 on a PPRPRR arm); it must come out exactly 0."""
    for seed in range(40):
        rng = np.random.default_rng(seed)
        arm = random_arm(rng, int(rng.integers(2, 7)), prismatic_first=True, nice_angles=True,
                         prismatic_probability=0.5)
        model = derive(arm, "numeric")
        for (i, j, k), expr in model.D_ijk.items():
            if zero_by_equation_6(arm, j, k) or zero_by_equation_5(i, j, k):
                assert expr == 0, (seed, arm.joint_types, (i, j, k), expr)
