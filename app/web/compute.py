"""Numeric analysis over a cached model, on every core: a pool of compute processes.

The HTTP process keeps what is stateful (the job registry, the 3D view sessions, the answer
and model caches, reports); what is CPU-heavy and stateless — a significance report, a speed
sweep, an evaluation along samples — runs here, encoded to JSON bytes where it was computed,
so the HTTP process only relays bytes. One Python process holds the GIL for all its threads:
a second core only helps in a second process (docs/deployment.md has the figures).

:class:`ComputePool` runs the tasks in compute processes forked from the forkserver, each
with its own pipes, which the event loop reads itself (no executor threads: its docstring
has the reason and the figures): models sent by structure key, once per process (the
"miss" protocol); a killed process replaced and its task run once more (503 with
Retry-After after a second failure, :class:`ComputeUnavailableError`); a time limit
(``TERMSCOPE_COMPUTE_TIME_LIMIT``, :class:`ComputeTimeLimitError`: 422 at the motion);
``workers=0``: the same tasks in threads of the HTTP process, byte for byte the same answers.

Answers are encoded by orjson (docs/api-contract.md, "Encoding of the web answers"): the
force series of a significance report as float32 (:func:`plot_series`), every other number
as before.
"""

from __future__ import annotations

import asyncio
import contextlib
import fcntl
import logging
import math
import multiprocessing
import os
import pickle
import re
import signal
import struct
import threading
import time
import traceback
from collections import deque
from collections.abc import Awaitable, Callable, Hashable
from itertools import count
from pathlib import Path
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

log = logging.getLogger("termscope.compute")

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
_TASK_HEADER = struct.Struct("<Q")  # a task's frame: its pickle's length, then the pickle
_RESULT_HEADER = struct.Struct("<cQ")  # an answer's frame: its kind, its length, its bytes
_OK, _MISS, _ERROR = b"o", b"m", b"e"  # the answer's bytes / "miss" (no bytes) / an error
RESULT_PIPE_BYTES = 1 << 20
"""A result pipe's capacity (``F_SETPIPE_SZ``, at most ``/proc/sys/fs/pipe-max-size``): an
answer of up to ~1 MB is written at once, and read by the event loop at one wake-up."""


class RemoteTracebackError(Exception):
    """The traceback of an error raised in a compute process (the ``__cause__`` of the error
    re-raised here, as ``concurrent.futures`` does)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def _run(task: Callable[[DerivedModel, dict[str, Any]], bytes], key: Hashable,
         arm_json: str, pickled: bytes | None, args: dict[str, Any]) -> bytes | None:
    """In a compute process: the answer's bytes, or None ("miss") when it lacks the model and
    was sent none. ``task`` is one of :data:`TASKS` (pickled by name)."""
    global _PROCESS_MODELS
    if _PROCESS_MODELS is None:
        _PROCESS_MODELS = _Models(8)
    models = _PROCESS_MODELS
    model = models.model(key, arm_json)
    if model is None:
        if pickled is None:
            return None
        models.sent.put(key, pickle.loads(pickled))
        model = models.model(key, arm_json)
        assert model is not None
    return task(model, args)


def _read_exactly(fd: int, size: int) -> bytearray | None:
    """``size`` bytes from the blocking ``fd``; None at end of file."""
    buffer = bytearray(size)
    view, got = memoryview(buffer), 0
    while got < size:
        read = os.readv(fd, [view[got:]])
        if read == 0:
            return None
        got += read
    return buffer


def _write_all(fd: int, parts: list[bytes]) -> None:
    """Every byte of ``parts`` to the blocking ``fd`` (one ``writev`` when the pipe has room)."""
    views = [memoryview(part) for part in parts]
    while views:
        written = os.writev(fd, views)
        while views and written >= len(views[0]):
            written -= len(views[0])
            views.pop(0)
        if views:
            views[0] = views[0][written:]


def _answer_frame(task: bytes, board: Any, number: int) -> list[bytes]:
    """The task ``number`` (its pickle) run: the frame that answers it. Its start is written
    on ``board`` (a shared array: the number of the task started last, then its start) for
    the time limit, once it is read and loaded (the process may have started meanwhile)."""
    try:
        function, key, arm_json, pickled, args = pickle.loads(task)
        board[1] = time.monotonic()  # CLOCK_MONOTONIC: one clock for every process
        board[0] = number  # written last: the HTTP process reads it first
        content = _run(function, key, arm_json, pickled, args)
    except Exception as error:
        text = traceback.format_exc()
        try:
            data = pickle.dumps((error, text), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:
            data = pickle.dumps((RuntimeError(repr(error)), text))
        return [_RESULT_HEADER.pack(_ERROR, len(data)), data]
    if content is None:
        return [_RESULT_HEADER.pack(_MISS, 0)]
    return [_RESULT_HEADER.pack(_OK, len(content)), content]


def _serve(tasks: Any, results: Any, board: Any, model_cache: int) -> None:
    """A compute process: read a task from ``tasks`` (a pipe's read end), write its answer to
    ``results`` (another pipe's write end), until the HTTP process closes ``tasks`` (or
    dies). SIGINT is left to the server (a Ctrl-C stops the server, which stops the pool)."""
    global _PROCESS_MODELS
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _PROCESS_MODELS = _Models(model_cache)
    read_fd, write_fd = tasks.fileno(), results.fileno()
    for number in count(1):
        header = _read_exactly(read_fd, _TASK_HEADER.size)
        task = None if header is None else _read_exactly(read_fd,
                                                         _TASK_HEADER.unpack(header)[0])
        if task is None:
            return
        try:
            _write_all(write_fd, _answer_frame(bytes(task), board, number))
        except BrokenPipeError:  # the HTTP process stopped the pool meanwhile
            return


def _widen(fd: int, size: int = RESULT_PIPE_BYTES) -> None:
    """The pipe of ``fd`` made ``size`` bytes (or the system's most); kept as is when refused
    (another kernel, the user's pipe pages spent): then an answer takes several reads."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        limit = int(Path("/proc/sys/fs/pipe-max-size").read_text())
        fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, min(size, limit))


class _DiedError(Exception):
    """A task's process died under it (``timed_out``: killed at the time limit)."""

    def __init__(self, timed_out: bool) -> None:
        super().__init__(timed_out)
        self.timed_out = timed_out


class _Task:
    """A task given to the pool: its pickle, the future its request awaits."""

    __slots__ = ("future", "number", "payload", "timed_out", "timer")

    def __init__(self, payload: bytes, future: asyncio.Future[Any]) -> None:
        self.number = 0  # its number among the tasks of the process it is sent to
        self.payload = payload
        self.future = future
        self.timer: asyncio.TimerHandle | None = None
        self.timed_out = False


class _Process:
    """One compute process as the event loop sees it: its task pipe (written), its result
    pipe (read; one frame per task, in order), the tasks sent to it (the first runs)."""

    __slots__ = (
        "board",
        "count",
        "dead",
        "got",
        "head",
        "kind",
        "length",
        "parts",
        "process",
        "results",
        "sent",
        "tasks",
        "unsent",
    )

    def __init__(self, process: Any, tasks: Any, results: Any, board: Any) -> None:
        self.process = process
        self.board = board  # the process's [number of the task started last, its start]
        self.count = 0  # tasks sent to it
        self.tasks, self.results = tasks, results  # Connections: our ends of the two pipes
        self.sent: deque[_Task] = deque()  # sent, not answered: the first one runs
        self.unsent: memoryview | None = None  # the rest of a task the pipe had no room for
        self.head = b""  # the answer's frame as read so far: its header,
        self.kind = b""
        self.length = -1  # its length once the header is read (-1: none yet),
        self.parts: list[bytes] = []  # and its bytes
        self.got = 0
        self.dead = False


# -- the pool (in the HTTP process) -------------------------------------------------------------
class ComputePool:
    """The compute processes of one server (``workers`` of them; 0: threads in this one).

    Hand-written, not :class:`concurrent.futures.ProcessPoolExecutor`: the goal is ≈ 4 ms of CPU per
    computed answer on 2 cores, and the executor's hand-over alone took 1.9–2.6 ms in the HTTP
    process and ~1.5–2 ms in the compute processes. The executor sends every answer through ONE
    result pipe shared by all its processes, under a lock (``SemLock``), read by a manager thread
    that hands it to the event loop, tasks through a feeder thread: a 256 kB answer through a 64 kB
    pipe is several wake-ups of that thread while the child blocks on the lock and the pipe (a
    py-spy profile of a compute process: 14 % of its samples in ``Connection._send``, 8 % in
    ``SemLock``). Here each process has its own two pipes, the result pipe widened to
    :data:`RESULT_PIPE_BYTES`, so an answer is one ``writev`` in the child and one wake-up of the
    event loop, which reads it itself (``loop.add_reader``: no thread, no lock, no pickle of the
    answer's bytes). Measured on a 2-core machine (docs/benchmarks.md has the runs):

    * the hand-over alone (``python -m benchmarks.run answer``, its last stage: a task that
      only answers 256 kB, 20 in flight, 2 processes, 1,200 tasks per way in 6 alternating
      rounds), CPU per task, HTTP process + compute processes: the executor
      1.01 + 1.13 = 2.14 ms; the executor with its pipes widened to 1 MB (the cheapest
      candidate) 0.46 + 0.24 = 0.70 ms; this pool 0.15 + 0.10 = 0.25 ms (0.12× the
      executor's, 0.35× the widened one's);
    * the whole server (``python -m benchmarks.run web``, 5 rounds alternating with the
      executor), CPU per computed answer of the page's form (``series:
      "base64"``): HTTP process 3.23–3.63 ms (its event loop 2.23–2.47 + other threads,
      mostly the executor's, 1.00–1.20) → 2.03–2.43 ms (1.77–2.17 + 0.10–0.67: no thread
      is the pool's), compute processes 5.83–6.93 → 5.43–6.03 ms, in all 9.1–10.6 →
      7.9–8.5 ms (−15 % on average); the list form 10.4–12.6 → 8.6–9.6 ms (−18 %).
      docs/benchmarks.md has the rounds, req/s and p95.

    A per-process shared memory buffer for the answers (the third candidate) was not built:
    what is left of the hand-over, 0.25 ms per task in all, is below what these runs can
    tell apart.

    * **dispatch**: a task goes to an idle process (the one given a task the longest ago:
      every process gets the models early), else waits in a FIFO queue
      (:attr:`PER_PROCESS`); each process runs one task at a time. The event loop does it
      all (``run``, the readers, a timer per task): no lock, no thread on the common path.
    * **models by structure key**: each compute process keeps the models it was sent in an
      LRU (``TERMSCOPE_MODEL_CACHE``); a task names its model by key and its arm by
      canonical JSON, and carries no model: a process without it answers ``miss`` — then the
      task is sent again, to that process, with the model's pickle (pickled once in the
      HTTP process). So a
      model crosses to each process once, not per request, the compiled evaluator
      (``evaluate.evaluator``) is built once per process, and the HTTP process does not even
      look the model up while the processes have it.
    * **a killed process** (found by its sentinel, ``loop.add_reader(process.sentinel)``, or
      by the end of its result pipe — then it is killed if alive —, or a task pipe that no
      one reads): it is replaced by a fresh one (``restarts`` counts them) and the task it
      ran, if any, is run once more — the other processes and their tasks are untouched
      (the executor failed every task in flight and replaced every process). A task whose
      processes die twice is answered 503 with Retry-After (:class:`ComputeUnavailableError`).
      An answer already written whole when its process died is used.
    * **a time limit** (``TERMSCOPE_COMPUTE_TIME_LIMIT``, :class:`ComputeTimeLimitError`):
      a task that runs longer has its process killed (SIGKILL, by a ``loop.call_later``
      timer: it does not get to clean up, as after a crash); the process is replaced as
      after a crash and the request is answered 422 at its motion (or workspace), as a
      request whose derivation ran past the job time limit is answered at its arm. The time
      counts from when the process starts the task (it writes the task's number and start
      on a shared array of two doubles, which the timer reads when it fires: a process
      still starting, or loading the task, is not counted), not while it waits in the queue.
    * ``workers=0``: the same tasks in threads of the HTTP process (the embedded path of
      old, at most :data:`IN_PROCESS_THREADS` at once), over the model as the processes get
      it (its pickle, loaded): the answers are byte for byte the same. A pickle round trip
      of the symengine expressions may reorder the terms of a sum, and so change the last
      bit of a float64; every path evaluates the one pickle made per structure (the first
      one), so no answer depends on the process or the number of processes that computed it.

    ``run`` is called from one event loop at a time (the server's); between two
    ``asyncio.run`` (tests, benchmarks) the processes move to the new loop. ``start`` and
    ``stop`` are called from that loop's thread or with no loop running.
    """

    PER_PROCESS = 1
    """Tasks sent to a process at once. 2 (the next one waiting in its pipe, so it starts
    it as it writes an answer) measured no better than 1 (whole server, 20 clients, 5
    alternating rounds: 6.77 against 6.99 ms of CPU per answer in all, the
    sign changing from round to round), and a task sent behind a long one would wait for it
    while another process idles: 1. (After a "miss" the model's task goes to the process
    that missed even if it was given another meanwhile.)"""

    def __init__(self, workers: int, *, model_cache: int = 64, time_limit: float = 60.0,
                 start_method: str = "forkserver") -> None:
        self.workers = workers
        self.model_cache = model_cache
        self.time_limit = time_limit  # seconds a task may run (TERMSCOPE_COMPUTE_TIME_LIMIT)
        self._context = multiprocessing.get_context(start_method)
        self._processes: list[_Process] = []
        self._queue: deque[_Task] = deque()  # tasks waiting for an idle process, in order
        self._loop: asyncio.AbstractEventLoop | None = None  # the loop the pipes are watched by
        self.per_process = self.PER_PROCESS
        self._stopping = False
        self._lock = threading.Lock()  # the pickles (made in the route's coroutine or a thread)
        self._pickles: dict[Hashable, bytes] = {}
        self._limiter: Any = None
        self._local: _Models | None = None  # workers=0: the models as the processes get them
        self.restarts = 0  # processes replaced after they died

    # -- life cycle -------------------------------------------------------------------------
    def _spawn(self) -> _Process:
        """One more compute process, forked from the forkserver (a few ms once it runs),
        idle, watched by the loop if there is one."""
        task_read, task_write = self._context.Pipe(duplex=False)
        result_read, result_write = self._context.Pipe(duplex=False)
        _widen(result_write.fileno())
        board = self._context.RawArray("d", 2)
        process = self._context.Process(
            target=_serve, args=(task_read, result_write, board, self.model_cache), daemon=True,
            name=f"termscope-compute-{len(self._processes) + 1}")
        try:
            process.start()
        finally:
            task_read.close()  # the child's ends: theirs alone, so its death ends our pipes
            result_write.close()
        os.set_blocking(task_write.fileno(), False)
        os.set_blocking(result_read.fileno(), False)
        worker = _Process(process, task_write, result_read, board)
        self._processes.append(worker)
        if self._loop is not None and not self._loop.is_closed():
            self._watch(worker)
        return worker

    def _watch(self, worker: _Process) -> None:
        assert self._loop is not None
        self._loop.add_reader(worker.results.fileno(), self._readable, worker)
        self._loop.add_reader(worker.process.sentinel, self._ended, worker)
        if worker.unsent is not None:
            self._loop.add_writer(worker.tasks.fileno(), self._writable, worker)

    def _unwatch(self, worker: _Process) -> None:
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        loop.remove_reader(worker.results.fileno())
        loop.remove_reader(worker.process.sentinel)
        loop.remove_writer(worker.tasks.fileno())

    def _bind(self, loop: asyncio.AbstractEventLoop) -> None:
        """Watch the processes' pipes from ``loop`` (the first ``run``, or one on a new loop:
        the old one is closed, or idle). A process that died meanwhile is replaced."""
        if not self._processes:
            self.start()
        if self._loop is loop:
            return
        old = self._loop
        if old is not None and not old.is_closed():
            if self._queue or any(worker.sent for worker in self._processes):
                raise RuntimeError("the compute pool is busy in another event loop")
            for worker in self._processes:
                self._unwatch(worker)
        self._loop = loop
        for worker in list(self._processes):
            if worker.process.is_alive():
                self._watch(worker)
            else:
                self._ended(worker)

    def start(self) -> None:
        """Start the processes now (they fork from the forkserver: well under a second), so
        the first requests do not wait for them. Nothing to do with workers=0."""
        self._stopping = False
        while len(self._processes) < self.workers:
            self._spawn()

    def stop(self) -> None:
        """Stop the processes: a request waiting or running is cancelled; a later call starts
        new ones."""
        self._stopping = True
        processes, self._processes = self._processes, []
        waiting = [*self._queue, *(task for worker in processes for task in worker.sent)]
        self._queue.clear()
        loop = self._loop
        for task in waiting:
            if task.timer is not None:
                task.timer.cancel()
            if loop is not None and not loop.is_closed():
                loop.call_soon_threadsafe(task.future.cancel)
        for worker in processes:
            worker.dead = True
            self._unwatch(worker)
            if worker.sent:  # its answer is no one's: not waited for
                worker.process.kill()
            worker.tasks.close()  # an idle process reads the end of its tasks and returns
            worker.results.close()
        for worker in processes:
            worker.process.join(timeout=5)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(timeout=5)
        self._stopping = False

    def pids(self) -> list[int]:
        """The compute processes' ids (tests, docs/deployment.md's ps lines)."""
        return sorted(worker.process.pid for worker in self._processes)

    # -- the event loop's side of the pipes -------------------------------------------------
    def _dispatch(self) -> None:
        """Give waiting tasks, in order, to the processes with the fewest: an idle one first,
        then one more to each busy one (``per_process``); among those, the one given a task
        the longest ago (so every process gets the models early, even at one request at a
        time, instead of the first burst finding all but one without them)."""
        while self._queue:
            worker = min(self._processes, key=lambda process: len(process.sent), default=None)
            if worker is None or len(worker.sent) >= self.per_process:
                return
            task = self._queue.popleft()
            if not task.future.done():  # else its request was cancelled while it waited
                self._send(worker, task)

    def _started(self, worker: _Process, task: _Task) -> None:
        """``task`` is the first of ``worker``'s: it starts now, or soon (``_overrun``)."""
        assert self._loop is not None
        task.timer = self._loop.call_later(self.time_limit, self._overrun, worker, task)

    def _send(self, worker: _Process, task: _Task) -> None:
        assert self._loop is not None
        worker.count += 1
        task.number = worker.count
        worker.sent.append(task)
        self._processes.remove(worker)  # the last to be given one: the order _dispatch keeps
        self._processes.append(worker)
        if len(worker.sent) == 1:
            self._started(worker, task)
        header = _TASK_HEADER.pack(len(task.payload))
        if worker.unsent is not None:  # behind the rest of a task not yet written
            worker.unsent = memoryview(b"".join((worker.unsent, header, task.payload)))
            return
        try:
            written = os.writev(worker.tasks.fileno(), [header, task.payload])
        except BlockingIOError:
            written = 0
        except OSError:  # EPIPE: the process died
            self._ended(worker)
            return
        if written < len(header) + len(task.payload):  # a model's pickle larger than the pipe
            worker.unsent = memoryview(header + task.payload)[written:]
            self._loop.add_writer(worker.tasks.fileno(), self._writable, worker)

    def _writable(self, worker: _Process) -> None:
        assert worker.unsent is not None and self._loop is not None
        try:
            written = os.write(worker.tasks.fileno(), worker.unsent)
        except BlockingIOError:
            return
        except OSError:
            self._ended(worker)
            return
        worker.unsent = worker.unsent[written:] if written < len(worker.unsent) else None
        if worker.unsent is None:
            self._loop.remove_writer(worker.tasks.fileno())

    def _readable(self, worker: _Process, idle: bool = True) -> None:
        """Read what the result pipe holds: each whole answer (header, then its bytes: two
        reads when it was written at once) answers the first task sent to the process, and
        more are sent to it if ``idle`` (not when it has ended)."""
        fd = worker.results.fileno()
        try:
            while True:
                if worker.length < 0:
                    chunk = os.read(fd, _RESULT_HEADER.size - len(worker.head))
                    if not chunk:
                        raise EOFError
                    worker.head += chunk
                    if len(worker.head) < _RESULT_HEADER.size:
                        continue
                    worker.kind, worker.length = _RESULT_HEADER.unpack(worker.head)
                    worker.head, worker.parts, worker.got = b"", [], 0
                if worker.got < worker.length:
                    chunk = os.read(fd, worker.length - worker.got)
                    if not chunk:
                        raise EOFError
                    worker.parts.append(chunk)
                    worker.got += len(chunk)
                    if worker.got < worker.length:
                        continue
                parts, worker.parts, worker.length = worker.parts, [], -1
                self._answered(worker, worker.kind,
                               parts[0] if len(parts) == 1 else b"".join(parts), idle)
                if worker.dead:
                    return
        except BlockingIOError:
            return
        except (EOFError, OSError):
            self._died(worker)

    def _answered(self, worker: _Process, kind: bytes, content: bytes, idle: bool) -> None:
        if not worker.sent:  # an answer to nothing: a process out of step, not to be trusted
            self._kill(worker)
            return
        task = worker.sent.popleft()
        if task.timer is not None:
            task.timer.cancel()
        if worker.sent:  # the process goes on with the next one it was sent
            self._started(worker, worker.sent[0])
        if not task.future.done():
            if kind == _OK:
                task.future.set_result(content)
            elif kind == _MISS:  # the model is sent to this process, not another one
                task.future.set_result(worker)
            else:
                try:
                    error, text = pickle.loads(content)
                except Exception as unloaded:  # e.g. an error class this process lacks
                    error, text = RuntimeError(f"a compute process failed: {unloaded!r}"), ""
                error.__cause__ = RemoteTracebackError(text)
                task.future.set_exception(error)
        if idle:
            self._dispatch()

    def _ended(self, worker: _Process) -> None:
        """The process exited (its sentinel), or is killed, or its task pipe is closed: the
        answers it wrote whole first are used, then it is replaced (``_died``)."""
        if not worker.dead:
            self._readable(worker, idle=False)
        self._died(worker)

    def _kill(self, worker: _Process) -> None:
        if worker.process.exitcode is None:
            with contextlib.suppress(ProcessLookupError):  # it ended meanwhile
                worker.process.kill()
        self._ended(worker)

    def _overrun(self, worker: _Process, task: _Task) -> None:
        """The time limit, once it has passed since ``task`` was sent: if the process has run
        it that long (its board says since when it runs it), it is killed (SIGKILL); if it
        started it later (it was starting, or loading the task), or not yet, later."""
        if not (worker.sent and worker.sent[0] is task) or worker.dead:
            return
        assert self._loop is not None
        number, start = worker.board[0], worker.board[1]  # the number first: written last
        if number == task.number and time.monotonic() - start < self.time_limit:
            task.timer = self._loop.call_at(start + self.time_limit, self._overrun, worker,
                                            task)  # the loop's clock is time.monotonic
        elif number < task.number:  # not started: its time does not count yet
            task.timer = self._loop.call_later(min(1.0, max(0.01, self.time_limit / 10)),
                                               self._overrun, worker, task)
        elif number == task.number:
            task.timed_out = True
            self._kill(worker)
        # else it has answered: the answer is in the pipe, read at the loop's next turn

    def _died(self, worker: _Process) -> None:
        """A process died, or ended its result pipe (then it is killed: a process out of step
        is not trusted): its task fails (``run`` runs it once more), a new process takes its
        place."""
        if worker.dead:
            return
        worker.dead = True
        self._unwatch(worker)
        worker.tasks.close()
        worker.results.close()
        worker.process.join(timeout=0)
        if worker.process.exitcode is None:
            with contextlib.suppress(ProcessLookupError):
                worker.process.kill()
        if worker in self._processes:
            self._processes.remove(worker)
        sent, worker.sent = worker.sent, deque()
        if sent:  # the first ran (it fails: run once more); the others wait again, first
            task = sent.popleft()
            if task.timer is not None:
                task.timer.cancel()
            if not task.future.done():
                task.future.set_exception(_DiedError(task.timed_out))
            self._queue.extendleft(reversed(sent))
        if not self._stopping:
            self.restarts += 1
            try:
                self._spawn()
            except Exception:  # no process can start (the forkserver gone, out of memory)
                log.exception("a compute process could not be started")
                if not self._processes:  # none to wait for: the next request tries again
                    while self._queue:
                        waiting = self._queue.popleft().future
                        if not waiting.done():
                            waiting.set_exception(ComputeUnavailableError(
                                "no compute process could be started"))
                return
            self._dispatch()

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

    async def _once(self, task: str, key: Hashable, arm_json: str, pickled: bytes | None,
                    args: dict[str, Any], to: _Process | None) -> bytes | _Process:
        """One run of ``task`` in a compute process (``to``, if it is still there: the one that
        answered "miss", now sent the model; else the next free one): its bytes, or the
        process that answered "miss"; _DiedError if the process died."""
        loop = asyncio.get_running_loop()
        self._bind(loop)
        given = _Task(pickle.dumps((TASKS[task], key, arm_json, pickled, args),
                                   protocol=pickle.HIGHEST_PROTOCOL), loop.create_future())
        if to is not None and not to.dead and to in self._processes:
            self._send(to, given)  # the continuation of a task it was given: not queued
        else:
            self._queue.append(given)
            self._dispatch()
        return await given.future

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
        to: _Process | None = None
        deaths = 0
        while True:  # at most: a miss, then one process death
            try:
                answer = await self._once(task, key, arm_json, pickled, args, to)
            except _DiedError as died:
                if died.timed_out:
                    root = "workspace" if args.get("motion") is None else "motion"
                    raise ComputeTimeLimitError((root,), (
                        f"the {task} computation failed: stopped: the time limit of "
                        f"{self.time_limit:g} s (TERMSCOPE_COMPUTE_TIME_LIMIT) was reached; "
                        "ask for fewer samples")) from None
                deaths += 1
                if deaths == 2:
                    raise ComputeUnavailableError(
                        "the compute processes failed twice on this request") from None
                pickled, to = await self._pickle_for(key, model), None  # a new process: no model
                continue
            if isinstance(answer, bytes):
                return answer
            pickled, to = await self._pickle_for(key, model), answer  # "miss": the model to it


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
