"""The generated code against Pinocchio on every arm form and every output path.

What a control engineer takes away is the code `termscope codegen` prints, so that code — not
the engine it came from — is run and compared with an independent library: Pinocchio's
inverse dynamics (``tests/oracle.py`` builds its model from the arm file's fields; URDF robots
are read by ``pinocchio.buildModelFromUrdf`` itself). The random arms cover the three joint
forms (standard DH, modified DH, origin + axis), 1–8 joints, R/P mixes, generic and
right-angle twists and axes, bases (gravity re-expressed), tools, rotors and friction. Every
arm runs through the generated Python (NumPy); a seeded subset through the compiled C and the
MATLAB printer (read statement by statement, ``generated_code.run_generated_matlab``). The
tolerance is 1e-9 of max |τ|. The header's counts are recounted from the emitted code.

Negative controls: code generated for the arm without its base, without its tool, or read in
the other DH convention — what the generator before this test ignored — fails the comparison.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from generated_code import (
    count_python_ops,
    load_generated_python,
    run_generated_c,
    run_generated_matlab,
)
from oracle import model_terms, oracle_terms
from random_arms import (
    FORMS,
    ORACLE_CASES,
    check_cases_cover_every_form,
    oracle_case_arm,
    random_samples,
    relative_error,
)

from app.analysis.codegen import generate
from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.model import derive

TOLERANCE = 1e-9
SEED = 20_261_220
GCC = shutil.which("gcc")
DATA = Path(__file__).resolve().parents[1] / "data" / "urdf"

# (form, n, variant): every form with 1–8 joints, and a second arm of 2–6 joints; the variant
# picks right-angle or generic twists and which of base, tool, rotors and friction it carries
CASES = ORACLE_CASES
SUBSET = [case for k, case in enumerate(CASES) if k % 5 == 0]  # compiled C and MATLAB


def case_arm(form: str, n: int, variant: int) -> tuple[Arm, np.random.Generator]:
    """The random arm of one case and the generator its samples use (tests/random_arms.py)."""
    return oracle_case_arm(SEED, form, n, variant)


_error = relative_error


def _code(arm: Arm, lang: str) -> str:
    return generate(derive(arm, "numeric"), lang=lang).code


def test_cases_cover_every_form() -> None:
    """Each form with 1–8 joints, bases, tools, drives, generic and right angles, P joints."""
    check_cases_cover_every_form([case_arm(*case)[0] for case in CASES], CASES)
    assert {f for f, _, _ in SUBSET} == set(FORMS)


@pytest.mark.parametrize(("form", "n", "variant"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 6 else []) for case in CASES])
def test_generated_python_is_pinocchios_inverse_dynamics(form: str, n: int, variant: int,
                                                         tmp_path: Path) -> None:
    arm, rng = case_arm(form, n, variant)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    code = _code(arm, "python")
    module = load_generated_python(code, tmp_path)
    reference = oracle_terms(arm, q, qd, qdd)["tau"]
    assert _error(module.termscope_forces(q, qd, qdd), reference) < TOLERANCE


@pytest.mark.skipif(GCC is None, reason="gcc is part of every machine here")
@pytest.mark.parametrize(("form", "n", "variant"), SUBSET)
@pytest.mark.slow
def test_generated_c_is_pinocchios_inverse_dynamics(form: str, n: int, variant: int,
                                                    tmp_path: Path) -> None:
    arm, rng = case_arm(form, n, variant)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    out = run_generated_c(GCC, _code(arm, "c"), arm.n, arm.n, q, qd, qdd, tmp_path)
    assert _error(out, oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


@pytest.mark.parametrize(("form", "n", "variant"), SUBSET)
@pytest.mark.slow
def test_generated_matlab_is_pinocchios_inverse_dynamics(form: str, n: int,
                                                         variant: int) -> None:
    arm, rng = case_arm(form, n, variant)
    q, qd, qdd = random_samples(rng, arm.n, 10)
    out = run_generated_matlab(_code(arm, "matlab"), q, qd, qdd)
    assert _error(out, oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


@pytest.mark.parametrize(("form", "n", "variant"), SUBSET)
@pytest.mark.slow
def test_header_counts_are_the_emitted_codes(form: str, n: int, variant: int) -> None:
    """The op counts printed in the header are the operations of the emitted code."""
    arm, _ = case_arm(form, n, variant)
    generated = generate(derive(arm, "numeric"), lang="python")
    assert count_python_ops(generated.code) == generated.ops
    ops = generated.ops
    assert f"operations: {ops['mul']} mul, {ops['add']} add, {ops['trig']} trig" in generated.code


ROBOTS = {"ur5": None, "iiwa14": None, "panda": "panda_hand"}
LOCKED = {"panda": ("panda_finger_joint1", "panda_finger_joint2")}


def _urdf_reference(robot: str) -> pin.Model:
    model = pin.buildModelFromUrdf(str(DATA / f"{robot}.urdf"))
    if robot in LOCKED:
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in LOCKED[robot]],
                                      pin.neutral(model))
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    return model


@pytest.mark.parametrize("robot", list(ROBOTS))
@pytest.mark.parametrize("lang", ["python", "c"])
@pytest.mark.slow
def test_generated_code_of_urdf_robots_is_pinocchios(robot: str, lang: str,
                                                     tmp_path: Path) -> None:
    """The robots in tests/data/urdf, converted as `termscope convert` does, their code run
    against Pinocchio's own reading of the URDF (its damping and friction added: Pinocchio's
    rnea applies neither)."""
    if lang == "c" and GCC is None:
        pytest.skip("gcc is part of every machine here")
    arm = load_arm(DATA / f"{robot}.urdf", tip=ROBOTS[robot])
    model = _urdf_reference(robot)
    q, qd, qdd = random_samples(np.random.default_rng([SEED, len(robot)]), arm.n, 20)
    reference = (model_terms(model, q, qd, qdd)["tau"] + model.damping * qd
                 + model.friction * np.sign(qd))
    code = _code(arm, lang)
    if lang == "python":
        out = load_generated_python(code, tmp_path).termscope_forces(q, qd, qdd)
    else:
        out = run_generated_c(GCC, code, arm.n, arm.n, q, qd, qdd, tmp_path)
    assert _error(out, reference) < TOLERANCE


@pytest.mark.parametrize("change", ["base", "tool", "convention"])
def test_the_comparison_catches_what_was_ignored(change: str, tmp_path: Path) -> None:
    """Negative controls: the generated code of the arm without its base's rotation, without
    its tool, or read in the other convention disagrees with the oracle of the arm itself."""
    arm, rng = case_arm("modified", 5, 1)
    assert arm.base is not None and arm.tool is not None and arm.convention == "modified"
    wrong = arm.model_copy(update={"base": None} if change == "base" else {"tool": None}
                           if change == "tool" else {"convention": "standard"})
    q, qd, qdd = random_samples(rng, arm.n, 20)
    reference = oracle_terms(arm, q, qd, qdd)["tau"]
    right = load_generated_python(_code(arm, "python"), tmp_path, "right")
    assert _error(right.termscope_forces(q, qd, qdd), reference) < TOLERANCE
    module = load_generated_python(_code(wrong, "python"), tmp_path, "wrong")
    assert _error(module.termscope_forces(q, qd, qdd), reference) > 1e3 * TOLERANCE
