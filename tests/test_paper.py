"""The paper's claims (§4, §5) as acceptance tests on arms/stanford.yaml and arms/puma560.yaml.

Each figure the paper names, and each target set beside them, is checked here;
docs/paper-reproduction.md gives the command that prints it and what termscope gets.
"""

from __future__ import annotations

import pytest

from app.analysis.codegen import build_program, generate
from app.analysis.error_bound import workspace_box
from app.analysis.lock import lock_joints
from app.analysis.motion import parse_motion, sample_motion, workspace_samples
from app.analysis.significance import kept_terms, speed_sweep, term_values
from app.analysis.simplify import (
    forces_accuracy,
    simplified_error,
    simplify_at_threshold,
    simplify_function,
)
from app.arm_files import load_arm
from app.dynamics.evaluate import evaluator, joint_variables
from app.dynamics.model import derive

RNE_MUL, RNE_ADD = 150 * 6 - 48, 131 * 6 - 48  # Luh, Walker & Paul (1980), n = 6


@pytest.fixture(scope="module")
def stanford():
    arm = load_arm("stanford")
    return arm, derive(arm, "numeric")


def test_stanford_wrist_fixed_exact_beats_48_mul_26_add_2_trig():
    """§4: joints 1-3 with the wrist fixed, exact: 48 mult, 26 add, 2 trig in [8]."""
    arm = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    assert arm.joint_types == "RRP"
    ops = generate(derive(arm, "numeric"), lang="c").ops
    assert ops["mul"] <= 48 and ops["add"] <= 26 and ops["trig"] == 2, ops


def test_stanford_D11_simplified_to_95_percent_in_6_mul_4_add_2_trig(stanford):
    """§4: D11 from ~100 mult / 75 add / 10 trig to 6 / 4 / 2 at ~95 % accuracy, with no
    assumption on the motion (over the workspace)."""
    arm, model = stanford
    workspace = workspace_samples(arm, {"samples": 4000, "seed": 7})
    result = simplify_function(model, "D11", workspace, 0.95)
    assert result.accuracy >= 0.95
    program = build_program(model, [result.simplified], ["D11"])
    assert program.ops.mul <= 6 and program.ops.add <= 4 and program.ops.trig <= 2
    # and it holds on fresh samples it was not chosen on
    check = workspace_samples(arm, {"samples": 4000, "seed": 8})
    exact, kept = (evaluator(model).functions(check.q)[0][:, 0, 0],
                   build_and_eval(model, result.simplified, check))
    assert 1 - abs(exact - kept).max() / abs(exact).max() >= 0.94


def build_and_eval(model, expr, samples):
    import symengine as se

    f = se.Lambdify(model.variables, [expr])
    return f(joint_variables(model, samples.q)).reshape(-1)


def test_velocity_terms_grow_with_speed_and_gravity_dominates_slow_motion(stanford):
    """§5: for slow motion the centripetal and Coriolis forces are insignificant; their share
    grows with speed."""
    arm, model = stanford
    spec = parse_motion({"type": "quintic", "from": "home", "to": "reach", "duration": 2.0,
                         "samples": 400})
    sweep = speed_sweep(model, {s: sample_motion(arm, spec.model_copy(update={"speed": s}))
                                for s in (0.1, 1.0, 3.0)})
    velocity = [c + k for c, k in zip(sweep["kinds"]["centripetal"], sweep["kinds"]["coriolis"])]
    gravity = sweep["kinds"]["gravity"]
    assert velocity[0] < velocity[1] < velocity[2]
    assert gravity[0] > gravity[1] > gravity[2]
    slow = {kind: shares[0] for kind, shares in sweep["kinds"].items()}
    assert max(slow, key=slow.get) == "gravity"
    # at a tenth of the speed the joint-3 force is gravity to within 1 %
    tv = term_values(model, sample_motion(arm, spec.model_copy(update={"speed": 0.1})))
    kept = kept_terms(tv, 0.01)[2]
    assert {t.kind for t in kept} <= {"gravity", "effective_inertia", "coupling_inertia"}


@pytest.mark.slow
def test_puma_exact_inverse_dynamics_below_recursive_newton_euler():
    """Generated exact PUMA 560 code needs fewer operations than RNE's 852 mult / 738 add."""
    ops = generate(derive(load_arm("puma560"), "numeric"), lang="c").ops
    assert ops["mul"] < RNE_MUL and ops["add"] < RNE_ADD, ops


@pytest.mark.slow
def test_puma_one_percent_model_is_small_and_accurate():
    """At a 1 % significance threshold over the workspace (terms, then sub-terms), the PUMA
    model needs fewer than the 305 operations of Armstrong, Khatib & Burdick (1986); its worst
    error over the box it was sampled from is a few percent, more than on fresh samples
    (docs/paper-reproduction.md)."""
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    samples = workspace_samples(arm, {"samples": 2000})
    reduced = simplify_at_threshold(model, samples, 0.01)
    program = build_program(model, reduced.polynomials, [f"F{i}" for i in range(1, 7)],
                            basis=reduced.basis)
    exact = generate(model, lang="c").alternatives["lagrange"]  # the form simplified
    total = program.ops.mul + program.ops.add
    assert total < 305 and total < (exact["mul"] + exact["add"]) / 3
    fresh = workspace_samples(arm, {"samples": 2000, "seed": 3})
    on_samples = max(a["max"] for a in forces_accuracy(model, reduced, fresh).values())
    over_box = simplified_error(model, reduced, samples, workspace_box(arm))
    assert on_samples < over_box.worst < 0.06
    assert over_box.worst <= over_box.bound
