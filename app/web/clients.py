"""Who a request comes from, for the per-client limits (derivation jobs, view sessions).

A client is the request's peer host (``scope["client"]``). Not a cookie or a header id: a
client that wants more than its share would drop or rotate one; its address it cannot choose.
Behind a reverse proxy the peer is the proxy: ``termscope serve`` and ``termscope view`` run
uvicorn with its proxy headers on, which rewrites ``scope["client"]`` from X-Forwarded-For when
the peer is in FORWARDED_ALLOW_IPS (default 127.0.0.1 and ::1; app/web/serve.py ``run``).

:class:`ClientMiddleware` puts the client in ``app.web.jobs.CURRENT_CLIENT`` for the request,
and its ``receive`` in ``CURRENT_RECEIVE`` (a request awaiting a job stops following it when
its client goes away: ``app.web.engine.wait``); the job pool reads the client, so every route
that submits a job is bounded without passing the client through each route. Hand-written as
a ten-line pure ASGI middleware because it only sets context variables for the task that runs
the request (and its threads, which copy the context).
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, Response

from app.web.jobs import CURRENT_CLIENT, CURRENT_RECEIVE, ClientGoneError, TooManyJobsError


def client_of(scope: Any) -> str:
    """The client host of an ASGI scope (a Request or WebSocket works too)."""
    scope = getattr(scope, "scope", scope)
    peer = scope.get("client")
    return str(peer[0]) if peer else "unknown"


class ClientMiddleware:
    """Sets :data:`CURRENT_CLIENT` for each HTTP request and websocket."""

    def __init__(self, app: Any) -> None:
        self.app = app

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] not in {"http", "websocket"}:
            await self.app(scope, receive, send)
            return
        token = CURRENT_CLIENT.set(client_of(scope))
        waiting = CURRENT_RECEIVE.set(receive if scope["type"] == "http" else None)
        try:
            await self.app(scope, receive, send)
        finally:
            CURRENT_RECEIVE.reset(waiting)
            CURRENT_CLIENT.reset(token)


def is_json(headers: Any) -> bool:
    """Whether the Content-Type is JSON (``application/json`` or ``…+json``). A form or
    ``text/plain`` body is what another site can send without a CORS preflight."""
    kind = (headers.get("content-type") or "").split(";")[0].strip().lower()
    return kind == "application/json" or (kind.startswith("application/") and
                                         kind.endswith("+json"))


async def _too_many_jobs(request: Request, error: TooManyJobsError) -> JSONResponse:
    retry = request.app.state.settings.retry_after
    return JSONResponse({"detail": f"{error}; retry in {retry} s"}, status_code=429,
                        headers={"Retry-After": str(retry)})


async def _client_gone(request: Request, error: ClientGoneError) -> Response:
    return Response(status_code=499)  # nginx's "client closed request": nobody reads it


def install_clients(app: FastAPI) -> None:
    """The client middleware, the 429 of a client over its job limit, the 499 of one gone."""
    app.add_middleware(ClientMiddleware)
    app.add_exception_handler(TooManyJobsError, _too_many_jobs)
    app.add_exception_handler(ClientGoneError, _client_gone)
