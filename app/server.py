"""The server: the app put together (the API of app.web, the 3D view of app.view), and
`termscope serve` / `termscope view` running it in uvicorn (settings from the environment).

The one module that imports both app.web and app.view: the composition root, so neither
imports the other's routes (tests/test_imports.py). Nothing happens at import: settings are
read, the data folder created and the database opened when create_app() is called; worker
processes start on first use and stop with the app's lifespan.

A server that cannot start (settings that do not validate, a data folder it cannot write, a
database URL it cannot open) raises :class:`StartupError` with one line naming what, which
the CLI prints and exits 2 on, instead of a traceback.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import resource
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

import uvicorn
from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles
from gunicorn.app.base import BaseApplication
from pydantic import ValidationError
from sqlalchemy.engine import make_url
from sqlalchemy.exc import SQLAlchemyError
from uvicorn_worker import UvicornWorker

from app.reports.store import ReportStore
from app.web import warmup
from app.web.board import job_board
from app.web.cache import shared_store
from app.web.clients import install_clients
from app.web.docs import install_docs
from app.web.engine import ModelService
from app.web.errors import install_error_handlers
from app.web.guard import install_middleware
from app.web.protocol import protocol_for
from app.web.queue import pool_class
from app.web.routes import ROUTERS
from app.web.schemas import InternalError, ValidationErrorResponse
from app.web.settings import Settings

FD_RESERVE = 256
"""File descriptors a process needs beside its connections: the database, the worker
processes' pipes, the 3D view's server, log files."""


def create_app(settings: Settings | None = None) -> FastAPI:
    """The app for ``settings`` (default: from the environment)."""
    settings = settings or Settings()
    Path(settings.data_dir).mkdir(parents=True, exist_ok=True)
    pool = pool_class(settings)(workers=settings.derivation_workers,
                                queue_size=settings.queue_size,
                                time_limit=settings.job_time_limit, history=settings.job_history,
                                per_client=settings.jobs_per_client,
                                abandon_after=settings.job_abandon_seconds,
                                node=settings.node, board=job_board(settings))
    store = ReportStore(settings.resolved_database_url)
    shared = shared_store(settings)  # Redis, or None

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        pool.start()
        try:
            yield
        finally:
            pool.stop()
            store.close()
            if shared is not None:
                shared.close()

    app = FastAPI(title="termscope", version="0.1.0", lifespan=lifespan,
                  docs_url=None, redoc_url=None,  # app.web.docs: /docs without a CDN
                  max_body_size=settings.max_body_bytes,
                  description="Robot-arm dynamics after Bejczy & Paul, *Simplified Robot Arm "
                              "Dynamics for Control* (1981). See docs/api-contract.md.",
                  responses={422: {"model": ValidationErrorResponse,
                                   "description": "bad input; loc names the field"},
                             500: {"model": InternalError,
                                   "description": "a bug; error_id finds it in the log"}})
    app.state.settings = settings
    app.state.pool = pool
    app.state.engine = ModelService(pool, size=settings.model_cache,
                                    answer_cache_bytes=settings.answer_cache_bytes,
                                    shared=shared,
                                    share_after=settings.redis_answer_min_seconds)
    app.state.store = store
    install_error_handlers(app)
    install_docs(app)
    install_clients(app)
    install_middleware(app)
    for router in ROUTERS:
        app.include_router(router)
    if settings.view:
        from app.view import install

        install(app, settings)
    else:  # a view process elsewhere (termscope view), or none: /api/view/... answers 404
        from app.view.api import absent_router

        app.include_router(absent_router())
    if settings.warm_library:
        warmup.install(app)
    app.mount("/", StaticFiles(directory=settings.static_dir, check_dir=False), name="static")
    return app


def uvicorn_options(settings: Settings) -> dict[str, Any]:
    """How both commands run uvicorn (``run``, :class:`ProcessWorker`): proxy headers on, and
    the connection bounds of docs/security.md (app/web/protocol.py: idle connections closed,
    request heads bounded in time and bytes, connections capped)."""
    return {"proxy_headers": True, "http": protocol_for(settings),
            "timeout_keep_alive": settings.keep_alive_seconds,
            "limit_concurrency": settings.max_connections,
            "h11_max_incomplete_event_size": settings.max_header_bytes}


def ensure_descriptors(settings: Settings) -> None:
    """Raise this process's soft limit of open files to hold TERMSCOPE_MAX_CONNECTIONS
    connections and :data:`FD_RESERVE` more (up to the hard limit); StartupError naming the
    setting when the hard limit is lower."""
    needed = settings.max_connections + FD_RESERVE
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft != resource.RLIM_INFINITY and soft < needed:
        if hard != resource.RLIM_INFINITY and hard < needed:
            raise StartupError(f"setting TERMSCOPE_MAX_CONNECTIONS: {settings.max_connections} "
                               f"connections and {FD_RESERVE} more files need {needed} open "
                               f"files; this process may open {hard} (ulimit -Hn)")
        resource.setrlimit(resource.RLIMIT_NOFILE, (needed, hard))

M_ARENA_MAX = -8  # glibc's mallopt parameter (malloc.h)
MALLOC_ARENAS = 2


def limit_malloc_arenas(arenas: int = MALLOC_ARENAS) -> bool:
    """Cap glibc's malloc arenas for this process, unless MALLOC_ARENA_MAX is set.

    Hand-written (a ctypes call) because glibc gives each thread that allocates its own arena,
    up to 8 per core, and the numpy buffers of the analysis threads, freed, leave every
    arena's high-water mark resident: benchmarks/bench_hostile.py measured the server at
    302 → 331 → 342 MB over three 30 s runs of the same load with the default, flat
    (262 → 255 → 259 → 263 MB) with 2 arenas, health latency and throughput unchanged. The
    environment variable would do the same but must be set before the process starts; this
    works for every thread started after it. False where there is no glibc (nothing to do).
    """
    if os.environ.get("MALLOC_ARENA_MAX"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    return bool(libc.mallopt(M_ARENA_MAX, arenas))


class StartupError(RuntimeError):
    """The server cannot start; the message names the setting and why."""


def _first_line(error: BaseException) -> str:
    original = getattr(error, "orig", None) or error
    return (str(original).splitlines() or [type(error).__name__])[0][:300]


def _check_data_dir(settings: Settings) -> None:
    folder = Path(settings.data_dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise StartupError(f"data folder {folder} (TERMSCOPE_DATA_DIR): cannot create it: "
                           f"{error.strerror or error}") from None
    if not folder.is_dir():
        raise StartupError(f"data folder {folder} (TERMSCOPE_DATA_DIR): not a folder")
    if settings.database_url is None and not os.access(folder, os.W_OK | os.X_OK):
        raise StartupError(f"data folder {folder} (TERMSCOPE_DATA_DIR): not writable")


def read_settings(**overrides: object) -> Settings:
    """The environment's settings (``overrides`` win: the command line's); StartupError
    naming the first setting that does not validate."""
    try:
        return Settings(**overrides)
    except ValidationError as error:
        first = error.errors()[0]
        name = "TERMSCOPE_" + "_".join(str(part) for part in first["loc"]).upper()
        message = str(first["msg"]).removeprefix("Value error, ")
        raise StartupError(f"setting {name}: {message}") from None


def build_app(**overrides: object) -> tuple[FastAPI, Settings]:
    """The app from the environment's settings (``overrides`` win: the command line's);
    StartupError naming what is wrong."""
    settings = read_settings(**overrides)
    _check_data_dir(settings)
    try:
        return create_app(settings), settings
    except SQLAlchemyError as error:
        url = settings.resolved_database_url
        try:
            shown = make_url(url).render_as_string(hide_password=True)
        except SQLAlchemyError:
            shown = url[:100]
        raise StartupError(f"database {shown} (DATABASE_URL / TERMSCOPE_DATA_DIR): cannot "
                           f"open it: {_first_line(error)}") from None
    except OSError as error:
        raise StartupError(f"data folder {settings.data_dir}: {error}") from None


def serve(host: str | None = None, port: int | None = None, processes: int = 1) -> None:
    """uvicorn with the app. One process by default (its job pool's workers beside it);
    ``processes`` > 1 runs that many on the one port (:class:`Processes`), each built by
    :func:`create_app` from the environment: they share the jobs through the job board
    (app/web/board.py), so TERMSCOPE_REDIS_URL is required, and the 3D view, whose sessions
    live in one process, is left to ``termscope view``."""
    overrides: dict[str, object] = {}
    if host:  # the bound host is one the Host header may name (TERMSCOPE_ALLOWED_HOSTS)
        overrides["host"] = host
    settings = read_settings(**overrides)
    host = host or settings.host
    port = settings.port if port is None else port
    ensure_descriptors(settings)
    if not 1 <= processes <= 64:
        raise StartupError(f"--processes {processes}: give 1 to 64 (one per core)")
    if processes > 1:
        if not settings.redis_url:
            raise StartupError(f"--processes {processes}: the processes share their jobs in "
                               "Redis; set TERMSCOPE_REDIS_URL (docs/deployment.md)")
        _check_data_dir(settings)
        os.environ.update(TERMSCOPE_HOST=host, TERMSCOPE_VIEW="0")  # read by each process
        limit_malloc_arenas()  # the processes are forked from this one
        Processes(host, port, processes).run()
        return
    limit_malloc_arenas()  # before uvicorn and the app start their threads
    app, settings = build_app(**overrides)
    run(app, host, port)


class ProcessWorker(UvicornWorker):
    """gunicorn's worker running uvicorn with :func:`uvicorn_options` (the connection bounds
    of docs/security.md), built in gunicorn's master and forked."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.CONFIG_KWARGS = {**UvicornWorker.CONFIG_KWARGS,
                              **uvicorn_options(read_settings())}
        super().__init__(*args, **kwargs)


class Processes(BaseApplication):
    """``serve --processes N``: gunicorn's master with N :class:`ProcessWorker` processes on
    one port, each with its own SO_REUSEPORT socket (``reuse_port``), so the kernel spreads
    the connections over them by their addresses. Not uvicorn's own ``--workers``: its
    processes accept from one shared socket, and a process that happens to be awake takes the
    connections (20 kept-alive connections went 20/0 and 14/6 to two of them, and 20 clients
    on two such processes answered 0.77–0.92 × one client's throughput: ``python -m
    benchmarks.run web``, 2026-12-24). gunicorn restarts a process that dies."""

    def __init__(self, host: str, port: int, processes: int) -> None:
        self.options = {"bind": f"[{host}]:{port}" if ":" in host else f"{host}:{port}",
                        "workers": processes, "reuse_port": True,
                        "worker_class": "app.server.ProcessWorker", "graceful_timeout": 10}
        super().__init__()

    def load_config(self) -> None:
        for name, value in self.options.items():
            self.cfg.set(name, value)

    def load(self) -> FastAPI:
        return create_app()


def run(app: FastAPI, host: str, port: int) -> None:
    """uvicorn as both commands run it (:func:`uvicorn_options`, from the app's settings). Its
    proxy headers are on (its default): X-Forwarded-For and X-Forwarded-Proto are read from
    the peers in FORWARDED_ALLOW_IPS (default 127.0.0.1 and ::1, a proxy on this machine), so
    the per-client limits see the real client."""
    uvicorn.run(app, host=host, port=port, **uvicorn_options(app.state.settings))


def view(host: str = "127.0.0.1", port: int = 8001) -> None:
    """``termscope view``: the 3D view alone (app/view/standalone.py), on ``host:port``; the
    TERMSCOPE_VIEW_* settings and TERMSCOPE_NODE from the environment."""
    from app.view.standalone import create_view_app

    settings = read_settings(host=host)
    ensure_descriptors(settings)
    run(create_view_app(settings), host, port)
