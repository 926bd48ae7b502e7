"""The job board: what every HTTP process knows of the jobs any of them took, in Redis.

With ``TERMSCOPE_REDIS_URL`` set the HTTP processes are interchangeable (``termscope serve
--processes N``, gunicorn's processes on one port; nginx balancing machines): a job
is dispatched by the process that took it (its pool, app/web/jobs.py), and that process
copies the job's status, its events and, once done, its result to Redis, where the one that
serves ``GET /api/derivations/{id}``, its ``/events`` or its ``DELETE`` reads it
(:class:`BoardJob`). A cancel asked elsewhere is published on one channel; the owner, which
listens on it, stops the job. A follower elsewhere marks the job seen, so the owner's reaper
does not take it for abandoned. Each owner writes a heartbeat key; a job whose owner's
heartbeat is gone (the process died) reads as failed, not as running for ever. A client's
live jobs are counted here too, across the processes (:meth:`JobBoard.claim`), so
``TERMSCOPE_JOBS_PER_CLIENT`` bounds a client's jobs in the deployment, not per process.

Hand-written because RQ's records cover only the jobs its workers run, not those the
process runs itself (the Control tab's sweep, the simulated identification), nor the pool's
admission and events; the board is a few Redis keys per job, written by one thread
(:meth:`JobBoard.changed` never blocks the caller on Redis), read with redis' asyncio client.
Keys (``<prefix>:job:<id>``: a hash; ``...:events``: a list; ``...:seen``; ``<prefix>:owner:
<token>``) expire ``TTL`` s after the job's last change. Its cost (``python -m benchmarks.run
jobs``, 2026-12-24 06:00 UTC, load 0.8, Redis on loopback): a tiny job's hand-over 0.86 ms
with the board, 0.28 ms without (the new job is written before its id is answered), against
the hundreds of milliseconds of a derivation; a reader of the board (its own board and Redis
connection, as another process has) finds a job's end 0.9 ms after
its owner recorded it (median; at most 2.2 ms of 50).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import threading
import time
import weakref
from collections.abc import AsyncIterator, Callable
from typing import Any

import orjson
import redis
import redis.asyncio
from redis.asyncio.retry import Retry as AsyncRetry
from redis.backoff import NoBackoff
from redis.retry import Retry

from app.web.cache import Outage
from app.web.ids import new_id

log = logging.getLogger("termscope.board")
TTL = 3600
"""Seconds a job stays on the board after its last change."""
BEAT = 2.0
"""Seconds between an owner's heartbeats (its key lives ``3 × BEAT``)."""
POLL = 0.1
"""Seconds between a follower's looks at a job another process runs."""
RETRY = 1.0
"""Seconds after a failed Redis call in which a new job is not copied at once (its copy waits
for the copying thread, which tries every second), so a Redis away costs the event loop no
connection timeout per job."""
LEASE = 3 * BEAT
"""Seconds a client's claim on a live job holds unless its owner renews it (every ``BEAT`` s):
a process that died frees its clients' places within this."""
FINAL: frozenset[str] = frozenset({"done", "failed", "cancelled"})
CLAIM = """
redis.call('ZREMRANGEBYSCORE', KEYS[1], '-inf', ARGV[1])
if redis.call('ZCARD', KEYS[1]) >= tonumber(ARGV[2]) then return 0 end
redis.call('ZADD', KEYS[1], ARGV[3], ARGV[4])
redis.call('EXPIRE', KEYS[1], ARGV[5])
return 1
"""
"""A client's claims: expired ones dropped, then one more if there are fewer than the limit,
in one atomic step (two processes admitting the same client at once cannot both pass)."""


class Snapshot:
    """What a job says of itself, for a job of this process (app.web.jobs.Job) and one of
    another's (:class:`BoardJob`) alike."""

    status: str
    progress: float
    stage: str
    error: str | None

    @property
    def final(self) -> bool:
        return self.status in FINAL

    def snapshot(self) -> dict[str, Any]:
        """Status, progress and stage (what a progress event carries), and the error."""
        data: dict[str, Any] = {"status": self.status, "progress": round(self.progress, 4),
                                "stage": self.stage}
        if self.error is not None:
            data["error"] = self.error
        return data


class JobBoard:
    """This process's side of the board: it copies its jobs there and stops those that
    another process asks to cancel (``cancel(job_id, reason)``, the pool's)."""

    def __init__(self, url: str, *, prefix: str = "termscope", timeout: float = 0.5) -> None:
        self.prefix = prefix
        self.owner = new_id()
        # no retries inside the clients (as the shared caches'): a request must not wait
        # through their backoffs for a Redis that is away
        self._redis = redis.Redis.from_url(url, socket_timeout=timeout,
                                           socket_connect_timeout=timeout,
                                           retry=Retry(NoBackoff(), 0))
        self._async = lambda: redis.asyncio.Redis.from_url(
            url, socket_timeout=timeout, socket_connect_timeout=timeout,
            retry=AsyncRetry(NoBackoff(), 0))
        # an event loop -> its asyncio client (gone with the loop: a test's lifespan)
        self._readers: weakref.WeakKeyDictionary[Any, Any] = weakref.WeakKeyDictionary()
        self._dirty: dict[str, Any] = {}  # job id -> the job, changed since its last copy
        self._lock = threading.Lock()  # one copy at a time, in order (held over Redis calls)
        self._dirty_lock = threading.Lock()  # the dirty jobs (held briefly: a pool's thread)
        self.outage = Outage(log, "the job board's Redis", "jobs are not copied",
                             rest=RETRY)
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._cancel: Callable[[str, str], Any] | None = None
        self._claims: dict[str, tuple[str, Any]] = {}  # job id -> (client, job), until final
        self._claim = self._redis.register_script(CLAIM)

    @property
    def _reader(self) -> Any:
        """The asyncio client of the running event loop (a client's connections belong to
        the loop that opened them; a new lifespan runs a new loop)."""
        loop = asyncio.get_running_loop()
        found = self._readers.get(loop)
        if found is None:
            found = self._readers[loop] = self._async()
        return found

    def key(self, job_id: str, part: str = "") -> str:
        return f"{self.prefix}:job:{job_id}" + (f":{part}" if part else "")

    @property
    def channel(self) -> str:
        return f"{self.prefix}:jobs:cancel"

    def owner_key(self, owner: str) -> str:
        return f"{self.prefix}:owner:{owner}"

    def client_key(self, client: str) -> str:
        return f"{self.prefix}:client:{client}"

    def claim(self, client: str, job: Any, limit: int) -> bool:
        """A place for ``job`` among ``client``'s live jobs in every process: False when the
        client already has ``limit``. Held until the job's final copy (renewed every ``BEAT``
        s while it lives; a lease of ``LEASE`` s, so scores are compared across machines'
        clocks: keep them in step, as NTP does). With Redis away, True: the pool's own limit
        holds meanwhile."""
        if self.outage.resting:
            return True
        try:
            now = time.time()
            taken = self._claim(keys=[self.client_key(client)],
                                args=[now, limit, now + LEASE, job.id, int(LEASE) + 1])
        except Exception as error:
            self.outage.failed("counting a client's jobs", error)
            return True
        self.outage.answered()
        if taken:
            self._claims[job.id] = (client, job)
        return bool(taken)

    def release(self, job: Any) -> None:
        """``job`` ended: its client's place is free now, in every process (not only once its
        final copy is written: the client may ask again at once). If Redis fails, the final
        copy tries again, and at worst the lease runs out."""
        claim = self._claims.get(job.id)
        if claim is None or self.outage.resting:
            return
        try:
            self._redis.zrem(self.client_key(claim[0]), job.id)
        except Exception as error:
            self.outage.failed("freeing a client's place", error)
            return
        self._claims.pop(job.id, None)

    def _renew_claims(self) -> None:
        """Extend the lease of every claim of a job still live here (the listening thread)."""
        claims = [(client, job) for client, job in list(self._claims.values()) if not job.final]
        if claims:
            with self._redis.pipeline() as pipe:
                for client, job in claims:
                    key = self.client_key(client)
                    pipe.zadd(key, {job.id: time.time() + LEASE}, xx=True)
                    pipe.expire(key, int(LEASE) + 1)
                pipe.execute()

    # -- the owner's side -------------------------------------------------------------------
    def start(self, cancel: Callable[[str, str], Any]) -> None:
        """Copy changed jobs in one thread; in another, beat and listen for cancels."""
        self._cancel = cancel
        self._stop.clear()
        for target, name in ((self._copy_loop, "termscope-board-copy"),
                             (self._listen_loop, "termscope-board-listen")):
            thread = threading.Thread(target=target, daemon=True, name=name)
            self._threads.append(thread)
            thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        for thread in self._threads:
            thread.join(timeout=5)
        self._threads = []
        self.copy_all()  # the final states of jobs the pool stopped

    def changed(self, job: Any) -> None:
        """``job`` changed (its ``record``): copied soon, by the copying thread."""
        with self._dirty_lock:
            self._dirty[job.id] = job
        self._wake.set()

    def copy(self, job: Any) -> None:
        """Write ``job``'s new events and state to the board now (a new job before its id is
        answered, so any process finds it at once). While Redis has just failed (RETRY s) it
        is only marked for the copying thread, which tries again every second."""
        if self.outage.resting:
            self.changed(job)
        else:
            self._write(job)

    def _write(self, job: Any) -> None:
        with self._lock:
            with self._dirty_lock:
                self._dirty.pop(job.id, None)
            sent = job.copied  # its events already on the board
            events = list(job.events)
            state = {"task": job.task, "status": job.status, "progress": job.progress,
                     "stage": job.stage, "error": job.error or "", "cached": int(job.cached),
                     "owner": self.owner}
            if job.status == "done":
                try:
                    state["result"] = orjson.dumps(job.result, option=orjson.OPT_SERIALIZE_NUMPY
                                                   | orjson.OPT_NON_STR_KEYS)
                except TypeError as error:  # a bug of the task's result: said, not hidden
                    log.error("job %s: its result is not JSON: %s", job.id, error)
                    state.update(status="failed", error=f"its result is not JSON: {error}")
            try:
                with self._redis.pipeline() as pipe:
                    key = self.key(job.id)
                    if len(events) > sent:
                        pipe.rpush(key + ":events", *(json.dumps(e) for e in events[sent:]))
                    pipe.hset(key, mapping=state)
                    pipe.expire(key, TTL).expire(key + ":events", TTL)
                    # the owner's heartbeat too: a Redis restarted empty has lost it
                    pipe.set(self.owner_key(self.owner), "1", ex=int(3 * BEAT))
                    claim = self._claims.get(job.id) if job.final else None
                    if claim is not None:  # its client's place is free again
                        pipe.zrem(self.client_key(claim[0]), job.id)
                    pipe.execute()
            except Exception as error:  # Redis away: the job runs on, other processes
                self.outage.failed("copying a job", error)  # do not see it meanwhile; the copying
                with self._dirty_lock:  # thread tries again in a second
                    self._dirty.setdefault(job.id, job)
                return
            self.outage.answered()
            job.copied = len(events)
            if job.final:
                self._claims.pop(job.id, None)

    def copy_all(self) -> None:
        with self._dirty_lock:
            jobs = list(self._dirty.values())
        for job in jobs:
            self._write(job)

    def seen_elsewhere(self, job_id: str, within: float) -> bool:
        """Whether a follower in another process looked at the job in the last ``within`` s
        (the owner's reaper asks before it cancels an unfollowed job)."""
        try:
            seen = self._redis.get(self.key(job_id, "seen"))
        except Exception as error:
            self.outage.failed("reading a job's followers", error)
            return True  # unknown: not abandoned
        return seen is not None and time.time() - float(seen) < within

    def health(self) -> str:
        failure = self.outage.failure
        return "ok" if failure is None else f"the job board's Redis: {failure}"

    def _copy_loop(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(timeout=None if self.outage.failure is None else RETRY)
            self._wake.clear()
            self.copy_all()

    def _listen_loop(self) -> None:
        """Beat every ``BEAT`` s and stop the jobs whose cancel another process published;
        a lost connection is opened again (the pubsub subscribes anew)."""
        pubsub = None
        beaten = 0.0
        while not self._stop.is_set():
            try:
                if pubsub is None:
                    pubsub = self._redis.pubsub(ignore_subscribe_messages=True)
                    pubsub.subscribe(self.channel)
                if time.monotonic() - beaten >= BEAT:
                    self._redis.set(self.owner_key(self.owner), "1", ex=int(3 * BEAT))
                    self._renew_claims()
                    beaten = time.monotonic()
                    self.outage.answered()
                message = pubsub.get_message(timeout=min(BEAT, 0.5))
                if message is not None and self._cancel is not None:
                    job_id, _, reason = message["data"].decode().partition(" ")
                    self._cancel(job_id, reason or "cancelled")
            except Exception as error:  # Redis away: try again shortly
                self.outage.failed("listening for cancels", error)
                if pubsub is not None:
                    with contextlib.suppress(Exception):
                        pubsub.close()
                pubsub = None
                self._stop.wait(0.5)
        if pubsub is not None:
            with contextlib.suppress(Exception):
                pubsub.close()

    # -- any process's side -----------------------------------------------------------------
    async def job(self, job_id: str) -> BoardJob | None:
        """The job as the board has it, or None (no such job, or Redis away)."""
        if not job_id or len(job_id) > 80:
            return None
        try:
            state = await self._reader.hgetall(self.key(job_id))
        except Exception as error:
            self.outage.failed("reading a job", error)
            return None
        if not state:
            return None
        job = BoardJob(self, job_id, {k.decode(): v.decode() for k, v in state.items()})
        with contextlib.suppress(Exception):  # Redis away just now: as the hash says
            await job.check_owner()
        return job

    async def cancel(self, job_id: str, reason: str = "cancelled") -> None:
        """Ask the job's owner, wherever it runs, to stop it."""
        with contextlib.suppress(Exception):
            await self._reader.publish(self.channel, f"{job_id} {reason}")


def job_board(settings: Any) -> JobBoard | None:
    """The board of ``settings``' Redis (TERMSCOPE_REDIS_URL), or None without one."""
    if not settings.redis_url:
        return None
    return JobBoard(settings.redis_url, prefix=settings.redis_prefix,
                    timeout=settings.redis_timeout)


class BoardJob(Snapshot):
    """A job another process took, as the board says (what the routes read of a Job)."""

    def __init__(self, board: JobBoard, job_id: str, state: dict[str, str]) -> None:
        self.board = board
        self.id = job_id
        self._state(state)

    def _state(self, state: dict[str, str]) -> None:
        self.task = state.get("task", "")
        self.status = state.get("status", "queued")
        self.progress = float(state.get("progress", 0.0))
        self.stage = state.get("stage", "")
        self.error = state.get("error") or None
        self.cached = state.get("cached") == "1"
        self.owner = state.get("owner", "")
        self.result = json.loads(state["result"]) if "result" in state else None

    def touch(self) -> None:
        """Mark the job seen (the owner's reaper then leaves it), in the background."""
        with contextlib.suppress(RuntimeError):  # no running loop: nothing to mark from
            asyncio.get_running_loop().create_task(self._seen())

    async def _seen(self) -> None:
        with contextlib.suppress(Exception):
            await self.board._reader.set(self.board.key(self.id, "seen"), str(time.time()),
                                         ex=TTL)

    async def refresh(self) -> None:
        """Read the job's state again (and :meth:`check_owner`)."""
        state = await self.board._reader.hgetall(self.board.key(self.id))
        if state:
            self._state({k.decode(): v.decode() for k, v in state.items()})
        await self.check_owner()

    async def check_owner(self) -> None:
        """A live job whose owner's heartbeat is gone (the process died) reads as failed."""
        if not self.final and not await self.board._reader.exists(
                self.board.owner_key(self.owner)):
            self.status, self.stage = "failed", "failed"
            self.error = "the server process that took the job stopped"

    async def follow(self) -> AsyncIterator[dict[str, Any]]:
        """The job's events from its start, then each new one, ending with the final one
        (looked for every ``POLL`` s)."""
        reader, events_key = self.board._reader, self.board.key(self.id, "events")
        sent, marked = 0, 0.0
        while True:
            new = [json.loads(e) for e in await reader.lrange(events_key, sent, -1)]
            sent += len(new)
            for event in new:
                yield event
                if event["status"] in FINAL:
                    return
            if time.monotonic() - marked > 1.0:
                marked = time.monotonic()
                await self._seen()
            await self.refresh()
            if self.final and not await reader.llen(events_key) > sent:
                yield self.snapshot()  # its owner died: said once, at the end
                return
            await asyncio.sleep(POLL)

    async def cancel(self) -> None:
        """Ask the owner to stop the job and wait (≤ 5 s) until the board says it ended."""
        await self.board.cancel(self.id)
        deadline = time.monotonic() + 5
        while not self.final and time.monotonic() < deadline:
            await asyncio.sleep(POLL)
            await self.refresh()
