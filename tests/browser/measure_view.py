"""Measure the 3D view: scene updates per second per browser and their Python cost.

    .venv/bin/python tests/browser/measure_view.py [browsers] [seconds]

Starts the app on a free port, opens ``browsers`` headless chromium contexts on the Stanford
arm, runs a significance analysis in each (300 samples over 2 s), plays them all for
``seconds`` and prints, per browser, the scene updates the server sent per second, and the
mean Python time of one update (ArmScene.show: one atomic batch of property updates).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for conftest's helpers


def main(browsers: int = 1, seconds: float = 5.0) -> None:
    import tempfile

    from conftest import launch_chromium, serving
    from playwright.sync_api import sync_playwright

    from app.server import create_app
    from app.web.settings import Settings

    app = create_app(Settings(data_dir=tempfile.mkdtemp()))
    with serving(app) as base, sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        pages = []
        received: list[list[float]] = []
        for _ in range(browsers):
            page = browser.new_context(viewport={"width": 1600, "height": 1000}).new_page()
            times: list[float] = []
            received.append(times)
            page.on("websocket", lambda ws, times=times: ws.on(
                "framereceived", lambda _frame: times.append(time.monotonic())))
            page.goto(f"{base}/?arm=stanford")
            page.wait_for_function(
                "() => (window.termscope.state.done || '').startsWith('Stanford')",
                timeout=120_000)
            page.click("nav.tabs button[data-tab='analysis']")
            page.click("#run-significance")
            page.wait_for_selector("#plot-F1 .main-svg", timeout=120_000)
            pages.append(page)
        ids = [page.get_attribute("#viser-frame", "data-session") for page in pages]
        state = lambda sid: httpx.get(f"{base}/api/view/sessions/{sid}").json()
        while not all(state(sid)["drawn"] and state(sid)["samples"] == 300 for sid in ids):
            time.sleep(0.2)
        before = {sid: state(sid)["frames"] for sid in ids}
        stats0 = httpx.get(f"{base}/api/view/stats").json()
        for page in pages:
            page.click("#play")
        began = time.monotonic()
        while time.monotonic() - began < seconds:
            pages[0].wait_for_timeout(100)  # let Playwright deliver websocket events
        ended = time.monotonic()
        after = {sid: state(sid)["frames"] for sid in ids}
        stats1 = httpx.get(f"{base}/api/view/stats").json()
        for index, sid in enumerate(ids):
            got = sum(1 for stamp in received[index] if began <= stamp <= ended)
            print(f"browser {index + 1}: {(after[sid] - before[sid]) / seconds:.1f} scene "
                  f"updates/s sent, {got / (ended - began):.1f} websocket messages/s received")
        frames = stats1["frames"] - stats0["frames"]
        print(f"mean Python cost of one scene update (all sessions): "
              f"{stats1['mean_update_ms']:.3f} ms over {stats1['frames']} updates "
              f"({frames} during playback)")
        browser.close()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1,
         float(sys.argv[2]) if len(sys.argv) > 2 else 5.0)
