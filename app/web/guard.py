"""The app's own ASGI middleware: security headers, the Host allowlist, the Origin check, UTF-8
bodies, one size cap for every JSON answer, and 500s that leave the connection usable.

The Host allowlist is Starlette's TrustedHostMiddleware (TERMSCOPE_ALLOWED_HOSTS,
``Settings.hosts``), wrapped only to answer a refusal as JSON naming the setting: a page of a
DNS-rebinding site (evil.example resolving to 127.0.0.1) sends ``Host: evil.example`` and an
``Origin`` of evil.example, which the Origin check alone finds same-origin. The rest is
hand-written because neither Starlette nor FastAPI ships it: Starlette has CORS (which
*allows* cross-origin reads; it does not refuse cross-origin writes), TrustedHost and GZip.
Each is a few lines of pure ASGI (no BaseHTTPMiddleware, which buffers streaming answers
such as the derivation events).
"""

from __future__ import annotations

import codecs
import logging
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any
from urllib.parse import urlsplit

from fastapi import HTTPException
from starlette.datastructures import Headers
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse

from app.web.errors import internal_error

log = logging.getLogger(__name__)

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

PAGE_CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
            "img-src 'self' data: blob:; connect-src 'self'; frame-src 'self'; "
            "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'self'")
"""The page and the API: scripts only from files of this origin (static/ has no inline
script); styles may be inline because plotly injects its own; the 3D view's frame is
same-origin (/viser/), and only this origin may frame the page."""

VISER_CSP = "frame-ancestors 'self'; object-src 'none'; base-uri 'self'"
"""viser's client page (/viser/): one inline bootstrap script that unpacks WebAssembly and
injects the app as another inline script, which no script-src short of 'unsafe-inline' and
'wasm-unsafe-eval' allows. The page holds no user data (the scene arrives over the
websocket), so its policy only keeps it from being framed by other sites."""

DOCS_CSP = ("default-src 'self'; script-src 'self' 'unsafe-inline'; "
            "style-src 'self' 'unsafe-inline'; img-src 'self' data:; frame-ancestors 'self'")
"""/docs (app.web.docs): FastAPI's inline start-up script; Swagger UI from this server."""

HEADERS = [(b"x-content-type-options", b"nosniff"),
           (b"referrer-policy", b"same-origin"),
           (b"x-frame-options", b"SAMEORIGIN")]

STATE_CHANGING = {"POST", "PUT", "PATCH", "DELETE"}


def _policy(path: str) -> str:
    if path.startswith("/viser"):
        return VISER_CSP
    if path in {"/docs", "/redoc", "/docs/oauth2-redirect"}:
        return DOCS_CSP
    return PAGE_CSP


class SecurityHeaders:
    """nosniff, Referrer-Policy, X-Frame-Options and a Content-Security-Policy on every
    answer (an answer that sets its own CSP, the report page's with its script hashes,
    keeps it)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        policy = _policy(scope.get("path", "")).encode()

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                names = {name.lower() for name, _ in headers}
                headers += [item for item in HEADERS if item[0] not in names]
                if b"content-security-policy" not in names:
                    headers.append((b"content-security-policy", policy))
                message["headers"] = headers
            await send(message)

        await self.app(scope, receive, send_with_headers)


def _own_host(scope: Scope) -> str | None:
    for name, value in scope.get("headers", []):
        if name == b"host":
            return value.decode("latin-1").lower()
    server = scope.get("server")
    return f"{server[0]}:{server[1]}" if server else None


def _default_port(scheme: str) -> int:
    return 443 if scheme in {"https", "wss"} else 80


def same_origin(origin: str, host: str | None) -> bool:
    """Whether an ``Origin`` header names this server (``host``, as the Host header gives
    it). A port left out is the default of the Origin's scheme, for the Host header too: the
    browser sent both, so behind a proxy that ends TLS ``https://host`` still matches
    ``Host: host``."""
    if not host or origin == "null":
        return False
    parts = urlsplit(origin)
    if not parts.hostname:
        return False
    own = urlsplit(f"//{host}")
    try:
        theirs_port = parts.port or _default_port(parts.scheme)
        own_port = own.port or _default_port(parts.scheme)
    except ValueError:
        return False
    return parts.hostname == own.hostname and theirs_port == own_port


class OriginCheck:
    """Refuse (403) a POST, PUT, PATCH or DELETE whose ``Origin`` is another site's: a page
    elsewhere cannot make a visitor's browser create view sessions or delete reports here.
    A request without ``Origin`` (curl, scripts, the tests) passes: browsers always send it
    on cross-origin writes."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope.get("method") in STATE_CHANGING:
            origin = next((value.decode("latin-1") for name, value in scope.get("headers", [])
                           if name == b"origin"), None)
            if origin is not None and not same_origin(origin, _own_host(scope)):
                response = JSONResponse({"detail": f"cross-origin request refused (Origin "
                                                   f"{origin[:100]!r} is not this server)"},
                                        status_code=403)
                await response(scope, receive, send)
                return
        await self.app(scope, receive, send)


class AllowedHosts:
    """Refuse (400, JSON naming TERMSCOPE_ALLOWED_HOSTS) a request or websocket whose Host is
    not one of ``hosts``; Starlette's TrustedHostMiddleware decides, its plain-text refusal is
    replaced by this one."""

    def __init__(self, app: ASGIApp, hosts: list[str]) -> None:
        self.app = app
        self.allow_any = "*" in hosts
        self.trusted = TrustedHostMiddleware(self._allowed, allowed_hosts=hosts,
                                             www_redirect=False)

    async def _allowed(self, scope: Scope, receive: Receive, send: Send) -> None:
        scope["termscope.host_allowed"] = True
        await self.app(scope, receive, send)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if self.allow_any or scope["type"] not in {"http", "websocket"}:
            await self.app(scope, receive, send)
            return

        async def refusal_dropped(message: Message) -> None:
            if scope.get("termscope.host_allowed"):
                await send(message)

        await self.trusted(scope, receive, refusal_dropped)
        if not scope.get("termscope.host_allowed"):
            host = Headers(scope=scope).get("host", "")
            response = JSONResponse({"detail": f"Host {host[:100]!r} is not a name this server "
                                               "answers to (TERMSCOPE_ALLOWED_HOSTS)"},
                                    status_code=400)
            await response(scope, receive, send)


def _is_json(content_type: bytes) -> bool:
    kind = content_type.split(b";")[0].strip().lower()
    return kind == b"application/json" or (kind.startswith(b"application/")
                                           and kind.endswith(b"+json"))


class AnswerCap:
    """Every JSON answer of known length passes here: one over ``max_bytes``
    (TERMSCOPE_MAX_ANSWER_BYTES) is replaced, before any of it is sent, by a 422 naming the
    limit. The routes that can tell sooner refuse sooner (app/web/limits.py, the compute
    tasks, the expressions job), naming their field; this is the bound no route can miss.
    Pages and files are not JSON answers: the report page is bounded by its stored report
    (TERMSCOPE_MAX_REPORT_BYTES), the files by what is on disk."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        refused = False

        async def capped(message: Message) -> None:
            nonlocal refused
            if refused:  # the body of the answer refused: dropped
                return
            if message["type"] == "http.response.start":
                length, kind = None, b""
                for name, value in message.get("headers", []):
                    if name.lower() == b"content-length":
                        length = int(value)
                    elif name.lower() == b"content-type":
                        kind = value
                if length is not None and length > self.max_bytes and _is_json(kind):
                    refused = True
                    await self._refuse(scope, receive, send, length)
                    return
            await send(message)

        await self.app(scope, receive, capped)

    async def _refuse(self, scope: Scope, receive: Receive, send: Send, length: int) -> None:
        log.warning("answer of %d bytes to %s %s refused (TERMSCOPE_MAX_ANSWER_BYTES %d)",
                    length, scope.get("method"), scope.get("path"), self.max_bytes)
        loc = "body" if scope.get("method") in STATE_CHANGING else "path"
        response = JSONResponse({"detail": [{
            "loc": [loc], "type": "answer_too_large",
            "msg": f"the answer is {length / 1e6:.3g} MB, over the limit of {self.max_bytes} "
                   "bytes (TERMSCOPE_MAX_ANSWER_BYTES): ask for less"}]}, status_code=422)
        await response(scope, receive, send)


class Utf8Body:
    """Bodies must be UTF-8 (the contract): Python's json.loads also reads UTF-16 and
    UTF-32, which this refuses (a NUL byte or a byte that is not UTF-8), as 422 at
    ``["body"]`` through the app's handler for unreadable bodies."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope.get("method") not in STATE_CHANGING:
            await self.app(scope, receive, send)
            return
        decoder = codecs.getincrementaldecoder("utf-8")()

        async def checked() -> Message:
            message = await receive()
            if message["type"] == "http.request":
                chunk = message.get("body", b"")
                try:
                    decoder.decode(chunk, final=not message.get("more_body", False))
                except UnicodeDecodeError:
                    raise HTTPException(400, "the body is not UTF-8") from None
                if b"\x00" in chunk:
                    raise HTTPException(400, "the body holds NUL bytes (UTF-16?), not UTF-8")
            return message

        await self.app(scope, checked, send)


class InternalErrors:
    """Any exception the app's handlers did not answer becomes the 500 JSON (with its error
    id, logged) here, inside the server's error middleware, which would answer the same and
    then re-raise: uvicorn then closes the connection, and the client's next request on
    it failed too. An answer already started is left to the server (it is broken)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def tracking(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, tracking)
        except Exception as error:
            if started:
                raise
            response = internal_error(Request(scope), f"{type(error).__name__}: {error}",
                                      error)
            await response(scope, receive, send)


def install_middleware(app: Any) -> None:
    """Add them in order: the headers outermost, so every answer carries them, then the Host
    allowlist; the answer cap outside the 500s, so a 500 is checked too. Reads the limits from
    ``app.state.settings``."""
    settings = app.state.settings
    app.add_middleware(InternalErrors)
    app.add_middleware(AnswerCap, max_bytes=settings.max_answer_bytes)
    app.add_middleware(Utf8Body)
    app.add_middleware(OriginCheck)
    app.add_middleware(AllowedHosts, hosts=settings.hosts)
    app.add_middleware(SecurityHeaders)
