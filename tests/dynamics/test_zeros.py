"""The paper's list of identically zero functions of the Stanford arm (§4), by the CLI.

``termscope zeros stanford --symbolic``, with the paper's wrist assumptions declared in
arms/stanford.yaml (links 4–6: centre of mass on z, Ixx = Iyy), must list all 35 functions the
paper names. Without the declared symmetries (per the reference notes) D455, D644, D446, D556
and D45 are not zero. The classes and reasons follow Eqs. 5 and 6.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from oracle import pinocchio_model
from random_arms import random_samples

from app.arm_files import load_arm
from app.cli import main
from app.dynamics.model import derive
from app.dynamics.paper import PAPER_STANFORD_ZEROS as PAPER_ZEROS
from app.dynamics.zeros import (
    classify_zeros,
    without_symmetries,
    zero_by_equation_5,
    zero_by_equation_6,
)

NEED_SYMMETRY = ("D455", "D644", "D446", "D556", "D45")
SEVEN_ON_LINK6_COM = ("D36", "D56", "D6", "D356", "D366", "D466", "D566")


def run_zeros(capsys, *args: str) -> dict:
    assert main(["zeros", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def stanford_symbolic():
    return derive(load_arm("stanford"), "symbolic")


def pinocchio_functions(arm, q: np.ndarray) -> dict[str, np.ndarray]:
    """Every D function at the states ``q``, computed by Pinocchio (tests/oracle.py), an
    independent library: D_ij = M, D_i = the generalised gravity, and D_ijk from
    h(v) = C(q, v) v = Σ_jk D_ijk v_j v_k at v = e_j, e_k, e_j + e_k (D_ijk = D_ikj)."""
    model = pinocchio_model(arm)
    data = model.createData()
    n, unit = arm.n, np.eye(arm.n)
    values: dict[str, list[float]] = {}
    for sample in q:
        h = {}
        for j in range(n):
            for k in range(j, n):
                v = unit[j] + unit[k] if j != k else unit[j]
                h[j, k] = pin.computeCoriolisMatrix(model, data, sample, v) @ v
        M = pin.crba(model, data, sample)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, sample)
        for i in range(n):
            for j in range(n):
                values.setdefault(f"D{i + 1}{j + 1}", []).append(M[i, j])
                for k in range(n):
                    a, b = min(j, k), max(j, k)
                    D = h[a, a][i] if a == b else (h[a, b][i] - h[a, a][i] - h[b, b][i]) / 2
                    values.setdefault(f"D{i + 1}{j + 1}{k + 1}", []).append(D)
            values.setdefault(f"D{i + 1}", []).append(g[i])
    return {name: np.array(v) for name, v in values.items()}


def test_the_paper_list_is_what_an_independent_library_finds_zero() -> None:
    """The 35 names the paper lists are 35 distinct functions of the 6-joint arm, and Pinocchio
    (not this code) finds each of them 0 at random states; and over all 258 functions the
    functions classify_zeros calls zero are exactly those Pinocchio finds 0 there."""
    assert len(PAPER_ZEROS) == len(set(PAPER_ZEROS)) == 35
    arm = load_arm("stanford")
    q, _, _ = random_samples(np.random.default_rng(2026), arm.n, 6)
    values = pinocchio_functions(arm, q)
    assert len(values) == 6 * 6 + 6**3 + 6 == 258 and set(PAPER_ZEROS) <= set(values)
    scale = {size: max(1.0, max(np.abs(v).max() for name, v in values.items()
                                if len(name) == size)) for size in (2, 3, 4)}
    numerically_zero = {name for name, v in values.items()
                        if np.abs(v).max() <= 1e-9 * scale[len(name)]}
    assert set(PAPER_ZEROS) <= numerically_zero
    info = classify_zeros(derive(arm, "numeric"))
    assert {name for name, item in info.items() if item.zero} == numerically_zero


def test_cli_lists_every_function_the_paper_names(capsys) -> None:
    result = run_zeros(capsys, "stanford", "--symbolic")
    missing = [name for name in PAPER_ZEROS if name not in result["zero"]]
    assert missing == []
    assert set(result["reasons"]) == set(result["zero"]) == set(result["classes"])
    assert all(result["reasons"][name] for name in result["zero"])


def test_without_wrist_symmetries_five_are_not_zero(stanford_symbolic) -> None:
    arm = without_symmetries(stanford_symbolic.arm)
    assert not any(joint.symmetry for joint in arm.joints)
    info = classify_zeros(derive(arm, "symbolic"))
    for name in NEED_SYMMETRY:
        assert info[name].kind == "nonzero", name
    others = [name for name in PAPER_ZEROS if name not in NEED_SYMMETRY]
    assert all(info[name].zero for name in others)


def test_classes_and_reasons(stanford_symbolic) -> None:
    info = classify_zeros(stanford_symbolic)
    # Eq. 5: i = j > k, D_iii (and i = k > j by D_ijk = D_ikj)
    for name in ("D333", "D444", "D555", "D666", "D434", "D535", "D636"):
        assert info[name].kind == "eq5", name
        assert "Eq. 5" in info[name].reason
    # Eq. 6: joint 3 is prismatic, so D_i3k = 0 for k ≥ 3
    for name in ("D334", "D335", "D336", "D435", "D436", "D534", "D536", "D634", "D635",
                 "D433", "D533", "D633"):
        assert info[name].kind == "eq6", name
        assert "joint 3 is prismatic" in info[name].reason
    # The wrist assumptions are what makes these five zero
    for name in NEED_SYMMETRY:
        assert info[name].kind == "symmetry", name
        assert "(declared)" in info[name].reason
        assert any(r.endswith("Ixx=Iyy (declared)") for r in info[name].rests_on), name
    # The rest of the list: kinematic geometry (axes, gravity along z) ...
    for name in ("D344", "D345", "D346", "D34"):
        assert info[name].kind == "geometry", name
        assert info[name].rests_on == ()
    # ... and link 6's centre of mass written on z (zero parameter values)
    for name in SEVEN_ON_LINK6_COM:
        assert info[name].kind == "inertial_zeros", name
        assert info[name].rests_on and all(r.startswith("link 6:") for r in info[name].rests_on)
    assert info["D11"].kind == "nonzero" and info["D2"].kind == "nonzero"


def test_every_zero_is_exactly_zero_and_every_nonzero_is_not(stanford_symbolic) -> None:
    info = classify_zeros(stanford_symbolic)
    for indices, expr in stanford_symbolic.functions():
        name = "D" + "".join(map(str, indices))
        assert (expr == 0) == info[name].zero, name


def test_both_orders_of_j_k_are_listed(capsys) -> None:
    result = run_zeros(capsys, "stanford", "--symbolic")
    for name in result["zero"]:
        if len(name) == 4:
            assert "D" + name[1] + name[3] + name[2] in result["zero"], name


def test_eq5_eq6_predicates() -> None:
    arm = load_arm("stanford")
    assert zero_by_equation_5(3, 3, 1) and zero_by_equation_5(2, 2, 2)
    assert zero_by_equation_5(4, 3, 4) and not zero_by_equation_5(1, 2, 3)
    assert zero_by_equation_6(arm, 3, 5) and zero_by_equation_6(arm, 6, 3)
    assert not zero_by_equation_6(arm, 2, 3)


def test_numeric_mode_has_parameter_zeros_class() -> None:
    """A function zero only for these values is classed ``parameters``: put link 2's centre of
    mass on joint 2's axis (x = -a2 in frame 2) and the gravity term D2 cancels numerically,
    though not for the structure (symbols m2, a2, cx2)."""
    arm = load_arm("planar_2r")
    link = arm.joints[1]
    balanced = arm.model_copy(update={"joints": (arm.joints[0], link.model_copy(
        update={"com": (-link.a, 0.0, 0.0)}))})
    info = classify_zeros(derive(balanced, "numeric"))
    assert info["D2"].kind == "parameters"
    assert "numeric" in info["D2"].reason
    assert info["D1"].kind == "nonzero"
    assert classify_zeros(derive(arm, "numeric"))["D2"].kind == "nonzero"


def _link6_off_axis(arm):
    """Link 6's centre of mass moved 1-2 cm off z, its declared symmetries dropped."""
    joints = list(arm.joints)
    six = joints[5]
    joints[5] = six.model_copy(update={"com": (0.01, 0.02, six.com[2]), "symmetry": ()})
    return arm.model_copy(update={"joints": tuple(joints)})


def test_what_a_zero_rests_on_is_what_makes_it_nonzero(stanford_symbolic) -> None:
    """Independently of the probe derivation: move link 6's COM off z and derive again. The
    zeros said to rest on link 6's inertial zeros become nonzero; the geometric ones stay."""
    info = classify_zeros(stanford_symbolic)
    moved = derive(_link6_off_axis(load_arm("stanford")), "symbolic")
    resting = [name for name, z in info.items()
               if z.kind == "inertial_zeros" and all(r.startswith("link 6:") for r in z.rests_on)
               and any("x̄" in r or "ȳ" in r for r in z.rests_on)]
    assert set(SEVEN_ON_LINK6_COM) <= set(resting)
    for name in resting:
        assert moved.function(name) != 0, name
    for name, z in info.items():
        if z.kind in ("geometry", "eq5", "eq6"):
            assert moved.function(name) == 0, name
    # the paper's list: the 7 plus the 5 that need the symmetry become nonzero (12 of 35)
    nonzero = [name for name in PAPER_ZEROS if moved.function(name) != 0]
    assert set(SEVEN_ON_LINK6_COM) <= set(nonzero) and len(nonzero) >= 7


def test_geometry_zeros_stay_zero_for_a_general_inertia() -> None:
    """Negative control for ``geometry``: give every link a general inertia (COM off every
    axis, products of inertia) and the geometric zeros are still zero, the others not."""
    arm = load_arm("puma560")
    joints = []
    for index, joint in enumerate(arm.joints, start=1):
        inertia = joint.inertia.model_copy(update={"xy": 1e-4 * index, "xz": 2e-4, "yz": 3e-4})
        com = tuple(c if c != 0 else 0.01 * index for c in joint.com)
        joints.append(joint.model_copy(update={"com": com, "inertia": inertia}))
    general = derive(arm.model_copy(update={"joints": tuple(joints)}), "symbolic")
    info = classify_zeros(derive(arm, "symbolic"))
    kinds = {z.kind for z in info.values()}
    assert {"geometry", "inertial_zeros"} <= kinds
    for name, z in info.items():
        if z.kind == "geometry":
            assert general.function(name) == 0, name
        elif z.kind == "inertial_zeros":
            assert general.function(name) != 0, name


def test_zeros_json_gives_rests_on_and_the_paper_marks(capsys) -> None:
    result = run_zeros(capsys, "stanford", "--symbolic", "--paper")
    assert set(result["rests_on"]) == set(result["zero"])
    assert result["rests_on"]["D111"] == [] and result["rests_on"]["D6"]
    assert any("Ixx=Iyy" in r for r in result["rests_on"]["D455"])
    assert result["paper"]["listed"] == 35
    assert sorted(result["paper"]["found"]) == sorted(PAPER_ZEROS)
    assert result["paper"]["missing"] == []
    assert main(["zeros", "puma560", "--paper"]) == 2  # the list is the Stanford arm's
