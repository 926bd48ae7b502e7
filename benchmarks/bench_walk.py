"""A request's walk through the code: the modules and functions of ``app`` one warm
``POST /api/significance`` calls (PUMA 560, 500 samples, the page's form, model cached, a
motion not asked before), traced with ``sys.setprofile`` in every thread of this process
(comprehensions counted as functions). docs/architecture.md, "A request's walk", has the
figures before and after issue 21.

    .venv/bin/python -m benchmarks.run walk
"""

from __future__ import annotations

import asyncio
import sys
import tempfile
import threading
from pathlib import Path
from types import FrameType
from typing import Any

import httpx

from app.server import create_app
from tests.web.helpers import make_settings

_calls: dict[str, set[str]] = {}
_tracing = False


def _profile(frame: FrameType, event: str, arg: Any) -> None:
    if _tracing and event == "call":
        module = frame.f_globals.get("__name__", "")
        if module.startswith("app."):
            _calls.setdefault(module, set()).add(frame.f_code.co_name)


async def _walk(data_dir: str) -> None:
    global _tracing
    app = create_app(make_settings(Path(data_dir)))
    motion = {"type": "quintic", "from": "zero", "to": "qr", "duration": 2, "samples": 500}
    body = {"arm": "puma560", "motion": motion, "series": "base64"}
    try:
        async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app),
                                     base_url="http://127.0.0.1") as client:
            (await client.post("/api/significance", json=body)).raise_for_status()  # derived
            motion["duration"] = 2.5
            _tracing = True
            answer = await client.post("/api/significance", json=body)
            _tracing = False
            answer.raise_for_status()
    finally:
        app.state.pool.stop()


def main() -> None:
    sys.setprofile(_profile)
    threading.setprofile(_profile)  # the analysis thread, started after this
    try:
        with tempfile.TemporaryDirectory(prefix="termscope-walk-") as data_dir:
            asyncio.run(_walk(data_dir))
    finally:
        sys.setprofile(None)
        threading.setprofile(None)  # type: ignore[arg-type]
    web = [module for module in _calls if module.startswith("app.web")]
    print(f"POST /api/significance, warm: {len(_calls)} modules of app ({len(web)} of app.web), "
          f"{sum(map(len, _calls.values()))} functions:")
    for module in sorted(_calls):
        print(f"  {module:34s} {len(_calls[module]):3d}  {', '.join(sorted(_calls[module]))}")


if __name__ == "__main__":
    main()
