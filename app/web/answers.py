"""The numeric analyses' answers: computed in a thread of the HTTP process, encoded once.

Significance reports, speed sweeps and simplifications take milliseconds over a cached model
(PUMA 560, 500 samples: ~3 ms), bounded in size before they start (app/web/limits.py): they
run in at most :data:`ANALYSIS_THREADS` threads of the process that answers, so they neither
block the event loop nor cross a process boundary. More cores serve more requests through
more HTTP processes behind a proxy (docs/deployment.md), not through a pool of this one.
Seconds-long symbolic work (derivations, code, printing) goes to the job pool instead, where
a time limit can stop it.

Answers are encoded by orjson (docs/api-contract.md, "Encoding of the web answers"): the
force series of a significance report as float32 (:func:`plot_series`), every other number
as before.
"""

from __future__ import annotations

import asyncio
import math
import re
import time
import weakref
from collections.abc import Callable
from typing import Any

import anyio
import numpy as np
import orjson
import pybase64

from app.analysis.error_bound import workspace_box
from app.analysis.motion import sample_motion, workspace_samples
from app.analysis.report import significance_report
from app.analysis.significance import speed_sweep
from app.analysis.simplify import simplify_report
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel

ANALYSIS_THREADS = 1
"""Analyses at once in one HTTP process: they hold the GIL for most of their time, so a second
thread only takes turns with the first and with the event loop. Measured with
``python -m benchmarks.run web`` (2026-12-24 05:07–05:12 UTC, 2 cores, PUMA, 500 samples,
distinct motions, series as lists): with two threads 20 clients on one process answered 0.87 ×
one client's throughput at 3.47 ms of server CPU an answer, two processes 1.53 × (goal 1.6);
with one thread 1.01–1.18 × at 2.50–2.53 ms, two processes 1.66–1.77 ×."""

FLOAT32_MAX = float(np.finfo(np.float32).max)

# -- encoding ---------------------------------------------------------------------------------
def _peak(array: np.ndarray) -> float:
    """max |value| of ``array``; FieldError (at ``motion``) when a value is not finite (one
    reduction checks both: the peak is NaN or infinite exactly when a value is)."""
    peak = float(np.abs(array).max()) if array.size else 0.0
    if not math.isfinite(peak):
        raise FieldError(("motion",), "the results are not finite (values too large?)")
    return peak


def plot_series(values: np.ndarray) -> Any:
    """A force series as the API sends it: float32 (orjson writes the shortest decimal that
    reads back to the same float32: at most 9 significant digits, relative rounding
    ≤ 6e-8), float64 where a value is beyond float32's range. FieldError (at ``motion``) when
    a value is not finite. A 2-D
    ``values`` is several series, one per row (a list of them, each decided alone)."""
    array = np.asarray(values, dtype=np.float64)
    peak = _peak(array)
    if array.ndim == 2:
        if peak > FLOAT32_MAX:  # some row beyond float32: each row decides for itself
            return [plot_series(row) for row in array]
        return list(array.astype(np.float32))  # each row a C-contiguous view
    if peak > FLOAT32_MAX:
        return np.ascontiguousarray(array)
    return array.astype(np.float32)


SERIES_ENCODINGS = ("lists", "base64")
"""How a significance answer's series are written (the request's ``series``): JSON lists of
numbers (the default), or each series packed in one string (:func:`packed`)."""


def packed(array: np.ndarray) -> dict[str, Any]:
    """A series in a compact form: ``{"dtype": "float32" | "float64", "base64": ...}``, the
    base64 of its values little-endian, with ``"shape": [rows, columns]`` for a 2-D array
    (rows one after another). Decoded, the very numbers of the list form: JSON's decimal of a
    float32 reads back to the same float32, of a float64 to the same float64."""
    dtype = "<f4" if array.dtype == np.float32 else "<f8"
    data = np.ascontiguousarray(array, dtype=dtype).tobytes()
    item: dict[str, Any] = {"dtype": "float32" if dtype == "<f4" else "float64",
                            "base64": pybase64.b64encode_as_string(data)}
    if array.ndim == 2:
        item["shape"] = list(array.shape)
    return item


def packed_series(values: np.ndarray) -> Any:
    """:func:`plot_series`, each series packed (``series: "base64"``): the same float32 (or
    float64 beyond float32's range) and the same FieldError for a value not finite. Rows of
    float32 are cut from one buffer (one conversion per joint, not per series)."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 2 or not array.size or _peak(array) > FLOAT32_MAX:
        held = plot_series(array)
        return [packed(row) for row in held] if isinstance(held, list) else packed(held)
    data = memoryview(array.astype("<f4").tobytes())  # every row float32, as plot_series
    step = 4 * array.shape[1]
    return [{"dtype": "float32", "base64": pybase64.b64encode_as_string(data[at: at + step])}
            for at in range(0, len(data), step)]


def finite_numbers(values: np.ndarray) -> np.ndarray:
    """``values`` when every one is finite, else FieldError (at ``motion``): the check of the
    significance report's numbers (``significance_summary``'s ``check``) and of t and q."""
    if not np.isfinite(values).all():
        raise FieldError(("motion",), "the results are not finite (values too large?)")
    return values


def packed_positions(values: np.ndarray) -> dict[str, Any]:
    """t or q (rounded to 10 decimals) packed as float64 (``series: "base64"``); FieldError
    (at ``motion``) when a value is not finite."""
    return packed(finite_numbers(np.asarray(values, dtype=np.float64)))


def list_positions(values: np.ndarray) -> np.ndarray:
    """t or q as they are: orjson writes a float64 array as the lists ``tolist`` would give,
    byte for byte, without making a Python float of each number; FieldError (at ``motion``)
    when a value is not finite (orjson would write it null)."""
    return finite_numbers(values)


_NULLABLE = re.compile(rb'"(?:threshold|simplified|velocity_to_gravity|velocity_to_inertia'
                       rb'|error|ops|workspace)":null\Z')
_KEY_WINDOW = 32  # bytes before a null that hold the longest nullable key and its quotes


def _unexpected_null(content: bytes) -> bool:
    """A null in ``content`` that is not the value of a key that may be null: each null
    found (bytes.find: a few per answer) is checked against the keys just before it, where a
    regular expression over the whole answer (400 kB) cost more than orjson's encoding."""
    at = content.find(b"null")
    while at != -1:
        if not _NULLABLE.search(content, max(0, at - _KEY_WINDOW), at + 4):
            return True
        at = content.find(b"null", at + 4)
    return False


def _finite(item: Any) -> bool:
    stack = [item]
    while stack:
        item = stack.pop()
        if isinstance(item, float):
            if not math.isfinite(item):
                return False
        elif isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, np.ndarray) and item.dtype.kind == "f" and \
                not np.isfinite(item).all():
            return False
    return True


def encode(result: Any, root: str, max_bytes: int, *, checked: bool = False) -> bytes:
    """``result`` as JSON bytes (orjson; numpy arrays as lists). FieldError at ``root`` when a
    number is not finite (orjson writes those as null: a null anywhere but after a key that
    may be null is checked by a walk of ``result``) or the answer is over ``max_bytes``
    (TERMSCOPE_MAX_ANSWER_BYTES). ``checked``: every number of ``result`` was found finite
    where it was made (a significance report without a simplified model: its series,
    positions and ``check`` hooks), so any null is a None and the answer is not scanned."""
    content = orjson.dumps(result, option=orjson.OPT_SERIALIZE_NUMPY)
    if not checked and _unexpected_null(content) and not _finite(result):
        raise FieldError((root,), "the results are not finite (values too large?)")
    if len(content) > max_bytes:
        raise FieldError((root,), f"the answer is {len(content) / 1e6:.3g} MB, over the limit "
                                  f"of {max_bytes} bytes (TERMSCOPE_MAX_ANSWER_BYTES): ask for "
                                  "fewer samples")
    return content


# -- the tasks (in a thread of the HTTP process) ------------------------------------------------
def significance_task(model: DerivedModel, args: dict[str, Any]) -> bytes:
    """POST /api/significance: the report of ``model`` along ``args["motion"]``, or over the
    workspace samples when no motion is given (paper §3–5: "without making any assumption on
    the motion"), with the simplified model at ``threshold`` over ``workspace`` when asked."""

    trajectory, samples = significance_samples(model.arm, args)
    workspace = args["workspace"]
    # the (seconds-long) box search only when a workspace is asked for: the page's threshold
    # slider sends none and gets the error along the motion
    box = workspace_box(model.arm, workspace) if workspace is not None else None
    report = significance_report(model, trajectory, threshold=args["threshold"],
                                 workspace=samples, box=box)
    compact = args.get("series", "lists") == "base64"
    return encode(written(report, compact), "motion", args["max_bytes"])


def significance_samples(arm: Any, args: dict[str, Any]) -> tuple[Any, Any]:
    """The samples a significance report ranks along (the motion's, else the workspace's) and
    those its simplified model's accuracy is measured over (with a threshold: the
    workspace's; else None)."""
    threshold, workspace = args["threshold"], args["workspace"]
    if args["motion"] is None:
        trajectory = workspace_samples(arm, workspace)
        return trajectory, (trajectory if threshold is not None else None)
    trajectory = sample_motion(arm, args["motion"])
    return trajectory, (workspace_samples(arm, workspace) if threshold is not None else None)


def written(report: dict[str, Any], compact: bool) -> dict[str, Any]:
    """A significance report as the API writes it: its float64 series (F_i, each kind's,
    F̂_i) as float32 (:func:`plot_series`) or packed (:func:`packed_series`), t and q as
    float64 lists or packed; every series of the answer converted in one call. FieldError at
    ``motion`` for a value not finite."""
    series_of = packed_series if compact else plot_series
    positions_of = packed_positions if compact else list_positions
    forces = report["forces"]
    kinds = [list(force["by_kind"]) for force in forces]
    rows = [force["F"] for force in forces] + \
        [force["by_kind"][kind] for force, names in zip(forces, kinds) for kind in names]
    held = iter(series_of(np.stack(rows)) if rows else [])
    written_forces = [{**force, "F": next(held)} for force in forces]
    for force, names in zip(written_forces, kinds):
        force["by_kind"] = {kind: next(held) for kind in names}
    answer = {**report, "t": positions_of(report["t"]), "q": positions_of(report["q"]),
              "forces": written_forces}
    simplified = report.get("simplified")
    if simplified is not None and "F" in simplified:
        F = simplified["F"]
        answer["simplified"] = {**simplified, "F": list(series_of(np.stack(F))) if F else []}
    return answer


def speeds_task(model: DerivedModel, args: dict[str, Any]) -> bytes:
    """POST /api/significance/speeds: kind shares of one path at several speed factors."""

    motion = args["motion"]  # parsed by the route
    trajectories = {speed: sample_motion(model.arm, motion.model_copy(update={"speed": speed}))
                    for speed in args["speeds"]}
    return encode(speed_sweep(model, trajectories), "motion", args["max_bytes"])


def simplify_task(model: DerivedModel, args: dict[str, Any]) -> bytes:
    """POST /api/simplify: the numeric model's functions simplified to ``accuracy`` along the
    motion's samples, or the workspace's with the worst error over its box."""

    arm, motion, workspace = model.arm, args["motion"], args["workspace"]
    samples = sample_motion(arm, motion) if motion is not None else \
        workspace_samples(arm, workspace)
    box = workspace_box(arm, workspace) if motion is None else None
    report = simplify_report(model, args["function"], samples, args["accuracy"], box)
    return encode(report, "motion", args["max_bytes"])


TASKS: dict[str, Callable[[DerivedModel, dict[str, Any]], bytes]] = {
    "significance": significance_task, "speeds": speeds_task, "simplify": simplify_task}


_LIMITERS: weakref.WeakKeyDictionary[Any, anyio.CapacityLimiter] = weakref.WeakKeyDictionary()
"""One limiter per event loop (tests and benchmarks run apps on several loops)."""


async def compute_answer(task: str, model: DerivedModel, args: dict[str, Any]
                         ) -> tuple[bytes, float]:
    """The JSON bytes of ``TASKS[task]`` over ``model``, in a thread off the event loop, and
    the seconds its computing took there (not its wait for the thread: what sharing the
    answer would save another process)."""
    loop = asyncio.get_running_loop()
    limiter = _LIMITERS.get(loop)
    if limiter is None:
        limiter = _LIMITERS[loop] = anyio.CapacityLimiter(ANALYSIS_THREADS)
    return await anyio.to_thread.run_sync(_timed, TASKS[task], model, args, limiter=limiter)


def _timed(task: Callable[[DerivedModel, dict[str, Any]], bytes], model: DerivedModel,
           args: dict[str, Any]) -> tuple[bytes, float]:
    began = time.perf_counter()
    content = task(model, args)
    return content, time.perf_counter() - began
