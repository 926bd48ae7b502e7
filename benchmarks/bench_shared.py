"""Shared-state benchmarks: what a model costs in Redis against deriving it.

For each library arm's symbolic model: the derivation's time, the size of its Redis entry
(app/dynamics/serialize.py: a node table, JSON, zlib) and the time to encode it and to decode
it; then, against a redis-server started here on a loopback port (Debian's package, as the
tests start it), the time another instance takes to get it (GET + decode) and to get a
1 MB answer. Also how long starting PostgreSQL (initdb + start, and a restart after kill -9)
and Redis takes, as the test suite does once per session (tests/services.py).

    .venv/bin/python -m benchmarks.run shared
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from benchmarks.timing import timed

ROOT = Path(__file__).resolve().parents[1]
ARMS = ["planar_2r", "scara", "stanford", "puma560", "iiwa7"]


def main() -> None:
    from app.arm_files import load_arm
    from app.dynamics.model import derive
    from app.dynamics.serialize import dumps, loads

    sys.path.insert(0, str(ROOT / "tests"))
    import services  # the suite's own server starter

    print(f"shared state (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    blobs = {}
    for name in ARMS:
        arm = load_arm(name)
        derived, _ = timed(lambda arm=arm: derive(arm, "symbolic"), 3)
        model = derive(arm, "symbolic")
        blob = dumps(model)
        blobs[name] = blob
        encode, _ = timed(lambda model=model: dumps(model), 3)
        decode, _ = timed(lambda blob=blob: loads(blob), 3)
        print(f"  {name:10s} derive {derived * 1e3:8.1f} ms   entry {len(blob) / 1e3:7.1f} kB"
              f"   encode {encode * 1e3:6.1f} ms   decode {decode * 1e3:6.1f} ms")
    try:
        postgres = services.PostgresServer.create()
    except services.ServiceError as error:
        print(f"  PostgreSQL: not measured ({error})")
    else:
        try:
            postgres.kill()
            restart, _ = timed(postgres.start, 1)
            print(f"  PostgreSQL: initdb + start {postgres.start_seconds:.2f} s, "
                  f"restart after kill -9 {restart:.2f} s")
        finally:
            postgres.remove()
    try:
        redis_server = services.RedisServer.create()
    except services.ServiceError as error:
        print(f"  Redis: not measured ({error})")
        return
    try:
        from app.web.cache import ANSWER, MODEL, RedisStore

        print(f"  Redis: start {redis_server.start_seconds:.2f} s")
        store = RedisStore(redis_server.url)
        for name, blob in blobs.items():
            store.put(MODEL, name, blob)
        store.put(ANSWER, "answer", bytes(1_000_000))
        store.drain()
        for name in ("stanford", "puma560", "iiwa7"):
            fetched, _ = timed(lambda name=name: loads(store.get(MODEL, name)), 5)
            print(f"  {name:10s} from Redis (GET + decode) {fetched * 1e3:6.1f} ms")
        answer, _ = timed(lambda: store.get(ANSWER, "answer"), 5)
        print(f"  a 1 MB answer from Redis {answer * 1e3:.2f} ms")
        store.close()
    finally:
        redis_server.remove()
