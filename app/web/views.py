"""Plain-data views of a model that several routes and the reports share."""

from __future__ import annotations

from typing import Any

from app.dynamics.collect import collect_on_parameters
from app.dynamics.errors import FieldError
from app.dynamics.model import (
    DerivedModel,
    canonical_function_name,
    function_name,
    parse_function_name,
)
from app.dynamics.paper import paper_applies, paper_check
from app.dynamics.printing import as_latex, as_mathml, as_text
from app.dynamics.summary import function_ops
from app.dynamics.vocabulary import Mode
from app.dynamics.zeros import ZeroInfo, zero_names
from app.web.engine import Models, ModelService, values_key


def zero_table(info: dict[str, ZeroInfo], joint_types: str | None = None) -> dict[str, Any]:
    """``{"zero": [...], "reasons": {...}, "classes": {...}, "rests_on": {...}}`` as the CLI's
    ``zeros``; with ``"paper"`` (the paper's §4 list, found and missing, as ``zeros --paper``)
    when the arm has the Stanford arm's joint types."""
    names = zero_names(info)
    table: dict[str, Any] = {
        "zero": names, "reasons": {name: info[name].reason for name in names},
        "classes": {name: info[name].kind for name in names},
        "rests_on": {name: list(info[name].rests_on) for name in names}}
    if joint_types is not None and paper_applies(joint_types):
        table["paper"] = paper_check(names)
    return table


def function_names(models: Models, names: list[str] | None, field: str = "functions"
                   ) -> list[str]:
    """The requested function names checked (FieldError naming the entry), or all of them."""
    n = models.arm.n
    if names is None:
        return [function_name(indices) for indices, _ in models.symbolic.functions()]
    for index, name in enumerate(names):
        try:
            parse_function_name(name, n)
        except ValueError as error:
            if field == "functions":  # a list
                raise FieldError((field, index), str(error)) from None
            raise FieldError((field,), str(error)) from None
    return list(dict.fromkeys(names))


def expression(engine: ModelService, models: Models, mode: Mode, name: str,
               zeros: dict[str, ZeroInfo]) -> dict[str, Any]:
    """One function as text, LaTeX and MathML, with its zero class and op counts (memoised)."""
    model = models.model(mode)
    # D21 is D12, D132 is D123: printed once
    same = canonical_function_name(parse_function_name(name, models.arm.n))
    key = ("expression", mode, engine.structure(models.arm),
           values_key(models.arm) if mode == "numeric" else "", same)

    def compute() -> dict[str, Any]:
        expr = model.function(name)
        return {"text": as_text(expr), "latex": as_latex(expr), "mathml": as_mathml(expr),
                "collected": collected_form(model, expr), "ops": function_ops(model, expr)}

    printed = engine.memo(key, compute)
    info = zeros[name]
    return {**printed, "zero": info.zero, "class": info.kind, "reason": info.reason}


def collected_form(model: DerivedModel, expr: Any) -> dict[str, Any]:
    """The function collected on the model's parameter symbols (app.dynamics.collect)."""
    form = collect_on_parameters(expr, model.variables, model.params.symbols)
    return {"text": form.as_text(), "latex": form.as_latex(), "mathml": form.as_mathml(),
            "groups": form.mathml_pieces(), "terms": form.size}


def expressions(engine: ModelService, models: Models, mode: Mode, names: list[str] | None
                ) -> dict[str, dict[str, Any]]:
    """Several functions by name (all when ``names`` is None)."""
    chosen = function_names(models, names)
    zeros = engine.zeros(models, mode)
    return {name: expression(engine, models, mode, name, zeros) for name in chosen}


def report_computed(engine: ModelService, models: Models, mode: Mode) -> dict[str, Any]:
    """What a report shows that the server derives itself: the zero map, the exact nonzero
    functions (i ≤ j, j ≤ k) in MathML with their op counts. Memoised per arm and mode."""
    arm = models.arm
    key = ("report", mode, engine.structure(arm), values_key(arm) if mode == "numeric" else "")

    def compute() -> dict[str, Any]:
        zeros = engine.zeros(models, mode)
        equations = {}
        for indices, _ in models.model(mode).functions():
            name = function_name(indices)
            if zeros[name].zero or name != canonical_function_name(indices):
                continue  # one of D12, D21 (and of D123, D132)
            entry = expression(engine, models, mode, name, zeros)
            equations[name] = {"mathml": entry["mathml"], "text": entry["text"],
                               "collected": entry["collected"], "ops": entry["ops"]}
        return {"n": arm.n, "joint_types": arm.joint_types, "mode": mode,
                "zeros": zero_table(zeros), "classes": {k: v.kind for k, v in zeros.items()},
                "equations": equations}

    return engine.memo(key, compute)
