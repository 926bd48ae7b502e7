"""Scripts the browser tests run in the page (shared by the test modules of this folder)."""

import time

from playwright.sync_api import expect

LOG_REQUESTS = """() => {
    window.requests = [];  // "fetch <path>" and "abort <path>", in order
    const fetch0 = window.fetch;
    window.fetch = (url, options = {}) => {
        window.requests.push(`fetch ${url}`);
        options.signal?.addEventListener('abort', () => window.requests.push(`abort ${url}`));
        return fetch0(url, options);
    };
}"""
"""Log every fetch and its abort in ``window.requests`` ("fetch <path>", "abort <path>")."""


def hold_first_request(page, pattern: str) -> list:
    """Keep the first request matching ``pattern`` in flight (never answered unless the test
    continues it) and let later ones through; the list holds the held route."""
    held: list = []

    def route(request_route) -> None:
        if held:
            request_route.continue_()
        else:
            held.append(request_route)

    page.route(pattern, route)
    return held


def close_webgl_notice(page, wait: float = 0.0) -> None:
    """Close viser's "Software WebGL rendering detected" notice in the page's 3D view (headless
    chromium renders WebGL in software; a browser with a GPU shows none), waiting up to
    ``wait`` seconds for it to appear."""
    frame = page.frame_locator("#viser-frame")
    notice = frame.get_by_text("Software WebGL rendering detected")
    deadline = time.monotonic() + wait
    while not notice.count() and time.monotonic() < deadline:
        page.wait_for_timeout(250)  # (not time.sleep: Playwright delivers events meanwhile)
    if notice.count():
        frame.locator(".mantine-Notification-closeButton, button[class*=close]").first.click()
        expect(notice).to_have_count(0, timeout=10_000)  # gone: its exit transition is over
