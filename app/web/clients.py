"""Who a request comes from, for the per-client limits (derivation jobs, view sessions).

A client is the request's peer host (``scope["client"]``). Not a cookie or a header id: a
client that wants more than its share would drop or rotate one; its address it cannot choose.
An IPv6 peer is its /64 (:func:`client_key`): one subscriber is given a whole /64 and may use
any of its 2^64 addresses, so counting addresses would let one machine take every view session
with 17 of them; an IPv4-mapped IPv6 address counts as its IPv4 address.
Behind a reverse proxy the peer is the proxy: ``termscope serve`` and ``termscope view`` run
uvicorn with its proxy headers on, which rewrites ``scope["client"]`` from X-Forwarded-For when
the peer is in FORWARDED_ALLOW_IPS (default 127.0.0.1 and ::1; app/server.py ``run``).

:class:`ClientMiddleware` puts the client in ``app.web.jobs.CURRENT_CLIENT`` for the request,
and its ``receive`` in ``CURRENT_RECEIVE`` (a request awaiting a job stops following it when
its client goes away: ``app.web.engine.wait``); the job pool reads the client, so every route
that submits a job is bounded without passing the client through each route. Hand-written as
a ten-line pure ASGI middleware because it only sets context variables for the task that runs
the request (and its threads, which copy the context).
"""

from __future__ import annotations

import ipaddress
from functools import lru_cache
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, Response

from app.web.jobs import CURRENT_CLIENT, CURRENT_RECEIVE, ClientGoneError, TooManyJobsError

IPV6_CLIENT_PREFIX = 64
"""The IPv6 prefix one client holds (a subscriber's LAN: RFC 6177 gives each at least a /64)."""


@lru_cache(maxsize=4096)
def client_key(host: str) -> str:
    """Who ``host`` (a peer address as the server gives it) is, for the per-client limits: an
    IPv4 address as it is, an IPv6 address as its /64 (``2001:db8:1:2::/64``; an IPv4-mapped
    one as its IPv4 address), anything else (a Unix socket's peer, a test client's name) as
    it is."""
    try:
        address = ipaddress.ip_address(host.split("%", 1)[0])  # a zone index names no client
    except ValueError:
        return host
    if isinstance(address, ipaddress.IPv6Address):
        if address.ipv4_mapped is not None:
            return str(address.ipv4_mapped)
        return str(ipaddress.IPv6Network((address, IPV6_CLIENT_PREFIX), strict=False))
    return str(address)


def client_of(scope: Any) -> str:
    """The client of an ASGI scope (a Request or WebSocket works too): :func:`client_key` of
    its peer host."""
    scope = getattr(scope, "scope", scope)
    peer = scope.get("client")
    return client_key(str(peer[0])) if peer else "unknown"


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
