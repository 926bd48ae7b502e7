"""Two or more server settings side by side: each a real ``termscope serve`` on a free port, the
20-client load of distinct motions (``bench_web``'s, the page's form) on each in turn, for a
number of alternating rounds, so that every setting sees the machine as it is that minute
(the same idle machine gives a third more or less CPU per answer from one quarter hour to the
next: docs/deployment.md, "Where p95 stands").

    python -m benchmarks.compare_servers --setting two=ANSWER_CACHE_BYTES=64000000 \\
        --setting one=ANSWER_CACHE_BYTES=0 --rounds 8

A setting is ``name=VAR=value[,VAR=value…]``, each VAR a TERMSCOPE_ setting without its prefix.
Prints, per setting, the p95 and the throughput of every round.
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import os
import signal
import subprocess
import tempfile

import httpx

from app.web.settings import Settings
from benchmarks.bench_web import ARM, _load, fresh_motion
from tests.web.helpers import free_port, start_server

CLIENTS = 20
REQUESTS = 15  # per client and round: 300 answers a round, as bench_web's load


def _setting(text: str) -> tuple[str, dict[str, str]]:
    name, _, assignments = text.partition("=")
    environment = {}
    for assignment in filter(None, assignments.split(",")):
        variable, equals, value = assignment.partition("=")
        if not equals or not variable:
            raise argparse.ArgumentTypeError(f"{assignment!r}: expected VAR=value")
        if variable.lower() not in Settings.model_fields:  # the settings ignore unknown names
            raise argparse.ArgumentTypeError(f"{variable!r}: no such setting (app/web/settings.py)")
        environment[f"TERMSCOPE_{variable.upper()}"] = value
    if not name:
        raise argparse.ArgumentTypeError(f"{text!r}: expected name=VAR=value[,VAR=value…]")
    return name, environment


def _ready(port: int) -> None:
    """The first answer: the library's PUMA 560 derived (start_server waited for health)."""
    httpx.post(f"http://127.0.0.1:{port}/api/significance", timeout=120,
               json={"arm": ARM, "motion": fresh_motion(0)}).raise_for_status()


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.compare_servers",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--setting", type=_setting, action="append", required=True,
                        help="name=VAR=value[,VAR=value…] (repeat for each setting)")
    parser.add_argument("--rounds", type=int, default=6)
    arguments = parser.parse_args()
    names = [name for name, _ in arguments.setting]
    if len(set(names)) < len(names):
        parser.error(f"each setting needs a name of its own: {', '.join(names)}")
    counter = itertools.count(1)
    servers: dict[str, tuple[int, subprocess.Popen]] = {}
    with tempfile.TemporaryDirectory(prefix="termscope-bench-") as data:
        try:
            for index, (name, environment) in enumerate(arguments.setting):
                port = free_port()
                folder = os.path.join(data, str(index))
                os.mkdir(folder)
                servers[name] = (port, start_server(folder, port, **environment))
            for port, _ in servers.values():
                _ready(port)
                asyncio.run(_load([port], True, counter, clients=CLIENTS, requests=2,
                                  series="base64"))  # every process has the model
            began = os.getloadavg()[0]
            rounds: dict[str, list[dict]] = {name: [] for name in servers}
            for _ in range(arguments.rounds):
                for name, (port, _) in servers.items():
                    rounds[name].append(asyncio.run(_load(
                        [port], True, counter, clients=CLIENTS, requests=REQUESTS,
                        series="base64")))
        finally:
            for _, process in servers.values():
                os.killpg(process.pid, signal.SIGTERM)
                process.wait(30)
    print(f"{ARM}, 500 samples, distinct motions, the page's form, {CLIENTS} clients × "
          f"{REQUESTS} requests a round, {arguments.rounds} alternating rounds (load "
          f"{began:.2f} → {os.getloadavg()[0]:.2f}):")
    for name, results in rounds.items():
        print(f"  {name:12s} p95 ms " + " ".join(f"{r['p95_ms']:6.1f}" for r in results)
              + "   req/s " + " ".join(f"{r['throughput_per_s']:5.0f}" for r in results))


if __name__ == "__main__":
    main()
