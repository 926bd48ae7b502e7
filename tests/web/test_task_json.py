"""The tasks as they cross Redis (app/web/queue_tasks.py): each task of
``app.analysis.tasks.TASKS``, written as JSON by its fields, sent through ``json`` and read back
by their types, runs in :func:`run_task` to the very answer the task gives on the objects
themselves — on a small arm, every field kind (arm, models, trajectory, box, tuples, options)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from app.analysis.error_bound import workspace_box
from app.analysis.motion import sample_motion
from app.analysis.tasks import (
    TASK_TYPES,
    TASKS,
    CodegenTask,
    DerivationTask,
    Derived,
    ExpressionsTask,
    IdentificationTask,
    SimulationTask,
    WorkedTask,
)
from app.arm_files import load_arm
from app.dynamics.model import derive, numeric_model
from app.web.queue_tasks import from_json, run_task, task_result, to_json

ARM = load_arm("planar_2r")
MOTION = {"type": "quintic", "from": "stretched", "to": "elbow", "duration": 1,
          "samples": 40}


def _tasks() -> dict[str, Any]:
    symbolic = derive(ARM, "symbolic")
    numeric = numeric_model(symbolic, ARM)
    samples = sample_motion(ARM, MOTION)
    return {
        "derivation": DerivationTask(ARM, "numeric", describe=True, symbolic=symbolic),
        "codegen": CodegenTask(numeric, "c", samples=samples, box=workspace_box(ARM, None),
                               threshold=0.05),
        "expressions": ExpressionsTask(symbolic, ["D11", "D1"], 1_000_000, ("functions",),
                                       "TERMSCOPE_MAX_ANSWER_BYTES"),
        "worked": WorkedTask(symbolic, "D12"),
        "identification": IdentificationTask(symbolic, {"noise": 0.01, "samples": 60,
                                                        "evaluations": 40}),
        "simulation": SimulationTask(ARM, numeric, MOTION, {"law": "pd-gravity",
                                                            "points": 20},
                                     thresholds=[0.1]),
    }


def _quiet(fraction: float, stage: str) -> None:
    pass


def _same(local: Any, remote: Any) -> None:
    if isinstance(local, Derived):
        # the derivation's wall time is the one field two runs do not share
        assert remote.derived == local.derived
        assert _timeless(remote.description) == _timeless(local.description)
        assert remote.description["seconds"] >= 0
        for name in ("symbolic", "unsymmetric", "numeric"):
            mine, theirs = getattr(local, name), getattr(remote, name)
            assert (mine is None) == (theirs is None)
            if mine is not None:  # the same functions, term for term
                assert [str(f) for _, f in mine.functions()] == \
                    [str(f) for _, f in theirs.functions()]
        return
    assert _close(json.loads(json.dumps(to_json(local))), remote)


def _timeless(description: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in description.items() if key != "seconds"}


def _close(mine: Any, theirs: Any) -> bool:
    """Equal, numbers to 1e-9 relative: a model read back from its node table builds its
    expressions anew, and a least-squares answer may differ in its last bits."""
    if isinstance(mine, dict):
        return isinstance(theirs, dict) and mine.keys() == theirs.keys() and all(
            _close(mine[k], theirs[k]) for k in mine)
    if isinstance(mine, list):
        return isinstance(theirs, list) and len(mine) == len(theirs) and all(
            _close(a, b) for a, b in zip(mine, theirs))
    if isinstance(mine, float) and isinstance(theirs, float):
        return mine == pytest.approx(theirs, rel=1e-9, abs=1e-300) or mine == theirs
    return mine == theirs


@pytest.mark.parametrize("name", sorted(TASKS))
def test_a_task_through_json_answers_as_the_task(monkeypatch, name):
    monkeypatch.setattr("app.web.queue_tasks._progress", lambda: _quiet)
    task = _tasks()[name]
    assert set(_tasks()) == set(TASKS) == set(TASK_TYPES)
    sent = json.loads(json.dumps(to_json(task)))
    read = from_json(TASK_TYPES[name], sent)
    assert type(read) is TASK_TYPES[name]
    answer = json.loads(json.dumps(run_task(name, sent)))
    assert set(answer) == {"result"}, answer
    _same(TASKS[name](task, _quiet), task_result(name, answer))


def test_arrays_and_tuples_come_back_as_themselves():
    task = _tasks()["codegen"]
    read = from_json(CodegenTask, json.loads(json.dumps(to_json(task))))
    for field in ("t", "q", "qd", "qdd"):
        mine, theirs = getattr(task.samples, field), getattr(read.samples, field)
        assert theirs.shape == mine.shape and np.array_equal(theirs, mine)  # bit for bit
    assert np.array_equal(read.box.low, task.box.low)
    expressions = from_json(ExpressionsTask, to_json(_tasks()["expressions"]))
    assert expressions.loc == ("functions",)
