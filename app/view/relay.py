"""Single origin for the 3D view: viser's client page under /viser/ and its websocket relayed.

viser is not an ASGI app (viser.md): it serves its own port on 127.0.0.1. The app serves the
client page at /viser/ and relays /viser/ws/<session> to ws://127.0.0.1:<port>/?session=<id>,
passing the ``viser-v<version>`` subprotocol through, so one port serves everything.

A websocket is refused (closed before it is accepted, code 4403) when its Origin is another
site's — browsers send Origin with every websocket, and cookies or not, a page elsewhere must
not drive this one's view. ``Origin: null`` is taken: the page's frame is sandboxed (an opaque
origin, in a process of its own so that viser's rendering never holds up the page), and what
a null origin still needs is the session id, unguessable, which only its tab has. It is
closed with 4404 for an unknown session and, once accepted
(so that a browser sees the code and reason), 4429 when the session has its maximum of
viewers. Each relayed websocket counts as a viewer of its session until it closes.
"""

from __future__ import annotations

import asyncio
import contextlib
from functools import lru_cache
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Request, WebSocket
from fastapi.responses import HTMLResponse, Response
from starlette.websockets import WebSocketDisconnect

from app.web.guard import same_origin

MAX_MESSAGE_BYTES = 64 * 1024 * 1024


EMBED_STYLE = (
    b"<style id=\"termscope-embed\">"
    # viser's own control panel, in each of its layouts: the bottom sheet of a view narrower
    # than 576 px (viser's mobile breakpoint; the page's 3D view is ~500 px wide), and the
    # floating window or its minimised bar of a wider one. The page carries the view's
    # controls (play, time, speed), its title and the bar legend, so the panel is not shown
    # and covers nothing of the arm. viser 1.1 has no option for this: its
    # server-side minimize() does not reach the bottom sheet.
    b"[data-floating-window],[data-dock-bar],"
    b"#root .mantine-Paper-root[style*=\"position: fixed\"]{display:none!important}"
    b"</style>")
"""A stylesheet added to viser's client page (viser's page takes any style: VISER_CSP)."""

EMBED_SCRIPT = (
    b"<script id=\"termscope-sandbox\">"
    # The page embeds viser in a sandboxed frame (an opaque origin, run in a process of its
    # own: static/js/view3d.js). There history.replaceState with a URL throws SecurityError,
    # which stops viser's client before it connects (it rewrites its own URL's query); a
    # frame shows no URL, so the rewrite is skipped.
    b"(function(){for(var k of['replaceState','pushState']){var f=history[k].bind(history);"
    b"history[k]=function(s,t,u){try{return f(s,t,u)}catch(e){return f(s,t)}}}"
    # and a module worker from a blob: URL does not start there (a data: URL one does): viser's
    # websocket worker is given its code as a data: URL
    b"var W=window.Worker;window.Worker=function(u,o){var s=String(u);"
    b"if(o&&o.type==='module'&&s.startsWith('blob:')){var x=new XMLHttpRequest();"
    b"x.open('GET',s,false);x.send();"
    b"u='data:text/javascript;charset=utf-8,'+encodeURIComponent(x.responseText)}"
    b"return new W(u,o)};window.Worker.prototype=W.prototype})();"
    b"</script>")
"""A script run first in viser's client page (VISER_CSP allows it)."""


@lru_cache(maxsize=1)
def client_page() -> bytes:
    """viser's built client (one self-contained index.html), with :data:`EMBED_SCRIPT` first
    and :data:`EMBED_STYLE` last in its head."""
    import viser

    page = (Path(viser.__file__).parent / "client" / "build" / "index.html").read_bytes()
    start, end = page.find(b"<head>"), page.find(b"</head>")
    if start < 0 or end < 0:  # pragma: no cover - a viser page without a head
        return EMBED_SCRIPT + EMBED_STYLE + page
    start += len(b"<head>")
    return page[:start] + EMBED_SCRIPT + page[start:end] + EMBED_STYLE + page[end:]


def relay_router(get_service: Any) -> APIRouter:
    """Routes /viser/ (the page) and /viser/ws/{session} (the websocket relay)."""
    router = APIRouter()

    @router.get("/viser/", include_in_schema=False)
    def viser_page() -> Response:
        return HTMLResponse(client_page(), headers={"Cache-Control": "no-cache"})

    @router.get("/viser", include_in_schema=False)
    def viser_page_no_slash(request: Request) -> Response:
        query = f"?{request.url.query}" if request.url.query else ""
        return Response(status_code=307, headers={"Location": f"/viser/{query}"})

    @router.websocket("/viser/ws/{session_id}")
    async def viser_socket(websocket: WebSocket, session_id: str) -> None:
        service = get_service()
        origin = websocket.headers.get("origin")
        # the check the app's writes get (app.web.guard): the Origin names the Host the
        # browser sent, default ports implied (TLS ended by a proxy: https://h and Host h)
        if origin not in {None, "null"} and not same_origin(origin, websocket.headers.get("host")):
            await websocket.close(code=4403, reason="websocket from another origin")
            return
        if service.get(session_id) is None:
            await websocket.close(code=4404, reason="unknown view session")
            return
        offered = list(websocket.scope.get("subprotocols") or [])
        refused = service.attach_viewer(session_id)
        if refused is not None:
            await websocket.accept(subprotocol=offered[0] if offered else None)
            await websocket.close(code=4429 if "viewers" in refused else 4404, reason=refused)
            return
        try:
            await _relay(websocket, service, session_id, offered)
        finally:
            service.detach_viewer(session_id)

    return router


async def _relay(websocket: WebSocket, service: Any, session_id: str, offered: list[str]
                 ) -> None:
    """Connect to viser for ``session_id`` and pass messages both ways until one side closes."""
    await relay_websocket(websocket, f"ws://127.0.0.1:{service.port}/?session={session_id}",
                          offered)


async def until_first(coroutines: list[Any], ignored: tuple[type[BaseException], ...]
                      ) -> None:
    """Run ``coroutines`` until one of them ends, then cancel the others and wait for them
    (the two directions of a relay: either side closing ends both); ``ignored`` are the
    errors a side ends with when its connection goes."""
    tasks = [asyncio.ensure_future(coroutine) for coroutine in coroutines]
    try:
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for task in tasks:
            task.cancel()
        for task in tasks:
            with contextlib.suppress(asyncio.CancelledError, *ignored):
                await task


UNSENDABLE = {1005, 1006, 1015}
"""Close codes that say no close frame came: never sent in one (RFC 6455, 7.4.1)."""


async def relay_websocket(websocket: WebSocket, url: str, offered: list[str], *,
                          headers: dict[str, str] | None = None,
                          refused_before_accept: bool = False) -> None:
    """Connect to the websocket ``url`` (offering the browser's subprotocols), accept the
    browser's with the one chosen, and pass messages both ways until one side closes; the
    browser's socket is closed with the code and reason the other side closed with. An
    upstream that refuses the handshake: refused before accepting when
    ``refused_before_accept`` (another process of this server refused it — an unknown
    session —, so the browser sees what the owner would have shown it: the handshake
    refused), else closed 1011, as an upstream that cannot be reached."""
    import websockets
    import websockets.asyncio.client

    try:
        upstream = await websockets.asyncio.client.connect(
            url, subprotocols=offered or None, max_size=MAX_MESSAGE_BYTES,
            compression=None, open_timeout=10, additional_headers=headers,
            proxy=None)  # never a proxy from the environment: the upstream is local
    except websockets.exceptions.InvalidStatus:
        if refused_before_accept:
            await websocket.close(code=4404, reason="unknown view session")
        else:
            await websocket.close(code=1011, reason="3D view unavailable")
        return
    except (TimeoutError, OSError, websockets.exceptions.WebSocketException):
        await websocket.close(code=1011, reason="3D view unavailable")
        return
    await websocket.accept(subprotocol=upstream.subprotocol)

    async def browser_to_upstream() -> None:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                return
            if message.get("bytes") is not None:
                await upstream.send(message["bytes"])
            elif message.get("text") is not None:
                await upstream.send(message["text"])

    async def upstream_to_browser() -> None:
        async for data in upstream:
            if isinstance(data, bytes):
                await websocket.send_bytes(data)
            else:
                await websocket.send_text(data)

    try:
        await until_first([browser_to_upstream(), upstream_to_browser()],
                          (WebSocketDisconnect, websockets.exceptions.ConnectionClosed,
                           RuntimeError))
    finally:
        await upstream.close()
        code = upstream.close_code
        with contextlib.suppress(RuntimeError, WebSocketDisconnect):
            if code is None or code in UNSENDABLE:
                await websocket.close()
            else:
                await websocket.close(code=code, reason=upstream.close_reason or "")
