"""The job pool's tasks on RQ (Redis Queue) workers, when
``TERMSCOPE_JOB_QUEUE=rq``: ``termscope worker`` on any machine that reaches the Redis of
``TERMSCOPE_REDIS_URL`` runs them.

The server keeps its :class:`~app.web.jobs.JobPool` — admission (a bounded queue answering 503
with Retry-After, at most a few live jobs per client answering 429), job records, progress
events, the reaper — and :class:`QueuePool` only changes where a job of a registered task
runs (any of ``app.analysis.tasks.TASKS``; app/web/queue_tasks.py): each dispatcher slot
hands its job to RQ and
follows it there instead of sending it to a local process. Why RQ, by what the jobs need, in
docs/deployment.md:

- **progress**: the worker appends each stage to the RQ job's ``meta``; the dispatcher relays
  every one, in order, as the local pool's worker messages are;
- **cancellation** and **the time limit** stop the work by killing the work horse (RQ's
  stop-job command: SIGKILL), which stops C-level symengine work too — RQ's own
  ``job_timeout`` raises in Python only when the C++ call returns, so the limit is the
  dispatcher's, as in the local pool (``job_timeout`` stays as a backstop for a server gone);
- **a worker that dies** (kill -9, a machine lost) leaves its RQ job "started" for good: the
  dispatcher watches the heartbeat the worker writes every ``HEARTBEAT`` s while it works, and
  when it stops for ``DEAD_AFTER`` s (or the worker is no longer registered) it fails the RQ
  job and enqueues it once more, for another worker (the jobs are pure functions); with no
  other worker registered, or a second death, the job fails as "unavailable" (503 +
  Retry-After);
- **memory**: RQ forks a fresh work horse for every job, which exits after it.
"""

from __future__ import annotations

import functools
import re
import time
from collections.abc import Callable, Iterable
from typing import Any

from app.dynamics.errors import FieldError
from app.web.jobs import Job, JobPool

try:
    from redis.exceptions import ConnectionError as _RedisConnectionError
    from redis.exceptions import TimeoutError as _RedisTimeoutError

    _REDIS_DOWN: tuple[type[BaseException], ...] = (_RedisConnectionError, _RedisTimeoutError,
                                                    OSError)
except ImportError:  # without redis the queue is never used
    _REDIS_DOWN = (OSError,)
from app.web.queue_tasks import REMOTE, RemoteTask

QUEUE = "termscope-derivations"
POLL = 0.05
"""Seconds between looks at the RQ job while it runs (its progress, its end)."""
BACKSTOP = 30
"""Seconds past the time limit after which RQ itself gives up on a job (a server gone)."""
HEARTBEAT = 1
"""Seconds between a working ``termscope worker``'s heartbeats (RQ's job monitoring
interval: the worker process writes ``last_heartbeat`` while its work horse runs)."""
DEAD_AFTER = 5.0
"""Seconds without a heartbeat after which the worker running a job counts as dead."""
LOOK_AT_WORKER = 0.5
"""Seconds between looks at the running job's worker (its heartbeat)."""
NO_WORKER_AFTER = 5.0
"""Seconds a job waits with no worker registered on the queue before it fails as unavailable
(instead of waiting out the whole time limit for a worker that is not there)."""
HEALTH_EVERY = 1.0
"""Seconds /api/health reuses its last look at Redis and the workers (it is polled often)."""
RECONNECT = (0.5, 5.0)
"""A worker's first and longest wait (s) before it starts again after losing its Redis."""

UNAVAILABLE = "unavailable"
"""``Job.error_kind`` of a job the queue could not run (Redis away, no worker, its workers
died): the API answers 503 with Retry-After, as for a full queue; neither the arm's fault nor
a bug."""


def _connection(url: str) -> Any:
    import redis

    return redis.Redis.from_url(url)


def _queue(connection: Any) -> Any:
    from rq import Queue
    from rq.serializers import JSONSerializer

    return Queue(QUEUE, connection=connection, serializer=JSONSerializer)


def rq_job_id(job_id: str, attempt: int = 0) -> str:
    """The RQ job id of the pool's job ``job_id`` (its ``attempt``-th run): RQ takes letters,
    digits, ``_`` and ``-`` only, so anything else in the pool's id becomes ``_``."""
    safe = re.sub(r"[^A-Za-z0-9_-]", "_", job_id)
    return f"termscope-{safe}" if attempt == 0 else f"termscope-{safe}-retry{attempt}"


class _Heartbeat:
    """Whether the worker running an RQ job still lives: its ``last_heartbeat`` changes.

    Judged by this server's own clock (when the value last changed), not by comparing the
    worker's timestamp with ours, so clocks of different machines need not agree."""

    def __init__(self) -> None:
        self.worker: str | None = None
        self.beat: bytes | None = None
        self.changed = 0.0
        self.looked = 0.0

    def dead(self, remote: Any, now: float) -> str | None:
        """The name of the job's worker if it has stopped, else None (looks at most every
        ``LOOK_AT_WORKER`` s)."""
        from rq import Worker

        if now - self.looked < LOOK_AT_WORKER:
            return None
        self.looked = now
        name = remote.connection.hget(remote.key, "worker_name")
        name = name.decode() if isinstance(name, bytes) else name
        if not name:
            return None
        beat = remote.connection.hget(Worker.redis_worker_namespace_prefix + name,
                                      "last_heartbeat")
        if beat is None:  # no longer registered: it shut down, or its key expired
            return name
        if name != self.worker or beat != self.beat:
            self.worker, self.beat, self.changed = name, beat, now
            return None
        return name if now - self.changed > DEAD_AFTER else None


class QueuePool(JobPool):
    """A :class:`JobPool` whose jobs run on RQ workers (see the
    module's docstring)."""

    def __init__(self, *, redis_url: str, **options: Any) -> None:
        super().__init__(**options)
        self.redis_url = redis_url
        self._rq: Any = None
        self._worker_seen = time.monotonic()  # when a worker was last seen registered
        self._worker_looked = 0.0
        self._health: tuple[float, str] = (0.0, "ok")

    def _rq_queue(self) -> Any:
        if self._rq is None:
            self._rq = _queue(_connection(self.redis_url))
        return self._rq

    def _run(self, slot: int, job: Job) -> None:
        task = REMOTE.get(job.task)
        if task is None:
            super()._run(slot, job)
            return
        try:
            arguments = task.arguments(job.payload)
        except Exception as failure:  # a payload that is not JSON-able: a bug, said as one
            job.error_kind = "internal"
            self._finish(job, "failed", error=f"{type(failure).__name__}: {failure}")
            return
        for attempt in range(2):
            try:
                remote = self._rq_queue().enqueue_call(
                    task.function, args=arguments, job_id=rq_job_id(job.id, attempt),
                    timeout=int(self.time_limit) + BACKSTOP, result_ttl=600, failure_ttl=600,
                    ttl=int(self.time_limit) + BACKSTOP, at_front=attempt > 0)
            except Exception as failure:  # Redis unreachable: the job fails, the server serves
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"the job queue is unreachable: {failure}")
                return
            dead = self._follow(slot, job, remote, task)
            if dead is None:
                return
            self._abandon(remote, dead)
            if attempt == 0 and self._other_workers(remote, dead):
                with self._lock:
                    job.stage = f"its worker {dead} stopped: retrying on another"
                    job.record()
                continue
            job.error_kind = UNAVAILABLE
            self._finish(job, "failed", error=(
                f"the worker running the job ({dead}) stopped answering"
                + (" twice" if attempt else " and no other worker is registered")))
            return

    def _relay(self, job: Job, meta: dict[str, Any], relayed: int) -> int:
        """Record the stages of the RQ job's ``meta`` after the first ``relayed`` as the job's
        events, in order; how many are relayed now."""
        if not isinstance(meta, dict):
            raise ValueError(f"its meta is not a mapping: {str(meta)[:80]}")
        events = meta.get("events") or []
        if not isinstance(events, list):
            raise ValueError(f"its meta's events are not a list: {str(events)[:80]}")
        if len(events) > relayed:
            stages = [_stage(event) for event in events[relayed:]]
            with self._lock:
                for fraction, stage in stages:
                    job.progress, job.stage = max(job.progress, fraction), stage
                    job.record()
        return max(relayed, len(events))

    def _follow(self, slot: int, job: Job, remote: Any, task: RemoteTask) -> str | None:
        """Relay the RQ job's progress, and its end, to ``job``; stop it (kill its work
        horse) when ``job`` is cancelled or reaches its time limit. None once ``job`` is
        final; the name of the worker if the one running it died (``job`` still running)."""
        from rq.exceptions import InvalidJobOperation
        from rq.job import JobStatus

        waiting_since = time.monotonic()
        deadline: float | None = None  # from the moment a worker takes it
        wakeup = self._wakeups[slot]
        heartbeat = _Heartbeat()
        relayed = 0
        while True:
            try:
                status = remote.get_status(refresh=True)
                # a finished job's last stages too: they may have come after the last look
                meta = (remote.get_meta(refresh=True)
                        if status in (JobStatus.STARTED, JobStatus.FINISHED) else {})
                now = time.monotonic()
                dead = heartbeat.dead(remote, now) if status == JobStatus.STARTED else None
            except _REDIS_DOWN as failure:
                self._stop(remote)
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"the job queue went away: {failure}")
                return None
            except InvalidJobOperation:  # its record is gone: Redis restarted, or flushed
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error="the job queue lost the job (its Redis "
                                                  "restarted?)")
                return None
            except Exception as failure:  # a job record that does not decode: a fault, said
                self._stop(remote)
                job.error_kind = "internal"
                self._finish(job, "failed", error=f"the RQ job does not decode: "
                                                  f"{type(failure).__name__}: {failure}")
                return None
            if job.cancel_requested:
                self._stop(remote)
                self._finish(job, "cancelled", error=job.cancel_reason)
                return None
            if status == JobStatus.STARTED and deadline is None:
                deadline = now + self.time_limit
            if deadline is not None and now >= deadline:
                self._stop(remote)
                self._finish(job, "failed",
                             error=f"stopped: the time limit of {self.time_limit:g} s was reached")
                return None
            if deadline is None and not self._workers_seen(remote, now):
                self._stop(remote)
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"no `termscope worker` is registered on the "
                             f"queue {QUEUE!r} (for {NO_WORKER_AFTER:g} s)")
                return None
            if deadline is None and now - waiting_since > self.time_limit:
                self._stop(remote)
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"no worker took the job in "
                             f"{self.time_limit:g} s: is `termscope worker` running?")
                return None
            try:
                relayed = self._relay(job, meta, relayed)
            except (ValueError, TypeError) as failure:  # a malformed meta fails its job only
                self._stop(remote)
                job.error_kind = "internal"
                self._finish(job, "failed", error=f"the worker's progress does not decode: "
                                                  f"{failure}")
                return None
            if status == JobStatus.FINISHED:
                self._finished(job, task, remote.return_value(refresh=True))
                return None
            if status in (JobStatus.FAILED, JobStatus.STOPPED, JobStatus.CANCELED):
                self._finish(job, "failed", error=_failure(remote))
                return None
            if dead is not None:
                return dead
            if wakeup.wait(POLL):  # a cancellation wakes us now
                wakeup.clear()

    def _finished(self, job: Job, task: RemoteTask, answer: Any) -> None:
        if not isinstance(answer, dict):
            self._finish(job, "failed", error="the worker answered nothing")
            return
        if answer.get("input_error"):
            error = answer["input_error"]
            job.error_kind = "input"
            job.input_error = FieldError(tuple(error["loc"]), error["message"])
            self._finish(job, "failed", error=str(error.get("text") or job.input_error))
            return
        if answer.get("error"):
            job.error_kind = "internal"
            self._finish(job, "failed", error=str(answer["error"]))
            return
        try:
            result = task.result(answer)
        except (ValueError, TypeError, KeyError) as failure:
            self._finish(job, "failed", error=f"the worker's answer does not decode: {failure}")
            return
        self._finish(job, "done", result=result)

    def _stop(self, remote: Any) -> None:
        """Stop the RQ job: dequeue it if it waits, kill its work horse if it runs."""
        from rq.command import send_stop_job_command
        from rq.job import JobStatus

        try:
            if remote.get_status(refresh=True) == JobStatus.STARTED:
                send_stop_job_command(remote.connection, remote.id,
                                      serializer=remote.serializer)
            else:
                remote.cancel()
        except Exception:  # gone already, or Redis is: nothing left to stop
            pass

    def _abandon(self, remote: Any, worker: str) -> None:
        """End the RQ job of a dead worker: out of the started registry, failed (as RQ's own
        cleanup of abandoned jobs does, minutes later), its horse told to stop in case the
        worker only stopped beating."""
        from rq.job_lifecycle import record_job_failure

        self._stop(remote)
        try:
            with remote.connection.pipeline() as pipeline:
                remote.started_job_registry.remove_executions(remote, pipeline=pipeline)
                record_job_failure(remote, f"its worker {worker} stopped answering", pipeline)
                pipeline.execute()
        except Exception:  # Redis away: the retry (or the failure) says so next
            pass

    def _workers_seen(self, remote: Any, now: float) -> bool:
        """False once no worker has been registered on the queue for NO_WORKER_AFTER s (looks
        at most every second; a failed look counts as a worker, the next call tells)."""
        from rq import Worker

        if now - self._worker_looked >= 1.0:
            self._worker_looked = now
            try:
                if Worker.count(connection=remote.connection, queue=self._rq_queue()):
                    self._worker_seen = now
            except Exception:
                self._worker_seen = now
        return now - self._worker_seen < NO_WORKER_AFTER

    def health(self) -> str:
        """"ok", or what keeps derivations from running: a stopped dispatcher, Redis not
        answering, no worker registered (looked at most every HEALTH_EVERY s), the board's
        Redis away."""
        local = self.dispatch_health()
        if local != "ok":
            return local
        looked, answer = self._health
        now = time.monotonic()
        if now - looked < HEALTH_EVERY:
            return self._with_board(answer)
        from rq import Worker

        try:
            queue = self._rq_queue()
            queue.connection.ping()
            workers = Worker.count(connection=queue.connection, queue=queue)
            answer = "ok" if workers else (f"no `termscope worker` is registered on the queue "
                                           f"{QUEUE!r}")
        except Exception as failure:
            answer = f"the job queue's Redis does not answer: {type(failure).__name__}"
        self._health = (now, answer)
        return self._with_board(answer)

    def _other_workers(self, remote: Any, dead: str) -> bool:
        """Whether a worker other than ``dead`` is registered on the queue (one that may take
        the retry; a dead one still registered makes the retry wait its time limit)."""
        from rq import Worker

        try:
            return any(worker.name != dead for worker in
                       Worker.all(connection=remote.connection, queue=self._rq_queue()))
        except Exception:
            return False


def _stage(event: Any) -> tuple[float, str]:
    """One progress event of a worker's meta, ``[fraction, stage]``; ValueError otherwise."""
    if not isinstance(event, list | tuple) or len(event) != 2:
        raise ValueError(f"a progress event is not [fraction, stage]: {str(event)[:80]}")
    fraction, stage = event
    if isinstance(fraction, bool) or not isinstance(fraction, int | float):
        raise ValueError(f"a progress fraction is not a number: {str(fraction)[:80]}")
    return float(fraction), str(stage)[:200]


def _failure(remote: Any) -> str:
    try:
        result = remote.latest_result()
        text = (result.exc_string or "").strip().splitlines() if result else []
    except Exception:
        text = []
    return f"the worker failed: {text[-1] if text else remote.get_status()}"


def pool_class(settings: Any) -> Callable[..., JobPool]:
    """The pool the settings ask for: :class:`QueuePool` on ``TERMSCOPE_REDIS_URL`` when
    ``TERMSCOPE_JOB_QUEUE=rq``, else the in-process :class:`JobPool` (the default)."""
    if getattr(settings, "job_queue", "local") == "rq":
        return functools.partial(QueuePool, redis_url=settings.redis_url)
    return JobPool


def registered_job_class(functions: Iterable[str] | None = None) -> type:
    """RQ's Job, restricted to ``functions`` (default: the tasks of ``REMOTE``): a job naming
    any other function, an instance or a callback fails before anything of it is imported.
    RQ imports and runs whatever function a job names, so without this anyone who can write
    to the Redis runs code on the workers."""
    from rq.job import Job

    allowed = frozenset(functions if functions is not None
                        else (task.function for task in REMOTE.values()))

    class RegisteredJob(Job):
        @property
        def func(self) -> Any:
            if self.func_name not in allowed or self.instance is not None:
                raise PermissionError(f"{str(self.func_name)[:100]!r} is not a termscope task "
                                      f"(one of {sorted(allowed)})")
            return super().func

        # a job's callbacks are functions it names, imported as its function is: none allowed
        success_callback = failure_callback = stopped_callback = property(lambda self: None)

    return RegisteredJob


def registered_worker_class() -> type:
    """RQ's Worker, registering itself again when Redis has lost its registration: RQ 3 waits
    for a Redis that went away and connects again, but registers a worker only at its start,
    so after a restart of a Redis without persistence a live worker was in no registry — the
    servers took it for absent (``Worker.count`` 0) and /api/health said so. Each heartbeat
    (every HEARTBEAT s while working; before each wait for a job when idle) checks the one
    set membership that says so, and registers again if it is missing."""
    from rq import Worker, worker_registration

    class RegisteredWorker(Worker):
        def heartbeat(self, timeout: int | None = None, pipeline: Any = None) -> Any:
            result = super().heartbeat(timeout, pipeline=pipeline)
            if pipeline is None and not self.connection.sismember(self.redis_workers_keys,
                                                                    self.key):
                with self.connection.pipeline() as again:
                    again.hset(self.key, mapping=self.serialize())
                    worker_registration.register(self, again)
                    again.expire(self.key, self.worker_ttl + 60)
                    again.execute()
                self.log.warning("Worker %s: registered again (Redis had lost it)", self.name)
            return result

    return RegisteredWorker


def run_worker(redis_url: str, *, burst: bool = False, functions: Iterable[str] | None = None,
               sleep: Callable[[float], None] = time.sleep) -> None:
    """``termscope worker``: an RQ worker on the derivation queue (a work horse per job; a
    heartbeat every ``HEARTBEAT`` s while it works, which the servers watch) that runs only
    the registered tasks (:func:`registered_job_class`; ``functions`` names others, for a
    test's own worker) and outlives a restart of its Redis.

    RQ waits for a lost Redis while it waits for a job, but a loss while a work horse runs
    ends ``work`` (quietly, or with ConnectionError from its teardown): unless it was told to
    stop, the worker then waits RECONNECT[0] s, doubling up to RECONNECT[1] s, and starts
    again (any horse left is killed first: the server failed its job when it lost Redis);
    :func:`registered_worker_class` registers again where Redis lost the registration."""
    import logging

    import redis
    from rq.serializers import JSONSerializer

    log = logging.getLogger("termscope.worker")
    connection = _connection(redis_url)
    worker_class, job_class = registered_worker_class(), registered_job_class(functions)
    wait = RECONNECT[0]
    while True:
        worker = worker_class([_queue(connection)], connection=connection,
                              serializer=JSONSerializer, job_class=job_class,
                              job_monitoring_interval=HEARTBEAT)
        try:
            worker.work(burst=burst, with_scheduler=False)
            if burst or getattr(worker, "_stop_requested", False):
                return  # done, or told to stop (SIGTERM, SIGINT)
            # RQ's work() ends quietly on an exception it does not handle, such as Redis
            # lost while it watched a horse
            reason = "its work loop ended on an error (logged above)"
        except (redis.ConnectionError, redis.TimeoutError) as error:
            if burst:
                raise
            reason = f"the queue's Redis went away ({error})"
        if worker.horse_pid:
            worker.kill_horse()
        log.warning("%s: starting again in %g s", reason, wait)
        sleep(wait)
        wait = min(2 * wait, RECONNECT[1])
