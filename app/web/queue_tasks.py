"""What a ``termscope worker`` runs for the RQ queue (app/web/queue.py), and the JSON its
tasks and answers cross Redis as (RQ's JSONSerializer; never pickles).

Every task of :data:`app.analysis.tasks.TASKS` runs there as :func:`run_task`, the one
function the workers accept (:func:`app.web.queue.registered_job_class`): the job names the
task, and its dataclass (``TASK_TYPES``) is written field by field by :func:`to_json` and read
back by its fields' types by :func:`from_json` — an arm as its file's JSON, a model as a node
table (app/dynamics/serialize.py; a factored model as its arm, its graph rebuilt from it as
its pickle does: a node table would expand every function, the work the factored
representation exists to avoid), arrays as lists of floats (``repr`` round-trips a float
exactly, so the worker computes on the same numbers as the server). Every progress message is
appended to the RQ job's ``meta["events"]``, so the server relays each stage, in order, as the
local pool's queue does. Bad input (a FieldError) and a failure of the task are answered, not
raised, so the API answers them as with the local pool (422 with the field; 500 for a bug).
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.tasks import TASK_TYPES, TASKS, Progress
from app.dynamics.arm import Arm, arm_from_data
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, derive
from app.dynamics.serialize import model_from_data, model_to_data


def model_json(model: DerivedModel) -> dict[str, Any]:
    """``model`` as JSON: a node table (:func:`model_to_data`), or for a factored model its
    arm, mode and timings (``{"factored": ...}``), as its pickle carries it."""
    if model.factored_graph is None:
        return model_to_data(model)
    return {"factored": {"arm": model.arm.model_dump(mode="json"), "mode": model.mode,
                         "seconds": model.seconds, "timings": dict(model.timings),
                         "reason": model.representation_reason}}


def model_from_json(data: Any) -> DerivedModel:
    """The model of :func:`model_json`'s JSON: decoded from its node table, or a factored
    model's graph rebuilt from its arm. ValueError (or the arm's FieldError) if it is
    neither."""
    if not (isinstance(data, dict) and "factored" in data):
        return model_from_data(data)
    factored = data["factored"]
    if not (isinstance(factored, dict) and factored.get("mode") in ("symbolic", "numeric")
            and isinstance(factored.get("seconds"), int | float)
            and isinstance(factored.get("timings"), dict)
            and all(isinstance(v, int | float) for v in factored["timings"].values())):
        raise ValueError("factored: expected arm, mode, seconds and timings")
    model = derive(arm_from_data(factored.get("arm")), factored["mode"],
                   representation="factored")
    return dataclasses.replace(model, seconds=float(factored["seconds"]),
                               timings={str(k): float(v) for k, v in
                                        factored["timings"].items()},
                               representation_reason=str(factored.get("reason", "")))


def to_json(value: Any) -> Any:
    """``value`` as JSON: a dataclass by its fields, an arm as its file's JSON, a model by
    :func:`model_json`, numpy arrays and scalars as lists and numbers."""
    if isinstance(value, DerivedModel):
        return model_json(value)
    if isinstance(value, Arm):
        return value.model_dump(mode="json")
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def from_json(kind: Any, data: Any) -> Any:
    """``data`` of :func:`to_json` read back as ``kind`` (a field's type: a dataclass, Arm,
    DerivedModel, an array, ``X | None``, a tuple; anything else as the JSON it is).
    ValueError, TypeError or KeyError (or the arm's FieldError) where it does not fit."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        if data is None:
            return None
        kind = next(arg for arg in typing.get_args(kind) if arg is not type(None))
    if kind is DerivedModel:
        return model_from_json(data)
    if kind is Arm:
        return arm_from_data(data)
    if kind is np.ndarray:
        return np.asarray(data, dtype=float)
    if isinstance(kind, type) and dataclasses.is_dataclass(kind):
        if not isinstance(data, dict):
            raise TypeError(f"{kind.__name__}: expected an object")
        hints = typing.get_type_hints(kind)
        return kind(**{f.name: from_json(hints[f.name], data[f.name])
                       for f in dataclasses.fields(kind) if f.name in data})
    if typing.get_origin(kind) is tuple:
        return tuple(data)
    return data


def _progress() -> Progress:
    """A progress callback appending (fraction, stage) to the current RQ job's meta."""
    from rq import get_current_job

    current = get_current_job()

    def progress(fraction: float, stage: str) -> None:
        if current is not None:
            current.meta.setdefault("events", []).append([float(fraction), str(stage)])
            current.save_meta()

    return progress


def run_task(name: str, payload: Any) -> dict[str, Any]:
    """The task ``name`` of TASKS on its JSON ``payload``, in a work horse: ``{"result"}``
    as JSON; bad input as ``input_error`` (its loc kept), a failure (an unknown task too) as
    ``error`` — the local worker's "input" and "internal" kinds."""
    try:
        task = from_json(TASK_TYPES[name], payload)
        return {"result": to_json(TASKS[name](task, _progress()))}
    except FieldError as error:
        return {"input_error": {"loc": list(error.loc), "message": error.message,
                                "text": str(error)}}
    except Exception as error:  # reported to the job, as the local worker does
        return {"error": f"{type(error).__name__}: {error}"}


def task_result(name: str, answer: dict[str, Any]) -> Any:
    """The local task's result from the worker's ``{"result"}``, read back as the type its
    function declares (a derivation's :class:`~app.analysis.tasks.Derived` with its models;
    a dict as the JSON it is)."""
    return from_json(typing.get_type_hints(TASKS[name])["return"], answer["result"])


@dataclass(frozen=True)
class RemoteTask:
    """How one task of the local pool runs on RQ: the function the worker calls (by name),
    its arguments from the payload, and the local result from the worker's answer."""

    function: str
    arguments: Callable[[Any], tuple[Any, ...]]
    result: Callable[[Any], Any]


REMOTE: dict[str, RemoteTask] = {
    name: RemoteTask("app.web.queue_tasks.run_task",
                     lambda payload, name=name: (name, to_json(payload)),
                     lambda answer, name=name: task_result(name, answer))
    for name in TASKS}
"""The tasks that run on the queue's workers: every registered one (a JobPool task not
listed, such as a test's own, runs locally)."""
