"""The threshold slider's first steps after an analysis, alone, optionally traced.

The slider part of ``bench_page`` without the arm picks before it: a `termscope serve` (3D
view on), the Stanford page opened in a fresh profile, the 3D view given ``--pre`` ms to
connect and draw (the benchmark's picks give it a minute), the analysis run, then five slider
steps timed as ``bench_page.SLIDE`` times them. ``--trace FILE`` records a Chrome trace of the
first step, or of step ``--trace-step`` (the GPU process's categories too: what its frame swap
waited for);
``--hide-view`` hides the 3D view's frame before the analysis (it then renders nothing), to
tell the view's cost from the page's. Prints each run's steps with the load average.

    PYTHONPATH=$PWD .venv/bin/python -m benchmarks.trace_slider [--runs 2] [--pre 20000]
        [--trace first-step.json] [--hide-view]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import tempfile
import time

from benchmarks.bench_page import CHROMIUM_ARGS, SLIDE, VIEWPORT, ZERO_MAP_OF
from tests.web.helpers import free_port, start_server

TRACE_CATEGORIES = ["devtools.timeline", "viz", "gpu", "cc", "toplevel", "blink", "v8.execute",
                    "gpu.angle", "disabled-by-default-gpu.service",
                    "disabled-by-default-gpu.decoder",
                    "disabled-by-default-devtools.timeline.frame"]
STEPS = [40, 30, 20, 60, 70]
TIMEOUT_MS = 300_000


def run(browser: object, base: str, *, pre_ms: int, hide_view: bool,
        trace: str | None, trace_step: int = 0) -> tuple[float, list[int]]:
    """One fresh page: (seconds the analysis took, ms per slider step)."""
    context = browser.new_context(viewport=VIEWPORT)  # type: ignore[attr-defined]
    try:
        page = context.new_page()
        page.goto(f"{base}/?arm=stanford")
        page.wait_for_function(ZERO_MAP_OF, arg="Stanford arm", polling="raf",
                               timeout=TIMEOUT_MS)
        page.wait_for_function("() => (window.termscope.state.done || '')"
                               ".startsWith('Stanford')", timeout=TIMEOUT_MS)
        page.wait_for_timeout(pre_ms)
        if hide_view:
            page.evaluate("document.querySelector('#viser-frame').style.visibility = 'hidden'")
        page.click("nav.tabs [data-tab='analysis']")
        began = time.monotonic()
        page.click("#run-significance")
        page.wait_for_selector("#plot-F1 .main-svg", timeout=TIMEOUT_MS)
        analysed = time.monotonic() - began
        page.wait_for_timeout(500)  # as bench_page
        steps = []
        for value in STEPS:
            if trace and len(steps) == trace_step:
                browser.start_tracing(page=page, path=trace,  # type: ignore[attr-defined]
                                      categories=TRACE_CATEGORIES)
            shown, _calls = page.evaluate(SLIDE, value)
            if trace and len(steps) == trace_step:
                browser.stop_tracing()  # type: ignore[attr-defined]
            steps.append(round(shown))
            page.wait_for_function("() => !document.querySelector('#ranking-box.stale')",
                                   timeout=TIMEOUT_MS)
            page.wait_for_timeout(300)
        return analysed, steps
    finally:
        context.close()


def main() -> None:
    from playwright.sync_api import sync_playwright

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--pre", type=int, default=20_000, help="ms for the 3D view to settle")
    parser.add_argument("--trace", help="a Chrome trace of the last run's first step")
    parser.add_argument("--trace-step", type=int, default=0,
                        help="which step to trace (0: the first after the analysis)")
    parser.add_argument("--hide-view", action="store_true")
    args = parser.parse_args()
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="termscope-trace-slider-") as data_dir:
        server = start_server(data_dir, port, TERMSCOPE_VIEW="1", TERMSCOPE_WARM_LIBRARY="1")
        try:
            with sync_playwright() as playwright:
                browser = playwright.chromium.launch(executable_path=shutil.which("chromium"),
                                                     headless=True, args=CHROMIUM_ARGS)
                for index in range(args.runs):
                    load = os.getloadavg()[0]
                    last = index == args.runs - 1
                    analysed, steps = run(browser, f"http://127.0.0.1:{port}", pre_ms=args.pre,
                                          hide_view=args.hide_view,
                                          trace=args.trace if last else None,
                                          trace_step=args.trace_step)
                    print(f"run {index + 1}: analysis {analysed:.2f} s; slider steps "
                          f"{', '.join(map(str, steps))} ms (the first after the analysis "
                          f"first); load average {load:.1f} at its start, "
                          f"{os.getloadavg()[0]:.1f} at its end", flush=True)
                browser.close()
        finally:
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)


if __name__ == "__main__":
    main()
