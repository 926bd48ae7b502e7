"""The page on a server without the 3D view (TERMSCOPE_VIEW=0, no view process behind it):
/api/view answers 404, the 3D panel says so in one line, and the rest of the page works."""

from __future__ import annotations

import os
import signal

import pytest

from tests.web.helpers import free_port, start_server

pytestmark = pytest.mark.browser


def test_the_page_says_no_3d_view_and_works_on(browser, tmp_path) -> None:
    port = free_port()
    server = start_server(tmp_path, port)  # TERMSCOPE_VIEW=0, as the helper starts it
    try:
        page = browser.new_context(viewport={"width": 1400, "height": 900}).new_page()
        problems: list[str] = []
        console: list[str] = []
        page.on("pageerror", lambda error: problems.append(str(error)))
        page.on("console", lambda message: console.append(message.text)
                if message.type in {"error", "warning"} else None)
        page.goto(f"http://127.0.0.1:{port}/?arm=stanford")
        page.wait_for_selector("body[data-ready='1']", timeout=60_000)
        page.wait_for_selector("#view-unavailable", timeout=30_000)
        assert page.inner_text("#view-unavailable") == "No 3D view on this server."
        assert page.locator("#viser-frame").count() == 0
        page.click("nav.tabs button[data-tab='analysis']")
        page.click("#run-significance")
        page.wait_for_selector("#plot-F1 .main-svg", timeout=90_000)  # the analysis still runs
        page.wait_for_selector("#ranking tbody tr")
        assert problems == []
        # the browser's own line for the one 404 (POST /api/view/sessions), nothing else
        assert len(console) <= 1 and all("404" in line for line in console), console
    finally:
        os.killpg(server.pid, signal.SIGKILL)
        server.wait(timeout=30)
