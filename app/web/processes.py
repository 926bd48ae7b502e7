"""`termscope serve --http-processes N`: N whole app processes on one port.

One Python process answers HTTP on one core at a time (the GIL): the answers served from the
answer cache, the parsing and routing of every request, were bounded by one core however many
compute processes stood behind it. Here the supervisor binds the port once and starts N
processes that all accept on it (the kernel hands each connection to one of them); each is the
whole app — its own job pool, compute processes, 3D view and caches — with its own **node
name** (``p0``, ``p1``, …: the prefix of the job and view-session ids it creates,
app/web/ids.py) and its own loopback port. A request for an id another process holds (a
derivation's status or events, a view session, its websocket) is forwarded there by the process
that received it (app/web/forward.py), as nginx routes by the same prefix in deploy/. Derived
models are shared through a SQLite file in the data folder (app/web/cache.py ``SqliteStore``,
or Redis when ``TERMSCOPE_REDIS_URL`` is set), so a structure derived by one process is not
derived again by the others.

Hand-written (about sixty lines) because uvicorn's and gunicorn's supervisors start identical
workers: each process here needs its own node name and its own second socket, which both
would only give through their private APIs. A process that dies is started again with the
same node name and sockets (its jobs and view sessions are lost, as in a restart of a one-
process server); the supervisor stops them all on SIGTERM or SIGINT.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import signal
import socket
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from app.web.settings import cores

PROCESSES_FILE = "processes.json"
"""In the data folder while the server runs: {node: {"port": its loopback port, "pid"}}, for
an operator (or a test) asking one process directly."""
RESTART_PAUSE = 1.0  # seconds between a process's death and its new start (no tight loop)


def listen(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` that child processes can accept on."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(2048)
    sock.set_inheritable(True)
    return sock


def share(total: int | None, processes: int) -> int:
    """Each process's part of ``total`` workers: at least one, none of none (compute
    workers 0: the analyses in each process's threads); None: one per core."""
    if total == 0:
        return 0
    return max(1, (cores() if total is None else total) // processes)


def serve_processes(public: socket.socket, count: int, overrides: dict[str, Any],
                    target: Callable[[socket.socket, socket.socket, dict[str, Any]], None],
                    *, data_dir: Path, compute_workers: int | None, derivation_workers: int,
                    warm_library: bool) -> None:
    """Start ``count`` app processes on the socket ``public``, keep them running until
    SIGTERM or SIGINT. Each runs ``target(public, its loopback socket, its settings)`` (a
    module-level function: it is pickled by name into a spawned process; app.web.serve's
    ``serve_one``). ``overrides`` are the command line's settings; the compute and
    derivation workers are shared out between the processes; only ``p0`` warms the library
    (the others find its models in the shared store)."""
    privates = [listen("127.0.0.1", 0) for _ in range(count)]
    nodes = [f"p{index}" for index in range(count)]
    peers = ",".join(f"{node}={sock.getsockname()[1]}" for node, sock in zip(nodes, privates))
    context = multiprocessing.get_context("spawn")
    stopping = threading.Event()
    listing = Path(data_dir) / PROCESSES_FILE

    def list_processes() -> None:
        # written aside and renamed: a reader never sees half a listing
        written = listing.with_name(f".{PROCESSES_FILE}.{os.getpid()}")
        written.write_text(json.dumps({node: {"port": sock.getsockname()[1], "pid": process.pid}
                                       for node, sock, process in zip(nodes, privates, running)}))
        os.replace(written, listing)

    def start(index: int) -> multiprocessing.process.BaseProcess:
        settings = {**overrides, "node": nodes[index], "peers": peers, "http_processes": count,
                    "compute_workers": share(compute_workers, count),
                    "derivation_workers": share(derivation_workers, count),
                    "warm_library": warm_library and index == 0}
        process = context.Process(target=target, name=f"termscope-{nodes[index]}",
                                  args=(public, privates[index], settings))
        process.start()
        return process

    running = [start(index) for index in range(count)]
    list_processes()

    def stop(signum: int, frame: Any) -> None:
        stopping.set()

    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        while not stopping.wait(0.5):
            for index, process in enumerate(running):
                if process.exitcode is None:
                    continue
                if process.exitcode == 2:  # a setting it cannot start with: all would fail
                    stopping.set()
                    break
                print(f"termscope serve: process {nodes[index]} ended ({process.exitcode}); "
                      "starting it again", file=sys.stderr)
                if not stopping.wait(RESTART_PAUSE):
                    running[index] = start(index)
                    list_processes()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for process in running:
            if process.exitcode is None and process.pid is not None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(process.pid, signal.SIGTERM)
        for process in running:
            process.join(timeout=15)
            if process.exitcode is None:
                process.kill()
                process.join(timeout=5)
        for sock in (public, *privates):
            sock.close()
        listing.unlink(missing_ok=True)
