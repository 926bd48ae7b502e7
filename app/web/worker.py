"""``termscope worker``: an RQ worker deriving for servers with ``TERMSCOPE_JOB_QUEUE=rq``
(app/web/queue.py), on the Redis of ``TERMSCOPE_REDIS_URL``."""

from __future__ import annotations

import sys

from pydantic import ValidationError

from app.web.queue import run_worker
from app.web.settings import Settings


def worker(*, burst: bool = False) -> int:
    """Run the worker until stopped (or, ``burst``, until the queue is empty); 2 with one line
    naming the setting when the settings are wrong."""
    try:
        settings = Settings()
    except ValidationError as error:
        first = error.errors()[0]
        name = "TERMSCOPE_" + "_".join(str(part) for part in first["loc"]).upper()
        print(f"termscope worker: setting {name}: {first['msg']}", file=sys.stderr)
        return 2
    if not settings.redis_url:
        print("termscope worker: TERMSCOPE_REDIS_URL is not set (the queue's Redis)",
              file=sys.stderr)
        return 2
    run_worker(settings.redis_url, burst=burst)
    return 0
