"""Derivations on RQ (Redis Queue) workers, when ``TERMSCOPE_JOB_QUEUE=rq``: ``termscope
worker`` on any machine that reaches the Redis of ``TERMSCOPE_REDIS_URL`` derives them.

The server keeps its :class:`~app.web.jobs.JobPool` — admission (a bounded queue answering 503
with Retry-After, at most a few live jobs per client answering 429), job records, progress
events, the reaper — and :class:`QueuePool` only changes where a ``derivation`` runs: each
dispatcher slot hands its job to RQ and follows it there instead of sending it to a local
process (code generation stays local). Why RQ, by what the jobs need, in
docs/deployment.md:

- **progress**: the worker writes each stage into the RQ job's ``meta``; the dispatcher reads
  it and records it as the local pool's worker messages are;
- **cancellation** and **the time limit** stop the work by killing the work horse (RQ's
  stop-job command: SIGKILL), which stops C-level symengine work too — RQ's own
  ``job_timeout`` raises in Python only when the C++ call returns, so the limit is the
  dispatcher's, as in the local pool (``job_timeout`` stays as a backstop for a server gone);
- **memory**: RQ forks a fresh work horse for every job, which exits after it.

Payloads and results cross Redis as JSON (RQ's JSONSerializer): arms as the arm file's JSON,
models as node tables (app/dynamics/serialize.py), never pickles.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from typing import Any

from app.dynamics.arm import Arm, arm_from_data
from app.dynamics.errors import FieldError
from app.dynamics.model import DerivedModel, numeric_model, with_arm
from app.dynamics.serialize import model_from_data, model_to_data
from app.web.jobs import Job, JobPool
from app.web.tasks import derivation

QUEUE = "termscope-derivations"
POLL = 0.05
"""Seconds between looks at the RQ job while it runs (its progress, its end)."""
BACKSTOP = 30
"""Seconds past the time limit after which RQ itself gives up on a job (a server gone)."""
UNAVAILABLE = "unavailable"
"""``Job.error_kind`` of a job the queue could not run (Redis away, no worker): the API
answers 503 with Retry-After, as for a full queue; neither the arm's fault nor a bug."""
"""Seconds past the time limit after which RQ itself gives up on a job (a server gone)."""


def rq_job_id(job_id: str) -> str:
    """The RQ job of a termscope job: RQ ids take only letters, digits, ``_`` and ``-``, so
    the ``.`` of a node-prefixed id (app/web/ids.py) becomes ``_`` (a node name has no ``_``:
    two ids never map to one)."""
    return f"termscope-{job_id.replace('.', '_')}"


def _connection(url: str) -> Any:
    import redis

    return redis.Redis.from_url(url)


def _queue(connection: Any) -> Any:
    from rq import Queue
    from rq.serializers import JSONSerializer

    return Queue(QUEUE, connection=connection, serializer=JSONSerializer)


def derivation_job(payload: dict[str, Any]) -> dict[str, Any]:
    """What a ``termscope worker`` runs: :func:`app.web.tasks.derivation` on the JSON payload,
    its progress into the RQ job's meta; bad input is answered, not raised (its loc kept)."""
    from rq import get_current_job

    current = get_current_job()

    def progress(fraction: float, stage: str) -> None:
        if current is not None:
            current.meta.update(progress=float(fraction), stage=str(stage))
            current.save_meta()

    given = {"arm": arm_from_data(payload["arm"]), "mode": payload["mode"],
             "describe": payload["describe"], "numeric": False,
             "symbolic": _model(payload.get("symbolic")),
             "unsymmetric": _model(payload.get("unsymmetric"))}
    try:
        result = derivation(given, progress)
    except FieldError as error:
        return {"input_error": {"loc": list(error.loc), "message": error.message,
                                "text": str(error)}}
    return {"symbolic": None if given["symbolic"] else model_to_data(result["symbolic"]),
            "unsymmetric": (None if given["unsymmetric"] or result["unsymmetric"] is None
                            else model_to_data(result["unsymmetric"])),
            "derived": result["derived"], "description": result.get("description")}


def _model(data: dict[str, Any] | None) -> DerivedModel | None:
    return None if data is None else model_from_data(data)


class QueuePool(JobPool):
    """A :class:`JobPool` whose derivations run on RQ workers (see the module's docstring)."""

    def __init__(self, *, redis_url: str, **options: Any) -> None:
        super().__init__(**options)
        self.redis_url = redis_url
        self._rq: Any = None

    def _rq_queue(self) -> Any:
        if self._rq is None:
            self._rq = _queue(_connection(self.redis_url))
        return self._rq

    def _run(self, slot: int, job: Job) -> None:
        if job.task != "derivation":
            super()._run(slot, job)
            return
        try:
            remote = self._rq_queue().enqueue_call(
                "app.web.queue.derivation_job", args=(_payload(job.payload),),
                job_id=rq_job_id(job.id), timeout=int(self.time_limit) + BACKSTOP,
                result_ttl=600, failure_ttl=600, ttl=int(self.time_limit) + BACKSTOP)
        except Exception as failure:  # Redis unreachable: the job fails, the server serves
            job.error_kind = UNAVAILABLE
            self._finish(job, "failed", error=f"the job queue is unreachable: {failure}")
            return
        self._follow(slot, job, remote)

    def _follow(self, slot: int, job: Job, remote: Any) -> None:
        """Relay the RQ job's progress, and its end, to ``job``; stop it (kill its work
        horse) when ``job`` is cancelled or reaches its time limit."""
        from rq.job import JobStatus

        waiting_since = time.monotonic()
        deadline: float | None = None  # from the moment a worker takes it
        wakeup = self._wakeups[slot]
        while True:
            try:
                status = remote.get_status(refresh=True)
                meta = remote.get_meta(refresh=True) if status == JobStatus.STARTED else {}
            except Exception as failure:
                self._stop(remote)
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"the job queue went away: {failure}")
                return
            if job.cancel_requested:
                self._stop(remote)
                self._finish(job, "cancelled", error=job.cancel_reason)
                return
            now = time.monotonic()
            if status == JobStatus.STARTED and deadline is None:
                deadline = now + self.time_limit
            if deadline is not None and now >= deadline:
                self._stop(remote)
                self._finish(job, "failed",
                             error=f"stopped: the time limit of {self.time_limit:g} s was reached")
                return
            if deadline is None and now - waiting_since > self.time_limit:
                self._stop(remote)
                job.error_kind = UNAVAILABLE
                self._finish(job, "failed", error=f"no worker took the job in "
                             f"{self.time_limit:g} s: is `termscope worker` running?")
                return
            if status == JobStatus.FINISHED:
                self._finished(job, remote.return_value(refresh=True))
                return
            if status in (JobStatus.FAILED, JobStatus.STOPPED, JobStatus.CANCELED):
                self._finish(job, "failed", error=_failure(remote))
                return
            if meta.get("stage"):
                with self._lock:
                    progress = float(meta.get("progress", 0.0))
                    if (progress, meta["stage"]) != (job.progress, job.stage):
                        job.progress, job.stage = max(job.progress, progress), meta["stage"]
                        job.record()
            if wakeup.reader in _ready(wakeup.reader, POLL):  # a cancellation wakes us now
                wakeup.clear()

    def _finished(self, job: Job, answer: Any) -> None:
        if not isinstance(answer, dict):
            self._finish(job, "failed", error="the worker answered nothing")
            return
        if answer.get("input_error"):
            error = answer["input_error"]
            job.error_kind = "input"
            job.input_error = FieldError(tuple(error["loc"]), error["message"])
            self._finish(job, "failed", error=str(error.get("text") or job.input_error))
            return
        payload = job.payload
        arm: Arm = payload["arm"]
        try:
            symbolic = payload.get("symbolic") or model_from_data(answer["symbolic"])
            unsymmetric = payload.get("unsymmetric") or _model(answer.get("unsymmetric"))
            symbolic = with_arm(symbolic, arm)
            numeric = numeric_model(symbolic, arm)
        except (ValueError, TypeError, KeyError) as failure:
            self._finish(job, "failed", error=f"the worker's answer does not decode: {failure}")
            return
        self._finish(job, "done", result={"symbolic": symbolic, "unsymmetric": unsymmetric,
                                          "numeric": numeric,
                                          "derived": bool(answer.get("derived")),
                                          "description": answer.get("description")})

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


def _payload(payload: dict[str, Any]) -> dict[str, Any]:
    """The JSON the worker gets: the arm as its file's JSON, models as node tables."""
    arm = payload["arm"]
    return {"arm": arm.model_dump(mode="json") if isinstance(arm, Arm) else arm,
            "mode": payload["mode"], "describe": bool(payload.get("describe")),
            "symbolic": (model_to_data(payload["symbolic"]) if payload.get("symbolic")
                         else None),
            "unsymmetric": (model_to_data(payload["unsymmetric"])
                            if payload.get("unsymmetric") else None)}


def _failure(remote: Any) -> str:
    try:
        result = remote.latest_result()
        text = (result.exc_string or "").strip().splitlines() if result else []
    except Exception:
        text = []
    return f"the worker failed: {text[-1] if text else remote.get_status()}"


def _ready(reader: Any, timeout: float) -> list[Any]:
    from multiprocessing.connection import wait

    return wait([reader], timeout=timeout)


def pool_class(settings: Any) -> Callable[..., JobPool]:
    """The pool the settings ask for: :class:`QueuePool` on ``TERMSCOPE_REDIS_URL`` when
    ``TERMSCOPE_JOB_QUEUE=rq``, else the in-process :class:`JobPool` (the default)."""
    if getattr(settings, "job_queue", "local") == "rq":
        return functools.partial(QueuePool, redis_url=settings.redis_url)
    return JobPool


def run_worker(redis_url: str, *, burst: bool = False) -> None:
    """``termscope worker``: an RQ worker on the derivation queue (a work horse per job)."""
    from rq import Worker
    from rq.serializers import JSONSerializer

    connection = _connection(redis_url)
    Worker([_queue(connection)], connection=connection, serializer=JSONSerializer,
           job_monitoring_interval=5).work(burst=burst, with_scheduler=False)
