"""Numeric analysis over a cached model, on every core: a pool of compute processes (issue 12).

The HTTP process keeps what is stateful (the job registry, the 3D view sessions, the answer
and model caches, reports); what is CPU-heavy and stateless — a significance report, a speed
sweep, an evaluation along samples — runs here, encoded to JSON bytes where it was computed,
so the HTTP process only relays bytes. One Python process holds the GIL for all its threads:
a second core only helps in a second process (docs/deployment.md has the figures).

:class:`ComputePool` is :class:`concurrent.futures.ProcessPoolExecutor` (a well-kept pool:
processes started from the forkserver, a queue, results as futures the event loop awaits)
plus what the executor does not do:

* **models by structure key**: each compute process keeps the models it was sent in an LRU
  (``TERMSCOPE_MODEL_CACHE``); a task names its model by key and its arm by canonical JSON,
  and carries no model: a process without it answers ``miss`` — then the task is sent again
  with the model's pickle (pickled once in the HTTP process). So a model crosses to each
  process once, not per request, the compiled evaluator (``evaluate.evaluator``) is built
  once per process, and the HTTP process does not even look the model up while the
  processes have it.
* **a killed process**: the executor then breaks (every task in flight fails with
  BrokenProcessPool); the pool is replaced by a fresh one and each failed task is run once
  more on it (they are pure functions of their input). A second failure is answered 503
  with Retry-After (:class:`ComputeUnavailableError`).
* **a time limit** (``TERMSCOPE_COMPUTE_TIME_LIMIT``, :class:`ComputeTimeLimitError`): a task
  that runs longer has its process killed (found by the slot board each process writes its
  running task on, watched by one thread of the HTTP process); the pool is then replaced as
  after a crash, the other requests in flight run once more, and the slow one is answered
  422 at its motion (or workspace), as a request whose derivation ran past the job time
  limit is answered at its arm. The time counts from when a process starts the task, not
  while it waits for one.
* ``workers=0``: the same tasks in threads of the HTTP process (the embedded path of old,
  at most :data:`IN_PROCESS_THREADS` at once), over the model as the processes get it (its
  pickle, loaded): the answers are byte for byte the same. A pickle round trip of the
  symengine expressions may reorder the terms of a sum, and so change the last bit of a
  float64; every path evaluates the one pickle made per structure (the first one), so no
  answer depends on the process or the number of processes that computed it.

Answers are encoded by orjson (docs/api-contract.md, "Encoding of the web answers"): the
force series of a significance report as float32 (:func:`plot_series`), every other number
as before.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import multiprocessing
import os
import pickle
import re
import signal
import threading
import time
from collections.abc import Awaitable, Callable, Hashable, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from itertools import count
from typing import Any

import anyio
import numpy as np
import orjson
import pybase64
from fastapi.responses import JSONResponse

from app.analysis.error_bound import workspace_box
from app.analysis.motion import sample_motion, workspace_samples
from app.analysis.report import significance_report
from app.analysis.significance import speed_sweep
from app.analysis.simplify import simplify_report
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, with_arm
from app.web.engine import LRU

IN_PROCESS_THREADS = 2
"""``workers=0``: analyses at once in the HTTP process (they hold the GIL; more threads would
only take turns)."""

FLOAT32_MAX = float(np.finfo(np.float32).max)

ModelSource = Callable[[], Awaitable[DerivedModel]]
"""Gives the model of a task's key when a process lacks it (the route: the engine's model,
derived in the job pool if need be)."""


class ComputeUnavailableError(RuntimeError):
    """The compute processes failed twice on one request (killed, out of memory): the API
    answers 503 with Retry-After."""


class ComputeTimeLimitError(FieldError):
    """A task ran past the compute time limit and its process was killed: 422 at the
    request's motion (or workspace), type ``compute_failed`` (a derivation past its limit:
    422 at the arm, ``derivation_failed``)."""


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
    a value is not finite. ``significance.Series`` for the significance report: a 2-D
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


# -- the tasks (run in a compute process, or in a thread with workers=0) -------------------------
def significance_task(model: DerivedModel, args: dict[str, Any]) -> bytes:
    """POST /api/significance: the report of ``model`` along ``args["motion"]``, or over the
    workspace samples when no motion is given (paper §3–5: "without making any assumption on
    the motion"), with the simplified model at ``threshold`` over ``workspace`` when asked."""

    arm = model.arm
    threshold, workspace = args["threshold"], args["workspace"]
    if args["motion"] is None:
        trajectory = workspace_samples(arm, workspace)
        samples = trajectory if threshold is not None else None
    else:
        trajectory = sample_motion(arm, args["motion"])
        samples = workspace_samples(arm, workspace) if threshold is not None else None
    # the (seconds-long) box search only when a workspace is asked for: the page's threshold
    # slider sends none and gets the error along the motion
    box = workspace_box(arm, workspace) if workspace is not None else None
    compact = args.get("series", "lists") == "base64"
    report = significance_report(model, trajectory, threshold=threshold, workspace=samples,
                                 box=box, series=packed_series if compact else plot_series,
                                 positions=packed_positions if compact else list_positions,
                                 check=finite_numbers)
    # without a threshold every number went through a hook that refuses one not finite (the
    # simplified model's, with one, did not)
    return encode(report, "motion", args["max_bytes"], checked=threshold is None)


def speeds_task(model: DerivedModel, args: dict[str, Any]) -> bytes:
    """POST /api/significance/speeds: kind shares of one path at several speed factors."""

    trajectories = {speed: sample_motion(model.arm, {**args["motion"], "speed": speed})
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


class _Models:
    """A compute process's models: by key as sent, and re-based per arm (``with_arm``: the
    same object for the same arm, so what is cached on it is found again)."""

    def __init__(self, size: int) -> None:
        self.sent = LRU(size)
        self.rebased = LRU(4 * size)

    def model(self, key: Hashable, arm_json: str) -> DerivedModel | None:
        """The model sent under ``key`` re-based on the arm ``arm_json`` (its canonical JSON,
        ``engine.arm_key``: parsed once per arm, not pickled per request)."""
        base = self.sent.get(key)
        if base is None:
            return None
        found = self.rebased.get((key, arm_json))
        if found is None or found.owner is not base.owner:
            found = with_arm(base, Arm.model_validate_json(arm_json))
            self.rebased.put((key, arm_json), found)
        return found


_PROCESS_MODELS: _Models | None = None
_board: Any = None  # this pool's slot board (a shared array of doubles), this process's slot
_slot = -1
SLOT_FIELDS = 3  # per process on the board: pid, the running task's token (0: none), its start


def _setup(size: int, board: Any = None, slots: Any = None) -> None:
    """A compute process starts: its model cache and its slot on ``board`` (taken from the
    shared counter ``slots``); SIGINT left to the server (a Ctrl-C stops the server, which
    stops the pool)."""
    global _PROCESS_MODELS, _board, _slot
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _PROCESS_MODELS = _Models(size)
    if board is not None and slots is not None:
        with slots.get_lock():
            _slot, slots.value = slots.value, slots.value + 1
        if _slot < len(board) // SLOT_FIELDS:
            _board = board


def _post(token: float) -> None:
    """Say on the board which task this process runs since when (token 0: none). The token
    is written last and cleared first, and the watcher reads it before and after the rest:
    it believes a slot only when both reads agree."""
    if _board is None:
        return
    base = SLOT_FIELDS * _slot
    _board[base + 1] = 0.0
    if token:
        _board[base] = float(os.getpid())
        _board[base + 2] = time.monotonic()  # CLOCK_MONOTONIC: one clock for every process
        _board[base + 1] = token


def _run(task: Callable[[DerivedModel, dict[str, Any]], bytes], token: float, key: Hashable,
         arm_json: str, pickled: bytes | None, args: dict[str, Any]) -> tuple[Any, ...]:
    """In a compute process: ("ok", bytes), or ("miss",) when it lacks the model and was sent
    none. ``task`` is one of :data:`TASKS` (pickled by name); ``token`` names this run on the
    board for the time limit. A FieldError (bad input found by the analysis) crosses back
    whole, by pickle."""
    models = _PROCESS_MODELS if _PROCESS_MODELS is not None else _Models(8)
    _post(token)
    try:
        model = models.model(key, arm_json)
        if model is None:
            if pickled is None:
                return ("miss",)
            models.sent.put(key, pickle.loads(pickled))
            model = models.model(key, arm_json)
            assert model is not None
        return ("ok", task(model, args))
    finally:
        _post(0.0)


def _pid() -> int:
    return os.getpid()


# -- the pool (in the HTTP process) -------------------------------------------------------------
class ComputePool:
    """The compute processes of one server (``workers`` of them; 0: threads in this one)."""

    def __init__(self, workers: int, *, model_cache: int = 64, time_limit: float = 60.0,
                 start_method: str = "forkserver") -> None:
        self.workers = workers
        self.model_cache = model_cache
        self.time_limit = time_limit  # seconds a task may run (TERMSCOPE_COMPUTE_TIME_LIMIT)
        self._context = multiprocessing.get_context(start_method)
        self._executor: ProcessPoolExecutor | None = None
        self._board: Any = None  # the executor's slot board (_setup)
        self._tokens: Iterator[int] = count(1)
        self._timed_out: set[float] = set()  # tokens whose process the watcher killed
        self._watcher: threading.Thread | None = None
        self._stopping = threading.Event()
        self._lock = threading.Lock()
        self._pickles: dict[Hashable, bytes] = {}
        self._limiter: Any = None
        self._local: _Models | None = None  # workers=0: the models as the processes get them
        self.restarts = 0  # pools replaced after a process died

    # -- life cycle -------------------------------------------------------------------------
    def _pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._executor is None:
                self._board = self._context.RawArray("d", SLOT_FIELDS * self.workers)
                self._executor = ProcessPoolExecutor(
                    self.workers, mp_context=self._context, initializer=_setup,
                    initargs=(self.model_cache, self._board, self._context.Value("i", 0)))
            if self._watcher is None:
                self._stopping.clear()
                self._watcher = threading.Thread(target=self._watch, daemon=True,
                                                 name="compute-time-limit")
                self._watcher.start()
            return self._executor

    def _watch(self) -> None:
        """The time limit: every tenth of it (at most 1 s), a process whose task has run past
        it is killed (SIGKILL: a task does not get to clean up, as after a crash); the
        executor then breaks, and ``run`` answers that request ComputeTimeLimitError."""
        every = min(1.0, max(0.01, self.time_limit / 10))
        while not self._stopping.wait(every):
            with self._lock:
                board = self._board
            if board is None:
                continue
            now = time.monotonic()
            for base in range(0, len(board), SLOT_FIELDS):
                token, pid, start = board[base + 1], board[base], board[base + 2]
                if not token or board[base + 1] != token or now - start <= self.time_limit:
                    continue
                with self._lock:
                    self._timed_out.add(token)
                board[base + 1] = 0.0  # killed once: its pid is not looked at again
                with contextlib.suppress(ProcessLookupError):  # it ended meanwhile
                    os.kill(int(pid), signal.SIGKILL)

    def start(self) -> None:
        """Start the processes now (they fork from the forkserver: well under a second), so
        the first requests do not wait for them. Nothing to do with workers=0."""
        if self.workers == 0:
            return
        pool = self._pool()
        for _ in range(self.workers):  # each submit with none idle starts one more process
            pool.submit(_pid)

    def stop(self) -> None:
        """Stop the processes (what waits is cancelled); a later call starts a new pool."""
        with self._lock:
            executor, self._executor, self._board = self._executor, None, None
            watcher, self._watcher = self._watcher, None
        self._stopping.set()
        if watcher is not None:
            watcher.join(timeout=5)
        if executor is not None:
            executor.shutdown(wait=True, cancel_futures=True)

    def _replace(self, broken: ProcessPoolExecutor) -> None:
        """A process died: a new pool in place of the broken one (once, whoever sees it)."""
        with self._lock:
            if self._executor is not broken:
                return
            self._executor, self._board = None, None
            self.restarts += 1
        broken.shutdown(wait=False, cancel_futures=True)

    def pids(self) -> list[int]:
        """The compute processes' ids (tests, docs/deployment.md's ps lines)."""
        with self._lock:
            executor = self._executor
        processes = getattr(executor, "_processes", None) or {}  # the executor's own table
        return sorted(processes)

    # -- work -------------------------------------------------------------------------------
    def _pickled(self, key: Hashable, model: DerivedModel) -> bytes:
        """The model's pickle, made once per key: the first one stays while the key is among
        the ``model_cache`` last (every process evaluates the same expressions)."""
        with self._lock:
            found = self._pickles.get(key)
            if found is not None:
                return found
        data = pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            data = self._pickles.setdefault(key, data)
            while len(self._pickles) > self.model_cache:
                self._pickles.pop(next(iter(self._pickles)))
        return data

    async def _pickle_for(self, key: Hashable, model: ModelSource) -> bytes:
        """The pickle sent under ``key``; ``model()`` asked only when there is none yet."""
        with self._lock:
            found = self._pickles.get(key)
        return found if found is not None else self._pickled(key, await model())

    async def _in_process(self, key: Hashable, arm_json: str, model: ModelSource
                          ) -> DerivedModel:
        """workers=0: the model as a compute process would have it, re-based on its arm."""
        with self._lock:
            if self._local is None:
                self._local = _Models(self.model_cache)
            local = self._local
        found = local.model(key, arm_json)
        if found is None:
            local.sent.put(key, pickle.loads(await self._pickle_for(key, model)))
            found = local.model(key, arm_json)
            assert found is not None
        return found

    async def run(self, task: str, key: Hashable, arm_json: str, args: dict[str, Any],
                  model: ModelSource) -> bytes:
        """The JSON bytes of ``task`` with ``args`` over the model ``key`` re-based on the arm
        ``arm_json``; ``model()`` gives that model (e.g. derives it) when a process lacks it
        (not on the common path: a process that has the model needs nothing else). FieldError
        for bad input, ComputeUnavailableError when processes died twice,
        ComputeTimeLimitError when the task ran past ``time_limit`` (workers=0: no limit, a
        thread cannot be killed)."""
        if self.workers == 0:
            if self._limiter is None:
                self._limiter = anyio.CapacityLimiter(IN_PROCESS_THREADS)
            local = await self._in_process(key, arm_json, model)
            return await anyio.to_thread.run_sync(TASKS[task], local, args,
                                                  limiter=self._limiter)
        pickled: bytes | None = None
        deaths = 0
        while True:  # at most: a miss, then one process death
            executor = self._pool()
            token = float(next(self._tokens))
            try:
                future = executor.submit(_run, TASKS[task], token, key, arm_json, pickled,
                                         args)
                answer = await asyncio.wrap_future(future)
            except BrokenProcessPool:
                self._replace(executor)
                with self._lock:
                    timed_out = token in self._timed_out
                    self._timed_out.discard(token)
                if timed_out:
                    root = "workspace" if args.get("motion") is None else "motion"
                    raise ComputeTimeLimitError((root,), (
                        f"the {task} computation failed: stopped: the time limit of "
                        f"{self.time_limit:g} s (TERMSCOPE_COMPUTE_TIME_LIMIT) was reached; "
                        "ask for fewer samples")) from None
                deaths += 1
                if deaths == 2:
                    raise ComputeUnavailableError(
                        "the compute processes failed twice on this request") from None
                pickled = await self._pickle_for(key, model)  # new processes: no model
                continue
            if answer[0] == "ok":
                return answer[1]
            pickled = await self._pickle_for(key, model)  # "miss": send the model along


async def _unavailable(request: Any, error: ComputeUnavailableError) -> Any:
    retry = request.app.state.settings.retry_after
    return JSONResponse({"detail": f"{error}; retry in {retry} s"}, status_code=503,
                        headers={"Retry-After": str(retry)})


async def _timed_out(request: Any, error: ComputeTimeLimitError) -> Any:
    return JSONResponse({"detail": [{"loc": ["body", *error.loc], "msg": str(error),
                                     "type": "compute_failed"}]}, status_code=422)


def install_compute(app: Any) -> None:
    """The 503 + Retry-After of a request whose compute processes died twice; the 422 of one
    that ran past the time limit."""
    app.add_exception_handler(ComputeUnavailableError, _unavailable)
    app.add_exception_handler(ComputeTimeLimitError, _timed_out)
