"""Web benchmarks: a real `termscope serve` on a free port.

* ``POST /api/significance`` for the PUMA 560 (6 joints), 500 samples, derivation cached:
  throughput of one client, then p50, p95 and throughput of 20 concurrent clients. Three
  loads: *repeated* (the same motion: identical requests, answered from the answer cache)
  and *distinct* (every request a new motion: each one computed in full), with the API's
  default answer (series as lists), then *distinct* again asking what the page asks for
  (``"series": "base64"``: each series packed, docs/api-contract.md); the two distinct
  loads' 20 clients run in turns (``ROUNDS``), so neither gets the machine's later minutes
  alone, and each form's figures sum its rounds (300 requests). Goals, each
  printed PASS/FAIL: p95 ≤ 50 ms with 20 clients; throughput with 20 clients
  ≥ 0.8 × cores × the one-client throughput (ratios measured in this one run).
* CPU per answer under the 20-client load (/proc: the server process — its event loop's
  thread and its other threads (the thread pool; until the compute pool read its own pipes,
  its executor's threads) —, its child processes, the load client): what each answer
  costs, nearly independent of other load on the machine; and what the cores allow at that
  cost (Little's law): the throughput of 20 clients is at most cores / CPU per answer, their
  mean latency at least 20 × CPU per answer / cores — the bound any server on these cores
  meets, with the load client's share in it.
* ``GET /api/health`` p95 idle, then while the 20 distinct clients run (one more client
  asking it every 20 ms). Goal: under load ≤ 10 × idle.
* Time from ``POST /api/derivations`` of an arm structure the server has not seen to its
  finished derivation (followed on the event stream), next to the engine's own time for the
  same work in this process (derive + zeros + describe_model).

The load client is a minimal asyncio HTTP/1.1 client (one kept-alive connection per client;
it checks each answer's status and start but does not parse its JSON), on the same cores as
the server. ``TERMSCOPE_WORKERS`` (or ``serve --workers``) sets the server's compute
processes; this runs the server as ``make run`` does (its defaults: one HTTP process), then
again with one HTTP process per core (``serve --http-processes N``, app/web/processes.py: the
compute and derivation workers shared out between them), each load measured the same way.

    .venv/bin/python -m benchmarks.run web
"""

from __future__ import annotations

import asyncio
import itertools
import json
import os
import signal
import statistics
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx

from app.web.settings import cores  # what the server's default uses too
from benchmarks.timing import verdict
from tests.web.helpers import free_port, start_server

ROOT = Path(__file__).resolve().parents[1]
ARM = "puma560"
CLIENTS = 20
REQUESTS_PER_CLIENT = 15
ONE_CLIENT_REQUESTS = 60
SAMPLES = 500
P95_GOAL_MS = 50.0
SCALING_GOAL = 0.8  # × cores × the one-client throughput
HEALTH_GOAL = 10.0  # × the idle p95
HEALTH_EVERY = 0.02  # s between the health client's requests under load
HEALTH_IDLE_REQUESTS = 100
ROUNDS = 3  # the two forms' distinct 20-client loads run in turns, in rounds of 5 requests
# per client: whichever ran last paid more CPU in every run of one load after the other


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


async def _load(port: int, distinct: bool, counter: Iterator[int], *, clients: int,
                requests: int, health: bool = False, series: str = "lists"
                ) -> dict[str, Any]:
    latencies: list[float] = []
    extra = {} if series == "lists" else {"series": series}  # lists: the API's default

    async def client_loop() -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", port, limit=2**22)
        try:
            for _ in range(requests):
                motion = fresh_motion(next(counter) if distinct else 0)
                body = json.dumps({"arm": ARM, "motion": motion, **extra}).encode()
                begin = time.perf_counter()
                status, content = await _post(reader, writer, port, "/api/significance", body)
                latencies.append(time.perf_counter() - begin)
                if status != 200 or not content.startswith(b'{"n":6'):
                    raise RuntimeError(f"significance answered {status}: {content[:200]!r}")
        finally:
            writer.close()

    stop = asyncio.Event()
    prober = asyncio.ensure_future(_health(port, stop, 0, HEALTH_EVERY)) if health else None
    started = time.perf_counter()
    try:
        await asyncio.gather(*(client_loop() for _ in range(clients)))
    finally:
        stop.set()
    wall = time.perf_counter() - started
    return _summary(latencies, wall, await prober if prober is not None else None)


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


def _cpu_seconds(root: int, http_processes: int = 1) -> dict[str, float]:
    """CPU seconds (user + system) used so far by the server's HTTP processes ("server": the
    process ``root``, or with ``http_processes`` > 1 the app processes its supervisor ``root``
    started), their main threads ("loop": each event loop's thread) and their descendants
    ("children": the forkserver's compute and derivation processes), from /proc; CPU time,
    unlike wall time, hardly changes with what else the machine runs."""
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
    http = {root} if http_processes == 1 else {pid for pid, (parent, _) in stats.items()
                                                if parent == root}
    children, frontier = set(), set(http)
    while frontier:
        frontier = {pid for pid, (parent, _) in stats.items() if parent in frontier}
        children |= frontier
    loop = 0.0  # read after the processes: it may lead them by a tick (10 ms), never more
    for pid in http:  # a process's main thread alone (its event loop: task id = process id)
        try:
            fields = (Path(f"/proc/{pid}/task/{pid}/stat").read_text().rsplit(")", 1)[1]
                      .split())
            loop += (int(fields[11]) + int(fields[12])) / ticks
        except OSError:
            pass
    return {"server": sum(stats.get(pid, (0, 0.0))[1] for pid in http), "loop": loop,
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
    from app.dynamics.arm import arm_from_data
    from app.web.tasks import derivation

    arm = arm_from_data(arm_data)
    begin = time.perf_counter()
    derivation({"arm": arm, "mode": mode, "describe": True}, lambda fraction, stage: None)
    return time.perf_counter() - begin


def _significance(port: int, server_pid: int, http_processes: int) -> None:
    n = cores()
    counter = itertools.count(1)
    server = ("one HTTP process (termscope serve's default)" if http_processes == 1 else
              f"{http_processes} HTTP processes (termscope serve --http-processes "
              f"{http_processes})")
    print(f"significance, {ARM}, {SAMPLES} samples, derivation cached, {n} cores, server "
          f"({server}) and load client on them; goals: p95 <= {P95_GOAL_MS:g} ms with "
          f"{CLIENTS} clients, throughput >= {SCALING_GOAL} x {n} x one client's:")
    for _ in range(2):  # warm every compute process (each derives its evaluator once)
        asyncio.run(_load(port, True, counter, clients=CLIENTS, requests=2))
    idle = asyncio.run(_health(port, None, HEALTH_IDLE_REQUESTS, HEALTH_EVERY))
    idle_p95 = 1000 * _percentile(idle, 0.95)
    loads = {"repeated": ("repeated motion (answer cache), series as lists (the API's "
                          "default)", False, "lists"),
             "lists": ("distinct motions (computed), series as lists (the API's default)",
                       True, "lists"),
             "base64": ('distinct motions (computed), series: "base64" (what the page asks '
                        "for)", True, "base64")}
    ones = {name: asyncio.run(_load(port, distinct, counter, clients=1,
                                    requests=ONE_CLIENT_REQUESTS, series=series))
            for name, (_, distinct, series) in loads.items()}
    tallies: dict[str, dict[str, Any]] = {name: {} for name in loads}

    def measure(name: str, requests: int) -> None:
        _, distinct, series = loads[name]
        tally = tallies[name]
        tally.setdefault("loads", []).append(os.getloadavg()[0])
        before, client_before = _cpu_seconds(server_pid, http_processes), time.process_time()
        run = asyncio.run(_load(port, distinct, counter, clients=CLIENTS, requests=requests,
                                health=distinct, series=series))
        after, client_after = _cpu_seconds(server_pid, http_processes), time.process_time()
        tally.setdefault("latencies", []).extend(run["latencies"])
        tally["wall"] = tally.get("wall", 0.0) + run["wall"]
        if run["probed"] is not None:
            tally.setdefault("probed", []).extend(run["probed"])
        for key in ("server", "loop", "children"):
            tally[key] = tally.get(key, 0.0) + after[key] - before[key]
        tally["client"] = tally.get("client", 0.0) + client_after - client_before
        tally["loads"].append(os.getloadavg()[0])

    measure("repeated", REQUESTS_PER_CLIENT)
    for _ in range(ROUNDS):
        for name in ("lists", "base64"):
            measure(name, REQUESTS_PER_CLIENT // ROUNDS)
    for name, (label, distinct, _) in loads.items():
        one, tally = ones[name], tallies[name]
        many = _summary(tally["latencies"], tally["wall"], tally.get("probed"))
        ratio = many["throughput_per_s"] / one["throughput_per_s"]
        turns = f", in {ROUNDS} turns with the other form" if distinct else ""
        print(f"  {label} (load average {min(tally['loads']):.2f}-{max(tally['loads']):.2f}"
              f"{turns}):")
        print(f"    1 client   p50 {one['p50_ms']:7.1f} ms  p95 {one['p95_ms']:7.1f} ms  "
              f"{one['throughput_per_s']:6.1f} req/s ({one['requests']} requests)")
        print(f"    {CLIENTS} clients p50 {many['p50_ms']:7.1f} ms  p95 {many['p95_ms']:7.1f} ms  "
              f"{many['throughput_per_s']:6.1f} req/s ({many['requests']} requests)  "
              f"p95 {verdict(many['p95_ms'] <= P95_GOAL_MS)}")
        print(f"    throughput {CLIENTS} clients / 1 client {ratio:5.2f} (goal >= "
              f"{SCALING_GOAL * n:.2f}) {verdict(ratio >= SCALING_GOAL * n)}")
        per = 1000 / many["requests"]
        what = "server process" if http_processes == 1 else "HTTP processes"
        print(f"    CPU per answer under the {CLIENTS}-client load: {what} "
              f"{per * tally['server']:5.2f} ms (event loop {per * tally['loop']:4.2f}, "
              f"other threads {per * max(0.0, tally['server'] - tally['loop']):4.2f}), their "
              f"child "
              f"processes {per * tally['children']:5.2f} ms, load client "
              f"{per * tally['client']:5.2f} ms")
        # what the cores allow at this CPU per answer (Little's law: clients = throughput ×
        # mean latency), so a FAIL says whether the server or the 2 cores it shares with the
        # load client set the limit
        cpu = per * (tally["server"] + tally["children"] + tally["client"]) / 1000  # s
        ceiling = n / cpu
        print(f"    on {n} cores at {1000 * cpu:5.2f} ms of CPU per answer in all: at most "
              f"{ceiling:6.1f} req/s with {CLIENTS} clients (ratio at most "
              f"{ceiling / one['throughput_per_s']:4.2f}), mean latency at least "
              f"{1000 * CLIENTS / ceiling:6.1f} ms")
        if distinct:
            loaded = many["health_p95_ms"]
            print(f"    /api/health p95 idle {idle_p95:6.2f} ms, under this {CLIENTS}-client "
                  f"load {loaded:6.2f} ms ({many['health_requests']} requests): "
                  f"{loaded / idle_p95:5.1f} x (goal <= {HEALTH_GOAL:g} x) "
                  f"{verdict(loaded <= HEALTH_GOAL * idle_p95)}")


def _work_per_request() -> None:
    """The work of one significance answer in this process (no HTTP): the report with its
    series as lists of float64 encoded by pydantic (the older server's way), with
    float32 series encoded by orjson (app.web.compute: the API's default), and with the
    series packed (``series: "base64"``: what the page asks for), median of 30 distinct
    motions."""
    from app.analysis.motion import sample_motion
    from app.analysis.report import significance_report
    from app.arm_files import load_arm
    from app.web.compute import (
        encode,
        list_positions,
        packed_positions,
        packed_series,
        plot_series,
    )
    from app.web.errors import finite_json
    from app.web.tasks import derivation

    arm = load_arm(ARM)
    model = derivation({"arm": arm, "mode": "symbolic", "describe": False},
                       lambda fraction, stage: None)["symbolic"]
    ways = {"lists + pydantic JSON (before)": lambda tr: finite_json(
                significance_report(model, tr), "motion"),
            "float32 series + orjson (now)": lambda tr: encode(
                significance_report(model, tr, series=plot_series, positions=list_positions),
                "motion", 10**9),
            "packed series + orjson (the page's)": lambda tr: encode(
                significance_report(model, tr, series=packed_series,
                                    positions=packed_positions), "motion", 10**9)}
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


def _serve_and_measure(http_processes: int, derivations: bool) -> None:
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data_dir:
        server = start_server(data_dir, port, TERMSCOPE_HTTP_PROCESSES=str(http_processes))
        try:
            warm = httpx.post(f"{base}/api/significance", timeout=120,
                              json={"arm": ARM, "motion": fresh_motion(0)})
            warm.raise_for_status()
            _significance(port, server.pid, http_processes)
            if not derivations:
                return
            print("new arm structure: POST /api/derivations to done (event stream), next to "
                  "the engine in-process (derive + zeros + describe_model):")
            for index, mode in enumerate(("numeric", "symbolic")):
                arm = _new_structure(index)
                web = _derivation_time(base, arm, mode)
                engine = _engine_time(arm, mode)
                extra = "g_x" if index == 0 else "g_y"
                print(f"  {ARM} (+{extra}), {mode:8s}: web {web:6.2f} s, engine {engine:6.2f} "
                      f"s, overhead {web - engine:+.2f} s")
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)


def main() -> None:
    """The default server (one HTTP process), then one HTTP process per core."""
    _work_per_request()
    _serve_and_measure(1, derivations=True)
    if cores() > 1:
        _serve_and_measure(cores(), derivations=False)


if __name__ == "__main__":
    main()
