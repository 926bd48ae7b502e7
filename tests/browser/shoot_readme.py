"""Take the README's picture, docs/screenshot.png, as a user sees the page.

    .venv/bin/python tests/browser/shoot_readme.py [path]

Starts the app (3D view on) on a free port, opens the Stanford arm in headless chromium at
1400×900 (WebGL by SwiftShader), analyses its default motion at ε = 0.01, closes viser's
"software WebGL" notice (a browser with a GPU shows none), waits for the 3D view to draw
the motion, moves it to t = 1.2 s, scrolls the tabs to the top and saves the page's
viewport to ``path`` (default docs/screenshot.png).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for conftest's helpers

ROOT = Path(__file__).resolve().parents[2]


def main(path: Path = ROOT / "docs" / "screenshot.png") -> None:
    from conftest import launch_chromium, serving
    from pagelog import close_webgl_notice
    from playwright.sync_api import sync_playwright

    from app.server import create_app
    from app.web.settings import Settings

    app = create_app(Settings(data_dir=tempfile.mkdtemp()))
    with serving(app) as base, sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        page = browser.new_context(viewport={"width": 1400, "height": 900}).new_page()
        page.goto(f"{base}/?arm=stanford")
        page.wait_for_function(
            "() => (window.termscope.state.done || '').startsWith('Stanford')",
            timeout=120_000)
        page.click("nav.tabs button[data-tab='analysis']")
        page.evaluate("window.termscope.set({threshold: 0.01})")
        page.click("#run-significance")
        page.wait_for_selector("#plot-F1 .main-svg", timeout=120_000)
        page.wait_for_selector("#ranking tbody tr", timeout=120_000)
        close_webgl_notice(page, wait=30)
        # the tabs at the top (the 3D view is sticky): the plots and tables in sight
        page.evaluate("""() => {
            document.querySelector('nav.tabs').scrollIntoView({block: 'start'});
            window.scrollBy(0, -document.querySelector('header.top').offsetHeight - 8);
            window.termscope.state.view?.seekTime(1.2);  // the arm mid-motion, bars drawn
        }""")
        page.mouse.move(700, 30)  # off the plots: no Plotly toolbar in the picture
        page.wait_for_timeout(4000)  # swiftshader draws the motion's first frame slowly
        page.screenshot(path=str(path))
        browser.close()
    print(f"wrote {path}")


if __name__ == "__main__":
    main(*(Path(arg) for arg in sys.argv[1:2]))
