"""Generated code for the base regressor: Y_B(q, q̇, q̈) with F = Y_B β.

The symbolic regressor (``app/dynamics/regressor.py``: Newton–Euler linear in the standard
parameters, with the arm's geometric numbers in place) restricted to the columns B of the base
parameters (``app/dynamics/base_parameters.py``): since every dependent column is Y_D = Y_B K,
Y π = Y_B (π_B + K π_D) = Y_B β. Its named values go through the same pipeline as the
recursive Newton–Euler of F (``codegen.rnea_program``): canonical constants, common
subexpressions shared over all n × N outputs, powers as products, sympy's printers, counted
with docs/operation-counts.md's rules.

The same pipeline prints F itself with the base parameters as constants (``--regrouped``):
F = Y π* with π* = β on the parameters B are kept as and 0 on the others, so the recursive
Newton–Euler run with π* as the links' and drives' parameters computes F, and every
regrouped-away parameter is an exact zero that costs nothing (Khalil & Kleinfinger 1987:
the fewest operations of the inverse dynamics).

The regressor function takes (q, q̇, q̈) and returns the n × N matrix: NumPy ``(..., n, N)``
(vectorised over leading axes), C ``out[n * N]`` row-major (out[i N + b] = Y_B[i][b]),
MATLAB an n × N matrix. The header lists the base parameters of the columns and the arm's
values of them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import symengine as se

from app.analysis.codegen import RENDERERS, CodegenError, Program, straight_line_program
from app.analysis.rnea import LinkConstants, rnea_expressions
from app.dynamics.arm import Arm
from app.dynamics.base_parameters import BaseParameters, base_parameters
from app.dynamics.parameters import arm_parameters
from app.dynamics.regressor import Drives, live_assignments, regressor_expressions

REGRESSOR_LANGUAGES = ("c", "python", "matlab")
"""LaTeX is left out: an n × N matrix of named values is code, not a formula to read."""


def _stand_in(arm: Arm) -> SimpleNamespace:
    """What code generation's finishing and printing read of a model (its n and joint
    variables), without deriving Eq. 1: the regressor does not need it."""
    return SimpleNamespace(n=arm.n, params=arm_parameters(arm, "numeric"), arm=arm)


def regressor_program(arm: Arm, base: BaseParameters) -> Program:
    """The straight-line program of Y_B's n × N entries, row-major."""
    assignments, rows = regressor_expressions(arm, "numeric", base.drives)
    outputs = [rows[i][b] for i in range(arm.n) for b in base.independent]
    return _program(arm, live_assignments(assignments, outputs), outputs,
                    [f"Y{i + 1}_{b.name}" for i in range(arm.n) for b in base.base])


def _program(arm: Arm, assignments: list, outputs: list, names: list[str]) -> Program:
    """:func:`straight_line_program` on the stand-in model of ``arm``."""
    return straight_line_program(_stand_in(arm), assignments, outputs, names)


@dataclass(frozen=True)
class RegressorCode:
    """Source text of the base regressor, its operations, and the columns' parameters."""

    code: str
    ops: dict[str, int]
    language: str
    columns: list[str]
    values: list[float]
    shape: tuple[int, int]

    def as_dict(self) -> dict:
        return {"code": self.code, "ops": self.ops, "lang": self.language,
                "columns": self.columns, "values": self.values, "shape": list(self.shape)}


def generate_regressor(arm: Arm, *, lang: str = "c", drives: Drives = "arm",
                       base: BaseParameters | None = None) -> RegressorCode:
    """Code in ``lang`` of the base regressor Y_B of ``arm`` (module docstring)."""
    if lang not in REGRESSOR_LANGUAGES:
        raise CodegenError(("lang",), f"{lang!r}: the regressor is generated in "
                                      f"{', '.join(REGRESSOR_LANGUAGES)}")
    base = base or base_parameters(arm, drives)
    program = regressor_program(arm, base)
    n, width = arm.n, base.count
    ops = program.ops
    columns = [b.name for b in base.base]
    header = (f"termscope: {arm.name}, base regressor Y_B ({n} x {width}): F = Y_B beta\n"
              f"operations: {ops.mul} mul, {ops.add} add, {ops.trig} trig\n"
              f"columns (base parameters): {', '.join(columns)}\n"
              f"beta for this arm: {', '.join(f'{b.value:.10g}' for b in base.base)}")
    name = "termscope_regressor"
    if lang == "matlab":  # column-major: out(k) of an n x N matrix, k = i + (b - 1) n
        order = [i * width + b for b in range(width) for i in range(n)]
        program = replace(program, outputs=[program.outputs[k] for k in order],
                          output_names=[program.output_names[k] for k in order])
    code = RENDERERS[lang](_stand_in(arm), program, header, name)
    if lang == "python":
        last = code.rstrip("\n").rsplit("\n", 1)
        code = f"{last[0]}\n{last[1]}.reshape((*q.shape[:-1], {n}, {width}))\n"
    elif lang == "matlab":
        code = code.replace(f"out = zeros({n * width}, 1);", f"out = zeros({n}, {width});")
    return RegressorCode(code, ops.as_dict(), lang, columns, [b.value for b in base.base],
                         (n, width))


CHOP = 1e-13
"""Base-parameter values below this times the largest are round-off of an exact zero (a
product of inertia of the PUMA's link 3 regrouped to 4e-18): 0 in the constants."""


def beta_symbols(count: int) -> list[se.Symbol]:
    """beta1 … betaN: the base parameters as inputs of the generated code."""
    return [se.Symbol(f"beta{k}") for k in range(1, count + 1)]


def regrouped_constants(arm: Arm, base: BaseParameters, inputs: bool = False
                        ) -> list[LinkConstants]:
    """π* per joint as Newton–Euler takes it: m, MS, J about the origin (I_o = tr(Σ) 1 − Σ
    of the second moments Σ), the drive's (J_a, b, f); with ``inputs`` the kept parameters
    are the symbols beta1 … betaN (the regrouped ones stay exact zeros)."""
    star: list = [0.0] * len(base.standard)
    values = base.values
    largest = float(np.abs(values).max()) if values.size else 0.0
    for k, (column, value) in enumerate(zip(base.independent, values)):
        star[column] = (beta_symbols(base.count)[k] if inputs
                        else (0.0 if abs(value) <= CHOP * largest else float(value)))
    by_joint: list[dict] = [{} for _ in range(arm.n)]
    for parameter, value in zip(base.standard, star):
        by_joint[parameter.joint - 1][parameter.kind] = value
    out: list[LinkConstants] = []
    for entries in by_joint:

        def get(name: str, entries: dict = entries) -> Any:
            return entries.get(name, 0.0)

        if "XX" in entries:  # Khalil's basis: the inertia tensor's entries
            inertia = np.array([[get("XX"), get("XY"), get("XZ")],
                                [get("XY"), get("YY"), get("YZ")],
                                [get("XZ"), get("YZ"), get("ZZ")]], dtype=object)
            first, mass = np.array([get("MX"), get("MY"), get("MZ")], dtype=object), get("M")
        else:
            sigma = np.array([[get("Jxx"), get("Jxy"), get("Jxz")],
                              [get("Jxy"), get("Jyy"), get("Jyz")],
                              [get("Jxz"), get("Jyz"), get("Jzz")]], dtype=object)
            inertia = np.trace(sigma) * np.eye(3, dtype=object) - sigma
            first, mass = np.array([get("mx"), get("my"), get("mz")], dtype=object), get("m")
        out.append((mass, first, inertia, (get("Ja"), get("Bv"), get("Fc"))))
    return out


def regrouped_program(arm: Arm, base: BaseParameters, inputs: bool = False) -> Program:
    """F_1..F_n by Newton–Euler with the base parameters as the constants (π*), or as the
    inputs beta1 … betaN."""
    assignments, outputs = rnea_expressions(arm, regrouped_constants(arm, base, inputs))
    return _program(arm, assignments, outputs, [f"F{i}" for i in range(1, arm.n + 1)])


def generate_regrouped(arm: Arm, *, lang: str = "c", drives: Drives = "arm",
                       base: BaseParameters | None = None, inputs: bool = False
                       ) -> RegressorCode:
    """Code in ``lang`` of F_1..F_n with the base parameters of ``arm`` as constants, or
    (``inputs``) as a fourth argument beta[N] (identified values: ``termscope identify``),
    in the order of the header's list."""
    if lang not in REGRESSOR_LANGUAGES:
        raise CodegenError(("lang",), f"{lang!r}: the regrouped F is generated in "
                                      f"{', '.join(REGRESSOR_LANGUAGES)}")
    base = base or base_parameters(arm, drives, basis="inertia")
    program = regrouped_program(arm, base, inputs)
    ops = program.ops
    how = "inputs beta[k]" if inputs else "constants"
    header = (f"termscope: {arm.name}, F, exact, the {base.count} base parameters as "
              f"{how} (regrouped)\n"
              f"operations: {ops.mul} mul, {ops.add} add, {ops.trig} trig "
              f"(recursive Newton-Euler)")
    if inputs:
        header += "\nbeta: " + ", ".join(b.name for b in base.base)
    code = RENDERERS[lang](_stand_in(arm), program, header, "termscope_forces")
    if inputs:
        code = _beta_argument(code, lang, arm.n, base.count)
    return RegressorCode(code, ops.as_dict(), lang, [b.name for b in base.base],
                         [b.value for b in base.base], (arm.n, 1))


def _beta_argument(code: str, lang: str, n: int, count: int) -> str:
    """The generated function with a fourth argument beta (count values) and beta1 …
    betaN read from it, after the rates."""
    if lang == "python":
        code = code.replace("def termscope_forces(q, qd, qdd):",
                            "def termscope_forces(q, qd, qdd, beta):")
        read = "\n".join(f"    beta{k} = beta[..., {k - 1}]" for k in range(1, count + 1))
        anchor = "    qd, qdd = np.asarray(qd, float), np.asarray(qdd, float)\n"
        return code.replace(anchor, anchor + "    beta = np.asarray(beta, float)\n"
                            + read + "\n", 1)
    if lang == "c":
        code = code.replace(f"const double qdd[{n}], double out[",
                            f"const double qdd[{n}], const double beta[{count}], double out[")
        read = "\n".join(f"    const double beta{k} = beta[{k - 1}];"
                          for k in range(1, count + 1))
        anchor = "    (void)q; (void)qd; (void)qdd;\n"
        return code.replace(anchor, anchor + "    (void)beta;\n" + read + "\n", 1)
    code = code.replace("function out = termscope_forces(q, qd, qdd)",
                        "function out = termscope_forces(q, qd, qdd, beta)")
    lines = code.split("\n")
    at = next(k for k, line in enumerate(lines[1:], 1) if not line.startswith("  %"))
    read = [f"  beta{k} = beta({k});" for k in range(1, count + 1)]
    return "\n".join(lines[:at] + read + lines[at:])
