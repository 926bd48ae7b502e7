"""Single origin for the 3D view: viser's client page under /viser/ and its websocket relayed.

viser is not an ASGI app (viser.md): it serves its own port on 127.0.0.1. The app serves the
client page at /viser/ and relays /viser/ws/<session> to ws://127.0.0.1:<port>/?session=<id>,
passing the ``viser-v<version>`` subprotocol through, so one port serves everything.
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

MAX_MESSAGE_BYTES = 64 * 1024 * 1024


@lru_cache(maxsize=1)
def client_page() -> bytes:
    """viser's built client (one self-contained index.html)."""
    import viser

    return (Path(viser.__file__).parent / "client" / "build" / "index.html").read_bytes()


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
        import websockets
        import websockets.asyncio.client

        service = get_service()
        if service.get(session_id) is None:
            await websocket.close(code=4404, reason="unknown view session")
            return
        offered = list(websocket.scope.get("subprotocols") or [])
        url = f"ws://127.0.0.1:{service.port}/?session={session_id}"
        try:
            upstream = await websockets.asyncio.client.connect(
                url, subprotocols=offered or None, max_size=MAX_MESSAGE_BYTES,
                compression=None, open_timeout=10)
        except (OSError, websockets.exceptions.WebSocketException):
            await websocket.close(code=1011, reason="3D view unavailable")
            return
        await websocket.accept(subprotocol=upstream.subprotocol)

        async def browser_to_viser() -> None:
            while True:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    return
                if message.get("bytes") is not None:
                    await upstream.send(message["bytes"])
                elif message.get("text") is not None:
                    await upstream.send(message["text"])

        async def viser_to_browser() -> None:
            async for data in upstream:
                if isinstance(data, bytes):
                    await websocket.send_bytes(data)
                else:
                    await websocket.send_text(data)

        tasks = [asyncio.create_task(browser_to_viser()), asyncio.create_task(viser_to_browser())]
        try:
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for task in tasks:
                task.cancel()
            for task in tasks:
                with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect,
                                         websockets.exceptions.ConnectionClosed, RuntimeError):
                    await task
            await upstream.close()
            with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                await websocket.close()

    return router
