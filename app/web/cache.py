"""Caches shared by every process of a deployment (Redis), in front of which each process
keeps its own (app/web/engine.py's LRUs, as without Redis).

Two things are shared, when ``TERMSCOPE_REDIS_URL`` is set:

- derived symbolic models, by structure key — the expensive part (seconds to minutes of
  symbolic work, Eqs. 2–4). They are stored as node tables (app/dynamics/serialize.py:
  expressions written as data and built back with constructors), never as pickles;
- answers (the JSON bytes of an analysis), by request key, with a time to live.

A :class:`SharedStore` is the backend: bytes by (kind, key). :class:`RedisStore` is the one
here; ``None`` (no setting) means per process only. The two tiers wrap a process's LRU with
the same ``get``/``put`` the engine used before: :class:`SharedModels` (looked up in Redis
off the event loop, by ``fetch``) and :class:`SharedAnswers`. Writes to Redis go through one
background thread (a derivation's callback or an answer never waits for Redis).

Redis going away never fails a request: an error (refused, timed out, a bad entry) is logged
once, Redis is left alone for ``retry_seconds``, and each process caches by itself meanwhile;
it is tried again after that, and its return is logged too.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import json
import logging
import math
import queue
import threading
import time
from collections import Counter
from collections.abc import Callable, Hashable, Iterable
from typing import Any, Protocol

from app.dynamics import serialize
from app.dynamics.model import DerivedModel

log = logging.getLogger("termscope.cache")


def _app_version() -> str:
    try:
        return importlib.metadata.version("termscope")
    except importlib.metadata.PackageNotFoundError:
        return "0"


APP_VERSION = _app_version()
"""Part of every Redis key: another version of termscope shares nothing with this one."""

MODEL = "model"
ANSWER = "answer"


class SharedStore(Protocol):
    """Bytes by (kind, key), shared between processes; a miss or an unreachable store is
    None, never an exception."""

    def get(self, kind: str, key: str) -> bytes | None: ...

    def put(self, kind: str, key: str, value: bytes | Callable[[], bytes]) -> None:
        """Store ``value`` (or what the callable gives, computed in the background)."""

    def close(self) -> None: ...


def digest(key: Hashable) -> str:
    """A stable name for a cache key (tuples of strings and numbers, as the engine's are):
    SHA-256 of its JSON, so a key of any length names a short Redis key."""
    text = json.dumps(key, separators=(",", ":"), default=repr, ensure_ascii=False)
    return hashlib.sha256(text.encode()).hexdigest()


class Outage:
    """What the Redis calls of one user (the shared caches, the job board) last said: the
    first failure logged, its text kept (``failure``, for /api/health) and Redis left alone
    for ``rest`` s (``resting``), the return logged too. Hand-written because it is a few
    lines of state that both users share; redis-py's own retries would make a request wait
    through its backoffs instead."""

    def __init__(self, log: logging.Logger, who: str, meanwhile: str, rest: float) -> None:
        self.log, self.who, self.meanwhile, self.rest = log, who, meanwhile, rest
        self.failure: str | None = None
        self._until = 0.0
        self._lock = threading.Lock()

    @property
    def resting(self) -> bool:
        """True while Redis is left alone after a failure."""
        return time.monotonic() < self._until

    def failed(self, doing: str, error: Exception) -> None:
        with self._lock:
            self._until = time.monotonic() + self.rest
            first, self.failure = self.failure is None, f"{type(error).__name__}: {error}"[:200]
        if first:
            self.log.warning("%s: %s failed (%s); %s, trying again in %g s", self.who, doing,
                             self.failure, self.meanwhile, self.rest)

    def answered(self) -> None:
        if self.failure is not None:
            with self._lock:
                back, self.failure = self.failure is not None, None
            if back:
                self.log.warning("%s answers again", self.who)


class RedisStore:
    """A :class:`SharedStore` in Redis: keys ``<prefix>:<version>:<kind>:<sha256>``, models
    kept ``model_ttl`` seconds and answers ``answer_ttl``; values larger than
    ``max_item_bytes`` are not stored. Bound Redis itself (``maxmemory`` with
    ``allkeys-lru``, docs/deployment.md): then the least recently used entries go first."""

    def __init__(self, url: str, *, prefix: str = "termscope", answer_ttl: int = 3600,
                 model_ttl: int = 7 * 86400, max_item_bytes: int = 16_000_000,
                 timeout: float = 0.5, retry_seconds: float = 5.0, pending: int = 64) -> None:
        import redis
        from redis.backoff import NoBackoff
        from redis.retry import Retry

        self._errors: tuple[type[Exception], ...] = (redis.RedisError, OSError)
        # no retries inside the client: a request must not wait through ten backoffs
        self.client = redis.Redis.from_url(url, socket_timeout=timeout,
                                           socket_connect_timeout=timeout,
                                           retry=Retry(NoBackoff(), 0))
        where = self.client.connection_pool.connection_kwargs
        self.where = f"{where.get('host', where.get('path', '?'))}:{where.get('port', '')}"
        self.prefix = f"{prefix}:{APP_VERSION}:m{serialize.VERSION}"
        self.ttl = {MODEL: model_ttl, ANSWER: answer_ttl}
        self.max_item_bytes = max_item_bytes
        self.stats: Counter[str] = Counter()
        self.outage = Outage(log, f"redis at {self.where}", "caching per process",
                             retry_seconds)
        self._writes: queue.Queue[tuple[str, str, Any]] = queue.Queue(pending)
        self._writer = threading.Thread(target=self._write_loop, name="termscope-redis-writer",
                                        daemon=True)
        self._writer.start()

    def _name(self, kind: str, key: str) -> str:
        return f"{self.prefix}:{kind}:{key}"

    @property
    def available(self) -> bool:
        """False while Redis is left alone after an error."""
        return not self.outage.resting

    def _failed(self, doing: str, error: Exception) -> None:
        self.stats["errors"] += 1
        self.outage.failed(doing, error)

    def _answered(self) -> None:
        self.outage.answered()

    def get(self, kind: str, key: str) -> bytes | None:
        if not self.available:
            self.stats[f"{kind} skipped"] += 1
            return None
        try:
            value = self.client.get(self._name(kind, key))
        except self._errors as error:
            self._failed(f"reading a {kind}", error)
            return None
        self._answered()
        self.stats[f"{kind} {'hits' if value is not None else 'misses'}"] += 1
        return value

    def put(self, kind: str, key: str, value: bytes | Callable[[], bytes]) -> None:
        if not self.available:
            self.stats[f"{kind} skipped"] += 1
            return
        try:
            self._writes.put_nowait((kind, key, value))
        except queue.Full:  # Redis slower than the writes: drop this one, it is a cache
            self.stats[f"{kind} dropped"] += 1

    def _write_loop(self) -> None:
        while True:
            kind, key, value = self._writes.get()
            try:
                self._write(kind, key, value)
            except Exception:  # a bug in an encoder must not stop the writer
                log.exception("redis at %s: storing a %s failed", self.where, kind)
            finally:
                self._writes.task_done()

    def _write(self, kind: str, key: str, value: bytes | Callable[[], bytes]) -> None:
        if not self.available:
            self.stats[f"{kind} skipped"] += 1
            return
        data = value() if callable(value) else value
        if len(data) > self.max_item_bytes:
            self.stats[f"{kind} too large"] += 1
            return
        try:
            self.client.set(self._name(kind, key), data, ex=self.ttl[kind])
        except self._errors as error:
            self._failed(f"storing a {kind}", error)
            return
        self._answered()
        self.stats[f"{kind} stored"] += 1

    def drain(self) -> None:
        """Wait until every write queued so far is done (tests; shutdown)."""
        self._writes.join()

    def close(self) -> None:
        """Close the connections (the app's shutdown); a later call connects again."""
        with contextlib.suppress(*self._errors):
            self.client.close()


def shared_store(settings: Any) -> SharedStore | None:
    """The shared store the settings configure: Redis (``TERMSCOPE_REDIS_URL``), else None."""
    if not settings.redis_url:
        return None
    return RedisStore(settings.redis_url, prefix=settings.redis_prefix,
                      answer_ttl=settings.redis_answer_ttl, model_ttl=settings.redis_model_ttl,
                      max_item_bytes=settings.redis_max_item_bytes,
                      timeout=settings.redis_timeout)


class SharedModels:
    """Symbolic models by structure key: this process's LRU, then the shared store.

    ``get`` and ``put`` are the LRU's (``put`` also stores the model, encoded in the
    background); ``fetch`` (blocking: call it off the event loop) brings models from the
    shared store into the LRU."""

    def __init__(self, local: Any, shared: SharedStore | None) -> None:
        self.local = local
        self.shared = shared

    def get(self, key: str) -> DerivedModel | None:
        return self.local.get(key)

    def put(self, key: str, model: DerivedModel) -> None:
        self.local.put(key, model)
        # A factored model (a dense arm, app/dynamics/factored.py) is not shared: its graph is
        # rebuilt from the arm in well under a second, while its node table would expand every
        # function (minutes for a 4-joint arm with generic twists).
        if self.shared is not None and model.factored_graph is None:
            self.shared.put(MODEL, digest(key), lambda: serialize.dumps(model))

    def fetch(self, keys: Iterable[str]) -> int:
        """Bring the models of ``keys`` that this process lacks from the shared store; how
        many came. An entry that does not decode (another version, damage) is a miss."""
        found = 0
        for key in keys:
            if self.shared is None or self.local.get(key) is not None:
                continue
            blob = self.shared.get(MODEL, digest(key))
            if blob is None:
                continue
            try:
                model = serialize.loads(blob)
            except (ValueError, TypeError) as error:
                log.warning("a shared model of structure %s does not decode: %s",
                            digest(key)[:12], error)
                continue
            self.local.put(key, model)
            found += 1
        return found

    def __len__(self) -> int:
        return len(self.local)


class SharedAnswers:
    """Answers (JSON bytes) by request key: this process's bounded LRU, then the shared
    store. A miss here asks Redis (one GET with a short timeout, none while it is down).

    Only an answer that took ``share_after`` s or more to compute is shared
    (TERMSCOPE_REDIS_ANSWER_MIN_SECONDS, 0.05). Most answers are asked once (a new motion, a
    slider's step), so a write per answer is paid by every answer and saves few: writing each
    of the 2–3 ms significance reports (400 kB) cost 20 clients on two processes a quarter of
    their throughput (1.40 and 1.36 × one client, against 1.75 and 1.69 × sharing none;
    ``python -m benchmarks.run web``, 2026-12-24 07:16–07:17 UTC, PUMA, 500 samples, distinct
    motions). An answer of seconds (a box search) is worth a write."""

    def __init__(self, local: Any, shared: SharedStore | None, share_after: float = 0.0
                 ) -> None:
        self.local = local
        self.shared = shared
        self.share_after = share_after

    def get(self, key: Hashable) -> bytes | None:
        found = self.local.get(key)
        if found is None and self.shared is not None:
            found = self.shared.get(ANSWER, digest(key))
            if found is not None:
                self.local.put(key, found)
        return found

    def put(self, key: Hashable, value: bytes, seconds: float = math.inf) -> None:
        """Keep ``value``, an answer that took ``seconds`` to compute."""
        self.local.put(key, value)
        if self.shared is not None and seconds >= self.share_after:
            self.shared.put(ANSWER, digest(key), value)

    def __len__(self) -> int:
        return len(self.local)

    def __getattr__(self, name: str) -> Any:  # bytes, max_bytes, size: the LRU's
        return getattr(self.local, name)
