"""Background jobs: a pool of worker processes with progress, a time limit and cancellation.

Each worker slot is one process (``app.web.tasks.worker_main``) talking over its own pipe, and
one dispatcher thread in the server that feeds it jobs from a bounded queue and relays its
progress. The dispatcher sleeps in :func:`multiprocessing.connection.wait` on the worker's
pipe, its process sentinel and a wake-up socket, so a message, a death or a cancellation is
handled when it happens and the time limit is the wait's timeout. A job that runs past its time
limit, or is cancelled while running, is stopped by killing its process; a fresh process takes
the slot. The server's event loop never blocks on a job: callers wait on its ``future`` or
follow its events (:meth:`Job.follow`), woken by the thread that records each change.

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
import queue
import socket
import threading
import time
from collections import OrderedDict
from collections.abc import AsyncIterator, Callable, Hashable, Iterator
from concurrent.futures import Future
from contextvars import ContextVar
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from typing import Any, Literal

from app.web.ids import new_id
from app.web.tasks import worker_main

LOG = logging.getLogger("termscope.jobs")

Status = Literal["queued", "running", "done", "failed", "cancelled"]
FINAL: frozenset[str] = frozenset({"done", "failed", "cancelled"})
CURRENT_CLIENT: ContextVar[str | None] = ContextVar("termscope_client", default=None)
"""The client of the request being served (set by app.web.clients.ClientMiddleware): a job
submitted without ``client`` counts as this one's."""
CURRENT_RECEIVE: ContextVar[Callable[[], Any] | None] = ContextVar("termscope_receive",
                                                                   default=None)
"""The ASGI ``receive`` of the HTTP request being served (set by the same middleware): what
tells a request awaiting a job that its client went away (``http.disconnect``)."""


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
class Job:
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

    @property
    def final(self) -> bool:
        return self.status in FINAL

    def snapshot(self) -> dict[str, Any]:
        """Status, progress and stage (what a progress event carries)."""
        data: dict[str, Any] = {"status": self.status, "progress": round(self.progress, 4),
                                "stage": self.stage}
        if self.error is not None:
            data["error"] = self.error
        return data


def _worker_process(conn: Any, setup: Callable[[], None] | None) -> None:
    """A worker process: ``setup`` (if any) in the process, then the task loop."""
    if setup is not None:
        setup()
    worker_main(conn)


class _Worker:
    """One worker process and the server's end of its pipe."""

    def __init__(self, context: Any, setup: Callable[[], None] | None = None) -> None:
        self.conn, child = context.Pipe(duplex=True)
        self.process = context.Process(target=_worker_process, args=(child, setup),
                                       daemon=True, name="termscope-worker")
        self.process.start()
        child.close()

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.process.kill()
        else:
            try:
                self.conn.send(None)
            except (OSError, ValueError):
                self.process.kill()
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout=5)
        self.conn.close()


class _Wakeup:
    """A socket pair a dispatcher waits on beside its worker's pipe and process sentinel.

    Hand-written because :func:`multiprocessing.connection.wait` waits on file descriptors
    only: a thread that cancels a running job (or stops the pool) writes a byte here to wake
    the dispatcher now rather than at the job's deadline; a ``threading.Event`` cannot be
    waited on together with a pipe. Both ends are non-blocking: a full buffer already means
    a pending wake-up.
    """

    def __init__(self) -> None:
        self.reader, self._writer = socket.socketpair()
        self.reader.setblocking(False)
        self._writer.setblocking(False)

    def set(self) -> None:
        with contextlib.suppress(OSError):  # full: a wake-up is pending; closed: stopped
            self._writer.send(b"\0")

    def clear(self) -> None:
        with contextlib.suppress(OSError):  # BlockingIOError: drained
            while self.reader.recv(4096):
                pass

    def close(self) -> None:
        self.reader.close()
        self._writer.close()


class JobPool:
    """Worker processes, a bounded queue of jobs, and the record of recent jobs."""

    def __init__(self, *, workers: int = 2, queue_size: int = 32, time_limit: float = 60.0,
                 history: int = 1000, start_method: str = "forkserver",
                 worker_setup: Callable[[], None] | None = None, per_client: int | None = None,
                 abandon_after: float | None = None, node: str = "") -> None:
        """``worker_setup``: called in each worker process before it serves tasks, e.g. a test
        adding tasks to ``app.web.tasks.TASKS``; a module-level function (it is pickled by
        name into the process). ``per_client``: live jobs one client may have started (None:
        no limit). ``abandon_after``: seconds a live job may go unfollowed before it is
        cancelled (None: never). ``node``: prefix of the job ids (``<node>.<token>``,
        app/web/ids.py), so a proxy can route ``/api/derivations/<id>`` to this process."""
        self.size = workers
        self.node = node
        self.time_limit = time_limit
        self.history = history
        self.queue_size = queue_size
        self.per_client = per_client
        self.abandon_after = abandon_after
        # unbounded: the bound is on jobs still queued (_waiting), so a cancelled job left in
        # the queue until a dispatcher pops it takes no place
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._waiting: set[str] = set()
        self._by_client: dict[str, set[str]] = {}
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._live: dict[Hashable, Job] = {}
        self._lock = threading.RLock()
        self._threads: list[threading.Thread] = []
        self._workers: list[_Worker | None] = []
        self._wakeups: list[_Wakeup] = []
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
                context.set_forkserver_preload(["app.web.tasks"])
            self._context = context
            self._workers = [None] * self.size
            self._wakeups = [_Wakeup() for _ in range(self.size)]
            for slot in range(self.size):
                thread = threading.Thread(target=self._run_slot, args=(slot,), daemon=True,
                                          name=f"termscope-jobs-{slot}")
                self._threads.append(thread)
                thread.start()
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
        with self._lock:  # stopped: a later start() (a new lifespan) begins afresh
            for thread, wakeup in zip(self._threads, self._wakeups):
                if not thread.is_alive():  # one still waiting on it keeps it open
                    wakeup.close()
            self._threads, self._workers, self._wakeups = [], [], []
            self._started = self._stopping = False

    def health(self) -> str:
        """"ok", or what keeps jobs from running (for /api/health): a dispatcher thread that
        stopped."""
        with self._lock:
            if not self._started or self._stopping:
                return "ok"
            stopped = sum(not thread.is_alive() for thread in self._threads)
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
        :class:`TooManyJobsError` when ``client`` has ``per_client`` live jobs, and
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
                      on_done=on_done, client=client)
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
        job = Job(new_id(self.node), "cached", None, cached=cached)
        with self._lock:
            self._remember(job)
        job.started = job.created
        self._finish(job, "done", result=result, stage=stage)
        return job

    def live(self, key: Hashable) -> Job | None:
        """The live job with ``key``, if any."""
        with self._lock:
            return self._live.get(key)

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id)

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
        """Wake every dispatcher to look at its job's cancel flag (a spare wake-up is cheap)."""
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
                if job.followers == 0 and now - job.seen > self.abandon_after:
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

    def _worker(self, slot: int) -> _Worker:
        worker = self._workers[slot]
        if worker is None or not worker.process.is_alive():
            if worker is not None:
                worker.stop(kill=True)
            worker = self._workers[slot] = _Worker(self._context, self._worker_setup)
        return worker

    def _replace(self, slot: int) -> None:
        worker = self._workers[slot]
        if worker is not None:
            worker.stop(kill=True)
        self._workers[slot] = None if self._stopping else \
            _Worker(self._context, self._worker_setup)

    def _run_slot(self, slot: int) -> None:
        try:
            try:
                self._worker(slot)  # start the process now: the first job does not wait for it
            except Exception:  # retried, and reported, when a job comes
                self._workers[slot] = None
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
        finally:
            worker = self._workers[slot] if slot < len(self._workers) else None
            if worker is not None:
                worker.stop()
                self._workers[slot] = None

    def _run(self, slot: int, job: Job) -> None:
        try:
            worker = self._worker(slot)
            worker.conn.send((job.id, job.task, job.payload))
        except Exception as failure:  # the process could not start or take the job
            self._replace(slot)
            self._finish(job, "failed", error=f"worker unavailable: {failure}")
            return
        deadline = time.monotonic() + self.time_limit
        wakeup = self._wakeups[slot]
        while True:
            if job.cancel_requested:
                self._replace(slot)
                self._finish(job, "cancelled", error=job.cancel_reason)
                return
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._replace(slot)
                self._finish(job, "failed",
                             error=f"stopped: the time limit of {self.time_limit:g} s was reached")
                return
            # asleep until a message, the worker's death, a wake-up or the deadline
            ready = wait([worker.conn, worker.process.sentinel, wakeup.reader], timeout=remaining)
            if wakeup.reader in ready:
                wakeup.clear()  # then the loop looks at the cancel flag
            if worker.conn in ready:  # before the sentinel: a last message is not lost
                try:
                    message = worker.conn.recv()
                except (EOFError, OSError):
                    self._worker_died(slot, job)
                    return
            elif worker.process.sentinel in ready:
                self._worker_died(slot, job)
                return
            else:
                continue
            kind = message[0]
            if kind == "progress":
                with self._lock:
                    job.progress, job.stage = max(job.progress, message[2]), message[3]
                    job.record()
            elif kind == "done":
                self._finish(job, "done", result=message[2])
                return
            else:
                job.error_kind = message[3] if len(message) > 3 else "internal"
                job.input_error = message[4] if len(message) > 4 else None
                self._finish(job, "failed", error=message[2])
                return


    def _worker_died(self, slot: int, job: Job) -> None:
        """The job's worker process died (killed from outside, out of memory): a new one takes
        the slot and the job fails as ``unavailable`` (503 + Retry-After), as a job whose RQ
        worker died does (app.web.queue), not as the arm's fault."""
        self._replace(slot)
        job.error_kind = "unavailable"
        self._finish(job, "failed", error="the worker process died (killed, or out of memory)")

class JobFailedError(RuntimeError):
    """Raised by a job's future when it failed or was cancelled."""

    def __init__(self, job: Job) -> None:
        super().__init__(job.error or job.status)
        self.job = job
