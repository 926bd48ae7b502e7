"""Heavy and hostile use: does the server stay responsive and bounded?

Hostile classes, against a real `termscope serve` facing the network on its own (defaults,
FORWARDED_ALLOW_IPS empty so 127.0.0.1 is a client, not a proxy; docs/security.md): each
case's answer, its wall time and the server process's CPU for it (work done in the job
pool's processes shows in the wall time only), against its goal:

* every hostile URDF of tests/hostile_urdf.py (cycles, two parents, repeated names, a
  9,000-joint chain in under 1 MB, files past the budget): 422 within 1 s of CPU each;
* integers past the float range in an arm, a motion, samples and a workspace: 422;
* ``POST /api/expressions`` of iiwa7 symbolic (46 MB before the cap) and a report save of it
  (25.8 MB stored before): 422 / 413, the answer within TERMSCOPE_MAX_ANSWER_BYTES;
* 1,100 connections from one address held open: at most TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT
  kept, the rest refused at once, the server's open files bounded, and another client's
  health answered meanwhile (from 127.0.0.2, another loopback address);
* a request head of 200 MB: refused with 431 after at most TERMSCOPE_MAX_HEADER_BYTES and
  what was in flight, the server's memory unchanged;
* a DNS-rebinding Host: 400.

Heavy use, against a real `termscope serve` (uvicorn, one process, no 3D view) on a free port:

* 20 concurrent clients post ``/api/significance`` for the PUMA 560 for 30 s, every request
  a fresh motion (computed in full, never from the answer cache), while a 21st client asks
  ``GET /api/health`` every 20 ms: its p50 / p95 / max latency. Goal p95 ≤ 100 ms. The
  reference, measured in the same run: the same health client on the idle server.
* The server's memory (VmRSS of its process, /proc/<pid>/status) after each of three such
  runs. Goal: growth from run 1 to run 3 < 10 % (what one run leaves, caches full, must not
  keep growing).

The load clients are the minimal HTTP/1.1 clients of bench_web (one kept-alive connection
each; they check each answer's status and start), on the same 2 cores as the server.

    .venv/bin/python -m benchmarks.run hostile
"""

from __future__ import annotations

import asyncio
import itertools
import json
import os
import signal
import socket
import statistics
import tempfile
import time

import httpx

from benchmarks.bench_web import _percentile, _post, fresh_motion
from benchmarks.timing import verdict
from tests.hostile_urdf import CASES as HOSTILE_URDF
from tests.web.helpers import free_port, start_server

ARM = "puma560"
CLIENTS = 20
SECONDS = 30.0
RUNS = 3
SAMPLES = 500
HEALTH_EVERY = 0.02
HEALTH_GOAL_MS = 100.0
GROWTH_GOAL = 0.10


def _motion(index: int) -> dict:
    return fresh_motion(index, step=1e-4, samples=SAMPLES)


async def _get(reader: asyncio.StreamReader, writer: asyncio.StreamWriter, port: int,
               path: str) -> int:
    writer.write(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    await writer.drain()
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    length = next(int(line.split(":", 1)[1]) for line in lines[1:]
                  if line.lower().startswith("content-length:"))
    await reader.readexactly(length)
    return int(lines[0].split()[1])


async def _health(port: int, stop: asyncio.Event) -> list[float]:
    """Health latencies (s), one request every HEALTH_EVERY until ``stop``."""
    latencies: list[float] = []
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        while not stop.is_set():
            begin = time.perf_counter()
            status = await _get(reader, writer, port, "/api/health")
            latencies.append(time.perf_counter() - begin)
            if status != 200:
                raise RuntimeError(f"health answered {status}")
            await asyncio.sleep(HEALTH_EVERY)
    finally:
        writer.close()
    return latencies


async def _run(port: int, counter: itertools.count, load: bool) -> dict[str, float]:
    stop = asyncio.Event()
    answered = 0

    async def client_loop() -> None:
        nonlocal answered
        reader, writer = await asyncio.open_connection("127.0.0.1", port, limit=2**22)
        try:
            while not stop.is_set():
                body = json.dumps({"arm": ARM, "motion": _motion(next(counter))}).encode()
                status, content = await _post(reader, writer, port, "/api/significance", body)
                if status != 200 or not content.startswith(b'{"n":6'):
                    raise RuntimeError(f"significance answered {status}: {content[:200]!r}")
                answered += 1
        finally:
            writer.close()

    clients = [asyncio.create_task(client_loop()) for _ in range(CLIENTS if load else 0)]
    health = asyncio.create_task(_health(port, stop))
    started = time.perf_counter()
    await asyncio.sleep(SECONDS if load else 5.0)
    stop.set()
    latencies = await health
    await asyncio.gather(*clients)
    wall = time.perf_counter() - started
    return {"p50_ms": 1000 * statistics.median(latencies),
            "p95_ms": 1000 * _percentile(latencies, 0.95), "max_ms": 1000 * max(latencies),
            "health": len(latencies), "significance_per_s": answered / wall}


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


URDF_CPU_GOAL = 1.0
"""Seconds of the server's CPU a hostile URDF may cost before its 422."""
HELD = 1100
"""Connections one address opens and holds (1,100 took all 1,024 descriptors before)."""
HEADER_BYTES = 200_000_000
"""The request head a client tries to send (a 200 MB header was read whole before)."""
BIG = "1" + "0" * 400
"""An integer past the float range, as JSON text."""


def _cpu_seconds(pid: int) -> float:
    """user + system CPU of process ``pid`` and its waited-for children (/proc/<pid>/stat)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return sum(int(value) for value in fields[11:15]) / os.sysconf("SC_CLK_TCK")


def _open_files(pid: int) -> int:
    return len(os.listdir(f"/proc/{pid}/fd"))


def _posted(base: str, pid: int, path: str, content: bytes, timeout: float = 180
            ) -> tuple[int, int, float, float]:
    """POST ``content`` (JSON text): status, answer bytes, wall seconds, server CPU seconds."""
    cpu, began = _cpu_seconds(pid), time.perf_counter()
    answer = httpx.post(f"{base}{path}", content=content, timeout=timeout,
                        headers={"Content-Type": "application/json"})
    return (answer.status_code, len(answer.content), time.perf_counter() - began,
            _cpu_seconds(pid) - cpu)


def _row(name: str, status: int, size: int, wall: float, cpu: float, ok: bool) -> None:
    print(f"  {name:44s} {status:4d} {size:10,d} B {wall:7.2f} s {cpu:7.2f} s CPU  "
          f"{verdict(ok)}")


def hostile_classes() -> bool:
    """Each hostile class once against a server of its own (module docstring); True if
    every case met its goal."""
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    passed = True
    with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data_dir:
        server = start_server(data_dir, port, FORWARDED_ALLOW_IPS="")
        try:
            print("hostile classes, one `termscope serve` with the default limits "
                  "(case, status, answer bytes, wall, server CPU, goal):")
            for name, (text, _) in HOSTILE_URDF.items():
                status, size, wall, cpu = _posted(base, server.pid, "/api/arms/import",
                                                  json.dumps({"urdf": text}).encode())
                ok = status == 422 and cpu <= URDF_CPU_GOAL
                passed &= ok
                _row(f"URDF: {name}", status, size, wall, cpu, ok)
            # @ marks the number: the JSON text is written, never a Python float
            motion = '{"type": "quintic", "from": "stretched", "to": "up", "duration": @}'
            for name, path, body in [
                    ("integer past the float range: arm a", "/api/zeros",
                     '{"arm": {"name": "big", "joints": [{"type": "R", "a": @}]}}'),
                    ("  ... motion duration", "/api/significance",
                     '{"arm": "planar_2r", "motion": ' + motion + "}"),
                    ("  ... samples q", "/api/evaluate",
                     '{"arm": "planar_2r", "samples": {"q": [[@, 0]], "qd": [[0, 0]], '
                     '"qdd": [[0, 0]]}}'),
                    ("  ... workspace velocity", "/api/significance",
                     '{"arm": "planar_2r", "workspace": {"velocity": @}}')]:
                body = body.replace("@", BIG)
                status, size, wall, cpu = _posted(base, server.pid, path, body.encode())
                passed &= status == 422
                _row(name, status, size, wall, cpu, status == 422)
            cap = 16_000_000
            for name, path, body, expected in [
                    ("expressions of iiwa7, symbolic", "/api/expressions",
                     b'{"arm": "iiwa7", "mode": "symbolic"}', 422),
                    ("report of iiwa7, symbolic", "/api/reports",
                     b'{"title": "x", "arm": "iiwa7", "mode": "symbolic"}', 413)]:
                status, size, wall, cpu = _posted(base, server.pid, path, body)
                ok = status == expected and size <= cap
                passed &= ok
                _row(name, status, size, wall, cpu, ok)
            passed &= _held_connections(port, server.pid)
            passed &= _huge_head(port, server.pid)
            status = httpx.get(f"{base}/api/health",
                               headers={"Host": "rebound.example"}).status_code
            passed &= status == 400
            _row("Host: rebound.example (DNS rebinding)", status, 0, 0.0, 0.0, status == 400)
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)
    print(f"  every hostile class bounded: {verdict(passed)}")
    return passed


def _held_connections(port: int, pid: int) -> bool:
    """HELD connections from 127.0.0.1 held open while another client (127.0.0.2) asks for
    health; how many the server kept, its open files, the health latencies."""
    files_before = _open_files(pid)
    held, refused = [], 0
    for _ in range(HELD):
        sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        held.append(sock)
    time.sleep(0.5)  # the refusals written
    kept = []
    for sock in held:
        sock.setblocking(False)
        try:
            data = sock.recv(4096)
        except BlockingIOError:
            kept.append(sock)
            continue
        refused += data.startswith(b"HTTP/1.1 429") or data.startswith(b"HTTP/1.1 503")
    files = _open_files(pid)
    latencies = []
    with httpx.Client(transport=httpx.HTTPTransport(local_address="127.0.0.2")) as other:
        for _ in range(50):
            began = time.perf_counter()
            other.get(f"http://127.0.0.1:{port}/api/health", timeout=10).raise_for_status()
            latencies.append(time.perf_counter() - began)
    for sock in held:
        sock.close()
    p95 = 1000 * _percentile(latencies, 0.95)
    ok = len(kept) <= 64 and files - files_before <= 64 + 8 and p95 <= HEALTH_GOAL_MS
    print(f"  {HELD:,} connections from one address: {len(kept)} kept, {refused} refused "
          f"429/503; server open files {files_before} -> {files}; another client's health "
          f"p95 {p95:.1f} ms  {verdict(ok)}")
    return ok


def _huge_head(port: int, pid: int) -> bool:
    """A request head of HEADER_BYTES sent as fast as the server reads it: the status, the
    bytes the server took before closing, its RSS before and after."""
    rss = _rss_mb(pid)
    cpu, began = _cpu_seconds(pid), time.perf_counter()
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    sock.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: ")
    chunk, sent, answer = b"a" * 65536, 0, b""
    try:
        while sent < HEADER_BYTES:
            sock.sendall(chunk)
            sent += len(chunk)
    except (BrokenPipeError, ConnectionResetError):
        pass
    try:
        sock.settimeout(5)
        answer = sock.recv(4096)
    except OSError:
        pass
    sock.close()
    wall, used = time.perf_counter() - began, _cpu_seconds(pid) - cpu
    status = int(answer.split(b" ", 2)[1]) if answer.startswith(b"HTTP/1.1") else 0
    growth = _rss_mb(pid) - rss
    ok = status == 431 and sent < HEADER_BYTES and growth < 20
    print(f"  a {HEADER_BYTES / 1e6:.0f} MB request head: {status}, the server closed after "
          f"{sent / 1e6:.2f} MB sent, {wall:.2f} s, {used:.2f} s CPU, RSS {growth:+.1f} MB  "
          f"{verdict(ok)}")
    return ok


def main() -> None:
    hostile_classes()
    port = free_port()
    counter = itertools.count(1)
    with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data_dir:
        server = start_server(data_dir, port)
        try:
            httpx.post(f"http://127.0.0.1:{port}/api/significance", timeout=120,
                       json={"arm": ARM, "motion": _motion(0)}).raise_for_status()
            idle = asyncio.run(_run(port, counter, load=False))
            print(f"/api/health while {CLIENTS} clients post /api/significance ({ARM}, "
                  f"{SAMPLES} samples, a fresh motion each) for {SECONDS:.0f} s; goal p95 <= "
                  f"{HEALTH_GOAL_MS:.0f} ms; server RSS after each run, goal growth run 1 -> "
                  f"{RUNS} < {100 * GROWTH_GOAL:.0f} %:")
            print(f"  reference, idle server:  health p50 {idle['p50_ms']:6.1f} ms  p95 "
                  f"{idle['p95_ms']:6.1f} ms  max {idle['max_ms']:6.1f} ms  RSS "
                  f"{_rss_mb(server.pid):6.1f} MB")
            p95s, rss = [], []
            for run in range(1, RUNS + 1):
                result = asyncio.run(_run(port, counter, load=True))
                p95s.append(result["p95_ms"])
                rss.append(_rss_mb(server.pid))
                print(f"  run {run}: health p50 {result['p50_ms']:6.1f} ms  p95 "
                      f"{result['p95_ms']:6.1f} ms  max {result['max_ms']:6.1f} ms "
                      f"({result['health']} asks)  significance "
                      f"{result['significance_per_s']:5.1f}/s  RSS {rss[-1]:6.1f} MB  "
                      f"{verdict(result['p95_ms'] <= HEALTH_GOAL_MS)}")
            growth = rss[-1] / rss[0] - 1
            print(f"  health p95 worst run {max(p95s):6.1f} ms "
                  f"{verdict(max(p95s) <= HEALTH_GOAL_MS)}; RSS run 1 -> {RUNS}: "
                  f"{rss[0]:.1f} -> {rss[-1]:.1f} MB ({100 * growth:+.1f} %) "
                  f"{verdict(growth < GROWTH_GOAL)}")
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)


if __name__ == "__main__":
    main()
