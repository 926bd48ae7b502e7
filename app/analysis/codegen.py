"""Generated code for the force equations (Eq. 1) or any single D function, fewest operations.

The pipeline, each step chosen to cut multiplications:

1. the exact (or simplified: kept terms only) F_i as a polynomial in S_i, C_i, d_i, q̇, q̈ with
   the parameters folded into one constant per monomial (numeric mode), rewritten in each
   basis and chopped of the round-off residues the rewriting leaves (``constants.py``);
2. greedy multivariate Horner factoring (``horner.py``), trying a few variable orders;
3. canonical constants (values equal within 1e-12 are one literal, ``constants.py``), then
   common-subexpression elimination over all outputs together (symengine's ``cse``), which
   also shares the sin/cos of each joint;
4. integer powers written as shared products (x² once, x⁴ = (x²)²);
5. printing with sympy's code printers (C, NumPy, Octave/MATLAB, LaTeX).

The operation counts are taken from the very sympy objects that are printed, with the rules
of ``app.dynamics.opcount`` (docs/operation-counts.md), plus the trig evaluations and the
additions of nonzero joint offsets in the prologue.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

import symengine as se
import sympy

from app.analysis.basis import Basis, BasisVariable, bases, joint_basis
from app.analysis.constants import canonical_constants, chop_residues
from app.analysis.horner import best_horner, polynomial
from app.analysis.rnea import rnea_expressions
from app.analysis.terms import Term, all_force_terms
from app.dynamics.actuators import sign_symbols
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, PerModel, parse_function_name, rate_symbols
from app.dynamics.opcount import OpCount, count_ops
from app.dynamics.printing import latex_name

Language = Literal["c", "python", "latex", "matlab"]
Form = Literal["lagrange", "rnea"]
FORM_LABELS: dict[str, str] = {"lagrange": "closed form (Eq. 1)",
                               "rnea": "recursive Newton-Euler"}
LANGUAGES: tuple[Language, ...] = ("c", "python", "latex", "matlab")


class CodegenError(FieldError):
    """Bad code-generation input at its field (``("lang",)``, ``("function",)``)."""


@dataclass(frozen=True)
class Program:
    """Straight-line code: inputs used, assignments, outputs, and what it costs."""

    inputs: list[tuple[str, str, BasisVariable | None]]  # (name, kind: sin, cos, length,
    #                                                     qd, qdd; the basis variable)
    assignments: list[tuple[sympy.Symbol, sympy.Expr]]
    outputs: list[sympy.Expr]
    output_names: list[str]
    ops: OpCount  # the body's and the prologue's (trig evaluations, offset additions)
    form: Form = "lagrange"  # the closed form (Eq. 1) or recursive Newton–Euler
    alternatives: dict[str, dict[str, int]] = field(default_factory=dict)
    """The counts of every form that was generated, by form (the exact F: both)."""


def force_polynomials(model: DerivedModel, kept: list[list[Term]] | None = None
                      ) -> list[se.Basic]:
    """F_i = Σ terms (all nonzero terms, or only ``kept``), expanded, numeric coefficients;
    in qd_i, qdd_i and sgn_i = sign(q̇_i) (the Coulomb terms)."""
    if model.mode != "numeric":
        raise ValueError("model: code generation needs the numeric model")  # a caller's bug
    qd, qdd = rate_symbols(model.n)
    sgn = sign_symbols(model.n)
    terms = kept if kept is not None else all_force_terms(model)
    forces = []
    for joint_terms in terms:
        total = se.Integer(0)
        for term in joint_terms:
            total += term.coefficient(model) * term.rate_expression(qd, qdd, sgn)
        forces.append(se.expand(total))
    return forces




def _expand_powers(assignments: list[tuple[se.Symbol, se.Basic]], outputs: list[se.Basic]
                   ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """Replace x**k (k ≥ 2) by shared products built by binary exponentiation."""
    powers: dict[tuple[se.Basic, int], se.Symbol] = {}
    extra: list[tuple[se.Symbol, se.Basic]] = []

    def power(base: se.Basic, k: int) -> se.Basic:
        if k == 1:
            return base
        key = (base, k)
        if key not in powers:
            half = power(base, k // 2)
            value = half * half if k % 2 == 0 else half * half * base
            name = se.Symbol(f"{base}_{k}" if base.is_Symbol else f"pw{len(powers)}")
            powers[key] = name
            extra.append((name, value))
        return powers[key]

    def rewrite(expr: se.Basic) -> se.Basic:
        if expr.is_Pow and expr.args[1].is_Integer and int(expr.args[1]) >= 2:
            return power(rewrite(expr.args[0]), int(expr.args[1]))
        if expr.is_Add or expr.is_Mul:
            args = [rewrite(a) for a in expr.args]
            return se.Add(*args) if expr.is_Add else se.Mul(*args)
        return expr

    new_assignments = []
    for name, value in assignments:
        rewritten = rewrite(value)
        new_assignments.extend(extra)
        extra.clear()
        new_assignments.append((name, rewritten))
    new_outputs = [rewrite(out) for out in outputs]
    return _drop_aliases(new_assignments + extra, new_outputs)


def _drop_aliases(assignments: list[tuple[se.Symbol, se.Basic]], outputs: list[se.Basic]
                  ) -> tuple[list[tuple[se.Symbol, se.Basic]], list[se.Basic]]:
    """Remove assignments of a bare symbol (x0 = S2_2), renaming their uses."""
    rename: dict[se.Basic, se.Basic] = {}
    kept = []
    for name, value in assignments:
        value = value.xreplace(rename) if rename else value
        if value.is_Symbol:
            rename[name] = value
        else:
            kept.append((name, value))
    return kept, [o.xreplace(rename) if rename else o for o in outputs]


def _products(expr: sympy.Expr) -> sympy.Expr:
    """x**k written as the product x*x*... that was counted (no pow() in the code)."""
    return expr.replace(lambda e: e.is_Pow and e.exp.is_Integer and e.exp > 1,
                        lambda e: sympy.Mul(*[e.base] * int(e.exp), evaluate=False))


def build_program(model: DerivedModel, polynomials: list[se.Basic], names: list[str], *,
                  search: int | None = None, basis: Basis | None = None,
                  quick: bool = False) -> Program:
    """Factor, share and count: the straight-line program computing ``polynomials``.

    ``polynomials`` are in the canonical joint variables, or in ``basis`` if given; without a
    basis every basis of ``bases(model)`` is tried and the cheapest program kept.
    ``search``: random Horner orders to try (``horner.best_horner``; None chooses by size);
    ``quick``: one factoring per basis, for interactive use.
    """
    if basis is not None:
        return _program_in(model, polynomials, names, basis, search, quick)
    candidates = [_program_in(model, [chop_residues(b.convert(p), p) for p in polynomials],
                              names, b, search, quick) for b in bases(model)]
    return min(candidates, key=lambda p: (p.ops.mul + p.ops.add, p.ops.trig))


def _program_in(model: DerivedModel, polynomials: list[se.Basic], names: list[str],
                basis: Basis, search: int | None, quick: bool = False) -> Program:
    qd, qdd = rate_symbols(model.n)
    variables = basis.symbols + qd + qdd + sign_symbols(model.n)
    factored = best_horner([polynomial(p, variables) for p in polynomials], variables, search,
                           quick=quick)
    replacements, reduced = se.cse(canonical_constants(factored))
    used = set().union(*(e.free_symbols for e in polynomials)) if polynomials else set()
    return _finish(model, basis, list(replacements), list(reduced), names, used)


def _finish(model: DerivedModel, basis: Basis, assignments: list[tuple[se.Symbol, se.Basic]],
            outputs: list[se.Basic], names: list[str], used: set,
            form: Form = "lagrange") -> Program:
    """Powers as shared products, sympy objects to print, their count plus the prologue's
    (trig evaluations, offset additions) for the inputs ``used``."""
    qd, qdd = rate_symbols(model.n)
    assignments, outputs = _expand_powers(assignments, outputs)
    sym_assign = [(sympy.Symbol(str(n)), _products(v._sympy_())) for n, v in assignments]
    sym_out = [_products(o._sympy_()) for o in outputs]
    body = count_ops([v for _, v in sym_assign] + sym_out, trig_symbols=[])
    inputs: list[tuple[str, str, BasisVariable | None]] = []
    prologue = OpCount()
    arguments_formed: set[tuple[int, ...]] = set()
    for variable in basis.variables:
        if variable.symbol not in used:
            continue
        inputs.append((str(variable.symbol), variable.kind, variable))
        if variable.joints not in arguments_formed:  # sin and cos share their argument
            arguments_formed.add(variable.joints)
            prologue += OpCount(0, variable.additions, 0)
        if variable.kind != "length":
            prologue += OpCount(0, 0, 1)
    inputs += [(str(s), "qd", None) for s in qd if s in used]
    inputs += [(str(s), "qdd", None) for s in qdd if s in used]
    # sign(q̇_i) of the Coulomb terms: a comparison, not counted (docs/operation-counts.md)
    inputs += [(str(s), "sgn", None) for s in sign_symbols(model.n) if s in used]
    return Program(inputs, sym_assign, sym_out, names, body + prologue, form)


def rnea_program(model: DerivedModel) -> Program:
    """F_1..F_n by the customised recursive Newton–Euler (``rnea.py``): its named values
    with constants made canonical, shared by CSE, then finished as the closed form is."""
    assignments, outputs = rnea_expressions(model.arm)
    return straight_line_program(model, assignments, outputs,
                                 [f"F{i}" for i in range(1, model.n + 1)])


def straight_line_program(model: DerivedModel, assignments: list[tuple[se.Symbol, se.Basic]],
                          outputs: list[se.Basic], names: list[str]) -> Program:
    """The program of ``outputs`` after the named ``assignments`` (a recursion's values: the
    Newton–Euler's, the regressor's), constants made canonical, shared by CSE, then finished
    as the closed form is (form "rnea")."""
    values = canonical_constants([v for _, v in assignments] + outputs)
    replacements, reduced = se.cse(values)
    count = len(assignments)
    named = list(replacements) + [(s, v) for (s, _), v in zip(assignments, reduced[:count])]
    used: set = set()
    for _, value in named:
        used |= value.free_symbols
    for out in reduced[count:]:
        used |= out.free_symbols
    return _finish(model, joint_basis(model), _topological(named), list(reduced[count:]),
                   names, used, "rnea")


def _topological(assignments: list[tuple[se.Symbol, se.Basic]]
                 ) -> list[tuple[se.Symbol, se.Basic]]:
    """The assignments ordered so each comes after those it uses (CSE's replacements first
    would use names assigned later)."""
    by_name = dict(assignments)
    done: set[se.Basic] = set()
    ordered: list[tuple[se.Symbol, se.Basic]] = []
    for name, _ in assignments:
        stack = [(name, False)]
        while stack:
            current, expanded = stack.pop()
            if current in done:
                continue
            if expanded:
                done.add(current)
                ordered.append((current, by_name[current]))
                continue
            stack.append((current, True))
            stack += [(s, False) for s in by_name[current].free_symbols
                      if s in by_name and s not in done]
    return ordered


def _cost(program: Program) -> tuple[int, int]:
    return program.ops.mul + program.ops.add, program.ops.trig


CLOSED_FORM_RATIO = 2
"""The closed form is generated beside Newton–Euler only when F's expanded form has at most
this many monomials per Newton–Euler operation: factoring and sharing never brought a library
arm's closed form below 0.6 operations per monomial (docs/operation-counts.md), so past it
the closed form cannot win, and factoring 10,000 monomials (iiwa7) costs seconds."""


def _closed_form_may_win(model: DerivedModel, recursive: Program) -> bool:
    """Whether the exact closed form is worth generating beside ``recursive``: the model is
    expanded (a dense arm's factored functions are never expanded for code) and F has at most
    :data:`CLOSED_FORM_RATIO` monomials per operation of Newton–Euler."""
    if model.representation != "expanded":
        return False
    monomials = sum(len(p.args) if p.is_Add else int(p != 0) for p in force_polynomials(model))
    return monomials <= CLOSED_FORM_RATIO * (recursive.ops.mul + recursive.ops.add)


def _force_program(model: DerivedModel, kept_key: tuple | None, quick: bool) -> Program:
    kept = None
    if kept_key is not None:
        kept = [list(terms) for terms in kept_key]
    if kept is not None or not model.exact:  # only the closed form can drop terms
        closed = build_program(model, force_polynomials(model, kept),
                               [f"F{i}" for i in range(1, model.n + 1)], quick=quick)
        return replace(closed, alternatives={"lagrange": closed.ops.as_dict()})
    recursive = rnea_program(model)
    if not _closed_form_may_win(model, recursive):
        return replace(recursive, alternatives={"rnea": recursive.ops.as_dict()})
    closed = build_program(model, force_polynomials(model),
                           [f"F{i}" for i in range(1, model.n + 1)], quick=quick)
    alternatives = {"lagrange": closed.ops.as_dict(), "rnea": recursive.ops.as_dict()}
    best = min((closed, recursive), key=_cost)  # ties: the closed form, listed first
    return replace(best, alternatives=alternatives)


# per model: the exact program and those of the last kept-term sets (a threshold slider)
_force_programs: PerModel[Program] = PerModel(_force_program, size=64)


def force_program(model: DerivedModel, kept: list[list[Term]] | None = None, *,
                  quick: bool = False) -> Program:
    """The program computing F_1..F_n (exact, or with only the ``kept`` terms); kept while
    the model lives."""
    key = None if kept is None else tuple(tuple(terms) for terms in kept)
    return _force_programs(model, key, quick)


def exact_force_counts(model: DerivedModel, *, quick: bool = False) -> dict[str, Any]:
    """The exact F's generated-code counts as the answers carry them: ``exact`` (the cheaper
    of the closed form and Newton–Euler), ``exact_form`` (which), ``exact_closed_form`` (the
    closed form's, Eq. 1: what a simplified model, terms dropped, is cut from; None where it
    was not generated, :func:`_closed_form_may_win`)."""
    exact = force_program(model, quick=quick)
    return {"exact": exact.ops.as_dict(), "exact_form": exact.form,
            "exact_closed_form": exact.alternatives.get("lagrange")}


def function_program(model: DerivedModel, name: str) -> Program:
    """The program computing one D function, e.g. "D11"."""
    try:
        parse_function_name(name, model.n)
    except ValueError as error:
        raise CodegenError(("function",), str(error)) from None
    return build_program(model, [model.function(name)], [name])


def force_ops(model: DerivedModel, kept: list[list[Term]] | None, *, quick: bool = False
              ) -> dict[str, int]:
    """{"mul", "add", "trig"} of the generated force code."""
    return force_program(model, kept, quick=quick).ops.as_dict()


# ----------------------------------------------------------------------------- printing


def _input_value(name: str, kind: str, variable: BasisVariable | None, rate, joint,
                 prefix: str = "", sign=None) -> str:
    """Source text of one input: a rate, the sign of a rate (``sign`` writes it), sin/cos of
    a (sum of) joint angle(s), or a length."""
    if variable is None:
        if kind == "sgn":  # sign(q̇_j), 0 at q̇_j = 0
            return sign(rate("qd", int(name[len(kind):])))
        return rate(kind, int(name[len(kind):]))
    argument = variable.argument(joint)
    return argument if kind == "length" else f"{prefix}{kind}({argument})"


def _input_c(name: str, kind: str, variable: BasisVariable | None) -> str:
    value = _input_value(name, kind, variable, lambda k, j: f"{k}[{j - 1}]",
                         lambda j: f"q[{j - 1}]", sign=lambda x: f"(double)(({x} > 0) - ({x} < 0))")
    return f"    const double {name} = {value};"


def render_c(model: DerivedModel, program: Program, header: str, function_name: str) -> str:
    """C99: ``void name(const double q[n], const double qd[n], const double qdd[n], out)``."""
    n = model.n
    lines = [f"/* {line} */" for line in header.splitlines()]
    lines += ["#include <math.h>", "",
              f"void {function_name}(const double q[{n}], const double qd[{n}], "
              f"const double qdd[{n}], double out[{len(program.outputs)}])", "{",
              "    (void)q; (void)qd; (void)qdd;"]
    lines += [_input_c(name, kind, variable) for name, kind, variable in program.inputs]
    lines += [f"    const double {n} = {sympy.ccode(v)};" for n, v in program.assignments]
    lines += [f"    out[{k}] = {sympy.ccode(o)};  /* {name} */"
              for k, (o, name) in enumerate(zip(program.outputs, program.output_names))]
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_python(model: DerivedModel, program: Program, header: str, function_name: str) -> str:
    """NumPy: vectorised over leading axes of q, qd, qdd (..., n)."""
    lines = [f"# {line}" for line in header.splitlines()]
    lines += ["import numpy as np", "", "", f"def {function_name}(q, qd, qdd):",
              '    """Returns an array (..., outputs)."""',
              "    q = np.asarray(q, float)",
              "    qd, qdd = np.asarray(qd, float), np.asarray(qdd, float)"]
    for name, kind, variable in program.inputs:
        value = _input_value(name, kind, variable, lambda k, j: f"{k}[..., {j - 1}]",
                             lambda j: f"q[..., {j - 1}]", prefix="np.",
                             sign=lambda x: f"np.sign({x})")
        lines.append(f"    {name} = {value}")
    printer = sympy.printing.numpy.NumPyPrinter()
    lines += [f"    {n} = {printer.doprint(v)}" for n, v in program.assignments]
    outs = ", ".join(f"np.broadcast_to({printer.doprint(o)}, q.shape[:-1])"
                     for o in program.outputs)
    lines.append(f"    return np.stack([{outs}], axis=-1)")
    return "\n".join(lines) + "\n"


def render_matlab(model: DerivedModel, program: Program, header: str, function_name: str) -> str:
    """MATLAB/Octave function file (1-based indices)."""
    lines = [f"function out = {function_name}(q, qd, qdd)"]
    lines += [f"  % {line}" for line in header.splitlines()]
    for name, kind, variable in program.inputs:
        value = _input_value(name, kind, variable, lambda k, j: f"{k}({j})", lambda j: f"q({j})",
                             sign=lambda x: f"sign({x})")
        lines.append(f"  {name} = {value};")
    lines += [f"  {n} = {sympy.octave_code(v)};" for n, v in program.assignments]
    lines.append(f"  out = zeros({len(program.outputs)}, 1);")
    lines += [f"  out({k + 1}) = {sympy.octave_code(o)};" for k, o in enumerate(program.outputs)]
    lines.append("end")
    return "\n".join(lines) + "\n"


def render_latex(model: DerivedModel, program: Program, header: str, function_name: str) -> str:
    """An align* block of the assignments and outputs."""
    names = {}
    for expr in [v for _, v in program.assignments] + program.outputs:
        for s in expr.free_symbols:
            names[s] = latex_name(s.name)
    rows = [f"{sympy.latex(n, symbol_names=names)} &= {sympy.latex(v, symbol_names=names)}"
            for n, v in program.assignments]
    rows += [f"{latex_name(name) if not name.startswith('F') else 'F_{' + name[1:] + '}'} &= "
             f"{sympy.latex(o, symbol_names=names)}"
             for o, name in zip(program.outputs, program.output_names)]
    lines = [f"% {line}" for line in header.splitlines()]
    lines += ["\\begin{align*}", " \\\\\n".join(rows), "\\end{align*}"]
    return "\n".join(lines) + "\n"


RENDERERS = {"c": render_c, "python": render_python, "matlab": render_matlab,
             "latex": render_latex}


@dataclass(frozen=True)
class GeneratedCode:
    """Source text and the operations it performs."""

    code: str
    ops: dict[str, int]
    language: str
    outputs: list[str]
    form: str = "lagrange"
    alternatives: dict[str, dict[str, int]] = field(default_factory=dict)
    error: dict | None = None  # a simplified model's worst error (error_bound.ErrorBound)
    note: str = ""  # why the exact model was generated where a simplified one was asked for


def generate(model: DerivedModel, *, lang: str = "c", function: str | None = None,
             kept: list[list[Term]] | None = None, polynomials: list[se.Basic] | None = None,
             basis: Basis | None = None, description: str = "") -> GeneratedCode:
    """Code in ``lang`` for one D function, or for F: exact, with only the ``kept`` terms, or
    given as (simplified) ``polynomials`` F_1..F_n."""
    if lang not in RENDERERS:
        raise CodegenError(("lang",), f"{lang!r} is not one of {', '.join(LANGUAGES)}")
    if function:
        program = function_program(model, function)
    elif polynomials is not None:
        program = build_program(model, polynomials, [f"F{i}" for i in range(1, model.n + 1)],
                                basis=basis)
    else:
        program = force_program(model, kept)
    simplified = kept is not None or polynomials is not None
    what = function or ("F, simplified" if simplified else "F, exact")
    ops = program.ops
    header = (f"termscope: {model.arm.name}, {what}{'; ' + description if description else ''}\n"
              f"operations: {ops.mul} mul, {ops.add} add, {ops.trig} trig"
              f" ({FORM_LABELS[program.form]})")
    others = [f"{FORM_LABELS[f]}: {o['mul']} mul, {o['add']} add, {o['trig']} trig"
              for f, o in program.alternatives.items() if f != program.form]
    if others:
        header += "\nnot chosen: " + "; ".join(others)
    name = f"termscope_{function}" if function else "termscope_forces"
    code = RENDERERS[lang](model, program, header, name)
    return GeneratedCode(code, ops.as_dict(), lang, program.output_names, program.form,
                         dict(program.alternatives))
