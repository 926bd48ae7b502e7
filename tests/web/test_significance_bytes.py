"""A significance answer (``answers.significance_task``, both series forms) byte for byte the
same as a straightforward reference kept here: the compiled outputs from the joint variables
stacked as they were, each joint's terms gathered from them on their own, the summary of
``benchmarks/answer_before.py`` (one series hook call per series, Python loops, ``list.sort``),
and each series packed alone by the standard library's base64. Over several library arms and
motions, with and without a threshold and a workspace: the fast path (all terms at once, one
hook call for every series, no null scan of the answer) must give the very same bytes."""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
import orjson
import pytest

from app.analysis.error_bound import workspace_box
from app.analysis.motion import sample_motion
from app.analysis.report import simplified_summary
from app.analysis.significance import TermValues, significance_summary, term_layout, term_values
from app.arm_files import load_arm
from app.dynamics.actuators import coefficients, sign
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluator
from app.dynamics.model import DerivedModel, derive
from app.web.answers import (
    FLOAT32_MAX,
    encode,
    list_positions,
    significance_samples,
    significance_task,
    written,
)
from benchmarks import answer_before

MAX_BYTES = 16_000_000

# (arm, mode, motion): several joint types (stanford, scara, cylindrical: prismatic joints),
# every motion type, lists and scalars, angle text, a speed factor, a motion out of limits
CASES = [
    ("puma560", "symbolic", {"type": "sinusoid", "centre": 0, "amplitude": 0.5,
                             "frequency": 0.5, "duration": 2.0, "samples": 500}),
    ("puma560", "numeric", {"type": "quintic", "from": [0, 0, 0, 0, 0, 0],
                            "to": ["30deg", -0.4, 0.3, 1, -0.5, 2], "duration": 1.3,
                            "samples": 97, "speed": 1.7}),
    ("stanford", "symbolic", {"type": "spline", "via": [[0, 0, 0.4, 0, 0, 0],
                                                        [0.4, -0.3, 0.5, 0.2, 0.1, -0.2],
                                                        [0.1, 0.2, 0.45, -0.3, 0.4, 0.5]],
                              "times": [0, 0.6, 1.5], "samples": 64}),
    ("scara", "symbolic", {"type": "sinusoid", "centre": [0.1, -0.2, 0.1, 0.3],
                           "amplitude": [0.4, 0.3, 0.05, "20deg"], "frequency": [0.3, 0.7, 1, 2],
                           "phase": [0, "90deg", 1, 0], "duration": 3, "samples": 211}),
    ("planar_3r", "numeric", {"type": "samples", "t": [0, 0.2, 0.5, 0.9, 1.2],
                              "q": [[0, 0, 0], [0.1, 0.3, -0.2], [0.4, 0.2, 0.1],
                                    [0.2, -0.1, 0.5], [0, 0, 0]], "samples": 150}),
    ("cylindrical", "symbolic", {"type": "quintic", "from": [0, 0.2, 0.3], "to": [1, 0.5, 0.5],
                                 "duration": 0.8, "samples": 40}),
    ("iiwa7", "numeric", {"type": "sinusoid", "centre": 0, "amplitude": 0.3, "frequency": 0.8,
                          "duration": 1.5, "samples": 120}),
    ("puma560", "symbolic", {"type": "sinusoid", "centre": 0, "amplitude": 3.5,
                             "frequency": 0.4, "duration": 1, "samples": 50,
                             "on_limits": "warn"}),  # warnings in the answer
]

_models: dict[tuple[str, str], DerivedModel] = {}


def _model(name: str, mode: str) -> DerivedModel:
    if (name, mode) not in _models:
        _models[name, mode] = derive(load_arm(name), mode)
    return _models[name, mode]


# -- the reference ----------------------------------------------------------------------------
def _reference_outputs(model: DerivedModel, q: np.ndarray) -> np.ndarray:
    """The compiled routine's outputs, its inputs built as before: the joint variables one
    column each, stacked, then the parameters concatenated."""
    routine = evaluator(model).routine
    columns = []
    for index, variable in enumerate(model.params.variables):
        value = q[:, index] + variable.offset if variable.offset else q[:, index]
        columns += [np.sin(value), np.cos(value)] if variable.type == "R" else [value]
    table = model.input_values
    parameters = np.array([table[s] for s in routine.parameter_symbols], dtype=float)
    inputs = np.concatenate([np.stack(columns, axis=1),
                             np.broadcast_to(parameters, (len(q), len(parameters)))], axis=1)
    return np.asarray(routine.function(inputs)).reshape(len(q), -1)


def _reference_term_values(model: DerivedModel, samples: Any) -> TermValues:
    """Each joint's terms D·rate (Eq. 1, the drive's included) gathered on their own."""
    outputs = _reference_outputs(model, samples.q)
    N, n = outputs.shape[0], model.n
    qd, qdd = samples.qd, samples.qdd
    j, k = np.triu_indices(n)
    rates = np.concatenate([qdd, qd[:, j] * qd[:, k], np.ones((N, 1)), qd, sign(qd)], axis=1)
    drive = np.broadcast_to(coefficients(model.params).reshape(1, -1), (N, 3 * n))
    functions = np.concatenate([outputs, drive], axis=1)
    layout = term_layout(model)
    per_joint = [functions[:, o] * rates[:, r] * m for o, r, m in
                 zip(layout.output_index, layout.rate_index, layout.multiplicity)]
    F = np.stack([v.sum(axis=1) for v in per_joint], axis=1)
    return TermValues(layout.terms, per_joint, F, samples)


def _float32_or_64(values: np.ndarray) -> np.ndarray:
    if not np.isfinite(values).all():
        raise FieldError(("motion",), "the results are not finite (values too large?)")
    too_large = values.size and np.abs(values).max() > FLOAT32_MAX
    return values.copy() if too_large else values.astype(np.float32)


def _listed(values: np.ndarray) -> Any:
    """One series (or the rows of several) as the list form holds it."""
    if values.ndim == 2:
        return [_listed(row) for row in values]
    return _float32_or_64(values)


def _packed64(values: np.ndarray) -> dict[str, Any]:
    data = np.asarray(values, dtype="<f8")
    item = {"dtype": "float64", "base64": base64.b64encode(data.tobytes()).decode()}
    if data.ndim == 2:
        item["shape"] = list(data.shape)
    return item


def _packed(values: np.ndarray) -> Any:
    """One series (or the rows of several) packed alone."""
    if values.ndim == 2:
        return [_packed(row) for row in values]
    held = _float32_or_64(values)
    if held.dtype == np.float64:
        return _packed64(held)
    return {"dtype": "float32", "base64": base64.b64encode(held.astype("<f4").tobytes()).decode()}


def _reference_answer(model: DerivedModel, args: dict[str, Any], compact: bool) -> bytes:
    arm, threshold, workspace = model.arm, args["threshold"], args["workspace"]
    trajectory, samples = significance_samples(arm, args)  # the samples are not under test
    series = _packed if compact else _listed
    tv = _reference_term_values(model, trajectory)
    report = answer_before.significance_summary(tv, threshold, arm, series)
    rounded_t, rounded_q = (np.round(np.asarray(a, float), 10) for a in (trajectory.t,
                                                                         trajectory.q))
    report["t"], report["q"] = ((_packed64(rounded_t), _packed64(rounded_q)) if compact else
                                (rounded_t.tolist(), rounded_q.tolist()))
    if threshold is not None:
        box = workspace_box(arm, workspace) if workspace is not None else None
        simplified = simplified_summary(model, tv, threshold, samples, None, True, box)
        report["simplified"] = {**simplified, "F": [series(row) for row in simplified["F"]]}
    return orjson.dumps(report, option=orjson.OPT_SERIALIZE_NUMPY)


# -- the tests --------------------------------------------------------------------------------
@pytest.mark.parametrize("compact", [False, True], ids=["lists", "base64"])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_the_answer_is_the_reference_byte_for_byte(case: int, compact: bool) -> None:
    name, mode, motion = CASES[case]
    model = _model(name, mode)
    args = {"motion": motion, "threshold": None, "workspace": None, "max_bytes": MAX_BYTES,
            "series": "base64" if compact else "lists"}
    content = significance_task(model, args)
    assert content == _reference_answer(model, args, compact)
    if case == len(CASES) - 1:
        assert orjson.loads(content)["warnings"]  # the motion out of limits is said


@pytest.mark.parametrize("compact", [False, True], ids=["lists", "base64"])
@pytest.mark.parametrize(("name", "threshold", "workspace"), [
    ("planar_3r", 0.05, None),  # the simplified model along the motion
    ("scara", None, {"samples": 80, "seed": 3}),  # the workspace samples, no motion
    ("planar_2r", 0.02, {"samples": 40, "seed": 1}),  # both: the worst error over the box
])
def test_with_a_threshold_or_a_workspace_too(name: str, threshold: float | None,
                                             workspace: dict | None, compact: bool) -> None:
    model = _model(name, "numeric")
    motion = None if threshold is None else {"type": "sinusoid", "centre": 0.1,
                                             "amplitude": 0.4, "frequency": 0.6,
                                             "duration": 1.2, "samples": 90}
    args = {"motion": motion, "threshold": threshold, "workspace": workspace,
            "max_bytes": MAX_BYTES, "series": "base64" if compact else "lists"}
    assert significance_task(model, args) == _reference_answer(model, args, compact)


def test_a_number_not_finite_is_refused_though_every_series_is_finite() -> None:
    """Terms of 1e200: F and its kinds are finite (float64 past float32's range), but each
    term's RMS squares to infinity: the answer's encoding finds the null it would write."""
    model = _model("planar_3r", "numeric")
    samples = sample_motion(model.arm, CASES[4][2])
    tv = term_values(model, samples)
    huge = TermValues(tv.terms, [v * 1e200 for v in tv.values], tv.F * 1e200, samples)
    report = significance_summary(huge, None, model.arm)
    assert not np.isfinite(report["forces"][0]["terms"][0]["rms"])
    answer = written(report, compact=False)  # the series pass their own check
    with pytest.raises(FieldError, match="not finite"):
        encode(answer, "motion", MAX_BYTES)


def test_positions_not_finite_are_refused_in_the_list_form_too() -> None:
    with pytest.raises(FieldError, match="not finite"):
        list_positions(np.array([0.0, np.inf]))
