"""``termscope view``: the 3D view as a process of its own (docs/deployment.md, section 3).

A view session lives where its websocket is: the viser server, the scenes and the animation
loop are threads of one process. Run apart from ``termscope serve`` (``TERMSCOPE_VIEW=0``
there), the sessions outlive the API process that served the page (a restart or a crash of
it), and a reverse proxy sends ``/api/view/`` and ``/viser/`` here — with several view
processes, by the node prefix of the session id (``<TERMSCOPE_NODE>.<token>``).

This app serves only the view's routes (app.view.install: ``/api/view/...`` with
``GET /api/view/health``, ``/viser/``, ``/viser/ws/{session}``), through the same error
handlers, client identification and request guard (security headers, the Origin check, UTF-8
bodies) as the full app, so its answers and errors have the same shape.
"""

from __future__ import annotations

from fastapi import FastAPI

from app.view import install
from app.web.clients import install_clients
from app.web.errors import install_error_handlers
from app.web.guard import install_middleware
from app.web.settings import Settings


def create_view_app(settings: Settings | None = None) -> FastAPI:
    """The view-only app for ``settings`` (default: from the environment)."""
    settings = settings or Settings()
    app = FastAPI(title="termscope view", version="0.1.0", docs_url=None, redoc_url=None,
                  openapi_url=None, max_body_size=settings.max_body_bytes)
    app.state.settings = settings  # the error handlers read retry_after, max_body_bytes
    install_error_handlers(app)
    install_clients(app)
    install_middleware(app)
    install(app, settings)
    return app
