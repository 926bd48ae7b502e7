"""Web benchmarks: real `termscope serve` processes on free ports.

* ``POST /api/significance`` for the PUMA 560 (6 joints), 500 samples, derivation cached, on
  one server (``make run``'s: one process) and then on one server process per core, each on
  its own port, the load client spreading its clients over them as nginx would
  (docs/deployment.md). Three loads: *repeated* (the same motion: answered from the answer
  cache) and *distinct* (every request a new motion: computed in full), with the API's
  default answer (series as lists), then *distinct* asking what the page asks for
  (``"series": "base64"``); the two distinct loads' 20 clients run in turns (``ROUNDS``), so
  neither gets the machine's later minutes alone. Figures per load:
  - throughput of one client (60 requests) and of 20 closed-loop clients (each sending
    until the load's ``LOAD_SECONDS`` are over: the answers that came within them, per
    second — the steady state; a fixed batch per client would also count the batch's tail,
    where a process whose clients are done idles while another finishes its larger share);
    goal (issue 21): 20 clients on one process per core ≥ 0.8 × cores × one client's
    throughput on one process;
  - CPU per answer under the 20-client load (/proc: the server processes — event loop thread
    and the analysis threads — their children, the load client); goal: server CPU per
    computed answer ≤ 1.3 × the compute-pool server's 4.40 ms (HTTP 1.33 + compute 3.07,
    measured 2026-12-22 before the pool was removed);
  - the closed-loop p95 beside its Little's-law floor (mean latency ≥ 20 × CPU per answer /
    cores: what any server on these cores gives 20 clients that never pause);
  - an open loop: requests arriving as a Poisson process at 50 % of the measured 20-client
    throughput, for ``OPEN_LOOP_SECONDS``; goal: their p95 ≤ 3 × the idle p95 (one client).
* the same loads on ``termscope serve --processes <cores>`` — gunicorn's workers on one port,
  each with its own SO_REUSEPORT socket, a Redis of the run's own for the job board and the
  shared caches (docs/deployment.md): the shape that needs no proxy in front.
* ``GET /api/health`` p95 idle, then while the 20 distinct clients run (one more client
  asking it every 20 ms). Goal: under load ≤ 10 × idle.
* Time from ``POST /api/derivations`` of an arm structure the server has not seen to its
  finished derivation (followed on the event stream), next to the engine's own time for the
  same work in this process (derive + zeros + describe_model).

The load client is a minimal asyncio HTTP/1.1 client (one kept-alive connection per client;
it checks each answer's status and start but does not parse its JSON), on the same cores as
the servers.

    .venv/bin/python -m benchmarks.run web
"""

from __future__ import annotations

import asyncio
import itertools
import json
import math
import os
import random
import signal
import statistics
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx

from benchmarks.timing import cores, verdict
from tests.web.helpers import children, free_port, start_server

ROOT = Path(__file__).resolve().parents[1]
ARM = "puma560"
CLIENTS = 20
LOAD_SECONDS = 1.0  # each 20-client load's turn: every client sends until it is over
ONE_CLIENT_REQUESTS = 60
SAMPLES = 500
CPU_GOAL_MS = 1.3 * (1.33 + 3.07)  # issue 21: 1.3 × the compute-pool server's
OPEN_LOOP_SHARE = 0.5  # of the measured capacity
OPEN_LOOP_SECONDS = 8.0
OPEN_LOOP_GOAL = 3.0  # × the idle p95
SCALING_GOAL = 0.8  # × cores × the one-client throughput
HEALTH_GOAL = 10.0  # × the idle p95
HEALTH_EVERY = 0.02  # s between the health client's requests under load
HEALTH_IDLE_REQUESTS = 100
ROUNDS = 3  # the two forms' distinct 20-client loads run in turns, LOAD_SECONDS each:
# whichever ran last paid more CPU in every run of one load after the other


def fresh_motion(index: int, *, step: float = 1e-3, samples: int = SAMPLES) -> dict:
    """A motion no request has asked for before (its duration differs), so no answer is cached."""
    return {"type": "sinusoid", "centre": 0, "amplitude": 0.5, "frequency": 0.5,
            "duration": 2.0 + index * step, "samples": samples}


def _percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(fraction * (len(ordered) - 1)))]


async def _read(reader: asyncio.StreamReader) -> tuple[int, bytes]:
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    length = next(int(line.split(":", 1)[1]) for line in lines[1:]
                  if line.lower().startswith("content-length:"))
    return status, await reader.readexactly(length)


async def _post(reader: asyncio.StreamReader, writer: asyncio.StreamWriter, port: int,
                path: str, body: bytes) -> tuple[int, bytes]:
    """One POST on a kept-alive connection: a minimal HTTP/1.1 client, so the measurement is
    the server's and not a Python HTTP parser's (client and server share the cores)."""
    writer.write(f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: "
                 f"application/json\r\nContent-Length: {len(body)}\r\n\r\n".encode() + body)
    await writer.drain()
    return await _read(reader)


async def _get(reader: asyncio.StreamReader, writer: asyncio.StreamWriter, port: int,
               path: str) -> tuple[int, bytes]:
    writer.write(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    await writer.drain()
    return await _read(reader)


async def _health(port: int, stop: asyncio.Event | None, count: int,
                  every: float) -> list[float]:
    """``GET /api/health`` latencies: ``count`` requests, or until ``stop`` is set."""
    latencies: list[float] = []
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        while (stop is None and len(latencies) < count) or (stop is not None
                                                            and not stop.is_set()):
            begin = time.perf_counter()
            status, _ = await _get(reader, writer, port, "/api/health")
            latencies.append(time.perf_counter() - begin)
            if status != 200:
                raise RuntimeError(f"health answered {status}")
            await asyncio.sleep(every)
    finally:
        writer.close()
    return latencies


def _body(motion: dict, series: str) -> bytes:
    extra = {} if series == "lists" else {"series": series}  # lists: the API's default
    return json.dumps({"arm": ARM, "motion": motion, **extra}).encode()


def _checked(status: int, content: bytes) -> None:
    if status != 200 or not content.startswith(b'{"n":6'):
        raise RuntimeError(f"significance answered {status}: {content[:200]!r}")


async def _load(ports: list[int], distinct: bool, counter: Iterator[int], *, clients: int,
                requests: int | None = None, seconds: float | None = None,
                health: bool = False, series: str = "lists") -> dict[str, Any]:
    """``clients`` closed-loop clients, client k on ``ports[k % len(ports)]`` (a balancer's
    round robin), each sending ``requests`` in turn, or (``seconds``) sending until that time
    is over: then only the answers that came within it count, over exactly that time."""
    latencies: list[float] = []
    answered = 0  # within the time or after it: what the CPU was spent on
    started = time.perf_counter()
    deadline = started + seconds if seconds is not None else math.inf

    async def client_loop(port: int) -> None:
        nonlocal answered
        reader, writer = await asyncio.open_connection("127.0.0.1", port, limit=2**22)
        try:
            sent = 0
            while (sent < requests) if requests is not None else \
                    time.perf_counter() < deadline:
                sent += 1
                body = _body(fresh_motion(next(counter) if distinct else 0), series)
                begin = time.perf_counter()
                status, content = await _post(reader, writer, port, "/api/significance", body)
                end = time.perf_counter()
                _checked(status, content)
                answered += 1
                if end <= deadline:
                    latencies.append(end - begin)
        finally:
            writer.close()

    stop = asyncio.Event()
    prober = asyncio.ensure_future(_health(ports[0], stop, 0, HEALTH_EVERY)) if health \
        else None
    try:
        await asyncio.gather(*(client_loop(ports[k % len(ports)]) for k in range(clients)))
    finally:
        stop.set()
    wall = seconds if seconds is not None else time.perf_counter() - started
    return {**_summary(latencies, wall, await prober if prober is not None else None),
            "answered": answered}


async def _open_loop(ports: list[int], counter: Iterator[int], rate: float, seconds: float,
                     seed: int = 0) -> list[float]:
    """Latencies of requests arriving as a Poisson process of ``rate`` per second for
    ``seconds`` (each on its own connection from a pool of idle ones, on the port with the
    fewest requests in flight, as nginx's ``least_conn`` sends them; one port: the kernel
    chooses the process): an open loop, where a slow answer does not hold the next arrival
    back. Two queues each fed by turns are two M/D/1 queues, whose p95 at half load is 3.05 ×
    the service time; one queue for both processes (M/D/2) 1.91 × (over 2
    million arrivals, simulated)."""
    rng = random.Random(seed)
    idle: dict[int, list[tuple[asyncio.StreamReader, asyncio.StreamWriter]]] = {
        port: [] for port in ports}
    latencies: list[float] = []
    distinct = sorted(set(ports))
    in_flight = dict.fromkeys(distinct, 0)

    async def one(port: int, body: bytes) -> None:
        in_flight[port] += 1
        try:
            await request(port, body)
        finally:
            in_flight[port] -= 1

    async def request(port: int, body: bytes) -> None:
        pool = idle[port]
        reused = bool(pool)
        reader, writer = pool.pop() if pool else await asyncio.open_connection(
            "127.0.0.1", port, limit=2**22)
        begin = time.perf_counter()
        try:
            status, content = await _post(reader, writer, port, "/api/significance", body)
        except (asyncio.IncompleteReadError, ConnectionError):
            if not reused:
                raise
            # the server closed it while it sat idle (TERMSCOPE_KEEP_ALIVE_SECONDS): a new one
            writer.close()
            reader, writer = await asyncio.open_connection("127.0.0.1", port, limit=2**22)
            begin = time.perf_counter()
            status, content = await _post(reader, writer, port, "/api/significance", body)
        latencies.append(time.perf_counter() - begin)
        _checked(status, content)
        pool.append((reader, writer))

    tasks, start, at, index = [], time.perf_counter(), 0.0, 0
    while at < seconds:
        await asyncio.sleep(max(0.0, start + at - time.perf_counter()))
        body = _body(fresh_motion(next(counter)), "base64")
        # as nginx's least_conn (deploy/nginx): the port with the fewest requests in flight,
        # ties in turn
        port = min(distinct, key=lambda p: (in_flight[p],
                                            (distinct.index(p) - index) % len(distinct)))
        tasks.append(asyncio.ensure_future(one(port, body)))
        index += 1
        at += rng.expovariate(rate)
    await asyncio.gather(*tasks)
    for pool in idle.values():
        for _, writer in pool:
            writer.close()
    return latencies


def _summary(latencies: list[float], wall: float, probed: list[float] | None) -> dict[str, Any]:
    result: dict[str, Any] = {"p50_ms": 1000 * statistics.median(latencies),
                              "p95_ms": 1000 * _percentile(latencies, 0.95),
                              "requests": len(latencies),
                              "throughput_per_s": len(latencies) / wall,
                              "latencies": latencies, "wall": wall, "probed": probed}
    if probed is not None:
        result["health_p95_ms"] = 1000 * _percentile(probed, 0.95)
        result["health_requests"] = len(probed)
    return result


def _cpu_seconds(roots: list[int]) -> dict[str, float]:
    """CPU seconds (user + system) used so far by the server processes ``roots`` ("server"),
    their main threads ("loop": each event loop's thread) and their descendants ("children":
    the job pool's workers), from /proc; CPU time, unlike wall time, hardly changes with what
    else the machine runs."""
    ticks = os.sysconf("SC_CLK_TCK")
    stats: dict[int, tuple[int, float]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        stats[int(entry.name)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / ticks)
    children, frontier = set(), set(roots)
    while frontier:
        frontier = {pid for pid, (parent, _) in stats.items() if parent in frontier}
        children |= frontier
    loop = 0.0  # read after the processes: it may lead them by a tick (10 ms), never more
    for pid in roots:  # a process's main thread alone (its event loop: task id = process id)
        try:
            fields = (Path(f"/proc/{pid}/task/{pid}/stat").read_text().rsplit(")", 1)[1]
                      .split())
            loop += (int(fields[11]) + int(fields[12])) / ticks
        except OSError:
            pass
    return {"server": sum(stats.get(pid, (0, 0.0))[1] for pid in roots), "loop": loop,
            "children": sum(stats[pid][1] for pid in children)}


def _new_structure(index: int) -> dict:
    """The PUMA 560 with one more nonzero parameter: a structure the server has not seen."""
    from app.arm_files import load_arm

    arm = load_arm(ARM).model_dump(mode="json")
    arm["gravity"] = [[0.5, 0.0, -9.81], [0.0, 0.5, -9.81]][index]  # g_x or g_y nonzero
    return arm


def _derivation_time(base: str, arm: dict, mode: str) -> float:
    with httpx.Client(base_url=base, timeout=300) as client:
        begin = time.perf_counter()
        job = client.post("/api/derivations", json={"arm": arm, "mode": mode}).json()
        with client.stream("GET", f"/api/derivations/{job['id']}/events") as stream:
            for line in stream.iter_lines():
                if line.startswith("data: ") and json.loads(line[6:])["status"] in {
                        "done", "failed", "cancelled"}:
                    break
        seconds = time.perf_counter() - begin
        status = client.get(f"/api/derivations/{job['id']}").json()
        if status["status"] != "done" or job["cached"]:
            raise RuntimeError(f"derivation {status['status']}, cached {job['cached']}")
    return seconds


def _engine_time(arm_data: dict, mode: str) -> float:
    """The same work in this process: what the worker does for a new structure."""
    from app.analysis.tasks import DerivationTask, derivation
    from app.dynamics.arm import arm_from_data

    arm = arm_from_data(arm_data)
    begin = time.perf_counter()
    derivation(DerivationTask(arm, mode, describe=True), lambda fraction, stage: None)
    return time.perf_counter() - begin


def _significance(ports: list[int], pids: list[int],
                  one_process: dict[str, float] | None) -> dict[str, float]:
    """The loads on the servers ``ports`` (processes ``pids``); ``one_process``: the
    one-client throughputs measured on one process, the scaling goal's reference. Returns
    this run's one-client throughputs."""
    n = cores()
    counter = itertools.count(1 + 100_000 * len(ports))
    server = ("one server process (make run's)" if len(ports) == 1 else
              f"{len(ports)} server processes on one port (the kernel spreads the connections)"
              if len(set(ports)) == 1 else
              f"{len(ports)} server processes, the clients spread over them")
    print(f"significance, {ARM}, {SAMPLES} samples, derivation cached, {n} cores, {server} "
          "and the load client on them:")
    for _ in range(2):  # warm every process (each compiles its evaluator once)
        asyncio.run(_load(ports, True, counter, clients=CLIENTS, requests=2))
    idle = asyncio.run(_health(ports[0], None, HEALTH_IDLE_REQUESTS, HEALTH_EVERY))
    idle_p95 = 1000 * _percentile(idle, 0.95)
    loads = {"repeated": ("repeated motion (answer cache), series as lists (the API's "
                          "default)", False, "lists"),
             "lists": ("distinct motions (computed), series as lists (the API's default)",
                       True, "lists"),
             "base64": ('distinct motions (computed), series: "base64" (what the page asks '
                        "for)", True, "base64")}
    ones = {name: asyncio.run(_load(ports, distinct, counter, clients=1,
                                    requests=ONE_CLIENT_REQUESTS, series=series))
            for name, (_, distinct, series) in loads.items()}
    reference = one_process or {name: one["throughput_per_s"] for name, one in ones.items()}
    tallies: dict[str, dict[str, Any]] = {name: {} for name in loads}

    def measure(name: str, seconds: float) -> None:
        _, distinct, series = loads[name]
        tally = tallies[name]
        tally.setdefault("loads", []).append(os.getloadavg()[0])
        before, client_before = _cpu_seconds(pids), time.process_time()
        run = asyncio.run(_load(ports, distinct, counter, clients=CLIENTS, seconds=seconds,
                                health=distinct, series=series))
        after, client_after = _cpu_seconds(pids), time.process_time()
        tally.setdefault("latencies", []).extend(run["latencies"])
        tally["answered"] = tally.get("answered", 0) + run["answered"]
        tally["wall"] = tally.get("wall", 0.0) + run["wall"]
        if run["probed"] is not None:
            tally.setdefault("probed", []).extend(run["probed"])
        for key in ("server", "loop", "children"):
            tally[key] = tally.get(key, 0.0) + after[key] - before[key]
        tally["client"] = tally.get("client", 0.0) + client_after - client_before
        tally["loads"].append(os.getloadavg()[0])

    measure("repeated", LOAD_SECONDS)
    for _ in range(ROUNDS):
        for name in ("lists", "base64"):
            measure(name, LOAD_SECONDS)
    for name, (label, distinct, _) in loads.items():
        one, tally = ones[name], tallies[name]
        many = _summary(tally["latencies"], tally["wall"], tally.get("probed"))
        ratio = many["throughput_per_s"] / reference[name]
        turns = f", in {ROUNDS} turns with the other form" if distinct else ""
        print(f"  {label} (load average {min(tally['loads']):.2f}-{max(tally['loads']):.2f}"
              f"{turns}):")
        print(f"    1 client   p50 {one['p50_ms']:7.1f} ms  p95 {one['p95_ms']:7.1f} ms  "
              f"{one['throughput_per_s']:6.1f} req/s ({one['requests']} requests)")
        per = 1000 / tally["answered"]  # CPU per answer: every answer the load's CPU made
        cpu = per * (tally["server"] + tally["children"] + tally["client"]) / 1000  # s
        floor = 1000 * CLIENTS * cpu / n  # Little's law: the mean latency at least this
        print(f"    {CLIENTS} clients p50 {many['p50_ms']:7.1f} ms  p95 {many['p95_ms']:7.1f} ms  "
              f"{many['throughput_per_s']:6.1f} req/s ({many['requests']} requests); "
              f"Little's-law floor of the mean latency {floor:6.1f} ms")
        ceiling = n / cpu  # req/s the cores allow at this CPU per answer, load client included
        print(f"    on {n} cores at {1000 * cpu:5.2f} ms of CPU per answer in all (load client "
              f"included): at most {ceiling:6.1f} req/s, a ratio of at most "
              f"{ceiling / reference[name]:4.2f} to one client on one process")
        goal = f"goal >= {SCALING_GOAL * n:.2f}" if len(ports) == n else "no goal: one process"
        ok = verdict(ratio >= SCALING_GOAL * n) if len(ports) == n else ""
        print(f"    throughput {CLIENTS} clients / 1 client on one process {ratio:5.2f} "
              f"({goal}) {ok}")
        server_ms = per * (tally["server"] + tally["children"])
        cpu_ok = f"(goal <= {CPU_GOAL_MS:.2f} ms) {verdict(server_ms <= CPU_GOAL_MS)}" \
            if distinct else "(answer cache)"
        print(f"    CPU per answer under the {CLIENTS}-client load: server "
              f"{server_ms:5.2f} ms {cpu_ok} (event loops {per * tally['loop']:4.2f}, analysis "
              f"and other threads {per * max(0.0, tally['server'] - tally['loop']):4.2f}, child "
              f"processes {per * tally['children']:5.2f}), load client "
              f"{per * tally['client']:5.2f} ms")
        if distinct:
            loaded = many["health_p95_ms"]
            print(f"    /api/health p95 idle {idle_p95:6.2f} ms, under this {CLIENTS}-client "
                  f"load {loaded:6.2f} ms ({many['health_requests']} requests): "
                  f"{loaded / idle_p95:5.1f} x (goal <= {HEALTH_GOAL:g} x) "
                  f"{verdict(loaded <= HEALTH_GOAL * idle_p95)}")
    capacity = _summary(tallies["base64"]["latencies"], tallies["base64"]["wall"], None)
    rate = OPEN_LOOP_SHARE * capacity["throughput_per_s"]
    opened = asyncio.run(_open_loop(ports, counter, rate, OPEN_LOOP_SECONDS))
    p95, idle_one = 1000 * _percentile(opened, 0.95), ones["base64"]["p95_ms"]
    print(f"  open loop, series base64: Poisson arrivals at {rate:5.1f} req/s "
          f"({OPEN_LOOP_SHARE:.0%} of the {capacity['throughput_per_s']:.1f} req/s measured), "
          f"{len(opened)} requests in {OPEN_LOOP_SECONDS:g} s: p50 "
          f"{1000 * statistics.median(opened):6.1f} ms, p95 {p95:6.1f} ms = "
          f"{p95 / idle_one:4.2f} x the idle p95 {idle_one:.1f} ms (goal <= "
          f"{OPEN_LOOP_GOAL:g} x) {verdict(p95 <= OPEN_LOOP_GOAL * idle_one)}")
    return {name: one["throughput_per_s"] for name, one in ones.items()}


def _work_per_request() -> None:
    """The work of one significance answer in this process (no HTTP): the report with its
    series as lists of float64 encoded by pydantic (the older server's way), with
    float32 series encoded by orjson (app.web.answers: the API's default), and with the
    series packed (``series: "base64"``: what the page asks for), median of 30 distinct
    motions."""
    from app.analysis.motion import sample_motion
    from app.analysis.report import significance_report
    from app.analysis.tasks import DerivationTask, derivation
    from app.arm_files import load_arm
    from app.web.answers import encode, written
    from app.web.errors import finite_json

    arm = load_arm(ARM)
    model = derivation(DerivationTask(arm, "symbolic"), lambda fraction, stage: None).symbolic
    def plain(value: Any) -> Any:  # the report as lists of floats, as the older server had it
        if isinstance(value, dict):
            return {key: plain(item) for key, item in value.items()}
        if isinstance(value, list):
            return [plain(item) for item in value]
        return value.round(10).tolist() if hasattr(value, "tolist") else value

    ways = {"lists + pydantic JSON (before)": lambda tr: finite_json(
                plain(significance_report(model, tr)), "motion"),
            "float32 series + orjson (now)": lambda tr: encode(
                written(significance_report(model, tr), compact=False), "motion", 10**9),
            "packed series + orjson (the page's)": lambda tr: encode(
                written(significance_report(model, tr), compact=True), "motion", 10**9)}
    print(f"one significance answer in-process ({ARM}, {SAMPLES} samples, median of 30):")
    for label, way in ways.items():
        way(sample_motion(arm, fresh_motion(0)))  # compiled once
        times, size = [], 0
        for index in range(30):
            trajectory = sample_motion(arm, fresh_motion(10_000 + index))
            begin = time.perf_counter()
            size = len(way(trajectory))
            times.append(time.perf_counter() - begin)
        print(f"  {label:35s} {1000 * statistics.median(times):6.2f} ms, {size / 1000:6.1f} kB")


def _serve_and_measure(processes: int, derivations: bool,
                       one_process: dict[str, float] | None = None) -> dict[str, float]:
    ports = [free_port() for _ in range(processes)]
    with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data_dir:
        servers = [start_server(data_dir, port, TERMSCOPE_NODE=f"a{index}")
                   for index, port in enumerate(ports)]
        try:
            _warm(ports)
            ones = _significance(ports, [server.pid for server in servers], one_process)
            if derivations:
                _derivations(f"http://127.0.0.1:{ports[0]}")
            return ones
        finally:
            for server in servers:
                os.killpg(server.pid, signal.SIGTERM)
                server.wait(timeout=30)


def _serve_on_one_port(processes: int, one_process: dict[str, float]) -> None:
    """``termscope serve --processes N`` (uvicorn's workers on one port, the kernel handing
    each connection to one of them) with a Redis of its own for the job board and the shared
    caches: the same loads, CPU counted over the N processes uvicorn started."""
    from tests.services import RedisServer

    redis = RedisServer.create()
    port = free_port()
    try:
        with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data_dir:
            server = start_server(data_dir, port, "--processes", str(processes),
                                  TERMSCOPE_REDIS_URL=redis.url)
            try:
                workers = children(server.pid)  # gunicorn's workers
                print(f"serve --processes {processes}: one port, gunicorn's {len(workers)} "
                      "worker processes, Redis for the job board and the shared caches")
                _warm([port] * processes)
                before = [_cpu_seconds([pid])["server"] for pid in workers]
                _significance([port] * processes, workers, one_process)
                used = [_cpu_seconds([pid])["server"] - was for pid, was in zip(workers, before)]
                shares = " / ".join(f"{share / max(sum(used), 1e-9):.0%}" for share in used)
                print(f"  the processes' shares of the CPU over these loads: {shares} (each "
                      "accepts on its own SO_REUSEPORT socket: the kernel spreads the "
                      "connections by their addresses, not by load)")
            finally:
                os.killpg(server.pid, signal.SIGTERM)
                server.wait(timeout=30)
    finally:
        redis.remove()


def _warm(ports: list[int]) -> None:
    for port in ports:
        httpx.post(f"http://127.0.0.1:{port}/api/significance", timeout=120,
                   json={"arm": ARM, "motion": fresh_motion(0)}).raise_for_status()


def _derivations(base: str) -> None:
    print("new arm structure: POST /api/derivations to done (event stream), next to "
          "the engine in-process (derive + zeros + describe_model):")
    for index, mode in enumerate(("numeric", "symbolic")):
        arm = _new_structure(index)
        web = _derivation_time(base, arm, mode)
        engine = _engine_time(arm, mode)
        extra = "g_x" if index == 0 else "g_y"
        print(f"  {ARM} (+{extra}), {mode:8s}: web {web:6.2f} s, engine {engine:6.2f} "
              f"s, overhead {web - engine:+.2f} s")


def main() -> None:
    """The default server (one process), then one server process per core (each on its own
    port), then as many on one port (``serve --processes``)."""
    _work_per_request()
    ones = _serve_and_measure(1, derivations=True)
    if cores() > 1:
        _serve_and_measure(cores(), derivations=False, one_process=ones)
        _serve_on_one_port(cores(), one_process=ones)


if __name__ == "__main__":
    main()
