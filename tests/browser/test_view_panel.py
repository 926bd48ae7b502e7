"""Viser's own panel covers nothing of the arm, and the camera frames the
whole arm, at every pose and along the motion, in the page at 1400×900 and at 800 px.

The arm's box on screen is measured on a screenshot of the 3D view: the pixels of the arm's
own colours (the dark links, base and centres of mass, the label text, the coloured bars and
frame axes), not the light grey floor grid. viser's panel is whatever of its three layouts is
on screen (the bottom sheet of a narrow view, the floating window or its minimised bar of a
wide one), found by the connection status it always shows.

Screenshots: artifacts/browser/view-panel-<width>-<pose>.png.
"""

from __future__ import annotations

import time

import httpx
import numpy as np
import pytest
from pagelog import close_webgl_notice
from viewshot import changed, settled_view

pytestmark = pytest.mark.browser

PANEL_BOXES = """() => {
    // every layout of viser's control panel, and the box of its connection status
    const shown = (e) => { const r = e.getBoundingClientRect(); const s = getComputedStyle(e);
        return r.width > 0 && r.height > 0 && s.display !== 'none' && s.visibility !== 'hidden'; };
    const boxes = [...document.querySelectorAll(
        "[data-floating-window], [data-dock-bar], .mantine-Paper-root")].filter(shown);
    const status = [...document.querySelectorAll('body *')].filter(
        (e) => e.children.length === 0 && /^(Connected|Connecting…?|Disconnected)$/.test(
            e.textContent.trim()) && shown(e));
    return [...boxes, ...status].map((e) => { const r = e.getBoundingClientRect();
        return [r.left, r.top, r.right, r.bottom, e.className && String(e.className)]; });
}"""


def arm_box(image: np.ndarray) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) of the arm's pixels: dark (links, base, centres of mass,
    label text: every channel below 125; the grid's darkest lines are 140 grey) or coloured
    (bars, frame axes: channels 70 apart); rows and columns with a few stray pixels dropped."""
    dark = image.max(axis=2) < 125
    coloured = image.max(axis=2) - image.min(axis=2) > 70
    mask = dark | coloured
    rows = np.flatnonzero(mask.sum(axis=1) >= 2)
    cols = np.flatnonzero(mask.sum(axis=0) >= 2)
    assert rows.size and cols.size, "no arm drawn in the 3D view"
    return int(cols.min()), int(rows.min()), int(cols.max()), int(rows.max())


def overlaps(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def session_state(base: str, sid: str) -> dict:
    return httpx.get(f"{base}/api/view/sessions/{sid}").json()


def wait_version(base: str, sid: str, version: int, samples: int | None = None) -> None:
    """Until the session is past ``version`` and its viser client has drawn it."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        state = session_state(base, sid)
        if state["version"] > version and state["drawn"] >= 1 and (
                samples is None or state["samples"] == samples):
            return
        time.sleep(0.2)
    raise AssertionError(f"the 3D view never drew version {version + 1}: {state}")


def check_view(page, artifacts, name: str, before: np.ndarray | None = None) -> np.ndarray:
    """The arm inside the view with a margin, and no panel of viser's over it; the view's
    shot, which is the ``before`` of the next check: that check's shot waits until the view
    differs from it (the new pose drawn), as well as until the view is still."""
    close_webgl_notice(page, wait=0 if before is not None else 5)  # shown once, at the start
    # swiftshader renders slowly
    shot = settled_view(page, artifacts / f"{name}.png",
                        ok=None if before is None else lambda image: changed(image, before) > 0)
    image = shot[2:-2, 2:-2]
    height, width = image.shape[:2]
    left, top, right, bottom = box = arm_box(image)
    assert left > 3 and top > 3 and right < width - 4 and bottom < height - 4, (
        f"{name}: the arm {box} touches the edge of the {width}×{height} view")
    assert (right - left) * (bottom - top) > 0.04 * width * height, f"{name}: the arm is tiny"
    # panel boxes are in the frame's own coordinates: x there is column x + 1 of the
    # screenshot (the frame's 1 px border), x - 1 of the cropped image
    viser = next(f for f in page.frames if "/viser/" in f.url)
    panels = viser.evaluate(PANEL_BOXES)
    for panel in panels:
        shifted = (panel[0] - 1, panel[1] - 1, panel[2] - 1, panel[3] - 1)
        assert not overlaps(shifted, box), f"{name}: viser's panel {panel} covers the arm {box}"
    # and none of it is on screen at all: the page has the view's controls and legend
    assert panels == [], f"{name}: viser's panel is shown: {panels}"
    return shot


@pytest.mark.parametrize("width", [1400, 800])
@pytest.mark.webgl
def test_viser_panel_never_covers_the_arm(browser, live_server, artifacts, width) -> None:
    ctx = browser.new_context(viewport={"width": width, "height": 900})
    try:
        page = ctx.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(f"{live_server}/?arm=stanford")
        page.wait_for_selector("body[data-ready='1']", timeout=30_000)
        page.wait_for_function("() => (window.termscope.state.done || '').startsWith('Stanford')",
                               timeout=120_000)
        sid = page.get_attribute("#viser-frame", "data-session")
        # the view on screen, as a user looks at it: at 800 px the layout stacks and it is
        # below the left column, and Chrome runs no animation frames in an off-screen
        # cross-origin frame (the sandboxed viser frame's origin is opaque), so viser's
        # client does not connect until it is scrolled to
        page.locator("#viser-frame").scroll_into_view_if_needed()
        deadline = time.monotonic() + 60
        while not session_state(live_server, sid)["drawn"]:
            assert time.monotonic() < deadline, "viser's client never drew the arm"
            time.sleep(0.2)
        # the page names what the view shows (viser's panel, which did, is hidden)
        page.wait_for_function("() => document.querySelector('#view-title').textContent"
                               ".startsWith('Stanford arm')")
        arm = httpx.get(f"{live_server}/api/arms/stanford").json()
        shot = None
        for pose in arm["poses"]:  # every named pose, one after another in the same view
            version = session_state(live_server, sid)["version"]
            answer = httpx.put(f"{live_server}/api/view/sessions/{sid}",
                               json={"arm": "stanford", "pose": pose})
            assert answer.status_code == 200, answer.text
            wait_version(live_server, sid, version)
            shot = check_view(page, artifacts, f"view-panel-{width}-{pose}", shot)
        # the analysed motion, half-way: its labels carry the term values
        version = session_state(live_server, sid)["version"]
        page.click("nav.tabs [data-tab='analysis']")
        page.click("#run-significance")
        page.wait_for_selector("#plot-F1 .main-svg", timeout=120_000)
        wait_version(live_server, sid, version, samples=300)
        page.locator("#scrub").fill("500")
        page.wait_for_function("() => document.querySelector('#view-title').textContent"
                               " === 'Stanford arm: the motion, 300 samples'")
        check_view(page, artifacts, f"view-panel-{width}-motion", shot)
        assert not errors
    finally:
        ctx.close()
