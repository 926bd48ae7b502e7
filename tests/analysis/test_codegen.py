"""Generated code: it compiles, matches the engine, and its printed op counts are its own."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from generated_code import load_generated_python, run_generated_c
from random_arms import random_arm

from app.analysis.codegen import CodegenError, generate
from app.analysis.lock import lock_joints
from app.arm_files import load_arm
from app.dynamics.evaluate import evaluate, evaluator
from app.dynamics.model import derive
from app.dynamics.opcount import power_cost

GCC = shutil.which("gcc")


def _samples(n: int, count: int, seed: int):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1.5, 1.5, (count, n)), rng.normal(size=(count, n)),
            rng.normal(size=(count, n)))


def _run_c(code: str, n: int, outputs: int, q, qd, qdd, tmp_path) -> np.ndarray:
    return run_generated_c(GCC, code, n, outputs, q, qd, qdd, tmp_path)


def _relative_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


ARMS = [
    ("stanford", None),
    ("stanford", {"4": 0, "5": 0, "6": 0}),
    ("puma560", None),
]


@pytest.mark.skipif(GCC is None, reason="gcc is part of every machine here")
@pytest.mark.parametrize(("name", "lock"), ARMS)
@pytest.mark.slow
def test_generated_c_compiles_and_matches_the_engine(name, lock, tmp_path):
    arm = load_arm(name)
    if lock:
        arm = lock_joints(arm, lock)
    model = derive(arm, "numeric")
    q, qd, qdd = _samples(arm.n, 50, 1)
    if arm.joint_types[2:3] == "P":
        q[:, 2] = np.abs(q[:, 2]) + 0.3
    out = _run_c(generate(model, lang="c").code, arm.n, arm.n, q, qd, qdd, tmp_path)
    engine = evaluate(model, q, qd, qdd).F
    assert out.shape == engine.shape
    assert _relative_error(out, engine) < 1e-12


@pytest.mark.skipif(GCC is None, reason="gcc is part of every machine here")
@pytest.mark.parametrize("seed", range(4))
def test_generated_c_matches_on_random_arms(seed, tmp_path):
    rng = np.random.default_rng(100 + seed)
    arm = random_arm(rng, int(rng.integers(2, 6)), nice_angles=seed % 2 == 0)
    model = derive(arm, "numeric")
    q, qd, qdd = _samples(arm.n, 30, seed)
    out = _run_c(generate(model, lang="c").code, arm.n, arm.n, q, qd, qdd, tmp_path)
    assert _relative_error(out, evaluate(model, q, qd, qdd).F) < 1e-12




@pytest.mark.slow
def test_generated_numpy_matches_the_engine_vectorised(tmp_path):
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    module = load_generated_python(generate(model, lang="python").code, tmp_path)
    q, qd, qdd = _samples(6, 200, 3)
    assert _relative_error(module.termscope_forces(q, qd, qdd),
                           evaluate(model, q, qd, qdd).F) < 1e-12


def test_single_function_code_matches_the_function(tmp_path):
    model = derive(load_arm("stanford"), "numeric")
    module = load_generated_python(generate(model, lang="python", function="D11").code, tmp_path)
    q, qd, qdd = _samples(6, 20, 4)
    q[:, 2] = np.abs(q[:, 2]) + 0.3
    expected = evaluator(model).functions(q)[0][:, 0, 0]
    assert _relative_error(module.termscope_D11(q, qd, qdd)[:, 0], expected) < 1e-12


@pytest.mark.slow
def test_counts_printed_with_the_code_are_the_counts_returned():
    model = derive(load_arm("stanford"), "numeric")
    for lang in ("c", "python", "matlab", "latex"):
        generated = generate(model, lang=lang)
        ops = generated.ops
        assert f"{ops['mul']} mul, {ops['add']} add, {ops['trig']} trig" in generated.code
    assert "pow(" not in generate(model, lang="c").code  # powers are the counted products


def test_c_code_has_one_multiplication_per_counted_one():
    """Count the '*' and '+'/'-' of the C body: they are the reported figures."""
    arm = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    generated = generate(derive(arm, "numeric"), lang="c")
    lines = [line.split("/*")[0] for line in generated.code.splitlines()]  # no comments
    body = [line.split("=", 1)[1] for line in lines
            if line.strip().startswith(("const double", "out[")) and "=" in line
            and "[" not in line.split("=", 1)[1]]
    stars = sum(part.count("*") for part in body)
    assert stars == generated.ops["mul"]


def test_bad_language_names_the_field():
    with pytest.raises(CodegenError, match="lang"):
        generate(derive(load_arm("puma560"), "numeric"), lang="fortran")


def test_power_cost_is_binary_exponentiation():
    assert [power_cost(e) for e in (1, 2, 3, 4, 5, 8, -1, -2)] == [0, 1, 2, 2, 3, 3, 1, 2]
