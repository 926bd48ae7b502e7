"""Take the presentation-mode pictures of the Paper walk, docs/screenshots/present-*.png.

    .venv/bin/python tests/browser/shoot_present.py [arm] [folder]

Starts the app (3D view on) on a free port, opens ``arm`` (default stanford) in headless
chromium at 1920 × 1080 (WebGL by SwiftShader), enters presentation mode with the key P and
saves each step of the walk, paged with →, once its result is drawn, scrolled to its live
result (step 1: its claim, the equations; step 7: the worked derivation of D12). The arm's
motion is analysed first so the 3D view carries its labels.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for conftest's helpers

ROOT = Path(__file__).resolve().parents[2]


def main(arm: str = "stanford", folder: Path = ROOT / "docs" / "screenshots") -> None:
    from conftest import launch_chromium, serving
    from pagelog import close_webgl_notice
    from playwright.sync_api import sync_playwright

    from app.server import create_app
    from app.web.settings import Settings

    folder.mkdir(parents=True, exist_ok=True)
    app = create_app(Settings(data_dir=tempfile.mkdtemp()))
    with serving(app) as base, sync_playwright() as playwright:
        browser = launch_chromium(playwright)
        page = browser.new_context(viewport={"width": 1920, "height": 1080}).new_page()
        page.goto(f"{base}/?arm={arm}")
        page.wait_for_function("() => window.termscope.state.done", timeout=120_000)
        page.click("nav.tabs button[data-tab='analysis']")
        page.click("#run-significance")
        page.wait_for_selector("#ranking tbody tr", timeout=120_000)
        close_webgl_notice(page, wait=30)
        page.click("nav.tabs button[data-tab='paper']")
        page.keyboard.press("p")
        page.wait_for_function("() => document.body.classList.contains('presenting')")
        page.evaluate("window.termscope.state.view?.seekTime(1.2)")
        for step in range(1, 8):
            page.wait_for_selector(f"#paper-result-{step}[data-done='1']", timeout=180_000)
            if step > 1:  # the live result at the top of the screen, the claim above it
                page.evaluate("""n => { const step = document.querySelector(`#paper-step-${n}`);
                    step.scrollTop = step.querySelector('.computed').offsetTop
                        - step.offsetTop; }""", step)
            page.wait_for_timeout(3000 if step in (1, 6) else 1200)  # plots, the 3D frame
            page.screenshot(path=str(folder / f"present-{arm}-{step}.png"))
            page.keyboard.press("ArrowRight")
        browser.close()
    print(f"wrote {folder}/present-{arm}-*.png")


if __name__ == "__main__":
    main(*sys.argv[1:2], *(Path(arg) for arg in sys.argv[2:3]))
