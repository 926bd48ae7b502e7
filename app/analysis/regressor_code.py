"""Generated code for the base regressor: Y_B(q, q̇, q̈) with F = Y_B β.

The symbolic regressor (``app/dynamics/regressor.py``: Newton–Euler linear in the standard
parameters, with the arm's geometric numbers in place) restricted to the columns B of the base
parameters (``app/dynamics/base_parameters.py``): since every dependent column is Y_D = Y_B K,
Y π = Y_B (π_B + K π_D) = Y_B β. Its named values go through the same pipeline as the
recursive Newton–Euler of F (``codegen.rnea_program``): canonical constants, common
subexpressions shared over all n × N outputs, powers as products, sympy's printers, counted
with docs/operation-counts.md's rules.

The function takes (q, q̇, q̈) and returns the n × N matrix: NumPy ``(..., n, N)`` (vectorised
over leading axes), C ``out[n * N]`` row-major (out[i N + b] = Y_B[i][b]), MATLAB an n × N
matrix. The header lists the base parameters of the columns and the arm's values of them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace

import symengine as se

from app.analysis.basis import joint_basis
from app.analysis.codegen import RENDERERS, CodegenError, Program, _finish, _topological
from app.analysis.constants import canonical_constants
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
    assignments = live_assignments(assignments, outputs)
    values = canonical_constants([v for _, v in assignments] + outputs)
    replacements, reduced = se.cse(values)
    count = len(assignments)
    named = list(replacements) + [(s, v) for (s, _), v in zip(assignments, reduced[:count])]
    used: set = set()
    for _, value in named:
        used |= value.free_symbols
    for out in reduced[count:]:
        used |= out.free_symbols
    model = _stand_in(arm)
    names = [f"Y{i + 1}_{b.name}" for i in range(arm.n) for b in base.base]
    return _finish(model, joint_basis(model), _topological(named), list(reduced[count:]),
                   names, used, "rnea")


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
