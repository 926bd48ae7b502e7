"""Background jobs: worker processes with progress, a time limit and cancellation.

The processes are pebble's ``ProcessPool`` (forked from a forkserver that has imported the
tasks): it runs a task of ``app.analysis.tasks.TASKS`` (:func:`run_task`) with a timeout, and
a task past its timeout or cancelled while running is stopped by killing its process, which
the pool replaces. pebble rather than ``concurrent.futures`` (which cannot stop a running task) or
loky (which reuses processes but cancels only queued tasks); its cost per job is well under a
derivation's (``python -m benchmarks.run jobs``). Each worker slot is one dispatcher thread
here that takes jobs from a bounded queue, schedules them and waits for their end; progress
comes back on one multiprocessing queue, read by one thread. The server's event loop never
blocks on a job: callers wait on its ``future`` or follow its events (:meth:`Job.follow`),
woken by the thread that records each change.

Under load: a job may wait for another (``after``: the derivation of the same
structure, whose model it then reuses) instead of repeating its work; one client holds at
most ``per_client`` live jobs (:class:`TooManyJobsError`); and a job nobody follows any more
(no event stream, no waiting request, no poll, no job waiting for it) for ``abandon_after``
seconds is cancelled by the reaper thread, so a client that gave up frees its worker.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import multiprocessing
import os
import queue
import signal
import threading
import time
from collections import OrderedDict
from collections.abc import AsyncIterator, Callable, Hashable, Iterator
from concurrent.futures import CancelledError, Future
from concurrent.futures.process import BrokenProcessPool
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Any, Literal

import pebble

from app.analysis.tasks import TASKS
from app.dynamics.errors import FieldError
from app.web.board import FINAL, BoardJob, JobBoard, Snapshot
from app.web.ids import new_id

LOG = logging.getLogger("termscope.jobs")
PROGRESS_GRACE = 5.0
"""Seconds a job's answer waits for its last progress message (sent just before it)."""

Status = Literal["queued", "running", "done", "failed", "cancelled"]
CURRENT_CLIENT: ContextVar[str | None] = ContextVar("termscope_client", default=None)
"""The client of the request being served (set by app.web.clients.ClientMiddleware): a job
submitted without ``client`` counts as this one's."""
CURRENT_RECEIVE: ContextVar[Callable[[], Any] | None] = ContextVar("termscope_receive",
                                                                   default=None)
"""The ASGI ``receive`` of the HTTP request being served (set by the same middleware): what
tells a request awaiting a job that its client went away (``http.disconnect``)."""


# -- in a worker process ---------------------------------------------------------------------
_PROGRESS: Any = None
"""In a worker process: the queue its tasks' progress goes to (set by :func:`worker_init`)."""


def worker_init(progress: Any, setup: Callable[[], None] | None = None) -> None:
    """A worker process's start (pebble's ``initializer``): Ctrl-C is the server's business,
    the progress queue kept, then ``setup`` (a test's extra tasks)."""
    global _PROGRESS
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _PROGRESS = progress
    if setup is not None:
        setup()


def run_task(job_id: str, task: str, payload: Any) -> tuple[Any, ...]:
    """One job in a worker process: ("started", pid), then (fraction, stage) as it goes, then
    ("ended", None) sent on the progress queue (the server records the answer only after
    the last progress: the answer comes back on pebble's own channel). Answers ("done",
    result) or ("error", message, kind, field error), kind "input" for a FieldError (bad
    input; sent whole, with its loc), else "internal"."""
    _PROGRESS.put((job_id, "started", os.getpid()))

    def progress(fraction: float, stage: str) -> None:
        _PROGRESS.put((job_id, float(fraction), str(stage)))

    try:
        return ("done", TASKS[task](payload, progress))
    except Exception as error:  # reported to the job, never lost
        field = error if isinstance(error, FieldError) else None
        text = str(error) if field else f"{type(error).__name__}: {error}"
        return ("error", text, "input" if field else "internal", field)
    finally:
        _PROGRESS.put((job_id, "ended", None))


class ClientGoneError(RuntimeError):
    """The client of a request awaiting a job went away (nobody to answer: 499, not logged)."""


class QueueFullError(RuntimeError):
    """The job queue is full: try again later (the API answers 503 with Retry-After)."""


class TooManyJobsError(QueueFullError):
    """One client already has its maximum of live jobs (the API answers 429 with
    Retry-After; a QueueFullError, so 503 wherever only that is handled)."""

    def __init__(self, limit: int) -> None:
        super().__init__(f"at most {limit} derivations at once per client "
                         "(TERMSCOPE_JOBS_PER_CLIENT); wait for yours to finish")
        self.limit = limit


@dataclass
class Job(Snapshot):
    """One unit of background work and what is known about it."""

    id: str
    task: str
    payload: Any
    key: Hashable | None = None
    status: Status = "queued"
    progress: float = 0.0
    stage: str = "queued"
    error: str | None = None
    error_kind: str | None = None  # "input": a FieldError (bad input); else "internal"
    input_error: Exception | None = None  # that FieldError, with its loc
    result: Any = None
    worker_pid: int | None = None  # the process running it (local pool), once started
    cached: bool = False
    created: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    cancel_requested: bool = False
    cancel_reason: str = "cancelled"
    client: str | None = None  # who started it (app.web.clients.client_of), for per_client
    seen: float = field(default_factory=time.monotonic)
    """Last sign of interest (submitted, polled, a follower left): the reaper's clock."""
    after: Job | None = None  # the job this one waits for before it is queued
    future: Future = field(default_factory=Future)
    on_done: Callable[[Job], None] | None = None
    events: list[dict[str, Any]] = field(default_factory=list)
    """Every change of status, progress or stage, in order (what the event stream replays)."""
    observer: Callable[[Job], None] | None = None  # told of each change (the job board's)
    copied: int = 0  # of ``events``, those on the job board (app/web/board.py)
    _followers: set[tuple[asyncio.AbstractEventLoop, asyncio.Event]] = field(
        default_factory=set, init=False, repr=False, compare=False)
    _followers_lock: threading.Lock = field(default_factory=threading.Lock, init=False,
                                            repr=False, compare=False)
    _dependents: list[Job] = field(default_factory=list, init=False, repr=False, compare=False)

    def record(self) -> None:
        """Append the current snapshot to ``events`` if it differs from the last one, and wake
        whoever follows the job."""
        snapshot = self.snapshot()
        if (not self.events or self.events[-1] != snapshot) and \
                (len(self.events) < 500 or self.final):
            self.events.append(snapshot)  # before the wake-up: a woken follower sees it
            with self._followers_lock:
                followers = list(self._followers)
            for loop, changed in followers:  # record() runs on any thread: hand over to the loop
                with contextlib.suppress(RuntimeError):  # that loop closed: nobody listens
                    loop.call_soon_threadsafe(changed.set)
            if self.observer is not None:
                self.observer(self)

    async def follow(self) -> AsyncIterator[dict[str, Any]]:
        """Every event from the job's start, then each new one when it is recorded, ending
        with the final one.

        Hand-written because the events come from the pool's threads and the follower is a
        coroutine: an :class:`asyncio.Event` per follower, set through the follower's loop
        (``call_soon_threadsafe``), wakes it on each change instead of a polling tick; the
        list ``events`` stays the one record, so a late follower replays it all.
        """
        changed = asyncio.Event()
        with self.following(changed):
            sent = 0
            while True:
                changed.clear()  # before reading: a change recorded after this sets it again
                new = self.events[sent:]
                sent += len(new)
                for event in new:
                    yield event
                    if event["status"] in FINAL:
                        return
                if not new:
                    await changed.wait()

    @contextlib.contextmanager
    def following(self, changed: asyncio.Event | None = None) -> Iterator[asyncio.Event]:
        """Count the calling coroutine as a follower while inside (an event stream, a request
        awaiting the job); ``changed`` is set on each change. Leaving, also by cancellation
        (a client that went away), restarts the reaper's clock."""
        changed = changed or asyncio.Event()
        follower = (asyncio.get_running_loop(), changed)
        with self._followers_lock:
            self._followers.add(follower)
        try:
            yield changed
        finally:
            with self._followers_lock:
                self._followers.discard(follower)
            self.seen = time.monotonic()

    @property
    def followers(self) -> int:
        """How many follow the job now: coroutines (a stream that ended leaves none) and live
        jobs waiting for it."""
        with self._followers_lock:
            return len(self._followers) + sum(not job.final for job in self._dependents)

    def touch(self) -> None:
        """A sign of interest that is not following (a status poll): the reaper waits again."""
        self.seen = time.monotonic()


class JobPool:
    """Worker processes, a bounded queue of jobs, and the record of recent jobs."""

    def __init__(self, *, workers: int = 2, queue_size: int = 32, time_limit: float = 60.0,
                 history: int = 1000, start_method: str = "forkserver",
                 worker_setup: Callable[[], None] | None = None, per_client: int | None = None,
                 abandon_after: float | None = None, node: str = "",
                 board: JobBoard | None = None) -> None:
        """``worker_setup``: called in each worker process before it serves tasks, e.g. a test
        adding tasks to ``app.analysis.tasks.TASKS``; a module-level function (it is pickled by
        name into the process). ``per_client``: live jobs one client may have started (None:
        no limit). ``abandon_after``: seconds a live job may go unfollowed before it is
        cancelled (None: never). ``node``: prefix of the job ids (``<node>.<token>``,
        app/web/ids.py), so a proxy can route ``/api/derivations/<id>`` to this process.
        ``board``: where the jobs are copied for every HTTP process to read (app/web/board.py;
        with Redis), or None: only this process knows them."""
        self.size = workers
        self.node = node
        self.time_limit = time_limit
        self.history = history
        self.queue_size = queue_size
        self.per_client = per_client
        self.abandon_after = abandon_after
        self.board = board
        self._observer = None if board is None else board.changed  # each job's changes to it
        # unbounded: the bound is on jobs still queued (_waiting), so a cancelled job left in
        # the queue until a dispatcher pops it takes no place
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._waiting: set[str] = set()
        self._by_client: dict[str, set[str]] = {}
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._live: dict[Hashable, Job] = {}
        self._lock = threading.RLock()
        self._threads: list[threading.Thread] = []
        self._processes: pebble.ProcessPool | None = None
        self._progress: Any = None  # the workers' progress queue
        self._running: dict[str, Any] = {}  # job id -> its pebble future
        self._ended: dict[str, threading.Event] = {}  # job id -> its last progress came
        self._threads_progress: threading.Thread | None = None
        self._wakeups: list[threading.Event] = []  # per slot: set to wake its dispatcher
        self._worker_setup = worker_setup
        self._start_method = start_method
        self._started = False
        self._stopping = False
        self._reaper_stop = threading.Event()
        self._reaper: threading.Thread | None = None

    # -- life cycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Start the worker processes and their dispatcher threads (idempotent)."""
        with self._lock:
            if self._started or self._stopping:
                return
            self._started = True
            context = multiprocessing.get_context(self._start_method)
            if self._start_method == "forkserver":
                context.set_forkserver_preload(["app.web.jobs"])
            self._context = context
            self._progress = context.Queue()
            self._processes = self._new_processes()
            progress = threading.Thread(target=self._relay_progress, args=(self._progress,),
                                        daemon=True, name="termscope-jobs-progress")
            self._threads_progress = progress
            progress.start()
            self._wakeups = [threading.Event() for _ in range(self.size)]
            for slot in range(self.size):
                thread = threading.Thread(target=self._run_slot, args=(slot,), daemon=True,
                                          name=f"termscope-jobs-{slot}")
                self._threads.append(thread)
                thread.start()
            if self.board is not None:
                self.board.start(self.cancel)
            if self.abandon_after is not None:
                self._reaper_stop.clear()
                reaper = threading.Thread(target=self._reap, daemon=True,
                                          name="termscope-jobs-reaper")
                self._reaper = reaper
                reaper.start()

    def stop(self) -> None:
        """Cancel what is left, stop the dispatchers and their processes (restartable)."""
        with self._lock:
            if self._stopping:
                return
            self._stopping = True
            jobs = list(self._jobs.values())
        self._reaper_stop.set()
        if self._reaper is not None:
            self._reaper.join(timeout=5)
            self._reaper = None
        for job in jobs:
            if not job.final:
                job.cancel_requested = True
        self._wake()
        while True:  # drop what waits, then wake each dispatcher
            try:
                waiting = self._queue.get_nowait()
            except queue.Empty:
                break
            if waiting is not None:
                self._finish(waiting, "cancelled", error="server stopping")
        for _ in self._threads:
            self._queue.put(None)
        for thread in self._threads:
            thread.join(timeout=10)
        if self._processes is not None:
            self._processes.stop()
            self._processes.join(timeout=10)
        if self._progress is not None:
            self._progress.put(None)  # the progress thread's end
            if self._threads_progress is not None:
                self._threads_progress.join(timeout=5)
            self._progress.close()
        if self.board is not None:
            self.board.stop()
        with self._lock:  # stopped: a later start() (a new lifespan) begins afresh
            self._threads, self._wakeups = [], []
            self._processes = self._progress = None
            self._started = self._stopping = False

    def health(self) -> str:
        """"ok", or what keeps jobs from running (for /api/health): a dispatcher thread that
        stopped, the job board's Redis away."""
        return self._with_board(self.dispatch_health())

    def _with_board(self, health: str) -> str:
        """``health``, or when it is "ok" what the job board says of its Redis."""
        return health if health != "ok" or self.board is None else self.board.health()

    def dispatch_health(self) -> str:
        """"ok", or which of this process's dispatchers or worker processes stopped."""
        with self._lock:
            if not self._started or self._stopping:
                return "ok"
            stopped = sum(not thread.is_alive() for thread in self._threads)
            processes = self._processes
        if processes is not None and not processes.active:
            return "the worker processes' pool stopped"
        if stopped:
            return f"{stopped} of {len(self._threads)} job dispatchers stopped"
        return "ok"

    # -- the API ----------------------------------------------------------------------------
    def submit(self, task: str, payload: Any, *, key: Hashable | None = None,
               cached: bool = False, on_done: Callable[[Job], None] | None = None,
               client: str | None = None, after: Job | None = None,
               prepare: Callable[[Job], None] | None = None) -> Job:
        """Queue a job, or return the live (queued or running) job with the same ``key``.

        ``after``: a live job this one waits for; when it is done, ``prepare(job)`` (e.g. put
        the model it made into the payload) and the job is queued; when it failed, this one
        fails alike; when it was cancelled, this one runs by itself. Raises
        :class:`TooManyJobsError` when ``client`` has ``per_client`` live jobs (with a board:
        in every process), and
        :class:`QueueFullError` when ``queue_size`` jobs wait.
        """
        self.start()
        client = client if client is not None else CURRENT_CLIENT.get()
        with self._lock:
            if key is not None and key in self._live:
                return self._live[key]
            mine = self._by_client.get(client, set()) if client is not None else set()
            if self.per_client is not None and len(mine) >= self.per_client:
                raise TooManyJobsError(self.per_client)
            if len(self._waiting) >= self.queue_size:
                raise QueueFullError("the derivation queue is full")
            job = Job(new_id(self.node), task, payload, key=key, cached=cached,
                      on_done=on_done, client=client, observer=self._observer)
            # its jobs in the other processes: one Redis call, under the lock so that this
            # process admits one job at a time (a Redis away costs one timeout, then rests)
            if self.board is not None and client is not None and self.per_client is not None \
                    and not self.board.claim(client, job, self.per_client):
                raise TooManyJobsError(self.per_client)
            self._waiting.add(job.id)
            if client is not None:
                self._by_client.setdefault(client, set()).add(job.id)
            self._remember(job)
            if key is not None:
                self._live[key] = job
            if after is not None and not after.final:
                job.after, job.stage = after, "waiting for the same structure's derivation"
                with after._followers_lock:
                    after._dependents.append(job)
            job.record()
        if self.board is not None:
            self.board.copy(job)  # on the board before its id is answered
        if job.after is None:
            self._queue.put(job)
        else:
            after_job = job.after
            after_job.future.add_done_callback(
                lambda _: self._released(job, after_job, prepare))
        return job

    def _released(self, job: Job, after: Job, prepare: Callable[[Job], None] | None) -> None:
        """The job ``job`` waited for is final: queue ``job`` (or fail it as that one failed)."""
        with after._followers_lock:
            after._dependents = [j for j in after._dependents if j is not job]
        if job.final:
            return
        if job.cancel_requested or self._stopping:
            self._finish(job, "cancelled", error=job.cancel_reason)
            return
        if after.status == "failed":
            job.error_kind, job.input_error = after.error_kind, after.input_error
            self._finish(job, "failed", error=after.error)
            return
        if after.status == "done" and prepare is not None:
            with contextlib.suppress(Exception):  # a prepare that fails: it derives by itself
                prepare(job)
        with self._lock:
            job.stage = "queued"
            job.record()
        self._queue.put(job)

    def finished_job(self, result: Any, *, cached: bool = True, stage: str = "done") -> Job:
        """Record a job that needed no work (its result was cached)."""
        job = Job(new_id(self.node), "cached", None, cached=cached, observer=self._observer)
        with self._lock:
            self._remember(job)
        job.started = job.created
        self._finish(job, "done", result=result, stage=stage)
        if self.board is not None:
            self.board.copy(job)
        return job

    def live(self, key: Hashable) -> Job | None:
        """The live job with ``key``, if any."""
        with self._lock:
            return self._live.get(key)

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id)

    async def find(self, job_id: str) -> Job | BoardJob | None:
        """The job, this process's or (with a board) another's as the board has it."""
        job = self.get(job_id)
        if job is None and self.board is not None:
            return await self.board.job(job_id)
        return job

    def cancel(self, job_id: str, reason: str = "cancelled") -> Job | None:
        """Ask a job to stop: a queued job is dropped, a running one has its process killed."""
        job = self.get(job_id)
        if job is None or job.final:
            return job
        with self._lock:
            job.cancel_requested = True
            job.cancel_reason = reason
            if job.status == "queued":
                self._finish(job, "cancelled", error=reason)
        self._wake()  # a running job's dispatcher kills its worker now
        return job

    @property
    def queued(self) -> int:
        """Jobs admitted and not yet running (those waiting for another job included)."""
        with self._lock:
            return len(self._waiting)

    def live_jobs(self, client: str) -> int:
        """Live jobs ``client`` started (what ``per_client`` bounds)."""
        with self._lock:
            return len(self._by_client.get(client, ()))

    # -- inside -----------------------------------------------------------------------------
    def _wake(self) -> None:
        """Stop every running job whose cancel was asked (pebble kills its process), and wake
        every dispatcher to look at its job's cancel flag (a spare wake-up is cheap)."""
        with self._lock:
            asked = [future for job_id, future in self._running.items()
                     if self._jobs.get(job_id) is None or self._jobs[job_id].cancel_requested]
        for future in asked:
            future.cancel()
        for wakeup in list(self._wakeups):
            wakeup.set()

    def _reap(self) -> None:
        """The reaper thread: cancel live jobs nobody followed for ``abandon_after`` s."""
        assert self.abandon_after is not None
        tick = min(1.0, self.abandon_after / 4)
        while not self._reaper_stop.wait(tick):
            now = time.monotonic()
            with self._lock:
                jobs = [job for job in self._jobs.values() if not job.final]
            for job in jobs:
                if job.followers == 0 and now - job.seen > self.abandon_after and not (
                        self.board is not None
                        and self.board.seen_elsewhere(job.id, self.abandon_after)):
                    self.cancel(job.id, reason="abandoned: nobody followed the job for "
                                               f"{self.abandon_after:g} s")

    def _remember(self, job: Job) -> None:
        self._jobs[job.id] = job
        while len(self._jobs) > self.history:
            oldest = next(iter(self._jobs.values()))
            if not oldest.final:
                break
            self._jobs.popitem(last=False)

    def _finish(self, job: Job, status: Status, *, result: Any = None, error: str | None = None,
                stage: str | None = None) -> None:
        with self._lock:
            if job.final:
                return
            if job.key is not None and self._live.get(job.key) is job:
                del self._live[job.key]
            self._waiting.discard(job.id)
            if job.client is not None:
                mine = self._by_client.get(job.client)
                if mine is not None:
                    mine.discard(job.id)
                    if not mine:
                        del self._by_client[job.client]
        if self.board is not None:
            self.board.release(job)
        if status == "done" and job.on_done is not None:
            job.result = result
            try:
                job.on_done(job)
            except Exception as failure:  # a bad result is a failed job, not a dead thread
                status, error = "failed", f"{type(failure).__name__}: {failure}"
        with self._lock:
            if status != "done":
                job.result = None
            elif job.on_done is None:
                job.result = result
            job.error = error
            job.status = status
            job.stage = stage or status
            if status == "done":
                job.progress = 1.0
            job.finished = time.time()
            job.payload = None  # the models it carried are cached elsewhere or not needed
            job.record()
        if status == "done":
            job.future.set_result(job)
        else:
            job.future.set_exception(JobFailedError(job))

    def _new_processes(self) -> pebble.ProcessPool:
        return pebble.ProcessPool(max_workers=self.size, initializer=worker_init,
                                  initargs=(self._progress, self._worker_setup),
                                  context=self._context)

    def _renew_processes(self, old: pebble.ProcessPool) -> None:
        """``old``, whose workers all died, replaced by a new pool (pebble's stays broken);
        once, when several dispatchers see it."""
        with self._lock:
            if self._processes is not old or self._stopping:
                return
            self._processes = self._new_processes()
        with contextlib.suppress(Exception):
            old.stop()

    def _relay_progress(self, progress: Any) -> None:
        """The progress thread: each worker message recorded on its job, until None."""
        while True:
            try:
                message = progress.get()
            except (EOFError, OSError, ValueError):  # the queue closed under us: stopping
                return
            if message is None:
                return
            job_id, fraction, stage = message
            job = self.get(job_id)
            if job is None:
                continue
            with self._lock:
                if job.final:  # a late message after the job's answer
                    continue
                if fraction == "started":
                    job.worker_pid = stage
                    continue
                if fraction == "ended":
                    ended = self._ended.get(job_id)
                    if ended is not None:
                        ended.set()
                    continue
                job.progress, job.stage = max(job.progress, fraction), stage
                job.record()

    def _run_slot(self, slot: int) -> None:
        while True:
                job = self._queue.get()
                if job is None:
                    return
                with self._lock:
                    if job.status != "queued" or job.cancel_requested:
                        self._finish(job, "cancelled", error=job.cancel_reason)
                        continue
                    self._waiting.discard(job.id)
                    job.status, job.stage, job.started = "running", "starting", time.time()
                    job.record()
                try:
                    self._run(slot, job)
                except Exception as failure:  # a bug or a malformed answer: the job fails,
                    LOG.exception("job %s: its dispatch failed", job.id)  # not the dispatcher
                    if not job.final:
                        job.error_kind = "internal"
                        self._finish(job, "failed", error=f"the job's dispatch failed: "
                                                          f"{type(failure).__name__}: {failure}")

    def _run(self, slot: int, job: Job) -> None:
        """Run ``job`` in a worker process, to its end, its time limit or its cancel."""
        processes = self._processes
        if processes is None:
            raise RuntimeError("the pool is not started")
        try:
            future = processes.schedule(run_task, args=(job.id, job.task, job.payload),
                                              timeout=self.time_limit)
        except Exception as failure:  # the payload does not pickle, the pool broke
            if not processes.active:
                job.error_kind = "unavailable"
                self._renew_processes(processes)
            self._finish(job, "failed", error=f"worker unavailable: {failure}")
            return
        ended = threading.Event()
        with self._lock:
            self._running[job.id] = future
            self._ended[job.id] = ended
        if job.cancel_requested:  # asked while it was being scheduled
            future.cancel()
        try:
            answer = future.result()
        except CancelledError:
            self._finish(job, "cancelled", error=job.cancel_reason)
            return
        except TimeoutError:
            self._finish(job, "failed",
                         error=f"stopped: the time limit of {self.time_limit:g} s was reached")
            return
        except pebble.ProcessExpired:  # killed from outside, out of memory: 503, as a job
            job.error_kind = "unavailable"  # whose RQ worker died (app.web.queue), not 422
            self._finish(job, "failed", error="the worker process died (killed, or out of "
                                              "memory)")
            return
        except BrokenProcessPool as broken:  # workers that die as they start: a new pool
            job.error_kind = "unavailable"  # for the next job, this one answered 503
            self._renew_processes(processes)
            self._finish(job, "failed", error=f"the worker processes failed: {broken}")
            return
        else:
            ended.wait(timeout=PROGRESS_GRACE)  # its progress recorded before its end
        finally:
            with self._lock:
                self._running.pop(job.id, None)
                self._ended.pop(job.id, None)
        if answer[0] == "done":
            self._finish(job, "done", result=answer[1])
        else:
            job.error_kind, job.input_error = answer[2], answer[3]
            self._finish(job, "failed", error=answer[1])


class JobFailedError(RuntimeError):
    """Raised by a job's future when it failed or was cancelled."""

    def __init__(self, job: Job) -> None:
        super().__init__(job.error or job.status)
        self.job = job
