"""The regressor F = Y π and the base parameters, against Pinocchio and the paper's Eq. 1.

Y π is compared with Pinocchio's inverse dynamics (``tests/oracle.py``, plus the friction of
the arm file) on the oracle's random arms of every form (standard DH, modified DH, origin +
axis), 1–8 joints, with bases, tools, rotors and friction; the rank of Y stacked over random
states with the rank of Pinocchio's ``computeJointTorqueRegressor`` (which has the ten
parameters per body in its joint frame, a per-link change of basis of ours) plus the drive's
columns q̈_i, q̇_i, sign(q̇_i): PUMA 560 36 (links), 40 (with rotors), 52 (with rotors and
friction), Stanford arm 33. The base parameters are checked to reproduce F (Y_B β = Y π on
states the test did not use) and their expressions to be Khalil's regroupings where those
are known in closed form.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import symengine as se
from oracle import oracle_terms, pinocchio_model
from random_arms import (
    FORMS,
    ORACLE_CASES,
    check_cases_cover_every_form,
    oracle_case_arm,
    random_arm,
    random_samples,
    relative_error,
)

from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.base_parameters import (
    base_parameters,
    expression_text,
    random_states,
    snap,
    stacked_regressor,
)
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.dynamics.regressor import (
    parameter_values,
    regressor,
    regressor_expressions,
    standard_parameters,
)

TOLERANCE = 1e-9
SEED = 20_261_224
CASES = ORACLE_CASES


def case_arm(form: str, n: int, variant: int) -> tuple[Arm, np.random.Generator]:
    """The random arm of one case and the generator its samples use (tests/random_arms.py)."""
    return oracle_case_arm(SEED, form, n, variant)


_error = relative_error


def pinocchio_rank(arm: Arm, states: int = 400, seed: int = 5) -> int:
    """The rank of Pinocchio's joint-torque regressor with the arm's drive columns."""
    model = pinocchio_model(arm)
    data = model.createData()
    rng = np.random.default_rng(seed)
    drive = [(j.rotor is not None, j.friction is not None) for j in arm.joints]
    rows = []
    for _ in range(states):
        q, v, a = (rng.uniform(-np.pi, np.pi, arm.n), rng.normal(size=arm.n),
                   rng.normal(size=arm.n))
        block = [pin.computeJointTorqueRegressor(model, data, q, v, a).reshape(arm.n, -1)]
        for i, (rotor, friction) in enumerate(drive):
            unit = np.eye(arm.n)[:, i]
            block += [(unit * a[i])[:, None]] if rotor else []
            block += [(unit * v[i])[:, None], (unit * np.sign(v[i]))[:, None]] if friction else []
        rows.append(np.hstack(block))
    W = np.vstack(rows)
    norms = np.linalg.norm(W, axis=0)
    W = W[:, norms > 1e-10 * norms.max()] / norms[norms > 1e-10 * norms.max()]
    singular = np.linalg.svd(W, compute_uv=False)
    return int((singular > 1e-8 * singular[0]).sum())


def without(arm: Arm, *fields: str) -> Arm:
    """``arm`` with the joints' ``fields`` (rotor, friction) removed."""
    return arm.model_copy(update={"joints": tuple(
        j.model_copy(update={f: None for f in fields}) for j in arm.joints)})


# ----------------------------------------------------------------- Y π = F


def test_cases_cover_every_form() -> None:
    check_cases_cover_every_form([case_arm(*case)[0] for case in CASES], CASES)


@pytest.mark.parametrize(("form", "n", "variant"), CASES)
def test_regressor_times_parameters_is_pinocchios_inverse_dynamics(form: str, n: int,
                                                                   variant: int) -> None:
    arm, rng = case_arm(form, n, variant)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    Y = regressor(arm, q, qd, qdd)
    assert Y.shape == (20, arm.n, len(standard_parameters(arm)))
    assert _error(Y @ parameter_values(arm), oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


def test_the_comparison_catches_a_wrong_parameter() -> None:
    """Negative control: one standard parameter off by 1 % shows."""
    arm, rng = case_arm("standard", 5, 1)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    pi = parameter_values(arm)
    names = [p.name for p in standard_parameters(arm)]
    pi[names.index("mz3")] *= 1.01
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    assert _error(regressor(arm, q, qd, qdd) @ pi, tau) > 1e3 * TOLERANCE


@pytest.mark.parametrize("name", ["puma560", "stanford"])
def test_regressor_is_the_papers_equation_1(name: str) -> None:
    """Y π is the paper's F (Eq. 1 with the drive's terms) of the derived model."""
    arm = load_arm(name)
    q, qd, qdd = random_samples(np.random.default_rng(3), arm.n, 20)
    F = evaluate(derive(arm, "numeric"), q, qd, qdd).F
    assert _error(regressor(arm, q, qd, qdd) @ parameter_values(arm), F) < TOLERANCE


@pytest.mark.parametrize(("form", "n", "variant"),
                         [("standard", 3, 0), ("modified", 3, 1), ("transform", 2, 0),
                          ("transform", 3, 1),
                          pytest.param("standard", 4, 1, marks=pytest.mark.slow)])
def test_symbolic_regressor_is_the_numeric_one(form: str, n: int, variant: int) -> None:
    """The symbolic Y (geometry as the parameter table's symbols) at the arm's values and
    random states is the numeric Y; so is the one with the arm's numbers in place."""
    arm, rng = case_arm(form, n, variant)
    q, qd, qdd = random_samples(rng, arm.n, 3)
    numeric = regressor(arm, q, qd, qdd)
    from app.dynamics.parameters import arm_parameters, joint_variable

    values = {s: v for s, v in arm_parameters(arm, "symbolic").values.items()}
    for mode in ("symbolic", "numeric"):
        assignments, rows = regressor_expressions(arm, mode)
        for state in range(3):
            scope = dict(values)
            for k, joint in enumerate(arm.joints):
                var = joint_variable(k + 1, joint)
                offset = var.offset if joint.form == "dh" else 0.0
                angle = q[state, k] + offset
                if joint.type == "R":
                    scope[var.sin], scope[var.cos] = np.sin(angle), np.cos(angle)
                else:
                    scope[var.length] = angle
                scope[se.Symbol(f"qd{k + 1}")] = qd[state, k]
                scope[se.Symbol(f"qdd{k + 1}")] = qdd[state, k]
                scope[se.Symbol(f"sgn{k + 1}")] = np.sign(qd[state, k])
            for symbol, value in assignments:
                scope[symbol] = float(value.subs(scope))
            ours = np.array([[float(x.subs(scope)) for x in row] for row in rows])
            assert np.abs(ours - numeric[state]).max() < 1e-9 * max(1, np.abs(numeric).max())


# --------------------------------------------------------------------- ranks


@pytest.mark.slow
@pytest.mark.parametrize(("name", "drop", "count"), [
    ("puma560", ("rotor", "friction"), 36), ("puma560", ("friction",), 40),
    ("puma560", (), 52), ("stanford", (), 33)])
def test_base_parameter_counts_of_the_library_arms(name: str, drop: tuple[str, ...],
                                                   count: int) -> None:
    """The counts of the issue, and Pinocchio's rank of the same arm."""
    arm = without(load_arm(name), *drop)
    if name == "puma560":
        assert all(j.rotor and j.friction for j in load_arm(name).joints)
    if name == "stanford":
        assert not any(j.rotor or j.friction for j in arm.joints)
    result = base_parameters(arm)
    assert result.count == result.rank_pivoted == count
    assert pinocchio_rank(arm) == count
    assert result.gap[0] > 1e-4 > 1e-12 > result.gap[1]


def test_drives_none_is_the_links_only() -> None:
    """PUMA 560: 36 with the drive's columns left out by ``drives`` (40 and 52 with them:
    the slow test above, beside Pinocchio's)."""
    arm = load_arm("puma560")
    assert base_parameters(arm, "none").count == 36
    assert len(standard_parameters(arm, "all")) == len(standard_parameters(arm)) == 78
    assert len(standard_parameters(arm, "none")) == 60


@pytest.mark.slow
@pytest.mark.parametrize(("form", "n", "variant"), [c for k, c in enumerate(CASES) if k % 3 == 0])
def test_rank_is_pinocchios_on_random_arms(form: str, n: int, variant: int) -> None:
    arm, _ = case_arm(form, n, variant)
    assert base_parameters(arm).count == pinocchio_rank(arm)


# ------------------------------------------------------------ base parameters


@pytest.mark.parametrize("name", ["puma560", "stanford", "iiwa7"])
def test_base_regressor_times_base_values_is_F(name: str) -> None:
    """F = Y_B β on states other than the test's, and β = C π."""
    arm = load_arm(name)
    result = base_parameters(arm)
    W = stacked_regressor(arm, random_states(arm, 30, seed=99))
    F = W @ parameter_values(arm)
    assert _error(W[:, result.independent] @ result.values, F) < TOLERANCE
    assert np.allclose(result.matrix @ parameter_values(arm), result.values)
    # every column is the kept ones times its coefficients: W_D = W_B K
    kept = W[:, result.independent]
    assert _error(kept @ result.matrix, W) < 1e-8


def test_puma_regroupings_are_khalils() -> None:
    """Closed-form regroupings of the PUMA 560 (Khalil & Dombre, §14.5; in the paper's
    pseudo-inertias): link 1's mass and first moments have no effect (axis 1 vertical), the
    wrist's parameters regroup with coefficient 1 (intersecting axes), the masses of links
    3–6 enter link 2's with a_2² (joint 2 parallel to joint 3), the rotor of joint 1 merges
    with link 1's inertia about axis 1."""
    arm = load_arm("puma560")
    result = base_parameters(arm)
    by_name = {b.name: b for b in result.base}
    assert {"m1", "mx1", "my1", "mz1"} <= set(result.unidentifiable)
    assert by_name["Jzz4R"].coefficients == {"Jzz4": 1.0, "Jyy5": 1.0}
    assert by_name["Jzz5R"].coefficients == {"Jzz5": 1.0, "Jzz6": 1.0}
    assert by_name["mz5R"].coefficients == {"mz5": 1.0, "mz6": 1.0}
    a2 = arm.joints[1].a
    assert by_name["mx2R"].coefficients == pytest.approx(
        {"mx2": 1.0, **{f"m{p}": a2 for p in range(2, 7)}})
    assert any("Ja1" in b.coefficients and "Jzz2" in b.coefficients for b in result.base)
    # joint 2's rotor acts as link 2's inertia about its axis (Khalil's ZZ2R = ZZ2 + Ia2:
    # ZZ2 = Jxx2 + Jyy2), joint 3's (its axis parallel to joint 2's) is identifiable alone
    assert by_name["Jyy2R"].coefficients == {"Jyy2": 1.0, "Ja2": 0.5}
    assert {"Bv1", "Fc1", "Ja3", "Jxy2"} <= set(result.alone)
    assert {"Jxx2", "Ja1", "Ja2"} <= set(result.combinations)


def test_values_are_the_expressions_of_the_arm() -> None:
    arm = load_arm("stanford")
    result = base_parameters(arm)
    values = {p.name: p.value for p in result.standard}
    for b in result.base:
        assert b.value == pytest.approx(sum(k * values[name]
                                            for name, k in b.coefficients.items()), abs=1e-12)
        assert b.expression.split()[0] == b.standard
        assert b.name == b.standard + ("R" if len(b.coefficients) > 1 else "")


def test_as_dict_answers_the_cli_shape() -> None:
    answer = base_parameters(load_arm("planar_2r")).as_dict()
    assert set(answer) >= {"standard", "base", "count", "identifiable", "rank_test"}
    assert answer["count"] == len(answer["base"])
    assert set(answer["base"][0]) >= {"name", "expression", "value"}
    assert answer["standard"][:3] == ["Jxx1", "Jxy1", "Jxz1"]


def test_snap_and_text() -> None:
    assert snap(1.0 + 1e-13) == 1.0
    assert snap(0.5 - 1e-14) == 0.5
    assert snap(0.4318) == 0.4318
    assert expression_text({"Jxx2": 1.0, "m3": -0.25, "Jyy3": 1.0}) == "Jxx2 - 0.25 m3 + Jyy3"


# -------------------------------------------------------------------- errors


def test_bad_input_names_the_field() -> None:
    arm = load_arm("planar_2r")
    with pytest.raises(FieldError) as error:
        base_parameters(arm, "some")  # type: ignore[arg-type]
    assert error.value.loc == ("drives",)
    with pytest.raises(FieldError) as error:
        regressor(arm, [[0.0, 0.0, 0.0]], [[0.0, 0.0]], [[0.0, 0.0]])
    assert error.value.loc == ("samples", "q")
    with pytest.raises(FieldError) as error:
        regressor(arm, [[0.0, 0.0]], [[0.0, float("nan")]], [[0.0, 0.0]])
    assert error.value.loc == ("samples", "qd")
    with pytest.raises(FieldError) as error:
        regressor(arm, [[0.0, 0.0]], [["a", 0.0]], [[0.0, 0.0]])
    assert error.value.loc == ("samples", "qd")


def test_khalils_basis_gives_the_same_count_and_F() -> None:
    """Base parameters over Khalil's XX … M: the same count, names XX1 … M1, and β of that
    basis reproduces F too; the regrouping zeroes whole tensor entries (YY_j regrouped)."""
    arm = load_arm("puma560")
    ours, khalil = base_parameters(arm), base_parameters(arm, basis="inertia")
    assert khalil.count == ours.count == 52
    assert [p.name for p in khalil.standard][:10] == ["XX1", "XY1", "XZ1", "YY1", "YZ1", "ZZ1",
                                                      "MX1", "MY1", "MZ1", "M1"]
    W = stacked_regressor(arm, random_states(arm, 20, seed=5))
    from app.dynamics.regressor import inertia_basis

    _, T = inertia_basis(arm)
    assert _error((W @ T)[:, khalil.independent] @ khalil.values, W @ parameter_values(arm)) \
        < TOLERANCE
    kept = {b.standard for b in khalil.base}
    # of link 1 (joint 1 about y_1 in standard DH) only the inertia about the axis; of every
    # other link one diagonal entry of the tensor is regrouped away
    assert {name for name in kept if name.endswith("1")} == {"YY1", "Bv1", "Fc1"}
    for j in range(2, 7):
        assert len({"XX", "YY", "ZZ"} & {name[:-1] for name in kept if name.endswith(str(j))}) == 2
    with pytest.raises(FieldError) as error:
        base_parameters(arm, basis="other")
    assert error.value.loc == ("basis",)


@pytest.mark.parametrize(("form", "n"), [("standard", 3), ("modified", 2), ("transform", 2)])
def test_columns_are_the_derivatives_of_the_papers_F(form: str, n: int) -> None:
    """Y's column of a parameter is ∂F/∂π of the symbolic Eq. 1 (F = Σ D_ij q̈_j + Σ D_ijk
    q̇_j q̇_k + D_i, the derivation's parameter symbols Jxx1 … m_n) at the arm's values."""
    from app.dynamics.summary import force_expressions

    rng = np.random.default_rng([SEED, 9, FORMS.index(form), n])
    arm = random_arm(rng, n, form=form, nice_angles=True, prismatic_probability=0.0)
    model = derive(arm, "symbolic")
    forces = force_expressions(model)
    values = dict(model.params.values)
    q, qd, qdd = random_samples(rng, arm.n, 2)
    Y = regressor(arm, q, qd, qdd)
    names = [p.name for p in standard_parameters(arm)]
    compared = 0
    for symbol in values:
        if symbol.name not in names:
            continue  # a geometric or gravity symbol
        column = names.index(symbol.name)
        derivative = [se.diff(f, symbol) for f in forces]
        for state in range(2):
            scope = dict(values)
            for k, variable in enumerate(model.params.variables):
                angle = q[state, k] + variable.offset
                scope[variable.sin], scope[variable.cos] = np.sin(angle), np.cos(angle)
                scope[se.Symbol(f"qd{k + 1}")] = qd[state, k]
                scope[se.Symbol(f"qdd{k + 1}")] = qdd[state, k]
            ours = Y[state, :, column]
            paper = np.array([float(d.subs(scope)) for d in derivative])
            assert np.abs(ours - paper).max() <= 1e-9 * max(1.0, np.abs(paper).max())
        compared += 1
    assert compared >= 8 * n  # most of the ten per link are nonzero symbols


@pytest.mark.slow
@pytest.mark.parametrize(("robot", "tip"), [("ur5", None), ("iiwa14", None),
                                            ("panda", "panda_hand")])
def test_counts_of_urdf_robots_are_pinocchios_reading_of_the_urdf(robot: str,
                                                                  tip: str | None) -> None:
    """The robots of tests/data/urdf, converted as `termscope convert` does, against the rank
    of Pinocchio's regressor of its own reading of the URDF (fingers locked for the Panda)."""
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "data" / "urdf"
    arm = load_arm(data / f"{robot}.urdf", tip=tip)
    model = pin.buildModelFromUrdf(str(data / f"{robot}.urdf"))
    if robot == "panda":
        locked = [model.getJointId(j) for j in ("panda_finger_joint1", "panda_finger_joint2")]
        model = pin.buildReducedModel(model, locked, pin.neutral(model))
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    data_ = model.createData()
    rng = np.random.default_rng(7)
    rows = [pin.computeJointTorqueRegressor(model, data_, rng.uniform(-np.pi, np.pi, arm.n),
                                            rng.normal(size=arm.n), rng.normal(size=arm.n)
                                            ).reshape(arm.n, -1) for _ in range(400)]
    W = np.vstack(rows)
    norms = np.linalg.norm(W, axis=0)
    W = W[:, norms > 1e-10 * norms.max()] / norms[norms > 1e-10 * norms.max()]
    singular = np.linalg.svd(W, compute_uv=False)
    assert base_parameters(arm, "none").count == int((singular > 1e-8 * singular[0]).sum())
