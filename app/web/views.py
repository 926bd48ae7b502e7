"""Plain-data views of a model that several routes and the reports share.

The printed functions (POST /api/expressions, a report's equations) are printed in a job of
the pool (app/analysis/printed.py: under the job time limit, bounded in bytes) and memoised here.
"""

from __future__ import annotations

from typing import Any

from starlette.concurrency import run_in_threadpool

from app.analysis.printed import printed_size
from app.analysis.tasks import ExpressionsTask
from app.dynamics.errors import FieldError, Loc
from app.dynamics.model import (
    canonical_function_name,
    function_name,
    parse_function_name,
)
from app.dynamics.paper import paper_applies, paper_check
from app.dynamics.vocabulary import Mode
from app.dynamics.zeros import ZeroInfo, zero_names
from app.web.engine import DerivationError, Models, ModelService, values_key, wait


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


def _printed_key(engine: ModelService, models: Models, mode: Mode, name: str) -> tuple:
    """The memo key of a printed function: D21 is D12, D132 is D123 (printed once); in
    symbolic mode the same for every arm of the structure."""
    return ("expression", mode, engine.structure(models.arm),
            values_key(models.arm) if mode == "numeric" else "", name)


def canonical(models: Models, name: str) -> str:
    """The name a function is printed under (D21 as D12, D132 as D123: the same function)."""
    return canonical_function_name(parse_function_name(name, models.arm.n))


async def printed(engine: ModelService, models: Models, mode: Mode, names: list[str], *,
                  max_bytes: int, loc: Loc, setting: str,
                  partial: bool = False) -> dict[str, dict[str, Any]]:
    """Each function of ``names`` (canonical names) printed (app/analysis/printed.py): those
    printed before from the memo, the others in one job of the pool, under the job time limit
    (TERMSCOPE_JOB_TIME_LIMIT), which stops once they pass ``max_bytes`` (TooLargeError at
    ``loc`` naming ``setting``; with ``partial``, those that fit). A FieldError at ``loc``
    when the time limit stops it."""
    found: dict[str, dict[str, Any]] = {}
    missing: list[str] = []
    used = 0
    for name in dict.fromkeys(names):
        entry = engine.remembered(_printed_key(engine, models, mode, name))
        if entry is None:
            missing.append(name)
        else:
            found[name] = entry
            used += printed_size(entry)
    if not missing:
        return found
    structure = engine.structure(models.arm)
    values = values_key(models.arm) if mode == "numeric" else ""
    job = engine.pool.submit("expressions", ExpressionsTask(
        models.model(mode), missing, max_bytes, tuple(loc), setting, used, partial),
        key=("expressions", mode, structure, values, tuple(missing), max_bytes, partial))
    try:
        await wait(job)
    except DerivationError:
        if job.input_error is not None:  # too large (TooLargeError), or a bad name
            raise job.input_error from None
        if job.error and "time limit" in job.error:
            raise FieldError(loc, (
                f"printing {len(missing)} functions stopped: the time limit of "
                f"{engine.pool.time_limit:g} s (TERMSCOPE_JOB_TIME_LIMIT) was reached; ask "
                "for fewer functions" + (", or numeric mode" if mode == "symbolic" else "")
                )) from None
        raise
    for name, entry in job.result.items():
        engine.remember(_printed_key(engine, models, mode, name), entry)
        found[name] = entry
    return found


async def expressions(engine: ModelService, models: Models, mode: Mode, names: list[str] | None,
                      *, max_bytes: int) -> dict[str, dict[str, Any]]:
    """Several functions by name (all when ``names`` is None) as text, LaTeX and MathML with
    their zero class and op counts; TooLargeError at ``functions`` once the printed functions
    pass ``max_bytes`` (TERMSCOPE_MAX_ANSWER_BYTES)."""
    chosen = function_names(models, names)
    zeros = await run_in_threadpool(engine.zeros, models, mode)
    same = {name: canonical(models, name) for name in chosen}
    done = await printed(engine, models, mode, list(same.values()), max_bytes=max_bytes,
                         loc=("functions",), setting="TERMSCOPE_MAX_ANSWER_BYTES")
    return {name: {**done[same[name]], "zero": zeros[name].zero, "class": zeros[name].kind,
                   "reason": zeros[name].reason} for name in chosen}


async def report_computed(engine: ModelService, models: Models, mode: Mode, *, max_bytes: int,
                          setting: str) -> dict[str, Any]:
    """What a report shows that the server derives itself: the zero map, the exact nonzero
    functions (i ≤ j, j ≤ k) in MathML with their op counts. Memoised per arm and mode; the
    printing (app/analysis/printed.py) in a job of the pool, in function order until the
    equations take half of ``max_bytes`` (the rest of the report keeps the other half): the
    ones past it are listed in ``equations_omitted`` with the limit ``setting``, so a large
    arm (the iiwa7's 46 MB of symbolic equations) is saved with what fits, not refused."""
    arm = models.arm
    key = ("report", mode, engine.structure(arm), values_key(arm) if mode == "numeric" else "")
    found = engine.remembered(key)
    if found is not None:
        return found
    zeros = await run_in_threadpool(engine.zeros, models, mode)
    names = []
    for indices, _ in models.model(mode).functions():
        name = function_name(indices)
        if not zeros[name].zero and name == canonical_function_name(indices):
            names.append(name)  # one of D12, D21 (and of D123, D132)
    done = await printed(engine, models, mode, names, max_bytes=max_bytes // 2, loc=("mode",),
                         setting=setting, partial=True)
    equations = {name: {"mathml": done[name]["mathml"], "text": done[name]["text"],
                        "collected": done[name]["collected"], "ops": done[name]["ops"]}
                 for name in names if name in done}
    computed = {"n": arm.n, "joint_types": arm.joint_types, "mode": mode,
                "zeros": zero_table(zeros), "classes": {k: v.kind for k, v in zeros.items()},
                "equations": equations}
    omitted = [name for name in names if name not in done]
    if omitted:
        computed["equations_omitted"] = {"names": omitted, "setting": setting,
                                         "limit": max_bytes}
    engine.remember(key, computed)
    return computed
