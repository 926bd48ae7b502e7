"""The forwarder (app/web/forward.py) against a peer that takes a connection and never answers:
a browser that leaves drops the forwarded request at once; one that stays gets 503 with
Retry-After once HEADERS_WITHIN has passed."""

from __future__ import annotations

import asyncio
import time
from typing import Any

from app.web import forward
from app.web.forward import PeerForwarding


async def _never_answering_peer() -> tuple[asyncio.Server, list[asyncio.Event]]:
    """A loopback server that reads requests and never answers; each connection's event is
    set when the forwarder closes it."""
    closed: list[asyncio.Event] = []

    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        gone = asyncio.Event()
        closed.append(gone)
        while await reader.read(65536):
            pass
        gone.set()
        writer.close()

    return await asyncio.start_server(handle, "127.0.0.1", 0), closed


def _scope(path: str) -> dict[str, Any]:
    return {"type": "http", "method": "DELETE", "path": path, "raw_path": path.encode(),
            "query_string": b"", "headers": [(b"host", b"127.0.0.1:8000")],
            "client": ("127.0.0.1", 5000), "scheme": "http"}


async def _forward(leave_after: float | None) -> tuple[float, list[dict], list[asyncio.Event]]:
    """Seconds the forwarder took for a DELETE of p1's job, what it sent the browser, and the
    peer's connections; the browser leaves after ``leave_after`` seconds (None: stays)."""
    peer, closed = await _never_answering_peer()
    port = peer.sockets[0].getsockname()[1]

    async def app(scope: Any, receive: Any, send: Any) -> None:
        raise AssertionError("a request for p1's id was not forwarded")

    forwarding = PeerForwarding(app, node="p0", peers={"p0": 1, "p1": port},
                                max_body_bytes=1000, retry_after=2)
    messages = [{"type": "http.request", "body": b"", "more_body": False}]

    async def receive() -> dict:
        if messages:
            return messages.pop(0)
        if leave_after is None:
            await asyncio.Event().wait()
        await asyncio.sleep(leave_after)
        return {"type": "http.disconnect"}

    sent: list[dict] = []

    async def send(message: dict) -> None:
        sent.append(message)

    began = time.monotonic()
    try:
        await forwarding(_scope("/api/derivations/p1.abc123"), receive, send)
        took = time.monotonic() - began
        await asyncio.wait_for(asyncio.gather(*(gone.wait() for gone in closed)), 5)
    finally:
        if forwarding._client is not None:
            await forwarding._client.aclose()
        peer.close()
    return took, sent, closed


def test_a_browser_leaving_before_the_answer_drops_the_forwarded_request(monkeypatch) -> None:
    monkeypatch.setattr(forward, "HEADERS_WITHIN", 20.0)
    took, sent, closed = asyncio.run(_forward(leave_after=0.3))
    assert took < 5, f"the forwarder waited {took:.1f} s for a browser that had left"
    assert sent == []  # nothing is answered to a browser that has gone
    assert len(closed) == 1 and all(gone.is_set() for gone in closed)  # the peer's dropped


def test_no_answer_within_the_limit_is_a_503_with_retry_after(monkeypatch) -> None:
    monkeypatch.setattr(forward, "HEADERS_WITHIN", 0.5)
    took, sent, closed = asyncio.run(_forward(leave_after=None))
    assert 0.5 <= took < 5
    start = next(message for message in sent if message["type"] == "http.response.start")
    assert start["status"] == 503
    assert (b"retry-after", b"2") in start["headers"]
    assert len(closed) == 1 and all(gone.is_set() for gone in closed)  # asked, then dropped
