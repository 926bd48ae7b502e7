"""The FastAPI application: create_app() wires settings, services, routers and static files.

Nothing happens at import: settings are read, the data folder created and the database
opened when create_app() is called; worker processes start on first use and stop with the
app's lifespan.
"""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator
from pathlib import Path

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

from app.reports.store import ReportStore
from app.web import warmup
from app.web.cache import shared_store
from app.web.clients import install_clients
from app.web.docs import install_docs
from app.web.engine import ModelService
from app.web.errors import install_error_handlers
from app.web.guard import install_middleware
from app.web.queue import pool_class
from app.web.routes import ROUTERS
from app.web.schemas import InternalError, ValidationErrorResponse
from app.web.settings import Settings


def create_app(settings: Settings | None = None) -> FastAPI:
    """The app for ``settings`` (default: from the environment)."""
    settings = settings or Settings()
    Path(settings.data_dir).mkdir(parents=True, exist_ok=True)
    pool = pool_class(settings)(workers=settings.derivation_workers,
                                queue_size=settings.queue_size,
                                time_limit=settings.job_time_limit, history=settings.job_history,
                                per_client=settings.jobs_per_client,
                                abandon_after=settings.job_abandon_seconds,
                                node=settings.node)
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
                                    shared=shared)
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
