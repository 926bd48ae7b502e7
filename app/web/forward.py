"""A request for an id another process of this server holds, forwarded to it.

With ``termscope serve --http-processes N`` (app/web/processes.py) every process accepts on
the same port, and a job or view session lives in the process that created it; its id says
which (``<node>.<token>``, app/web/ids.py). :class:`PeerForwarding` sends a request whose path
names another node's id — ``/api/derivations/<id>…``, ``/api/view/sessions/<id>…``,
``/viser/ws/<id>`` (the paths nginx routes by the same prefix in deploy/) — to that process's
loopback port and relays its answer: status, headers and body as they come (a derivation's
event stream stays a stream, and stops when the browser goes away), or the websocket both
ways with its close code. The owner does every check (limits, Origin, the body's size) as
for a request of its own; the client's address goes along in X-Forwarded-For, which uvicorn
takes from a loopback peer. No proxy of the environment (HTTP_PROXY) is used. A request to an
owner being started again waits until it answers (a 404: the ids it held are gone); one that
cannot connect, or gets no answer within HEADERS_WITHIN, is a 503 with Retry-After; one whose
browser leaves first is dropped then (within milliseconds, before the owner has read it: a
DELETE then never reaches it, as when the browser's own connection breaks). The HTTP client
lives as long as the process.

Hand-written (an ASGI middleware over httpx and websockets) because what routes here is the
app's own id scheme, inside the app: a reverse proxy in front (deploy/'s nginx) does the same
for a deployment of many machines.
"""

from __future__ import annotations

import asyncio
import contextlib
import re
from typing import Any

import httpx
from starlette.responses import JSONResponse
from starlette.websockets import WebSocket

from app.view.relay import relay_websocket, until_first
from app.web.guard import same_origin

ROUTED = re.compile(r"^/(?:api/derivations|api/view/sessions|viser/ws)/([a-z0-9]{1,16})\.")
"""A path naming an id, and the id's node."""

HEADERS_WITHIN = 30.0
"""Seconds a forwarded request may wait for the start of its answer (a cancelled derivation's
DELETE waits up to 5 s); past it: 503. A process being started again holds connections in its
socket's queue until it answers them (with 404 for the ids it lost)."""

HOP_BY_HOP = {b"connection", b"keep-alive", b"transfer-encoding", b"upgrade", b"te",
              b"proxy-connection", b"x-forwarded-for", b"x-forwarded-proto", b"content-length"}


async def _disconnected(receive: Any) -> None:
    """Until the client goes (``http.disconnect``)."""
    while (await receive())["type"] != "http.disconnect":
        pass


class PeerForwarding:
    """Forwards requests for another node's ids to its port (``peers``: {node: port})."""

    def __init__(self, app: Any, *, node: str, peers: dict[str, int], max_body_bytes: int,
                 retry_after: int) -> None:
        self.app = app
        self.node = node
        self.peers = {name: port for name, port in peers.items() if name != node}
        self.max_body_bytes = max_body_bytes
        self.retry_after = retry_after
        self._client: httpx.AsyncClient | None = None

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] in {"http", "websocket"}:
            match = ROUTED.match(scope.get("path", ""))
            port = self.peers.get(match.group(1)) if match else None
            if port is not None:
                if scope["type"] == "http":
                    await self._http(scope, receive, send, port)
                else:
                    await self._websocket(scope, receive, send, port)
                return
        await self.app(scope, receive, send)

    def _url(self, scope: Any, port: int, scheme: str) -> str:
        path = scope.get("raw_path") or scope["path"].encode()
        query = scope.get("query_string") or b""
        return f"{scheme}://127.0.0.1:{port}{path.decode('latin-1')}" + (
            f"?{query.decode('latin-1')}" if query else "")

    @staticmethod
    def _client_host(scope: Any) -> str:
        peer = scope.get("client")
        return str(peer[0]) if peer else "unknown"

    async def _http(self, scope: Any, receive: Any, send: Any, port: int) -> None:
        body = bytearray()
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            body += message.get("body", b"")
            if len(body) > self.max_body_bytes:  # the owner's answer (app/web/errors.py)
                await JSONResponse({"detail": f"request body larger than "
                                              f"{self.max_body_bytes} bytes"},
                                   status_code=413)(scope, receive, send)
                return
            if not message.get("more_body", False):
                break
        headers = [(name, value) for name, value in scope["headers"]
                   if name.lower() not in HOP_BY_HOP]
        headers += [(b"x-forwarded-for", self._client_host(scope).encode()),
                    (b"x-forwarded-proto", scope.get("scheme", "http").encode())]
        if self._client is None:  # never a proxy from the environment: the peer is local
            self._client = httpx.AsyncClient(timeout=httpx.Timeout(10.0, read=None),
                                             limits=httpx.Limits(max_connections=None),
                                             trust_env=False)
        request = self._client.build_request(scope["method"], self._url(scope, port, "http"),
                                             headers=headers, content=bytes(body))
        # the browser may leave at any time, before the owner's answer starts too (a
        # derivation's DELETE waits up to 5 s): then the forwarded request is dropped
        leaving = asyncio.ensure_future(_disconnected(receive))
        answering = asyncio.ensure_future(self._client.send(request, stream=True))
        try:
            await asyncio.wait({answering, leaving}, timeout=HEADERS_WITHIN,
                               return_when=asyncio.FIRST_COMPLETED)
            if leaving.done():
                return
            # no answer's start in time, or no connection: 503 (other errors are raised)
            if not answering.done() or isinstance(answering.exception(), httpx.TransportError):
                await JSONResponse(
                    {"detail": f"the process holding this id is not answering; retry in "
                               f"{self.retry_after} s"},
                    status_code=503, headers={"Retry-After": str(self.retry_after)})(
                    scope, receive, send)
                return
            response = answering.result()
            await send({"type": "http.response.start", "status": response.status_code,
                        "headers": [(name, value) for name, value in response.headers.raw
                                    if name.lower() not in HOP_BY_HOP - {b"content-length"}]})

            async def relay() -> None:
                async for chunk in response.aiter_raw():
                    await send({"type": "http.response.body", "body": chunk, "more_body": True})
                await send({"type": "http.response.body", "body": b"", "more_body": False})

            # the browser leaving stops the relay (an event stream)
            await until_first([relay(), leaving], (httpx.HTTPError, OSError))
        finally:
            leaving.cancel()
            if answering.done() and not answering.cancelled() and answering.exception() is None:
                await answering.result().aclose()
            else:
                answering.cancel()
                with contextlib.suppress(asyncio.CancelledError, httpx.HTTPError, OSError):
                    await answering
            with contextlib.suppress(asyncio.CancelledError):
                await leaving

    async def _websocket(self, scope: Any, receive: Any, send: Any, port: int) -> None:
        websocket = WebSocket(scope, receive, send)
        origin = websocket.headers.get("origin")
        # the owner's check (app/view/relay.py), made here: the Host the browser sent is ours
        if origin not in {None, "null"} and not same_origin(origin, websocket.headers.get("host")):
            await websocket.close(code=4403, reason="websocket from another origin")
            return
        await relay_websocket(websocket, self._url(scope, port, "ws"),
                              list(scope.get("subprotocols") or []),
                              headers={"X-Forwarded-For": self._client_host(scope)},
                              refused_before_accept=True)

