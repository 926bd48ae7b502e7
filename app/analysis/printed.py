"""A function of a derived model as the API prints it: text, LaTeX, MathML, its collected form
and operation counts; and the printing of many, bounded in bytes.

Printing is the slow part of ``POST /api/expressions`` and of a report's equations (seconds
per function of a 6- or 7-joint arm in symbolic mode, 46 MB for all of the iiwa7's), so it runs
in a worker process of the job pool (app/analysis/tasks.py ``expressions``), under the job time
limit, and stops as soon as what it printed passes the byte limit it is given, rather than
printing all of it to refuse it after. Only the core is imported here: the worker imports this
module, and the views (app/web/views.py) memoise what it prints.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import orjson

from app.dynamics.collect import collect_on_parameters
from app.dynamics.errors import FieldError, Loc
from app.dynamics.model import DerivedModel
from app.dynamics.printing import as_latex, as_mathml, as_text
from app.dynamics.summary import function_ops


class TooLargeError(FieldError):
    """What was asked would be larger than its byte limit (``limit``, named by ``setting``):
    an answer 422 at ``loc``; a report to store, 413."""

    def __init__(self, loc: Loc, message: str, *, limit: int = 0, setting: str = "") -> None:
        super().__init__(loc, message)
        self.limit = limit
        self.setting = setting

    def __reduce__(self) -> tuple[Any, ...]:  # crosses the worker's pipe whole
        return (_too_large, (self.loc, self.message, self.limit, self.setting))


def _too_large(loc: Loc, message: str, limit: int, setting: str) -> TooLargeError:
    return TooLargeError(loc, message, limit=limit, setting=setting)


def collected_form(model: DerivedModel, expr: Any) -> dict[str, Any]:
    """The function collected on the model's parameter symbols (app.dynamics.collect)."""
    form = collect_on_parameters(expr, model.variables, model.params.symbols)
    return {"text": form.as_text(), "latex": form.as_latex(), "mathml": form.as_mathml(),
            "groups": form.mathml_pieces(), "terms": form.size}


def printed_function(model: DerivedModel, name: str) -> dict[str, Any]:
    """One function of ``model`` as text, LaTeX and MathML, collected, with its op counts."""
    expr = model.function(name)
    return {"text": as_text(expr), "latex": as_latex(expr), "mathml": as_mathml(expr),
            "collected": collected_form(model, expr), "ops": function_ops(model, expr)}


def printed_size(entry: dict[str, Any]) -> int:
    """Bytes of ``entry`` in a JSON answer."""
    return len(orjson.dumps(entry))


def print_functions(model: DerivedModel, names: list[str], *, max_bytes: int, loc: Loc,
                    setting: str, used: int = 0,
                    progress: Callable[[float, str], None] | None = None,
                    partial: bool = False) -> dict[str, dict[str, Any]]:
    """:func:`printed_function` of each name, in order; TooLargeError at ``loc`` as soon as
    ``used`` bytes and those printed pass ``max_bytes`` (the limit ``setting`` names), or with
    ``partial`` the ones printed before it (the rest left out: a report keeps what fits)."""
    printed: dict[str, dict[str, Any]] = {}
    total = used
    for index, name in enumerate(names):
        if progress is not None:
            progress(index / max(1, len(names)), f"printing {name}")
        entry = printed_function(model, name)
        total += printed_size(entry)
        if total > max_bytes and partial:
            break
        if total > max_bytes:
            raise TooLargeError(loc, (
                f"the functions printed would be over {max_bytes} bytes ({setting}): "
                f"{total / 1e6:.3g} MB after {index + 1} of {len(names)}; ask for fewer "
                "functions" + (", or numeric mode" if model.mode == "symbolic" else "")),
                limit=max_bytes, setting=setting)
        printed[name] = entry
    return printed
