"""The generated base regressor against Pinocchio, in every language it is printed in.

`termscope codegen ARM --regressor` prints a function of (q, q̇, q̈) returning Y_B, n × N, with
F = Y_B β (β the base parameters' values it lists). The code is run as the user runs it
(Python imported, C compiled with gcc, MATLAB read statement by statement:
``tests/generated_code.py``) on random arms of every form, with bases, tools, rotors and
friction, and Y_B β compared with Pinocchio's inverse dynamics plus the arm's friction
(``tests/oracle.py``) within 1e-9 of max |τ|. The header's counts are recounted from the code.
So is ``codegen --regrouped``: F by Newton–Euler with the base parameters as constants, and
its operation count on the PUMA 560 with drives (≤ 275 mul / 190 add).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from generated_code import (
    count_python_ops,
    load_generated_python,
    run_generated_c,
    run_generated_matlab,
)
from oracle import oracle_terms
from random_arms import FORMS, random_arm, random_samples

from app.analysis.codegen import force_program
from app.analysis.regressor_code import generate_regressor, generate_regrouped
from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.model import derive

TOLERANCE = 1e-9
SEED = 20_261_225
GCC = shutil.which("gcc")
CASES = [(form, n) for form in FORMS for n in (1, 2, 3, 4, 6, 8)]


def case_arm(form: str, n: int) -> tuple[Arm, np.random.Generator]:
    rng = np.random.default_rng([SEED, FORMS.index(form), n])
    arm = random_arm(rng, n, form=form, nice_angles=n % 3 == 0, prismatic_first=n % 4 == 1,
                     base=n % 2 == 0, tool=n % 3 != 1, rotors=n % 2 == 1, friction=n % 4 < 2)
    return arm, rng


def _error(ours: np.ndarray, reference: np.ndarray) -> float:
    return float(np.abs(ours - reference).max() / max(1.0, float(np.abs(reference).max())))


@pytest.mark.parametrize(("form", "n"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 4 else []) for case in CASES])
def test_generated_python_regressor_gives_pinocchios_torques(form: str, n: int,
                                                              tmp_path: Path) -> None:
    arm, rng = case_arm(form, n)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    code = generate_regressor(arm, lang="python")
    Y = load_generated_python(code.code, tmp_path).termscope_regressor(q, qd, qdd)
    assert Y.shape == (20, arm.n, len(code.columns)) == (20, *code.shape)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    assert _error(Y @ np.array(code.values), tau) < TOLERANCE
    assert count_python_ops(code.code) == code.ops


@pytest.mark.skipif(GCC is None, reason="gcc is part of every machine here")
@pytest.mark.parametrize(("form", "n"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 3 else [])
    for case in CASES[::2]])
def test_generated_c_regressor_gives_pinocchios_torques(form: str, n: int,
                                                         tmp_path: Path) -> None:
    arm, rng = case_arm(form, n)
    q, qd, qdd = random_samples(rng, arm.n, 10)
    code = generate_regressor(arm, lang="c")
    width = len(code.columns)
    out = run_generated_c(GCC, code.code, arm.n, arm.n * width, q, qd, qdd, tmp_path,
                          function="termscope_regressor")
    Y = out.reshape(-1, arm.n, width)  # row-major
    assert _error(Y @ np.array(code.values), oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


@pytest.mark.parametrize(("form", "n"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 3 else [])
    for case in CASES[1::2]])
def test_generated_matlab_regressor_gives_pinocchios_torques(form: str, n: int) -> None:
    arm, rng = case_arm(form, n)
    q, qd, qdd = random_samples(rng, arm.n, 5)
    code = generate_regressor(arm, lang="matlab")
    assert f"out = zeros({arm.n}, {len(code.columns)});" in code.code
    out = run_generated_matlab(code.code, q, qd, qdd)
    Y = out.reshape(-1, len(code.columns), arm.n).transpose(0, 2, 1)  # column-major
    assert _error(Y @ np.array(code.values), oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


def test_header_names_the_columns_and_their_values(tmp_path: Path) -> None:
    arm = load_arm("planar_2r")
    code = generate_regressor(arm, lang="python")
    assert f"columns (base parameters): {', '.join(code.columns)}" in code.code
    assert f"operations: {code.ops['mul']} mul, {code.ops['add']} add" in code.code
    assert code.shape == (2, len(code.values))


def test_latex_is_refused_at_lang() -> None:
    with pytest.raises(FieldError) as error:
        generate_regressor(load_arm("planar_2r"), lang="latex")
    assert error.value.loc == ("lang",)


# ------------------------------------------------ F with the base parameters as constants


@pytest.mark.parametrize(("form", "n"), [
    pytest.param(*case, marks=[pytest.mark.slow] if case[1] >= 4 else []) for case in CASES])
def test_regrouped_forces_are_pinocchios(form: str, n: int, tmp_path: Path) -> None:
    """F by Newton–Euler with π* (β on the kept parameters, 0 elsewhere) is the exact F."""
    arm, rng = case_arm(form, n)
    q, qd, qdd = random_samples(rng, arm.n, 20)
    code = generate_regrouped(arm, lang="python")
    F = load_generated_python(code.code, tmp_path).termscope_forces(q, qd, qdd)
    assert _error(F, oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE
    assert count_python_ops(code.code) == code.ops


@pytest.mark.skipif(GCC is None, reason="gcc is part of every machine here")
@pytest.mark.slow
def test_regrouped_puma_is_cheaper_than_the_exact_newton_euler(tmp_path: Path) -> None:
    """PUMA 560 with its drives: ≤ 275 mul / 190 add with the base parameters as constants
    (the exact F's Newton–Euler with the standard parameters costs more), in C as well."""
    arm = load_arm("puma560")
    code = generate_regrouped(arm, lang="c")
    assert code.ops["mul"] <= 275 and code.ops["add"] <= 190
    exact = force_program(derive(arm, "numeric")).ops
    assert code.ops["mul"] + code.ops["add"] < exact.mul + exact.add
    q, qd, qdd = random_samples(np.random.default_rng(8), arm.n, 10)
    out = run_generated_c(GCC, code.code, arm.n, arm.n, q, qd, qdd, tmp_path)
    assert _error(out, oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


def test_regrouped_matlab(tmp_path: Path) -> None:
    arm, rng = case_arm("modified", 3)
    q, qd, qdd = random_samples(rng, arm.n, 5)
    code = generate_regrouped(arm, lang="matlab")
    out = run_generated_matlab(code.code, q, qd, qdd)
    assert _error(out, oracle_terms(arm, q, qd, qdd)["tau"]) < TOLERANCE


# ------------------------------------------ the regrouped F with β as inputs (identified)


def _c_with_beta(code: str, n: int, beta: np.ndarray, q, qd, qdd, folder: Path) -> np.ndarray:
    """Compile the generated C with a main that passes ``beta`` and run it on the samples."""
    import subprocess

    values = ", ".join(f"{x:.17g}" for x in beta)
    main = f"""
#include <stdio.h>
int main(void) {{
    const double beta[{len(beta)}] = {{{values}}};
    double q[{n}], qd[{n}], qdd[{n}], out[{n}];
    while (1) {{
        for (int i = 0; i < {n}; ++i) if (scanf("%lf", &q[i]) != 1) return 0;
        for (int i = 0; i < {n}; ++i) if (scanf("%lf", &qd[i]) != 1) return 1;
        for (int i = 0; i < {n}; ++i) if (scanf("%lf", &qdd[i]) != 1) return 1;
        termscope_forces(q, qd, qdd, beta, out);
        for (int i = 0; i < {n}; ++i) printf("%.17g ", out[i]);
        printf("\\n");
    }}
}}
"""
    source, binary = folder / "beta.c", folder / "beta"
    source.write_text(code + main)
    subprocess.run([GCC, "-std=c99", "-O2", "-Wall", "-Werror", str(source), "-o", str(binary),
                    "-lm"], check=True, capture_output=True, text=True)
    lines = [" ".join(f"{x:.17g}" for x in np.concatenate(row)) for row in zip(q, qd, qdd)]
    run = subprocess.run([str(binary)], input="\n".join(lines) + "\n", check=True,
                         capture_output=True, text=True)
    return np.array([[float(x) for x in line.split()] for line in run.stdout.splitlines()])


@pytest.mark.parametrize(("form", "n"), [
    pytest.param("standard", 3, marks=pytest.mark.slow),
    pytest.param("modified", 4, marks=pytest.mark.slow), ("transform", 3)])
def test_regrouped_with_identified_beta_gives_the_torques(form: str, n: int,
                                                          tmp_path: Path) -> None:
    """β identified from Pinocchio's torques (Khalil's basis), passed to the generated F as
    its fourth argument, gives Pinocchio's torques on other states: Python, C, MATLAB."""
    from app.dynamics.identification import identify

    arm, rng = case_arm(form, n)
    q, qd, qdd = random_samples(rng, arm.n, 100)
    found = identify(arm, q, qd, qdd, oracle_terms(arm, q, qd, qdd)["tau"], basis="inertia")
    code = generate_regrouped(arm, lang="python", inputs=True, base=found.base)
    assert "beta: " + ", ".join(b.name for b in found.base.base) in code.code
    q, qd, qdd = random_samples(rng, arm.n, 10)
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    module = load_generated_python(code.code, tmp_path)
    assert _error(module.termscope_forces(q, qd, qdd, found.estimate), tau) < 1e-8
    assert count_python_ops(code.code) == code.ops
    if GCC is not None:
        c = generate_regrouped(arm, lang="c", inputs=True, base=found.base).code
        assert _error(_c_with_beta(c, arm.n, found.estimate, q, qd, qdd, tmp_path), tau) < 1e-8
    matlab = generate_regrouped(arm, lang="matlab", inputs=True, base=found.base).code
    lines = matlab.splitlines()
    lines[0] = lines[0].replace("(q, qd, qdd, beta)", "(q, qd, qdd)")
    for k, value in enumerate(found.estimate, 1):  # the harness passes q, qd, qdd only
        lines = [f"  beta{k} = {float(value)!r};" if line == f"  beta{k} = beta({k});" else line
                 for line in lines]
    assert _error(run_generated_matlab("\n".join(lines), q, qd, qdd), tau) < 1e-8
