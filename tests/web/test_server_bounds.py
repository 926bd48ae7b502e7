"""`termscope serve` as it faces the internet without a proxy (app/web/protocol.py): a real
server on a free port, spoken to over raw sockets. Idle connections are closed (1,100 from
one address took the 1,024 file descriptors), a request head is bounded in bytes (a 200 MB
header was read whole) and in time, and connections past the cap are answered 503 at once."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from app.server import FD_RESERVE, StartupError, ensure_descriptors, uvicorn_options
from app.web.protocol import bounded_protocol
from app.web.settings import Settings

from .helpers import free_port, start_server

KEEP_ALIVE = 1.0
HEAD_TIMEOUT = 2.0
MAX_HEADER = 8192
MAX_CONNECTIONS = 16


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[int]:
    """One `termscope serve` with short limits; yields its port."""
    port = free_port()
    process = start_server(tmp_path_factory.mktemp("bounds"), port,
                           TERMSCOPE_KEEP_ALIVE_SECONDS=str(KEEP_ALIVE),
                           TERMSCOPE_HEAD_TIMEOUT_SECONDS=str(HEAD_TIMEOUT),
                           TERMSCOPE_MAX_HEADER_BYTES=str(MAX_HEADER),
                           TERMSCOPE_MAX_CONNECTIONS=str(MAX_CONNECTIONS),
                           TERMSCOPE_WORKERS="1")
    try:
        yield port
    finally:
        _stop(process)


def _stop(process: subprocess.Popen) -> None:
    os.killpg(process.pid, signal.SIGTERM)
    process.wait(timeout=30)


def _connect(port: int) -> socket.socket:
    return socket.create_connection(("127.0.0.1", port), timeout=10)


def _until_closed(sock: socket.socket, within: float) -> tuple[bytes, float]:
    """Everything the server sends until it closes the connection, and when that was (s from
    now); AssertionError if it is still open after ``within`` s."""
    started = time.monotonic()
    sock.settimeout(within)
    received = b""
    try:
        while chunk := sock.recv(65536):
            received += chunk
    except ConnectionResetError:
        pass
    except TimeoutError:
        raise AssertionError(f"still open after {within} s") from None
    return received, time.monotonic() - started


def _status(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


def _answer(sock: socket.socket) -> int:
    """The status of the next whole answer on ``sock`` (its head, then Content-Length bytes)."""
    received = b""
    while b"\r\n\r\n" not in received:
        chunk = sock.recv(65536)
        assert chunk, "closed before an answer"
        received += chunk
    head, _, body = received.partition(b"\r\n\r\n")
    length = next(int(line.split(b":", 1)[1]) for line in head.split(b"\r\n")
                  if line.lower().startswith(b"content-length:"))
    while len(body) < length:
        body += sock.recv(65536)
    return _status(head)


def _request(path: str = "/api/health", headers: str = "", body: bytes = b"",
             method: str = "GET") -> bytes:
    length = f"Content-Length: {len(body)}\r\n" if body else ""
    return (f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n{headers}{length}\r\n".encode()
            + body)


def test_an_oversized_header_is_refused(server):
    with _connect(server) as sock:
        sock.sendall(_request().removesuffix(b"\r\n") + b"X-Big: ")
        try:
            for _ in range(200):  # 20 MB, if the server kept reading
                sock.sendall(b"a" * 100_000)
        except OSError:  # reset by the server: refused
            pass
        answer, _ = _until_closed(sock, 10)
    assert not answer or _status(answer) == 431
    if answer:
        assert b"TERMSCOPE_MAX_HEADER_BYTES" in answer


def test_headers_within_the_limit_and_a_large_body_pass(server):
    with _connect(server) as sock:
        sock.sendall(_request(headers=f"X-Fine: {'a' * (MAX_HEADER // 2)}\r\n"))
        assert _answer(sock) == 200
        # a head and a body far larger than the head limit in one write: the body is not head
        body = json.dumps({"arm": "planar_2r", "results": {"note": "x" * 200_000}}).encode()
        sock.sendall(_request("/api/arms/validate", "Content-Type: application/json\r\n", body,
                              method="POST"))
        assert _answer(sock) == 422  # an extra field: read as a request, not refused


def test_a_new_idle_connection_is_closed_after_the_keep_alive(server):
    with _connect(server) as sock:
        answer, after = _until_closed(sock, 10 * KEEP_ALIVE)
    assert answer == b"" and KEEP_ALIVE * 0.5 <= after <= KEEP_ALIVE + 3


def test_an_idle_connection_after_an_answer_is_closed(server):
    with _connect(server) as sock:
        sock.sendall(_request())
        assert _answer(sock) == 200
        answer, after = _until_closed(sock, 10 * KEEP_ALIVE)
    assert answer == b"" and after <= KEEP_ALIVE + 3


def test_a_slow_request_head_is_closed_at_the_head_timeout(server):
    """One byte a second restarts no timer: the head as a whole has HEAD_TIMEOUT s."""
    with _connect(server) as sock:
        sock.sendall(b"GET /api/health HTTP/1.1\r\n")
        started = time.monotonic()
        try:
            while time.monotonic() - started < HEAD_TIMEOUT + 5:
                sock.sendall(b"X")
                time.sleep(0.5)
        except OSError:
            pass
        answer, _ = _until_closed(sock, 10)
        elapsed = time.monotonic() - started
    assert _status(answer) == 408 and b"TERMSCOPE_HEAD_TIMEOUT_SECONDS" in answer
    assert elapsed <= HEAD_TIMEOUT + 3


def test_connections_past_the_cap_are_refused_at_once(server):
    """Past TERMSCOPE_MAX_CONNECTIONS a connection is answered 503 and closed (it holds no
    descriptor); once the others are gone the server answers again."""
    held = [_connect(server) for _ in range(MAX_CONNECTIONS + 6)]
    try:
        refused = 0
        for sock in held[MAX_CONNECTIONS:]:
            sock.settimeout(5)
            answer = sock.recv(65536)
            if answer:
                assert _status(answer) == 503 and b"TERMSCOPE_MAX_CONNECTIONS" in answer
                refused += 1
        assert refused == 6
    finally:
        for sock in held:
            sock.close()
    deadline = time.monotonic() + 10
    while True:
        try:
            if httpx.get(f"http://127.0.0.1:{server}/api/health", timeout=5).status_code == 200:
                break
        except httpx.HTTPError:
            pass
        assert time.monotonic() < deadline, "the server did not answer again"
        time.sleep(0.2)


def test_one_client_holds_at_most_its_share_of_connections(tmp_path: Path):
    """Past TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT connections of one address a new one of it is
    answered 429 and closed, while the total cap is far: one address cannot hold them all with
    cheap requests. Here 127.0.0.1 is a client, not a proxy (FORWARDED_ALLOW_IPS empty); a
    proxy's connections are not counted (the next test)."""
    port = free_port()
    process = start_server(tmp_path, port, TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT="4",
                           TERMSCOPE_MAX_CONNECTIONS="64", FORWARDED_ALLOW_IPS="",
                           TERMSCOPE_WORKERS="1")
    try:
        held = [_connect(port) for _ in range(4)]
        for sock in held:  # each answers requests: the share is connections, not requests
            sock.sendall(_request())
            assert _answer(sock) == 200
        extra = _connect(port)
        answer, _ = _until_closed(extra, within=5)
        assert _status(answer) == 429 and b"TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT" in answer
        held.pop().close()
        deadline = time.monotonic() + 10
        while True:  # a share given back is another connection's
            sock = _connect(port)
            sock.sendall(_request())
            try:
                if _answer(sock) == 200:
                    break
            except (AssertionError, OSError, ValueError):
                pass
            finally:
                sock.close()
            assert time.monotonic() < deadline, "a freed connection was never given again"
            time.sleep(0.1)
    finally:
        for sock in held:
            sock.close()
        _stop(process)


def test_a_proxy_is_not_one_client(tmp_path: Path):
    """From a peer in FORWARDED_ALLOW_IPS (127.0.0.1 by default) the connections carry many
    clients (nginx's): twice the per-client share pass."""
    port = free_port()
    process = start_server(tmp_path, port, TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT="4",
                           TERMSCOPE_MAX_CONNECTIONS="64",
                           TERMSCOPE_WORKERS="1")
    held = [_connect(port) for _ in range(8)]
    try:
        for sock in held:
            sock.sendall(_request())
            assert _answer(sock) == 200
    finally:
        for sock in held:
            sock.close()
        _stop(process)


def test_proxies_are_read_as_uvicorn_reads_them():
    from app.web.protocol import _is_proxy

    assert _is_proxy("127.0.0.1", "127.0.0.1,::1") and _is_proxy("::1", "127.0.0.1,::1")
    assert _is_proxy("10.1.2.3", "10.0.0.0/8") and not _is_proxy("11.1.2.3", "10.0.0.0/8")
    assert _is_proxy("192.0.2.7", "*") and not _is_proxy("127.0.0.1", "")
    assert _is_proxy("127.0.0.1", "['127.0.0.1', '::1']")  # a list, as str() writes it


def test_the_view_websocket_is_not_a_slow_head(tmp_path: Path):
    """The protocol hands an upgraded connection to the websocket protocol with its timers
    cancelled: a viewer's websocket stays open past the head timeout and keep-alive."""
    websockets = pytest.importorskip("websockets.sync.client")
    port = free_port()
    process = start_server(tmp_path, port, TERMSCOPE_VIEW="1",
                           TERMSCOPE_KEEP_ALIVE_SECONDS="1", TERMSCOPE_HEAD_TIMEOUT_SECONDS="1",
                           TERMSCOPE_WORKERS="1")
    try:
        base = f"127.0.0.1:{port}"
        sid = httpx.post(f"http://{base}/api/view/sessions", json={}, timeout=30).json()["id"]
        with websockets.connect(f"ws://{base}/viser/ws/{sid}", open_timeout=30,
                                subprotocols=["viser-v1.1.1"],
                                origin=f"http://{base}") as ws:
            assert ws.recv(timeout=30)
            time.sleep(3)  # past both timeouts
            ws.ping().wait(timeout=10)  # still open
    finally:
        _stop(process)


def test_the_settings_reach_uvicorn():
    settings = Settings(keep_alive_seconds=2, head_timeout_seconds=3, max_header_bytes=4096,
                        max_connections=100)
    options = uvicorn_options(settings)
    assert options["timeout_keep_alive"] == 2 and options["limit_concurrency"] == 100
    assert options["h11_max_incomplete_event_size"] == 4096
    assert options["http"].head_timeout == 3 and options["http"].max_head_bytes == 4096
    defaults = uvicorn_options(Settings())
    assert defaults["timeout_keep_alive"] == 5 and defaults["limit_concurrency"] == 512
    assert defaults["http"].head_timeout == 10 and defaults["http"].max_head_bytes == 32_768
    assert defaults["http"].max_per_client == 64
    assert bounded_protocol(head_timeout=1, max_head_bytes=1024).__name__.startswith("Bounded")


def test_the_connection_cap_fits_the_open_file_limit(monkeypatch):
    """The soft limit is raised to hold the connections and the reserve; past the hard limit
    the server does not start, naming TERMSCOPE_MAX_CONNECTIONS."""
    import resource

    limits = {"now": (1024, 4096)}
    monkeypatch.setattr(resource, "getrlimit", lambda which: limits["now"])
    monkeypatch.setattr(resource, "setrlimit", lambda which, value: limits.update(now=value))
    ensure_descriptors(Settings(max_connections=2000))
    assert limits["now"] == (2000 + FD_RESERVE, 4096)
    with pytest.raises(StartupError, match="TERMSCOPE_MAX_CONNECTIONS"):
        ensure_descriptors(Settings(max_connections=5000))
