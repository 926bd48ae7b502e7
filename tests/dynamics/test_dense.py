"""Dense arms: the factored representation against the expanded path.

* Both paths give every function the same zero class, reason and what it rests on, on every
  library arm and on random arms with right-angle twists (where the expanded path answers), and on
  small arms with generic twists (where it still answers quickly); the random arms have
  zero centres of mass, diagonal inertias, declared symmetries and undeclared equal values,
  so that every class occurs.
* The factored graph evaluates to the expanded functions; expanded on demand, one function
  is the canonical expanded form (symbolic mode: the same polynomial); past the budget it says so.
* The random-point zero test: a function it calls zero is zero (float evaluation at other
  points), its probability bound is stated, and a nonzero one is proved nonzero.
"""

from __future__ import annotations

import json
import pickle
from fractions import Fraction

import numpy as np
import pytest
import symengine as se
from random_arms import random_arm, random_samples

from app.arm_files import library_arms, load_arm
from app.dynamics import representation
from app.dynamics.arm import Arm
from app.dynamics.dag import ExpansionTooLargeError, Graph
from app.dynamics.evaluate import evaluate
from app.dynamics.factored import FactoredFunctions
from app.dynamics.identity import SET_SIZE, Setting, ZeroTester
from app.dynamics.model import all_function_indices, derive, numeric_model, with_arm
from app.dynamics.parameters import exact_trig
from app.dynamics.summary import NOT_EXPANDED, describe_model
from app.dynamics.zeros import classify_zeros

SEED = 20_261_300


def sparse_arm(seed: int, n: int, *, nice: bool) -> Arm:
    """A random arm with zeros and symmetries: per link, at random, zero lengths, offsets and
    twists, a link symmetric about z (centre of mass on it, Ixx = Iyy: declared or only in
    the numbers), the centre of mass on z alone, or neither; gravity along −z or not;
    ``nice``: twists multiples of 90°."""
    rng = np.random.default_rng([SEED, seed, n])
    data = random_arm(rng, n, nice_angles=nice, prismatic_probability=0.25).model_dump()
    if rng.random() < 0.5:
        data["gravity"] = [0.0, 0.0, -9.81]
    for joint in data["joints"]:
        for key in ("a", "d", "theta", "alpha"):  # lengths, offsets, twists zero or not
            if rng.random() < 0.6:
                joint[key] = 0.0
        symmetry = []
        if rng.random() < 0.7:  # symmetric about z: centre of mass on it, Ixx = Iyy
            xx = float(rng.uniform(0.05, 0.3))
            zz = float(rng.uniform(0.2, 1.9)) * xx  # xx + yy ≥ zz
            joint["com"] = [0.0, 0.0, float(rng.uniform(-0.2, 0.2))]
            joint["inertia"] = {"xx": xx, "yy": xx, "zz": zz}
            if rng.random() < 0.5:  # declared, or only in the numbers
                symmetry = ["com_on_z", "principal", "Ixx=Iyy"]
        elif rng.random() < 0.5:
            joint["com"] = [0.0, 0.0, float(rng.uniform(-0.2, 0.2))]
        joint["symmetry"] = symmetry
        joint.pop("poses", None)
    data.pop("poses", None)
    return Arm.model_validate(data)


def assert_same_classes(arm: Arm, mode: str) -> None:
    today = classify_zeros(derive(arm, mode, representation="expanded"))
    factored = classify_zeros(derive(arm, mode, representation="factored"))
    assert today.keys() == factored.keys()
    for name, info in today.items():
        other = factored[name]
        assert (info.kind, info.reason, info.rests_on) == (other.kind, other.reason,
                                                           other.rests_on), name


def test_the_representation_is_chosen_by_structure() -> None:
    for name in library_arms():  # right angles only: the sparse expanded path
        model = derive(load_arm(name), "numeric")
        assert model.representation == "expanded"
        assert "multiple of 90°" in model.representation_reason
    dense = sparse_arm(1, 4, nice=False)
    generic = [f"alpha{i}" for i, joint in enumerate(dense.joints, 1)
               if exact_trig(joint.alpha) is None]
    assert generic
    model = derive(dense, "symbolic")
    assert model.representation == "factored"
    assert (f"{len(generic)} fixed angle(s) not a multiple of 90° ({', '.join(generic)})"
            in model.representation_reason)


@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
@pytest.mark.parametrize("name", library_arms())
@pytest.mark.slow
def test_both_paths_classify_every_library_arm_alike(name: str, mode: str) -> None:
    assert_same_classes(load_arm(name), mode)


RIGHT_ANGLE_CASES = [*range(8), 39]
"""Seeded random arms with right-angle twists; case 39 is one whose zeros include one by a
declared symmetry, 1 one zero for its values only (``test_the_classes_cover_every_kind``)."""


@pytest.mark.parametrize("case", RIGHT_ANGLE_CASES)
@pytest.mark.slow
def test_both_paths_classify_random_right_angle_arms_alike(case: int) -> None:
    arm = sparse_arm(100 + case, 2 + case % 4, nice=True)
    for mode in ("numeric", "symbolic"):
        assert_same_classes(arm, mode)


@pytest.mark.parametrize("case", range(6))
def test_both_paths_classify_small_generic_arms_alike(case: int) -> None:
    arm = sparse_arm(200 + case, 2 + case % 2, nice=False)
    assert_same_classes(arm, "numeric" if case < 3 else "symbolic")


@pytest.mark.slow
def test_the_classes_cover_every_kind() -> None:
    """The random arms above are not trivial: together they have every zero class."""
    kinds = set()
    for case in RIGHT_ANGLE_CASES:
        arm = sparse_arm(100 + case, 2 + case % 4, nice=True)
        for mode in ("numeric", "symbolic"):
            model = derive(arm, mode, representation="factored")
            kinds |= {info.kind for info in classify_zeros(model).values()}
    assert kinds >= {"eq5", "eq6", "geometry", "inertial_zeros", "symmetry", "parameters",
                     "nonzero"}


@pytest.mark.parametrize("mode", ["numeric", "symbolic"])
@pytest.mark.parametrize("name", ["stanford", "puma560", "scara"])
@pytest.mark.slow
def test_the_graph_evaluates_to_the_expanded_functions(name: str, mode: str) -> None:
    arm = load_arm(name)
    q, qd, qdd = random_samples(np.random.default_rng(3), arm.n, 6)
    today = evaluate(derive(arm, mode, representation="expanded"), q, qd, qdd)
    factored = evaluate(derive(arm, mode, representation="factored"), q, qd, qdd)
    for ours, theirs in ((factored.D_ij, today.D_ij), (factored.D_ijk, today.D_ijk),
                         (factored.D_i, today.D_i), (factored.F, today.F)):
        assert np.abs(ours - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max())


def test_expanded_on_demand_a_function_is_the_canonical_form() -> None:
    arm = sparse_arm(300, 3, nice=False)
    today = derive(arm, "symbolic", representation="expanded")
    factored = derive(arm, "symbolic")
    assert factored.representation == "factored"
    for key in today.D_ij:
        assert se.expand(factored.D_ij[key] - today.D_ij[key]) == 0, key
    for key in today.D_ijk:
        assert se.expand(factored.D_ijk[key] - today.D_ijk[key]) == 0, key
    numeric_today = derive(arm, "numeric", representation="expanded")
    numeric = derive(arm, "numeric")
    point = {s: float(v) for s, v in zip(numeric.variables, np.random.default_rng(1).uniform(
        -1, 1, len(numeric.variables)))}
    for key in numeric_today.D_i:
        ours, theirs = numeric.D_i[key], numeric_today.D_i[key]
        assert (ours == 0) == (theirs == 0)
        assert abs(float(ours.xreplace(point)) - float(theirs.xreplace(point))) < 1e-9


def test_expansion_past_the_budget_is_refused_by_name(monkeypatch) -> None:
    model = derive(sparse_arm(400, 5, nice=False), "numeric")
    monkeypatch.setattr(representation, "EXPANSION_BUDGET", 40)
    with pytest.raises(ExpansionTooLargeError, match=r"D11: .*budget 40 terms"):
        model.inertia(1, 1)


def test_zeros_of_a_dense_arm_vanish_and_nonzeros_do_not() -> None:
    """A 7-joint arm with generic twists and zero centres of mass: each function called zero
    evaluates to round-off at float samples, each nonzero one does not; zeros that are not
    confirmed by expansion state their Schwartz–Zippel bound."""
    arm = sparse_arm(500, 7, nice=False)
    model = derive(arm, "numeric")
    assert model.representation == "factored"
    info = classify_zeros(model)
    q, qd, qdd = random_samples(np.random.default_rng(5), arm.n, 8)
    values = evaluate(model, q, qd, qdd)
    scale = max(np.abs(values.D_ij).max(), np.abs(values.D_ijk).max(), np.abs(values.D_i).max())
    for indices in all_function_indices(arm.n):
        name = "D" + "".join(map(str, indices))
        array = (values.D_ij if len(indices) == 2 else values.D_ijk if len(indices) == 3
                 else values.D_i)[(slice(None), *(i - 1 for i in indices))]
        if info[name].zero:
            assert np.abs(array).max() < 1e-12 * scale, name
            if info[name].kind not in ("eq5", "eq6") and "confirmed" not in info[name].evidence:
                assert "Schwartz–Zippel" in info[name].evidence and info[name].bound < 1e-12
        else:
            assert np.abs(array).max() > 1e-9 * scale, name
    assert sum(z.kind == "inertial_zeros" or z.kind == "geometry" for z in info.values()) > 0




def test_the_zero_test_proves_nonzero_and_bounds_a_zero() -> None:
    S, C = se.symbols("S C")
    graph = Graph([S, C])
    s, c = graph.input_ids[S], graph.input_ids[C]
    circle = graph.sub(graph.add(graph.mul(s, s), graph.mul(c, c)), graph.const(1))  # ≡ 0
    product = graph.mul(s, c)  # nonzero on the circle
    near = graph.sub(graph.mul(graph.mul(s, s), graph.const(Fraction(1, 3))),
                     graph.const(Fraction(1, 3)))  # S²/3 − 1/3: zero only at C = 0
    functions = FactoredFunctions(graph, [S, C], [], D_i={1: circle, 2: product, 3: near})
    tester = ZeroTester(functions, [(C, S)])
    setting = Setting({}, [], [(C, S)])
    tests = tester.test([(1,), (2,), (3,)], setting)
    assert tests[(1,)].zero and tests[(1,)].degree == 4 and tests[(1,)].points == 3
    assert tests[(1,)].bound == pytest.approx((4 / SET_SIZE) ** 3)
    assert not tests[(2,)].zero and not tests[(3,)].zero
    assert tester.confirm((1,), setting, tests[(1,)]).confirmed


def test_a_factored_model_pickles_rebases_and_substitutes() -> None:
    arm = sparse_arm(600, 4, nice=False)
    symbolic = derive(arm, "symbolic")
    numeric = derive(arm, "numeric")
    q, qd, qdd = random_samples(np.random.default_rng(9), arm.n, 4)
    reference = evaluate(numeric, q, qd, qdd).F
    copy = pickle.loads(pickle.dumps(numeric))
    assert copy.representation == "factored"
    np.testing.assert_allclose(evaluate(copy, q, qd, qdd).F, reference, rtol=1e-12)
    np.testing.assert_allclose(evaluate(numeric_model(symbolic), q, qd, qdd).F, reference,
                               rtol=1e-12)
    heavier = arm.model_copy(update={"joints": (*arm.joints[:-1], arm.joints[-1].model_copy(
        update={"mass": arm.joints[-1].mass * 2}))})
    rebased = with_arm(symbolic, heavier)
    np.testing.assert_allclose(evaluate(rebased, q, qd, qdd).F,
                               evaluate(derive(heavier, "numeric"), q, qd, qdd).F, rtol=1e-12)


def test_a_factored_model_is_described_without_expanding_it() -> None:
    model = derive(sparse_arm(700, 6, nice=False), "numeric")
    summary = describe_model(model)
    assert summary["representation"] == "factored"
    for entry in summary["functions"].values():
        assert entry["expression"] == ("0" if entry["zero"] else NOT_EXPANDED)
        assert entry["ops"]["expanded"] is None
    assert summary["F_ops"]["all"]["cse"]["mul"] > 0
    assert not model.D_ij._cache  # nothing was expanded


def test_the_cli_names_the_representation_and_refuses_an_oversized_expansion(
        tmp_path, capsys, monkeypatch) -> None:
    """``termscope derive`` says which path an arm took; a function too large to expand is a
    one-line input error (exit 2) naming it, not a crash."""
    from app.cli import main

    path = tmp_path / "dense.json"
    path.write_text(json.dumps(sparse_arm(800, 4, nice=False).model_dump(mode="json")))
    assert main(["derive", str(path)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "factored (" in first and "not a multiple of 90°" in first
    assert main(["derive", "planar_2r"]) == 0
    assert "expanded (every fixed angle is a multiple of 90°" in capsys.readouterr().out
    monkeypatch.setattr(representation, "EXPANSION_BUDGET", 5)
    model = derive(sparse_arm(800, 4, nice=False), "numeric")
    name = next(n for n, info in classify_zeros(model).items()
                if not info.zero and len(n) == 3)
    with pytest.raises(ExpansionTooLargeError) as error:
        model.function(name)
    assert error.value.loc == ("function",) and str(error.value).startswith(f"function: {name}:")
