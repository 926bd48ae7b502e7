"""The page's 3D view when its session is not there: on a server without the view
(TERMSCOPE_VIEW=0, no view process behind it) the 3D panel says so in one line and the rest
of the page works; a session that went away (the view process that held it restarted) is
replaced by a new one, which gets the arm again (docs/deployment.md, section 3)."""

from __future__ import annotations

import os
import signal

import httpx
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


@pytest.mark.webgl
def test_a_lost_session_is_replaced_and_gets_the_arm_again(browser, live_server) -> None:
    page = browser.new_context(viewport={"width": 1400, "height": 900}).new_page()
    problems: list[str] = []
    page.on("pageerror", lambda error: problems.append(str(error)))
    page.goto(f"{live_server}/?arm=stanford")
    page.wait_for_selector("body[data-ready='1']", timeout=60_000)
    page.wait_for_function("() => document.querySelector('#view3d').dataset.title",
                           timeout=60_000)
    lost = page.get_attribute("#viser-frame", "data-session")
    # what a restart of the view process does to the page's session: it is no more
    assert httpx.delete(f"{live_server}/api/view/sessions/{lost}").status_code == 204
    page.select_option("#arm-select", "puma560")  # the page sends the view the new arm
    page.wait_for_function("lost => document.querySelector('#viser-frame').dataset.session"
                           " !== lost", arg=lost, timeout=60_000)
    sid = page.get_attribute("#viser-frame", "data-session")
    state = httpx.get(f"{live_server}/api/view/sessions/{sid}").json()
    assert state["title"] == "PUMA 560"
    assert page.evaluate("() => sessionStorage.getItem('termscope.view.v1')") == sid
    page.wait_for_function("() => document.querySelector('#view3d').dataset.title"
                           " === 'PUMA 560'", timeout=30_000)
    assert problems == []
