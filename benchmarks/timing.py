"""Timing helpers shared by the benchmark modules."""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable


def timed(function: Callable[[], object], repeat: int) -> tuple[float, float]:
    """(best, median) seconds of ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def verdict(ok: bool) -> str:
    """PASS or FAIL against a goal."""
    return "PASS" if ok else "FAIL"


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1
