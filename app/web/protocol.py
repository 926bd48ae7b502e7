"""uvicorn's HTTP protocol with the bounds it leaves out when it serves the internet directly.

``termscope serve`` is uvicorn with no proxy in front (``make run``, the Docker image). As
uvicorn ships, its HTTP/1.1 protocols (httptools, the one installed, and h11) close an idle
connection only once it has answered a request on it: a connection that never sends one, or
sends a request head one byte at a time, is kept for ever (1,100 of them from one address
took all of the process's 1,024 file descriptors), and httptools reads a request head of any
size (a 200 MB header was read whole). uvicorn has no setting for any of this but h11's
``h11_max_incomplete_event_size``, which httptools ignores, so :func:`bounded_protocol`
subclasses the protocol uvicorn would pick with four bounds (docs/security.md):

* a new connection that sends nothing is closed after ``timeout_keep_alive`` seconds, as one
  idle after an answer already is (TERMSCOPE_KEEP_ALIVE_SECONDS);
* a request head (request line and headers) must arrive within ``head_timeout`` seconds of
  its first byte, else 408 and the connection is closed (TERMSCOPE_HEAD_TIMEOUT_SECONDS);
* a request head of more than ``max_head_bytes`` is answered 431 and the connection closed
  (TERMSCOPE_MAX_HEADER_BYTES); h11's own limit is set to the same;
* past ``limit_concurrency`` connections a new one is answered 503 and closed at once, so it
  holds no descriptor (TERMSCOPE_MAX_CONNECTIONS; uvicorn itself only answers the requests
  on connections past it 503, keeping the connections);
* past ``max_per_client`` connections of one client (its address, an IPv6 client's /64:
  app/web/clients.py) a new one of that client is answered 429 and closed, so one address
  cannot hold all of them with cheap requests (TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT). A
  peer in FORWARDED_ALLOW_IPS is a proxy carrying many clients: it is not counted, and the
  proxy bounds its clients' connections (nginx's ``limit_conn``, deploy/nginx).

A head is complete when the protocol starts a request cycle for it (``self.cycle`` changes),
which both of uvicorn's protocols do, so the subclass reads no parser state of its own. A
websocket upgrade hands the transport to the websocket protocol: the timers are cancelled
first (a viewer's websocket is not a slow request head).
"""

from __future__ import annotations

import asyncio
import ipaddress
import json
from functools import lru_cache
from typing import Any

from uvicorn.protocols.http.h11_impl import H11Protocol

from app.web.clients import client_key

try:
    from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol
except ImportError:  # no httptools: uvicorn's h11 protocol, bounded the same way
    HttpToolsProtocol = None

REASONS = {408: "Request Timeout", 429: "Too Many Requests",
           431: "Request Header Fields Too Large", 503: "Service Unavailable"}


class _Bounds:
    """The bounds, over one of uvicorn's HTTP protocols (the class after this in the MRO)."""

    head_timeout: float = 10.0
    max_head_bytes: int = 32_768
    max_per_client: int = 0  # 0: no per-client bound
    retry_after: int = 5

    # set by uvicorn's protocol
    transport: asyncio.Transport
    loop: asyncio.AbstractEventLoop
    cycle: Any
    connections: set[Any]
    config: Any
    limit_concurrency: int | None
    timeout_keep_alive: float
    timeout_keep_alive_task: asyncio.TimerHandle | None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)  # type: ignore[misc]
        self._head_bytes = 0
        self._head_timer: asyncio.TimerHandle | None = None
        self._cycle_seen: Any = None
        self._client = self._counted_client(transport)
        retry = [(b"retry-after", str(self.retry_after).encode())]
        if self.limit_concurrency is not None and len(self.connections) > self.limit_concurrency:
            self._refuse(503, "too many connections at once (TERMSCOPE_MAX_CONNECTIONS); "
                              f"retry in {self.retry_after} s", retry)
            return
        if self._client is not None and sum(
                getattr(other, "_client", None) == self._client
                for other in self.connections) > self.max_per_client:
            self._refuse(429, f"at most {self.max_per_client} connections at once per client "
                              f"(TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT); retry in "
                              f"{self.retry_after} s", retry)
            return
        # idle from the start: closed as a connection idle after an answer is
        self.timeout_keep_alive_task = self.loop.call_later(
            self.timeout_keep_alive, self.timeout_keep_alive_handler)  # type: ignore[attr-defined]

    def _counted_client(self, transport: asyncio.Transport) -> str | None:
        """The client this connection counts against, or None: no per-client bound, a peer
        that is a trusted proxy, or no address (a Unix socket)."""
        peer = transport.get_extra_info("peername")
        if not self.max_per_client or not isinstance(peer, tuple):
            return None
        host = str(peer[0])
        if _is_proxy(host, str(self.config.forwarded_allow_ips)):
            return None
        return client_key(host)

    def _awaiting_head(self) -> bool:
        return self.cycle is None or self.cycle.response_complete

    def data_received(self, data: bytes) -> None:
        awaiting = self._awaiting_head()
        if awaiting and self._head_timer is None:
            self._head_timer = self.loop.call_later(self.head_timeout, self._head_timed_out)
        super().data_received(data)  # type: ignore[misc]
        if self.cycle is not self._cycle_seen:  # a head was read whole: a request begins
            self._cycle_seen = self.cycle
            self._head_read()
        elif awaiting and self._head_timer is not None:
            self._head_bytes += len(data)
            if self._head_bytes > self.max_head_bytes and not self.transport.is_closing():
                self._refuse(431, f"the request head is over {self.max_head_bytes} bytes "
                                  "(TERMSCOPE_MAX_HEADER_BYTES)")

    def _head_read(self) -> None:
        self._head_bytes = 0
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _head_timed_out(self) -> None:
        self._head_timer = None
        if self._awaiting_head() and self._ours():
            self._refuse(408, f"the request head took over {self.head_timeout:g} s "
                              "(TERMSCOPE_HEAD_TIMEOUT_SECONDS)")

    def _ours(self) -> bool:
        """Whether the transport is still this protocol's (not a websocket's), and open."""
        return (not self.transport.is_closing()
                and getattr(self.transport, "get_protocol", lambda: self)() is self)

    def handle_websocket_upgrade(self, *args: Any) -> None:
        self._head_read()
        super().handle_websocket_upgrade(*args)  # type: ignore[misc]

    def connection_lost(self, exc: Exception | None) -> None:
        self._head_read()
        super().connection_lost(exc)  # type: ignore[misc]

    def _refuse(self, status: int, message: str,
                headers: list[tuple[bytes, bytes]] | None = None) -> None:
        """Answer ``status`` with ``{"detail": message}`` and close the connection."""
        self._head_read()
        body = json.dumps({"detail": message}).encode()
        head = [f"HTTP/1.1 {status} {REASONS[status]}".encode(),
                b"content-type: application/json",
                b"content-length: " + str(len(body)).encode(), b"connection: close",
                *(name + b": " + value for name, value in headers or [])]
        self.transport.write(b"\r\n".join(head) + b"\r\n\r\n" + body)
        self.transport.close()


@lru_cache(maxsize=1024)
def _proxies(allowed: str) -> tuple[bool, tuple[Any, ...], frozenset[str]]:
    """FORWARDED_ALLOW_IPS as uvicorn reads it ("127.0.0.1,::1", networks, "*" for any, a
    list's repr): whether any peer is a proxy, the networks, the other literal names."""
    names = [name.strip(" '\"[]") for name in allowed.split(",")]
    networks, literals = [], set()
    for name in filter(None, names):
        try:
            networks.append(ipaddress.ip_network(name, strict=False))
        except ValueError:
            literals.add(name)
    return "*" in literals, tuple(networks), frozenset(literals)


def _is_proxy(host: str, allowed: str) -> bool:
    """Whether the peer ``host`` is one of the proxies of FORWARDED_ALLOW_IPS."""
    any_peer, networks, literals = _proxies(allowed)
    if any_peer or host in literals:
        return True
    try:
        address = ipaddress.ip_address(host.split("%", 1)[0])
    except ValueError:
        return False
    return any(address.version == network.version and address in network for network in networks)


def bounded_protocol(*, head_timeout: float, max_head_bytes: int, max_per_client: int = 0,
                     retry_after: int = 5) -> type[asyncio.Protocol]:
    """The HTTP protocol class for ``uvicorn.Config(http=...)``: uvicorn's httptools protocol
    (its h11 one without httptools) with the bounds of this module. The idle time and the
    connection cap are uvicorn's own settings (``timeout_keep_alive``,
    ``limit_concurrency``), read from its config."""
    base = HttpToolsProtocol if HttpToolsProtocol is not None else H11Protocol
    return type(f"Bounded{base.__name__}", (_Bounds, base),
                {"head_timeout": head_timeout, "max_head_bytes": max_head_bytes,
                 "max_per_client": max_per_client, "retry_after": retry_after,
                 "__doc__": f"{base.__name__} with termscope's bounds (app/web/protocol.py)."})


def protocol_for(settings: Any) -> type[asyncio.Protocol]:
    """:func:`bounded_protocol` with the bounds of ``settings`` (app.web.settings)."""
    return bounded_protocol(head_timeout=settings.head_timeout_seconds,
                            max_head_bytes=settings.max_header_bytes,
                            max_per_client=settings.max_connections_per_client,
                            retry_after=settings.retry_after)
