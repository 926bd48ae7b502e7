"""What a ``termscope worker`` runs for the RQ queue (app/web/queue.py), and the JSON its
payloads and answers cross Redis as (RQ's JSONSerializer; never pickles).

Each task is the in-process pool's own (:mod:`app.analysis.tasks`: ``derivation``, ``codegen``)
run on decoded JSON: arms as their file's JSON; models as node tables
(app/dynamics/serialize.py), but a factored model as its arm, its graph rebuilt
from it as the model's pickle does (a node table would expand every function, the work the
factored representation exists to avoid); sample and box arrays as lists of floats (``repr``
round-trips a float exactly, so the worker computes on the same numbers as the server). Every
progress message is appended to the RQ job's ``meta["events"]``, so the server relays each
stage, in order, as the local pool's pipe does. Bad input (a FieldError) and a failure of the
task are answered, not raised, so the API answers them as with the local pool (422 with the
field; 500 for a bug).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.error_bound import Box
from app.analysis.motion.sampling import Trajectory
from app.analysis.tasks import Progress, codegen, derivation
from app.dynamics.arm import Arm, arm_from_data
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, derive, numeric_model, with_arm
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


def _model(data: dict[str, Any] | None) -> DerivedModel | None:
    return None if data is None else model_from_json(data)


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists (JSON-able)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _progress() -> Progress:
    """A progress callback appending (fraction, stage) to the current RQ job's meta."""
    from rq import get_current_job

    current = get_current_job()

    def progress(fraction: float, stage: str) -> None:
        if current is not None:
            current.meta.setdefault("events", []).append([float(fraction), str(stage)])
            current.save_meta()

    return progress


def _answered(task: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    """The task's answer; bad input as ``input_error`` (its loc kept), a failure as ``error``
    (the local worker's "input" and "internal" kinds)."""
    try:
        return task()
    except FieldError as error:
        return {"input_error": {"loc": list(error.loc), "message": error.message,
                                "text": str(error)}}
    except Exception as error:  # reported to the job, as the local worker does
        return {"error": f"{type(error).__name__}: {error}"}


# -- derivation ---------------------------------------------------------------------------------
def derivation_payload(payload: dict[str, Any]) -> dict[str, Any]:
    """The JSON the worker gets for a derivation: the arm as its file's JSON, models as node
    tables."""
    arm = payload["arm"]
    return {"arm": arm.model_dump(mode="json") if isinstance(arm, Arm) else arm,
            "mode": payload["mode"], "describe": bool(payload.get("describe")),
            "numeric": bool(payload.get("numeric")),
            "symbolic": (model_json(payload["symbolic"]) if payload.get("symbolic")
                         else None),
            "unsymmetric": (model_json(payload["unsymmetric"])
                            if payload.get("unsymmetric") else None)}


def derivation_job(payload: dict[str, Any]) -> dict[str, Any]:
    """:func:`app.analysis.tasks.derivation` on the JSON payload; answers the models it derived
    (node tables; those it was given are not sent back), ``derived`` and ``description``."""
    def run() -> dict[str, Any]:
        given = {"arm": arm_from_data(payload["arm"]), "mode": payload["mode"],
                 "describe": payload["describe"], "numeric": bool(payload.get("numeric")),
                 "symbolic": _model(payload.get("symbolic")),
                 "unsymmetric": _model(payload.get("unsymmetric"))}
        result = derivation(given, _progress())
        return {"symbolic": None if given["symbolic"] else model_json(result["symbolic"]),
                "unsymmetric": (None if given["unsymmetric"] or result["unsymmetric"] is None
                                else model_json(result["unsymmetric"])),
                "derived": result["derived"], "description": _plain(result.get("description"))}

    return _answered(run)


def derivation_result(payload: dict[str, Any], answer: dict[str, Any]) -> dict[str, Any]:
    """The local task's result from the worker's answer: its models (or the ones the payload
    carried) re-based on the payload's arm, and the numeric model made here (milliseconds)."""
    arm: Arm = payload["arm"]
    symbolic = payload.get("symbolic") or model_from_json(answer["symbolic"])
    unsymmetric = payload.get("unsymmetric") or _model(answer.get("unsymmetric"))
    symbolic = with_arm(symbolic, arm)
    return {"symbolic": symbolic, "unsymmetric": unsymmetric,
            "numeric": numeric_model(symbolic, arm), "derived": bool(answer.get("derived")),
            "description": answer.get("description")}


# -- code generation ----------------------------------------------------------------------------
def _samples_to_data(samples: Any) -> dict[str, Any] | None:
    if samples is None:
        return None
    return {name: np.asarray(getattr(samples, name), dtype=float).tolist()
            for name in ("t", "q", "qd", "qdd")}


def _samples_from_data(data: dict[str, Any] | None) -> Trajectory | None:
    if data is None:
        return None
    t, q, qd, qdd = (np.asarray(data[name], dtype=float) for name in ("t", "q", "qd", "qdd"))
    n = len(data["q"][0]) if data["q"] else 0
    return Trajectory(t, q.reshape(len(t), n), qd.reshape(len(t), n), qdd.reshape(len(t), n))


def codegen_payload(payload: dict[str, Any]) -> dict[str, Any]:
    """The JSON the worker gets for code generation: the numeric model as a node table, the
    samples and the box as lists of floats, the options as they are."""
    box: Box | None = payload.get("box")
    return {"numeric": model_json(payload["numeric"]),
            "samples": _samples_to_data(payload.get("samples")),
            "box": None if box is None else {
                name: np.asarray(getattr(box, name), dtype=float).tolist()
                for name in ("low", "high", "velocity", "acceleration")},
            **{name: payload.get(name) for name in ("error", "threshold", "lang", "function")}}


def codegen_job(payload: dict[str, Any]) -> dict[str, Any]:
    """:func:`app.analysis.tasks.codegen` on the JSON payload; answers its result (JSON already)."""
    def run() -> dict[str, Any]:
        box = payload.get("box")
        given = {"numeric": model_from_json(payload["numeric"]),
                 "samples": _samples_from_data(payload.get("samples")),
                 "box": None if box is None else Box(*(np.asarray(box[name], dtype=float)
                                                       for name in ("low", "high", "velocity",
                                                                    "acceleration"))),
                 **{name: payload.get(name) for name in ("error", "threshold", "lang",
                                                         "function")}}
        return {"result": _plain(codegen(given, _progress()))}

    return _answered(run)


def codegen_result(payload: dict[str, Any], answer: dict[str, Any]) -> dict[str, Any]:
    return answer["result"]


@dataclass(frozen=True)
class RemoteTask:
    """How one task of the local pool runs on RQ: the function the worker calls (by name),
    the payload as JSON, and the local result from the worker's answer."""

    function: str
    payload: Callable[[dict[str, Any]], dict[str, Any]]
    result: Callable[[dict[str, Any], dict[str, Any]], Any]


REMOTE: dict[str, RemoteTask] = {
    "derivation": RemoteTask("app.web.queue_tasks.derivation_job", derivation_payload,
                             derivation_result),
    "codegen": RemoteTask("app.web.queue_tasks.codegen_job", codegen_payload, codegen_result),
}
"""The tasks that run on the queue's workers (``JobPool`` tasks not listed run locally)."""
