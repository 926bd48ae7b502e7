"""Derived models for the API: cached by structure, derived in the job pool when missing.

The symbolic derivation of an arm depends only on its ``structure_key`` (joint types, which
parameters are zero, exact twists, declared symmetries): it is cached by that key, and a
numeric edit of an arm reuses it. Each arm gets the structure's model re-based on it,
``with_arm(symbolic, arm)``: the same expressions, the arm's parameter values, which enter
evaluation as inputs (``evaluate.evaluator`` compiles once per structure, keyed weakly by the
model owning the expressions). Numeric-mode models, needed where the numbers themselves decide
(zeros of class ``parameters``, numeric expressions, code), come from
``numeric_model(symbolic, arm)`` — a substitution, not a derivation — and are cached by values.
Models are only held here: dropped from these caches, they are freed with all that was
computed from them.

Jobs are shared by what they compute, never by the arm's name: a description by
(structure, mode, values) — its ``"arm"`` is the name of the arm that asked — and the
symbolic derivation by structure: a job for another arm of a structure being derived waits
for that job (``JobPool.submit(after=...)``) and then only re-bases its model. A structure
not derived yet is first estimated (``app.dynamics.estimate``); one estimated past the time limit
is refused at once (a FieldError at ``arm``, 422) instead of holding a worker until the limit.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any

import anyio
import cachetools

from app.analysis.tasks import DerivationTask, Derived, has_symmetries
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.estimate import Estimate, estimate
from app.dynamics.model import DerivedModel, with_arm
from app.dynamics.parameters import exact_trig, structure_key
from app.dynamics.vocabulary import Mode
from app.dynamics.zeros import ZeroInfo, classify_zeros, without_symmetries
from app.web.cache import SharedAnswers, SharedModels, SharedStore
from app.web.jobs import CURRENT_RECEIVE, ClientGoneError, Job, JobFailedError, JobPool


class LRU:
    """A thread-safe least-recently-used map: cachetools' LRUCache under a lock (the routes
    run on the event loop, the analyses and warm-up in threads). ``max_bytes``: bounded in
    total bytes too (``len`` of each value: the answer cache, whose four 100k-sample answers
    took 240 MB when bounded by count only); a value larger than the whole budget is not
    kept."""

    def __init__(self, size: int = 0, *, max_bytes: int | None = None) -> None:
        self._cache: cachetools.LRUCache = (
            cachetools.LRUCache(size) if max_bytes is None else
            cachetools.LRUCache(max_bytes, getsizeof=len))
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> Any:
        with self._lock:
            return self._cache.get(key)

    def put(self, key: Hashable, value: Any) -> None:
        with self._lock, contextlib.suppress(ValueError):  # over the budget: not kept
            self._cache[key] = value

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._cache

    def __len__(self) -> int:
        return len(self._cache)

    @property
    def bytes(self) -> float:
        """What the values weigh: their bytes with ``max_bytes``, else their count."""
        return self._cache.currsize


_ARM_KEYS = LRU(256)
"""id(arm) → (arm, its canonical JSON), for :func:`arm_key`."""


@dataclass(frozen=True)
class Models:
    """The models of one arm: symbolic (with and without declared symmetries) and numeric."""

    arm: Arm
    symbolic: DerivedModel
    unsymmetric: DerivedModel | None = None
    numeric: DerivedModel | None = None

    def model(self, mode: Mode) -> DerivedModel:
        return self.numeric if mode == "numeric" and self.numeric is not None else self.symbolic


class DerivationError(RuntimeError):
    """The derivation a request needed failed, was cancelled or stopped at its time limit."""

    def __init__(self, job: Job) -> None:
        super().__init__(job.error or job.status)
        self.job = job


def values_key(arm: Arm) -> str:
    """What decides a numeric model besides the structure: the joints, gravity, convention,
    base and tool."""
    return arm.model_dump_json(include={"convention", "joints", "gravity", "base", "tool"})


def arm_key(arm: Arm) -> str:
    """The whole arm as canonical JSON; remembered for the last arm objects (a library arm is
    one object per file version, asked for by every request that names it: its JSON is made
    once, not per request). Held by identity with the arm itself, so an id is not reused."""
    found = _ARM_KEYS.get(id(arm))
    if found is not None and found[0] is arm:
        return found[1]
    key = arm.model_dump_json()
    _ARM_KEYS.put(id(arm), (arm, key))
    return key


class ModelService:
    """Looks models up, or derives them in the pool; all blocking work stays off the loop."""

    def __init__(self, pool: JobPool, *, size: int = 64,
                 answer_cache_bytes: int = 64_000_000,
                 shared: SharedStore | None = None, share_after: float = 0.0) -> None:
        self.pool = pool
        self.shared = shared  # Redis (app.web.cache), or None: per process only
        self.derivations = 0  # symbolic derivations this process's jobs made
        # structure key -> DerivedModel, here and (with ``shared``) in Redis
        self._symbolic = SharedModels(LRU(size), shared)
        self._numeric = LRU(size)  # (structure key, values) -> DerivedModel
        self._descriptions = LRU(size)  # (structure, mode, values) -> describe_model(...)
        self._rebased = LRU(4 * size)  # arm -> with_arm(symbolic, arm), numeric likewise
        self._structures = LRU(16 * size)  # arm -> structure key
        self._memo = LRU(4 * size)  # (what, arm, mode, ...) -> computed views
        self._estimates = LRU(16 * size)  # structure key -> Estimate
        self._deriving: dict[Hashable, Job] = {}  # structure -> the live job deriving it
        self._making: dict[Hashable, Job] = {}  # (structure, values) -> a live job of them
        # (route, arm, request) -> answered JSON bytes
        self.responses = SharedAnswers(LRU(max_bytes=answer_cache_bytes), shared, share_after)
        self._memo_locks: dict[Hashable, threading.Lock] = {}
        self._locks_lock = threading.Lock()

    # -- lookup -----------------------------------------------------------------------------
    def structure(self, arm: Arm) -> str:
        """``structure_key(arm)``, remembered per arm (it builds the parameter table)."""
        found = self._structures.get(arm_key(arm))
        if found is None:
            found = structure_key(arm)
            self._structures.put(arm_key(arm), found)
        return found

    def cached(self, arm: Arm, mode: Mode = "symbolic") -> Models | None:
        """The arm's models if every one ``mode`` needs is cached, else None."""
        key = self.structure(arm)
        symbolic = self._symbolic.get(key)
        if symbolic is None:
            return None
        unsymmetric = None
        if has_symmetries(arm):
            unsymmetric = self._symbolic.get(structure_key(without_symmetries(arm)))
            if unsymmetric is None:
                return None
        numeric = None
        if mode == "numeric":
            numeric = self._numeric.get((key, values_key(arm)))
            if numeric is None:
                return None
            numeric = self._rebase(numeric, arm)
        return Models(arm, self._rebase(symbolic, arm), unsymmetric, numeric)

    def _rebase(self, model: DerivedModel, arm: Arm) -> DerivedModel:
        """``with_arm(model, arm)``, remembered per arm: the same object for the same arm, so
        what is cached on it (its numeric model, term layouts, programs) is found again."""
        key = (arm_key(arm), model.mode)
        found = self._rebased.get(key)
        if found is None or found.owner is not model.owner:  # none yet, or re-derived since
            found = with_arm(model, arm)
            self._rebased.put(key, found)
        return found

    def description(self, arm: Arm, mode: Mode) -> dict[str, Any] | None:
        found = self._descriptions.get(self._description_key(arm, mode))
        return None if found is None else {**found, "arm": arm.name}

    def _description_key(self, arm: Arm, mode: Mode) -> tuple[str, str, str]:
        # the values decide a description in both modes (the parameter table shows them)
        return self.structure(arm), mode, values_key(arm)

    # -- derivation -------------------------------------------------------------------------
    def estimate(self, arm: Arm) -> Estimate:
        """The estimated derivation time of the arm's structure, remembered per structure."""
        key = self.structure(arm)
        found = self._estimates.get(key)
        if found is None:
            found = estimate(arm)
            self._estimates.put(key, found)
        return found

    async def admit(self, arm: Arm) -> None:
        """Bring the structure's models from the shared cache, else estimate a new structure,
        off the event loop (then ``submit`` finds them)."""
        if self.shared is not None and self._symbolic.get(self.structure(arm)) is None:
            keys = [self.structure(arm)]
            if has_symmetries(arm):
                keys.append(structure_key(without_symmetries(arm)))
            await anyio.to_thread.run_sync(self._symbolic.fetch, keys)
        if self._symbolic.get(self.structure(arm)) is None and \
                self._estimates.get(self.structure(arm)) is None:
            await anyio.to_thread.run_sync(self.estimate, arm)

    def _refuse_hopeless(self, arm: Arm) -> None:
        found = self.estimate(arm)
        limit = self.pool.time_limit
        if found.hopeless(limit):
            generic = sum(exact_trig(joint.alpha) is None for joint in arm.joints)
            raise FieldError(("arm",), (
                f"arm: deriving {arm.name[:64]!r} ({arm.n} joints, {generic} twists not a "
                f"multiple of 90°) would take {found.text()} (estimated from the size of its "
                f"transforms, {found.terms} terms), over the time limit of {limit:g} s; "
                "zero the parameters that are zero, or use twists that are multiples of 90°"))

    def submit(self, arm: Arm, mode: Mode, *, describe: bool) -> Job:
        """A job giving the arm's models (and describe_model when ``describe``); a finished job
        at once when that is cached. Raises QueueFullError, TooManyJobsError, and FieldError
        for an arm whose derivation is estimated past the time limit.

        Every job makes the symbolic and the numeric model of its arm, so a request for
        models shares any live job of the same structure and values (a description too), and
        one for the symbolic model any live job of the structure."""
        if describe and (found := self.description(arm, mode)) is not None:
            return self.pool.finished_job(found)
        if not describe and self.cached(arm, mode) is not None:
            return self.pool.finished_job(None)
        key = self.structure(arm)
        values = values_key(arm)
        job_key = ("describe", key, mode, values) if describe else ("models", key, values)
        live = self.pool.live(job_key)
        if live is None and not describe:
            live = self._live(self._making, (key, values))
            if live is None and mode == "symbolic":
                live = self._live(self._deriving, key)
        if live is not None:  # the same work under way: share it
            return live
        symbolic = self._symbolic.get(key)
        unsymmetric = (self._symbolic.get(structure_key(without_symmetries(arm)))
                       if has_symmetries(arm) else None)
        after = None
        if symbolic is None:
            after = self._live(self._deriving, key)
            if after is None:
                self._refuse_hopeless(arm)
        payload = DerivationTask(arm, mode, describe=describe, numeric=True, symbolic=symbolic,
                                 unsymmetric=unsymmetric)
        job = self.pool.submit("derivation", payload, key=job_key,
                               cached=symbolic is not None and (unsymmetric is not None
                                                                or not has_symmetries(arm)),
                               on_done=lambda job: self._store(arm, mode, job),
                               after=after, prepare=lambda job: self._prepare(arm, job))
        for table in (self._making, self._deriving):
            for stale in [k for k, j in table.items() if j.final]:
                del table[stale]
        self._making.setdefault((key, values), job)
        if symbolic is None and after is None:
            self._deriving[key] = job
        return job

    @staticmethod
    def _live(table: dict[Hashable, Job], key: Hashable) -> Job | None:
        job = table.get(key)
        return None if job is None or job.final else job

    def _prepare(self, arm: Arm, job: Job) -> None:
        """A job that waited for its structure's derivation: give it the models made."""
        job.payload.symbolic = self._symbolic.get(self.structure(arm))
        if has_symmetries(arm):
            job.payload.unsymmetric = self._symbolic.get(structure_key(without_symmetries(arm)))

    def _store(self, arm: Arm, mode: Mode, job: Job) -> None:
        result: Derived = job.result
        key = self.structure(arm)
        if result.derived:
            self.derivations += 1
        if self._symbolic.get(key) is None:
            self._symbolic.put(key, result.symbolic)
        if result.unsymmetric is not None:
            plain_key = structure_key(without_symmetries(arm))
            if self._symbolic.get(plain_key) is None:
                self._symbolic.put(plain_key, result.unsymmetric)
        if result.numeric is not None:
            self._numeric.put((key, values_key(arm)), result.numeric)
        if result.description is not None:
            self._descriptions.put(self._description_key(arm, mode), result.description)
        job.result = result.description

    async def models(self, arm: Arm, mode: Mode = "symbolic") -> Models:
        """The arm's models, derived in the pool when not cached (waits without blocking)."""
        found = self.cached(arm, mode)
        if found is not None:
            return found
        await self.admit(arm)
        job = self.submit(arm, mode, describe=False)
        await wait(job)
        found = self.cached(arm, mode)
        if found is None:  # evicted meanwhile by other arms: derive again, once
            await wait(self.submit(arm, mode, describe=False))
            found = self.cached(arm, mode)
        if found is None:
            raise RuntimeError("the model cache is too small for the load")
        return found

    # -- computed views, memoised -----------------------------------------------------------
    def memo(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """``compute()`` once per key, even when many requests ask at the same time."""
        found = self._memo.get(key)
        if found is not None:
            return found
        with self._locks_lock:
            lock = self._memo_locks.setdefault(key, threading.Lock())
        with lock:
            found = self._memo.get(key)
            if found is None:
                found = compute()
                self._memo.put(key, found)
        with self._locks_lock:
            self._memo_locks.pop(key, None)
        return found

    def remembered(self, key: Hashable) -> Any:
        """What :meth:`memo` or :meth:`remember` keeps under ``key``, or None."""
        return self._memo.get(key)

    def remember(self, key: Hashable, value: Any) -> None:
        """Keep ``value`` under ``key`` (computed elsewhere: a job of the pool)."""
        self._memo.put(key, value)

    def zeros(self, models: Models, mode: Mode) -> dict[str, ZeroInfo]:
        """classify_zeros of the arm's model in ``mode`` (paper, Eqs. 5, 6 and §3)."""
        model = models.model(mode)
        key = ("zeros", mode, self.structure(models.arm),
               values_key(models.arm) if mode == "numeric" else "")
        return self.memo(key, lambda: classify_zeros(model, symbolic=models.symbolic,
                                                     unsymmetric=models.unsymmetric))


async def wait(job: Job) -> Job:
    """Wait for a job without blocking the event loop, counted as its follower until it ends
    or the request's client goes away (ClientGoneError); DerivationError if it did not
    finish."""
    receive = CURRENT_RECEIVE.get()
    # shielded: a cancelled waiter must not cancel the job's own future
    done = asyncio.shield(asyncio.wrap_future(job.future))
    with job.following():
        if receive is not None:
            gone = asyncio.ensure_future(_disconnected(receive))
            await asyncio.wait({done, gone}, return_when=asyncio.FIRST_COMPLETED)
            if not done.done():  # its outcome is nobody's now: mark it read when it comes
                done.add_done_callback(lambda future: future.cancelled() or future.exception())
                raise ClientGoneError(f"the client left while job {job.id} ran")
            gone.cancel()
        try:
            return await done
        except JobFailedError:
            raise DerivationError(job) from None


async def job_result(job: Job) -> Any:
    """The job's result once it is done (:func:`wait`); when its task refused its input (a
    FieldError naming the field), that error is raised as the request's own (422 at the
    field), not as a failed derivation."""
    try:
        await wait(job)
    except DerivationError:
        if job.input_error is not None:
            raise job.input_error from None
        raise
    return job.result


async def _disconnected(receive: Callable[[], Any]) -> None:
    """Returns when the client disconnects. Read only after the body was read (routes with a
    body get it before they run): the one message left is ``http.disconnect``, which the
    server sends when the connection closes and test transports when the answer is sent."""
    while (await receive())["type"] != "http.disconnect":
        pass
