"""Equations collected as the paper writes them, and reports that are the page: Stanford's D11
collected on the parameters reads without sideways scrolling at 1400 and 800 px, with its
left-hand side, a toggle to one term per monomial and the symbol key, its copied LaTeX with the
left-hand side and the screen's symbols; a plot downloads as SVG and PNG; a report saved from the
page draws its plots with the page's own plot code (the same traces, names, colours and dashes,
the same titles); axe-core finds no serious or critical violation on a saved report.

Screenshots go to artifacts/browser/equations-*.png and report-*.png (git-ignored).
"""

from __future__ import annotations

import struct
from pathlib import Path
from xml.etree import ElementTree

import httpx
import pytest
from test_lesson import axe_violations, open_page, run_analysis

pytestmark = pytest.mark.browser

SIDEWAYS = """id => { const box = document.getElementById(id);
    const groups = [...box.querySelectorAll('.group')];
    return {scroll: box.scrollWidth, width: box.clientWidth, form: box.dataset.form || 'terms',
            terms: Number(box.dataset.terms), groups: groups.length,
            widest: Math.max(0, ...groups.map(g => g.getBoundingClientRect().right)),
            right: box.getBoundingClientRect().right,
            lines: new Set(groups.map(g => Math.round(g.getBoundingClientRect().top))).size}; }"""

TRACES = """id => { const div = document.getElementById(id);
    return {title: div.layout.title.text,
            traces: div.data.map(d => [d.name, d.line && d.line.color, d.line && d.line.dash || '',
                                       d.yaxis || 'y', d.y.length])}; }"""


@pytest.mark.parametrize("width", [1400, 800])
def test_collected_d11_reads_without_sideways_scrolling(browser, live_server, artifacts, width):
    ctx = browser.new_context(viewport={"width": width, "height": 900})
    ctx.grant_permissions(["clipboard-read", "clipboard-write"], origin=live_server)
    ctx.route("**/viser/**", lambda route: route.abort())
    try:
        page = open_page(ctx, live_server, "stanford")
        assert page.input_value("#mode-select") == "symbolic"  # the page's default mode
        page.click("#grid-dij .cell[data-name='D11']")
        page.wait_for_selector("#math-exact[data-form='collected']", timeout=60_000)
        served = httpx.post(f"{live_server}/api/expressions", json={
            "arm": "stanford", "mode": "symbolic", "functions": ["D11"]}).json()["D11"]
        box = page.evaluate(SIDEWAYS, "math-exact")
        # one group per parameter monomial, as served; broken across lines, never sideways
        assert box["form"] == "collected" and box["terms"] == served["collected"]["terms"]
        assert box["groups"] == len(served["collected"]["groups"]) and box["lines"] > 2
        assert box["scroll"] <= box["width"] + 1 and box["widest"] <= box["right"] + 1, box
        assert page.text_content("#math-exact .lhs").replace(" ", "") == "D11="
        # a group of several terms wraps as one unit: "J_xx5 (2 − S₂² …)" starts a group
        group = page.locator("#math-exact .group.wrapped").filter(
            has=page.locator("[data-symbol='Jxx5']")).first
        assert group.locator(".term").count() > 3
        # the screen writes J_{5,xx} and m z̄_5 as the copied LaTeX does, which has its
        # left-hand side
        shown = page.text_content("#math-exact")
        assert "J5,xx" in shown and "Jxx" not in shown and "mz\u03045" in shown
        page.click("#equation-exact .copy-latex")
        copied = page.evaluate("() => navigator.clipboard.readText()")
        assert copied.startswith("D_{11} = ") and "J_{5,xx}" in copied
        assert "m\\bar{z}_{5}" in copied and "Jxx" not in copied
        # the symbol key is kept, and explains a symbol of the collected form on hover
        page.hover("#math-exact [data-symbol='mz5']")
        page.wait_for_selector("#symbol-tip:not([hidden])")
        assert "first moment" in page.inner_text("#symbol-tip")
        assert page.locator("#symbol-key tr[data-symbol='Jxx5']").count() == 1
        page.locator("#equation-exact").scroll_into_view_if_needed()
        page.screenshot(path=str(artifacts / f"equations-collected-{width}.png"))
        # the toggle: one term per monomial (the expanded form), still no sideways scrolling
        page.check("#equation-form input[value='terms']")
        page.wait_for_function("() => !document.getElementById('math-exact').dataset.form")
        terms = page.evaluate(SIDEWAYS, "math-exact")
        assert terms["terms"] > box["terms"] and terms["scroll"] <= terms["width"] + 1, terms
        # kept for the next function, and back
        page.select_option("#function-select", "D12")
        page.wait_for_selector("#equation-exact[data-function='D12'] #math-exact")
        assert page.get_attribute("#math-exact", "data-form") is None
        page.check("#equation-form input[value='collected']")
        page.wait_for_selector("#math-exact[data-form='collected']")
        assert not page.errors
    finally:
        ctx.close()


def test_a_saved_report_plots_what_the_page_plots(browser, live_server, artifacts):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, accept_downloads=True)
    ctx.route("**/viser/**", lambda route: route.abort())
    try:
        page = open_page(ctx, live_server, "stanford")
        run_analysis(page)
        page.wait_for_selector("#plot-F6 .main-svg")
        drawn = {j: page.evaluate(TRACES, f"plot-F{j}") for j in range(1, 7)}
        # every plot downloads for a slide: an SVG that parses, a PNG at twice the pixels
        for kind in ("SVG", "PNG"):
            page.hover("#plot-F1")
            with page.expect_download() as download:
                page.click(f"#plot-F1 .modebar-btn[data-title^='download the plot as {kind}']")
            assert download.value.suggested_filename == f"termscope-F1.{kind.lower()}"
            data = Path(download.value.path()).read_bytes()
            if kind == "SVG":
                svg = ElementTree.fromstring(data)
                assert svg.tag.endswith("svg") and len(data) > 5_000
                assert "F1 vs F̂" in "".join(svg.itertext())  # the title is drawn in it
            else:
                assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5_000
                width, height = struct.unpack(">II", data[16:24])  # IHDR
                box = page.locator("#plot-F1").bounding_box()
                assert abs(width - 2 * box["width"]) <= 4 and height > 300, (width, height)
        page.click("#save-report")
        page.wait_for_selector("#permalink:not([hidden])", timeout=60_000)
        url = page.get_attribute("#permalink", "href")
        report = ctx.new_page()
        errors: list[str] = []
        report.on("pageerror", lambda error: errors.append(str(error)))
        report.goto(f"{live_server}{url}")
        report.wait_for_selector("#plot-F6 .main-svg", timeout=30_000)
        for joint in range(1, 7):
            # the same traces (names, colours, dashes for dropped kinds, |F − F̂| on the right
            # axis) and the same title (ε, terms kept, the measured error)
            assert report.evaluate(TRACES, f"plot-F{joint}") == drawn[joint], joint
        names = [t[0] for t in drawn[1]["traces"]]
        assert names[0] == "F1 exact" and "F̂1 simplified" in names and "|F1 − F̂1|" in names
        kinds = httpx.get(f"{live_server}/api/vocabulary").json()["term_kinds"]
        colours = {t[0].removesuffix(" (dropped)"): t[1] for t in drawn[3]["traces"]}
        assert all(colours[k["label"]] == k["colour"] for k in kinds if k["label"] in colours)
        assert drawn[3]["traces"][0][1] != kinds[0]["colour"]  # F3 in the page's ink
        assert "(N)" in report.evaluate("() => document.getElementById('plot-F3').layout"
                                        ".yaxis.title.text")  # joint 3 is prismatic
        # collected equations in the report too, MathML, wrapped to the page
        d11 = report.locator(".eq.collected[aria-label='D11']")
        assert d11.locator(".group").count() > 10
        width = report.evaluate("() => document.documentElement.scrollWidth")
        assert width <= 1400, width
        report.screenshot(path=str(artifacts / "report-stanford.png"), full_page=True)
        report.locator("#plot-F1").screenshot(path=str(artifacts / "report-plot-F1.png"))
        page.locator("#plot-F1").screenshot(path=str(artifacts / "page-plot-F1.png"))
        assert not errors and not page.errors
    finally:
        ctx.close()


def _saved_report(base: str) -> str:
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 2, "samples": 60}
    with httpx.Client(base_url=base, timeout=120) as client:
        significance = client.post("/api/significance", json={
            "arm": "stanford", "motion": motion, "threshold": 0.01}).json()
        significance.pop("q", None)
        speeds = client.post("/api/significance/speeds", json={
            "arm": "stanford", "motion": motion, "speeds": [0.1, 1, 3]}).json()
        saved = client.post("/api/reports", json={
            "title": "Stanford arm along a quintic motion", "arm": "stanford",
            "mode": "symbolic", "motion": motion, "thresholds": {"significance": 0.01},
            "results": {"significance": significance, "speeds": speeds}})
        assert saved.status_code == 201, saved.text
        return saved.json()["url"]


@pytest.mark.parametrize("standalone", [False, True])
def test_axe_finds_no_serious_violation_on_a_report(browser, live_server, artifacts, standalone):
    url = _saved_report(live_server) + ("?standalone=1" if standalone else "")
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    try:
        page = ctx.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(f"{live_server}{url}")
        page.wait_for_selector("#plot-speed-ratios .main-svg", timeout=30_000)
        found = axe_violations(page, live_server)
        (artifacts / f"report-axe{'-standalone' if standalone else ''}.txt").write_text(
            repr(found))
        assert not found, found
        assert not errors
    finally:
        ctx.close()


def test_the_function_list_offers_d11_when_none_is_picked(browser, live_server):
    """With no function picked the list says so, not "D11": a D11 shown as picked could not be
    picked (no change), and the first arrow key from it went to D12."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    ctx.route("**/viser/**", lambda route: route.abort())
    try:
        page = open_page(ctx, live_server, "puma560")
        page.click("nav.tabs button[data-tab='equations']")
        assert page.input_value("#function-select") == ""
        assert "Pick a function" in page.inner_text("#equation")
        page.focus("#function-select")
        page.keyboard.press("ArrowDown")  # the keyboard's way to the first function
        page.wait_for_selector("#equation-exact[data-function='D11']", timeout=60_000)
        assert page.input_value("#function-select") == "D11"
        assert not page.errors
    finally:
        ctx.close()
