"""The 3D view (viser). ``install(app, settings)`` adds its routes and lifecycle to the app.

- a :class:`~app.view.service.ViewService` owning a ViserServer on 127.0.0.1 (its own port),
  per-browser scenes and the animation loop; started with the app's lifespan (or on first use);
- /viser/ (viser's client page) and /viser/ws/<session> (the websocket relay), so the page
  and the 3D view share one origin;
- /api/view/... (view sessions: arm, motion, term series, playback clock).
"""

from __future__ import annotations

import contextlib
import threading
from typing import Any

from app.view.api import view_router
from app.view.relay import relay_router
from app.view.service import (
    MAX_SESSIONS,
    RELEASE_SECONDS,
    SESSION_IDLE_SECONDS,
    SESSIONS_PER_CLIENT,
    VIEWERS_PER_SESSION,
    ViewService,
)


def install(app: Any, settings: Any) -> None:
    """Register the view's routes and start/stop hooks on the FastAPI ``app``."""
    def setting(name: str, default: Any) -> Any:  # a test may pass only some settings
        return getattr(settings, name, default)

    service = ViewService(
        port=int(setting("view_port", 0) or 0),
        max_sessions=setting("view_sessions", MAX_SESSIONS),
        per_client=setting("view_sessions_per_client", SESSIONS_PER_CLIENT),
        viewers=setting("view_viewers_per_session", VIEWERS_PER_SESSION),
        idle_seconds=60 * setting("view_idle_minutes", SESSION_IDLE_SECONDS / 60),
        release_seconds=setting("view_release_seconds", RELEASE_SECONDS),
        node=setting("node", ""))
    app.state.view = service
    started = threading.Lock()

    def get_service() -> ViewService:
        with started:
            if service.server is None:
                service.start()
        return service

    app.include_router(view_router(get_service))
    app.include_router(relay_router(get_service))

    previous = app.router.lifespan_context

    @contextlib.asynccontextmanager
    async def lifespan(scope_app: Any):  # type: ignore[no-untyped-def]
        get_service()
        try:
            async with previous(scope_app) as state:
                yield state
        finally:
            with started:
                service.stop()

    app.router.lifespan_context = lifespan
