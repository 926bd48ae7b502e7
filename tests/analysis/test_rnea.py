"""The customised recursive Newton–Euler code: Pinocchio's inverse dynamics, fewer operations."""

from __future__ import annotations

import dataclasses
import importlib.util

import numpy as np
import pytest
from oracle import oracle_terms
from random_arms import random_arm

from app.analysis.codegen import force_program, generate, render_python, rnea_program
from app.analysis.lock import lock_joints
from app.analysis.rnea import rnea_expressions
from app.analysis.terms import all_force_terms
from app.arm_files import library_arms, load_arm
from app.dynamics.model import derive


def _samples(arm, count: int, seed: int):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.5, 1.5, (count, arm.n))
    for j, kind in enumerate(arm.joint_types):
        if kind == "P":
            q[:, j] = np.abs(q[:, j]) + 0.3
    return q, rng.normal(size=(count, arm.n)), rng.normal(size=(count, arm.n))


def _load(code: str, tmp_path, name: str):
    path = tmp_path / f"{name}.py"
    path.write_text(code)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _relative_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


def _arms():
    arms = [load_arm(name) for name in library_arms()]
    rng = np.random.default_rng(2024)
    arms += [random_arm(rng, int(rng.integers(2, 7)), nice_angles=k % 2 == 0)
             for k in range(6)]
    return arms


@pytest.mark.parametrize("arm", _arms(), ids=lambda arm: f"{arm.name}-{arm.joint_types}")
@pytest.mark.slow
def test_rnea_code_is_pinocchios_inverse_dynamics(arm, tmp_path):
    model = derive(arm, "numeric")
    module = _load(render_python(model, rnea_program(model), "rnea", "forces"), tmp_path,
                   "rnea")
    q, qd, qdd = _samples(arm, 200, 7)
    expected = oracle_terms(arm, q, qd, qdd)["tau"]
    assert _relative_error(module.forces(q, qd, qdd), expected) < 1e-12


def test_rnea_against_the_wrong_oracle_fails():
    """Negative control: the oracle with link inertias left unmoved disagrees."""
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    q, qd, qdd = _samples(arm, 20, 8)
    namespace: dict = {}
    exec(compile(render_python(model, rnea_program(model), "rnea", "forces"), "rnea", "exec"),
         namespace)
    wrong = oracle_terms(arm, q, qd, qdd, move_inertia=False)["tau"]
    assert _relative_error(namespace["forces"](q, qd, qdd), wrong) > 1e-3


@pytest.mark.slow
def test_puma_exact_code_beats_opensymoros_count_and_codegen_picks_it():
    """Fewer than 378 mult and 329 add: OpenSYMORO's figure for the Stäubli RX-90."""
    program = force_program(derive(load_arm("puma560"), "numeric"))
    assert program.form == "rnea"
    assert program.ops.mul < 378 and program.ops.add < 329
    closed = program.alternatives["lagrange"]
    assert program.alternatives["rnea"] == program.ops.as_dict()
    assert program.ops.mul + program.ops.add < closed["mul"] + closed["add"]


def test_codegen_keeps_the_closed_form_where_it_is_cheaper():
    """The Stanford arm with its wrist fixed: the paper's closed form wins (42 vs 81 mult)."""
    arm = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    generated = generate(derive(arm, "numeric"), lang="c")
    assert generated.form == "lagrange"
    rnea = generated.alternatives["rnea"]
    assert rnea["mul"] + rnea["add"] > generated.ops["mul"] + generated.ops["add"]
    assert "recursive Newton-Euler" in generated.code  # the header names the alternative


def test_zero_propagation_drops_exact_zeros():
    """Joint 1 of the PUMA turns about gravity: sin and cos of q1 never enter the code."""
    assignments, outputs = rnea_expressions(load_arm("puma560"))
    used = set().union(*(v.free_symbols for _, v in assignments),
                       *(o.free_symbols for o in outputs))
    assert not {str(s) for s in used} & {"S1", "C1"}
    assert all(o != 0 for o in outputs)


@pytest.mark.slow
def test_simplified_code_stays_in_the_closed_form():
    model = derive(load_arm("puma560"), "numeric")
    kept = [terms[:3] for terms in all_force_terms(model)]
    program = force_program(model, kept)
    assert program.form == "lagrange" and set(program.alternatives) == {"lagrange"}


@pytest.mark.slow
def test_a_model_with_edited_functions_is_not_replaced_by_newton_euler():
    """Negative control for the choice: a simplified model's functions are not the arm's, so
    its code must be the closed form of those functions, not the arm's exact dynamics."""
    model = derive(load_arm("stanford"), "numeric")
    edited = dataclasses.replace(model, D_i={i: 0 * v for i, v in model.D_i.items()},
                                 exact=False)
    program = force_program(edited)
    assert program.form == "lagrange" and "rnea" not in program.alternatives
