"""The library arms derived at server start, in the background, so a page's first pick of one
need not wait for its derivation.

A page asks for an arm's derivation (``POST /api/derivations``: the models and
``describe_model``) and its zeros (``POST /api/zeros``) in the default parameter mode,
symbolic. A new server would derive each library arm on its first pick — iiwa7's took ~10 s
here — so ``install(app)`` adds a task to the app's lifespan that makes the same jobs itself,
one arm at a time (one worker busy, the other free for users), the paper's Stanford arm and the
page's default PUMA 560 first, then the others largest first (iiwa7's derivation is the one
that makes a user wait; a small arm's takes well under a second when asked for). A request
for an arm being warmed shares its live job (``ModelService.submit``), so it waits for no
more than the warm-up's remainder of that arm. ``TERMSCOPE_WARM_LIBRARY=0`` turns it off
(the tests' apps have it off: tests/web/helpers.py, tests/browser/conftest.py).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from typing import Any

import anyio

from app.arm_files import library_arms, load_arm
from app.web.engine import ModelService
from app.web.jobs import Job

log = logging.getLogger(__name__)

FIRST = ("stanford", "puma560")
"""Warmed first: the paper's arm, and the page's default arm."""


def warm_order(names: list[str] | None = None) -> list[str]:
    """``names`` (default: every library arm) in warming order: :data:`FIRST`, then by
    number of joints, most first (the derivation's time grows fast with it)."""
    names = library_arms() if names is None else list(names)
    first = [name for name in FIRST if name in names]
    return first + sorted((name for name in names if name not in first), key=_joints)


def _joints(name: str) -> tuple[int, str]:
    """(−joints, name); an arm that does not load last (warming it logs why)."""
    try:
        return -load_arm(name).n, name
    except Exception:  # any reason: warm_library says it
        return 1, name


async def warm_library(engine: ModelService, names: list[str] | None = None
                       ) -> dict[str, float]:
    """Derive, describe and classify the zeros of each arm in ``names`` (symbolic mode, as
    the page asks), one after another; seconds per arm. An arm that fails is logged and
    skipped: warming is an optimisation, never an error of the server."""
    seconds: dict[str, float] = {}
    for name in warm_order(names):
        began = time.perf_counter()
        try:
            arm = load_arm(name)
            await engine.admit(arm)
            await _follow(engine.submit(arm, "symbolic", describe=True))
            models = engine.cached(arm, "symbolic")
            if models is not None:  # (None: evicted meanwhile by a busy server's other arms)
                await anyio.to_thread.run_sync(engine.zeros, models, "symbolic")
        except asyncio.CancelledError:
            raise
        except Exception as error:
            log.warning("warming %s failed: %s", name, error)
            continue
        seconds[name] = time.perf_counter() - began
        log.info("warmed %s in %.2f s", name, seconds[name])
    return seconds


async def _follow(job: Job) -> None:
    """Wait for ``job`` as its follower (``engine.wait`` without a client); its outcome is
    read even when the warm-up is cancelled first (the app stopping)."""
    done = asyncio.wrap_future(job.future)
    done.add_done_callback(lambda future: future.cancelled() or future.exception())
    with job.following():
        await asyncio.shield(done)


def install(app: Any, names: list[str] | None = None) -> None:
    """Run :func:`warm_library` in the background while ``app`` serves (its lifespan, after
    the job pool has started); cancelled when the app stops."""
    previous = app.router.lifespan_context

    @contextlib.asynccontextmanager
    async def lifespan(scope_app: Any):  # type: ignore[no-untyped-def]
        async with previous(scope_app) as state:
            task = asyncio.create_task(warm_library(app.state.engine, names))
            app.state.warming = task
            try:
                yield state
            finally:
                task.cancel()
                with contextlib.suppress(asyncio.CancelledError, Exception):
                    await task

    app.router.lifespan_context = lifespan
