"""The page as a lecturer uses it: every library arm out of the box, results that
belong to the arm on screen, truthful progress, editing without dead ends, readable equations,
the zero map's legend, accessibility.

Screenshots go to artifacts/browser/lesson-*.png (git-ignored).
"""

from __future__ import annotations

import contextlib
import re
import time
from pathlib import Path

import httpx
import pytest
from pagelog import LOG_REQUESTS

pytestmark = pytest.mark.browser

ERRORS = ("#validation .error, #analysis-messages .error, #equation p.error, .field-error,"
          " [role=alert]")

SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")


def shown_number(text: str) -> float:
    """A number as the page writes it (format.js: U+2212 minus, "2.85 × 10⁻⁴")."""
    text = text.replace("\u2212", "-").strip()
    if " × 10" in text:
        mantissa, power = text.split(" × 10")
        return float(mantissa) * 10 ** int(power.translate(SUPERSCRIPTS))
    return float(text)


@pytest.fixture
def context(browser):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    ctx.route("**/viser/**", lambda route: route.abort())  # not about the 3D view: spare the CPU
    yield ctx
    ctx.close()


def open_page(context, base: str, arm: str | None = "stanford"):
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(f"{base}/?arm={arm}" if arm else f"{base}/")
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    page.errors = errors
    if arm:
        wait_derived(page, base, arm)
    return page


def wait_derived(page, base: str, arm: str) -> None:
    title = httpx.get(f"{base}/api/arms/{arm}").json()["name"]
    page.wait_for_function("title => (window.termscope.state.done || '').startsWith(title + '|')",
                           arg=title, timeout=120_000)


def shown_errors(page) -> list[str]:
    texts = page.eval_on_selector_all(
        ERRORS, "nodes => nodes.filter(n => n.offsetParent !== null).map(n => n.textContent)")
    return [t for t in texts if t.strip()]


def tab(page, name: str) -> None:
    page.click(f"nav.tabs [data-tab='{name}']")


def run_analysis(page) -> None:
    tab(page, "analysis")
    page.click("#run-significance")
    page.wait_for_selector("#plot-F1 .main-svg", timeout=120_000)
    page.wait_for_selector("#ranking tbody tr")


# -------------------------------------------------------------------------------- every arm works


def test_every_library_arm_runs_every_tabs_default_action(context, live_server, artifacts):
    arms = httpx.get(f"{live_server}/api/arms").json()
    assert len(arms) >= 7
    page = open_page(context, live_server, None)
    for entry in arms:
        name = entry["name"]
        arm = httpx.get(f"{live_server}/api/arms/{name}").json()
        poses = list(arm["poses"])
        page.select_option("#arm-select", name)
        wait_derived(page, live_server, name)
        # the default motion is the arm's own: its first pose to its second
        motion = page.evaluate("window.termscope.state.motion")
        assert [motion["from"], motion["to"]] == poses[:2], name
        tab(page, "analysis")
        assert page.input_value("[data-motion='from']") == poses[0]
        assert page.input_value("[data-motion='to']") == poses[1]
        # zero map
        tab(page, "zeros")
        page.wait_for_selector("#zeromap .cell")
        # equations: D11 exact and simplified
        page.click("#grid-dij .cell[data-name='D11']")
        page.wait_for_selector("#equation-exact[data-function='D11'] .math", timeout=60_000)
        page.wait_for_selector("#equation-simplified .math, #equation-simplified pre",
                               timeout=120_000)
        # significance along the default motion, and shares against speed
        run_analysis(page)
        page.wait_for_function("() => document.querySelectorAll('#plots .plot').length"
                               f" === {entry['n']}")
        page.click("#run-speeds")
        page.wait_for_selector("#plot-speeds .main-svg", timeout=120_000)
        # operation counts
        tab(page, "ops")
        page.wait_for_selector("#ops-exact tbody tr")
        # where the simplified closed form costs more than the exact Newton–Euler code (iiwa7
        # at ε = 0.01), the page says so beside the counts
        ops = page.evaluate("window.termscope.state.significance.report.simplified.ops")
        costlier = ops["exact_form"] == "rnea" and ops["simplified"]["mul"] > ops["exact"]["mul"]
        assert page.locator("#tab-ops [data-ops-note='costlier']").count() == costlier, name
        assert shown_errors(page) == [], name
        page.screenshot(path=str(artifacts / f"lesson-arm-{name}.png"))
    assert not page.errors


# ---------------------------------------------------------------------- results belong to the arm

class Holder:
    """Routes that keep matching requests in flight while ``on`` (never answered: the page's
    own abort is what ends them)."""

    def __init__(self, page, patterns):
        self.on = False
        self.held = []
        for pattern in patterns:
            page.route(pattern, self.handle)

    def handle(self, route):
        if self.on:
            self.held.append(route)
        else:
            route.continue_()


def stale_text(page, selector: str) -> str | None:
    return page.get_attribute(selector, "data-stale")


def test_results_always_belong_to_the_arm_on_screen(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    run_analysis(page)
    page.click("#run-speeds")
    page.wait_for_selector("#plot-speeds .main-svg", timeout=60_000)
    tab(page, "zeros")
    page.click("#grid-dij .cell[data-name='D22']")
    page.wait_for_selector("#equation-simplified .math", timeout=60_000)
    for selector in ("#zeromap", "#equation", "#plots", "#ranking-box", "#simplified",
                     "#speed-plot"):
        assert stale_text(page, selector) is None, selector
    page.evaluate(LOG_REQUESTS)
    hold = Holder(page, ["**/api/significance", "**/api/significance/speeds", "**/api/simplify",
                         "**/api/zeros", "**/api/derivations"])
    hold.on = True

    # a new motion: the plots and tables say they are for the previous one while it runs
    tab(page, "analysis")
    page.fill("[data-motion='duration']", "3")
    page.press("[data-motion='duration']", "Enter")
    page.wait_for_function("() => window.requests.includes('fetch /api/significance')")
    assert "previous motion" in stale_text(page, "#plots")
    assert "previous motion" in stale_text(page, "#ranking-box")
    page.click("#run-speeds")
    page.wait_for_function("() => window.requests.includes('fetch /api/significance/speeds')")
    page.screenshot(path=str(artifacts / "lesson-stale-motion.png"))

    # another arm: every request of the old one is aborted, every view cleared or marked
    page.select_option("#arm-select", "puma560")
    page.wait_for_function("() => window.requests.includes('fetch /api/zeros')", timeout=30_000)
    log = page.evaluate("window.requests")
    for path in ("/api/significance", "/api/significance/speeds", "/api/simplify"):
        assert f"abort {path}" in log, path
    assert "Stanford arm" in stale_text(page, "#zeromap")
    assert page.locator("#zeromap .cell").count() > 0  # still shown, marked
    assert page.locator("#plots .plot").count() == 0  # another arm's plots are cleared
    assert page.locator("#speed-plot .plot").count() == 0
    tab(page, "equations")
    # the equation is marked, or already fetched again for PUMA (its motion changed with the arm)
    switched = log.index("fetch /api/arms/puma560")
    assert ("Stanford arm" in (stale_text(page, "#equation") or "")
            or "fetch /api/expressions" in log[switched:])
    tab(page, "ops")
    assert page.locator("#ops-exact").count() == 0  # the old arm's counts are gone
    page.screenshot(path=str(artifacts / "lesson-stale-arm.png"))
    # and another before PUMA's zeros came in: PUMA's request is aborted in its turn
    page.select_option("#arm-select", "scara")
    page.wait_for_function("() => window.requests.includes('abort /api/zeros')", timeout=30_000)
    hold.on = False
    wait_derived(page, live_server, "scara")
    tab(page, "zeros")
    page.wait_for_function("() => !document.querySelector('#zeromap').dataset.stale",
                           timeout=30_000)
    tab(page, "equations")
    page.wait_for_selector("#equation-simplified .math", timeout=60_000)
    assert stale_text(page, "#equation") is None

    # an edit of the arm marks what was computed before it
    run_analysis(page)
    hold.on = True
    page.fill("[data-path='joints.1.mass']", "9")
    page.press("[data-path='joints.1.mass']", "Enter")
    page.wait_for_function("() => window.requests.filter(r => r === 'fetch /api/zeros')"
                           ".length >= 3", timeout=30_000)
    assert "before your edit" in stale_text(page, "#zeromap")
    assert "before your edit" in stale_text(page, "#plots")
    hold.on = False
    for route in hold.held:  # (already aborted by the page: nothing of them may be drawn)
        with contextlib.suppress(Exception):
            route.continue_()
    page.wait_for_function("() => !document.querySelector('#plots').dataset.stale"
                           " && !document.querySelector('#zeromap').dataset.stale", timeout=60_000)
    assert shown_errors(page) == []
    assert not page.errors


# ------------------------------------------------------------------ progress that tells the truth

SLOW_RESULT = """() => {  // the finished derivation's result is held until the test releases it
    // (a fixed delay raced the clicks below under the suite's load); the page records how long
    const fetch0 = window.fetch;
    let release = null;
    const held = new Promise(resolve => { release = resolve; });
    window.heldResult = { calledAt: null, releasedAt: null };
    window.releaseResult = () => { window.heldResult.releasedAt = performance.now(); release(); };
    window.fetch = (url, options = {}) => {
        if (!(/^\\/api\\/derivations\\/[^/]+$/.test(url) && (options.method || 'GET') === 'GET'))
            return fetch0(url, options);
        window.heldResult.calledAt ??= performance.now();
        return held.then(() => fetch0(url, options));
    };
}"""


def test_progress_shows_stages_and_the_total_the_user_waited(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    page.evaluate(SLOW_RESULT)
    began = time.monotonic()
    page.select_option("#arm-select", "planar_3r")
    # a clock that runs while the user waits
    clock = """least => { const m = /^deriving.*… ([0-9.]+) s$/.exec(
        document.querySelector('#status-text').textContent); return m && Number(m[1]) >= least; }"""
    page.wait_for_function(clock, arg=1.0, timeout=10_000)
    page.wait_for_function(clock, arg=1.5, timeout=10_000)
    page.click("#stages > summary")
    page.wait_for_selector("#stage-list li.current")
    page.screenshot(path=str(artifacts / "lesson-progress-running.png"))
    page.wait_for_function("window.heldResult.calledAt !== null")  # job done, its result held
    # held half a second: a slow step the page must name, ten times the tolerance below
    page.wait_for_timeout(500)
    page.evaluate("window.releaseResult()")
    wait_derived(page, live_server, "planar_3r")
    held = page.evaluate("(window.heldResult.releasedAt - window.heldResult.calledAt) / 1000")
    waited = time.monotonic() - began
    text = page.inner_text("#status-text")
    assert text.startswith("derived Planar 3R arm (symbolic) in ")
    total = float(text.split(" in ")[1].split(" s")[0])
    # waited also holds Playwright's round trips and wait_derived's polling after the page
    # finished (seconds under the suite's load); the page's total holds the time the result was held
    assert held <= total <= waited + 0.2 and total >= waited - 2.5, (held, total, waited)
    stages = page.eval_on_selector_all(
        "#stage-list li:not(.total):not(.hint)", """items => items.map(li =>
        [li.children[0].textContent, parseFloat(li.children[1].textContent)])""")
    labels = [label for label, _ in stages]
    assert labels[0] == "loading planar_3r" and labels[-1] == "drawing"
    assert "checking the arm" in labels
    # the slow step is named, with its time (the fetch held from its call to its release)
    fetching = [seconds for label, seconds in stages if label == "fetching the result"]
    assert fetching and max(fetching) >= held - 0.05, (stages, held)
    assert abs(sum(seconds for _, seconds in stages) - total) < 0.05 * len(stages)
    assert "on the server" in page.inner_text("#stage-list li.hint")
    shown_total = float(page.inner_text("#stage-list li.total").split("waited")[1].split(" s")[0])
    assert shown_total == total
    page.screenshot(path=str(artifacts / "lesson-progress-done.png"))
    assert not page.errors


# ---------------------------------------------------------------------- editing without dead ends


ZERO_COUNT = "Object.values(window.termscope.state.zeros).filter(z => z.zero).length"


def import_arm(page, name: str, arm: dict) -> None:
    import json

    page.set_input_files("#import", files=[{"name": name, "mimeType": "application/json",
                                            "buffer": json.dumps(arm).encode()}])


def test_an_imported_typo_is_shown_and_fixable_never_a_dead_end(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    assert page.get_attribute("#undo", "title") == "nothing to undo yet"
    stanford = page.evaluate(ZERO_COUNT)
    arm = httpx.get(f"{live_server}/api/arms/stanford").json()
    arm["name"] = "typo arm"
    arm["joints"][1]["alpah"] = "90deg"  # misspelt: alpha is missing, alpah unknown
    del arm["joints"][1]["alpha"]
    arm["joints"][3]["colour"] = "red"  # not a key of the format at all
    import_arm(page, "typo.json", arm)
    page.wait_for_selector("#unknown-keys li[data-path='joints.1.alpah']")
    panel = page.inner_text("#unknown-keys")
    assert "joint 2: alpah = 90deg" in panel and "did you mean alpha?" in panel
    assert "joint 4: colour = red" in panel
    # the server's refusal lands on the row of the key it names
    page.wait_for_selector("#unknown-keys li[data-path='joints.1.alpah'] .field-error",
                           timeout=30_000)
    assert "Extra inputs" in page.inner_text("li[data-path='joints.1.alpah'] .field-error")
    # and the analysis says why it cannot run, instead of doing nothing
    tab(page, "analysis")
    assert page.is_disabled("#run-significance")
    why = page.inner_text("#run-why")
    assert "not valid" in why
    assert page.get_attribute("#run-significance", "aria-describedby") == "run-why"
    page.locator("#editor-box").screenshot(path=str(artifacts / "lesson-import-typo.png"))
    page.click("[data-use='joints.1.alpah']")
    page.click("[data-remove='joints.3.colour']")
    page.wait_for_function("() => !document.querySelector('#unknown-keys')")
    assert page.input_value("[data-path='joints.1.alpha']") == "90"
    wait_derived_name = "() => (window.termscope.state.done || '').startsWith('typo arm|')"
    page.wait_for_function(wait_derived_name, timeout=60_000)
    assert page.is_enabled("#run-significance")
    assert page.inner_text("#run-why") == ""
    # the fixed arm has the Stanford arm's 35 zeros back (90deg exactly)
    page.wait_for_function("() => !document.querySelector('#zeromap').dataset.stale")
    zeros = page.evaluate(ZERO_COUNT)
    assert zeros == stanford
    assert not page.errors


def field_error_of(page, path: str) -> str | None:
    """The message shown beside the field data-path=path (in its own table cell)."""
    return page.evaluate("""path => {
        const note = document.querySelector(`.field-error[data-for="${path}"]`);
        return note ? note.textContent : null; }""", path)


def test_errors_sit_beside_the_field_they_name(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    # a prismatic limit in degrees: on the limit typed into, not on the joint's type box
    field = page.locator("[data-path='joints.2.limits.0']")
    field.fill("10deg")
    field.press("Enter")
    page.wait_for_selector(".field-error", timeout=30_000)
    assert "metres" in field_error_of(page, "joints.2.limits.0")
    assert "invalid" not in (page.get_attribute("[data-path='joints.2.type']", "class") or "")
    assert page.get_attribute("[data-path='joints.2.limits.0']", "aria-invalid") == "true"
    described = page.get_attribute("[data-path='joints.2.limits.0']", "aria-describedby")
    assert page.inner_text(f"#{described.split()[-1]}").startswith("limits:")
    page.locator("#editor-box").screenshot(path=str(artifacts / "lesson-error-limit.png"))
    page.click("#undo")
    page.wait_for_function("() => !document.querySelector('.field-error')", timeout=30_000)
    # a bad Izz: the inertia is refused as a whole, the message goes beside Izz (typed into)
    field = page.locator("[data-path='joints.1.inertia.zz']")
    field.fill("50")
    field.press("Enter")
    page.wait_for_selector(".field-error", timeout=30_000)
    assert "triangle" in field_error_of(page, "joints.1.inertia.zz")
    assert field_error_of(page, "joints.1.inertia.xx") is None
    # the list under the table names it too, and takes the focus there
    page.click("#validation button.link")
    assert page.evaluate("document.activeElement.dataset.path") == "joints.1.inertia.zz"
    page.click("#undo")
    page.wait_for_function("() => !document.querySelector('.field-error')", timeout=30_000)
    assert not page.errors


def test_an_angle_close_to_90_degrees_says_it_is_not_exact(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    zeros = page.evaluate(ZERO_COUNT)
    field = page.locator("[data-path='joints.1.alpha']")
    field.fill("1.5708rad")
    field.press("Enter")
    note = page.wait_for_selector(".field-note[data-for='joints.1.alpha']")
    assert note.inner_text().startswith("1.5708rad is not exactly 90°; the twist gets cos/sin"
                                        " symbols — write 90deg for the exact structure")
    described = page.get_attribute("[data-path='joints.1.alpha']", "aria-describedby")
    assert described == note.get_attribute("id")
    page.wait_for_function("n => Object.values(window.termscope.state.zeros || {})"
                           ".filter(z => z.zero).length !== n"
                           " && !document.querySelector('#zeromap').dataset.stale", arg=zeros,
                           timeout=60_000)
    page.locator("#editor-box").screenshot(path=str(artifacts / "lesson-angle-notice.png"))
    page.click("[data-fix='joints.1.alpha']")
    page.wait_for_function("() => !document.querySelector('.field-note')")
    assert page.evaluate("window.termscope.state.arm.joints[1].alpha") == page.evaluate("Math.PI/2")
    page.wait_for_function("n => !document.querySelector('#zeromap').dataset.stale"
                           " && Object.values(window.termscope.state.zeros || {})"
                           ".filter(z => z.zero).length === n", arg=zeros, timeout=60_000)
    # typed in degrees, exact: no notice
    field = page.locator("[data-path='joints.1.alpha']")
    field.fill("90")
    field.press("Enter")
    page.wait_for_timeout(300)
    assert page.locator(".field-note").count() == 0
    assert not page.errors


# ------------------------------------------------------------------- equations a student can read

NO_SIDEWAYS = """id => { const box = document.getElementById(id);
    return [box.scrollWidth, box.clientWidth, box.getBoundingClientRect().height,
            Number(box.dataset.terms)]; }"""


def test_equations_read_as_the_paper_writes_them(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford")
    page.click("#grid-dij .cell[data-name='D11']")
    page.wait_for_selector("#math-exact")
    page.wait_for_selector("#math-simplified", timeout=60_000)
    # the left-hand side, then the terms wrapped to the box: no sideways scrolling
    assert page.text_content("#math-exact .lhs").replace(" ", "") == "D11="
    scroll, width, height, terms = page.evaluate(NO_SIDEWAYS, "math-exact")
    assert terms > 20 and scroll <= width + 1 and height > 80, (scroll, width, height, terms)
    # a key for every symbol, with meaning and unit
    key = {row[0]: row[1:] for row in page.eval_on_selector_all(
        "#symbol-key tbody tr", "rows => rows.map(r => [r.dataset.symbol,"
        " ...[...r.children].map(c => c.textContent)])")}
    text = page.evaluate("window.termscope.state.model.functions.D11.expression")

    used = set(re.findall(r"[A-Za-z]+\d*", text))
    assert used <= set(key), used - set(key)
    assert key["S2"][1].startswith("sin θ₂") and key["S2"][2] == "–"
    assert "extension" in key["d3"][1] and key["d3"][2] == "m"  # joint 3 slides
    assert key["mz5"][2] == "kg·m" and key["Jxx5"][2] == "kg·m²"
    assert "second moment" in key["Jxx5"][1]
    assert shown_number(key["Jxx5"][3]) > 0  # this arm's value, as format.js writes it
    # and on hover
    page.hover("#math-exact [data-symbol='Jxx5']")
    page.wait_for_selector("#symbol-tip:not([hidden])")
    assert "second moment" in page.inner_text("#symbol-tip")
    assert "hover" in page.get_attribute("#symbol-key tr[data-symbol='Jxx5']", "class")
    # exact and simplified side by side, with the accuracy
    exact_box = page.locator("#math-numeric").bounding_box()
    simple_box = page.locator("#math-simplified").bounding_box()
    assert abs(exact_box["y"] - simple_box["y"]) < 2 and simple_box["x"] > exact_box["x"]
    assert re.search(r"accuracy \d+\.\d % of the peak \(target 95 %",
                     page.inner_text("#simplified-accuracy"))
    # one operation-count vocabulary, explained where counts appear
    forms = page.eval_on_selector_all("#ops-function tbody td:nth-child(2)",
                                      "cells => cells.map(c => c.textContent)")
    assert forms == ["expanded", "shared subexpressions"]
    forms = page.eval_on_selector_all("#ops-simplified-function tbody td:nth-child(2)",
                                      "cells => cells.map(c => c.textContent)")
    assert forms == ["generated code", "generated code"]
    line = page.inner_text("#tab-equations .ops-explained")
    assert "expanded:" in line and "shared subexpressions:" in line and "generated code:" in line
    page.locator("#tab-equations").screenshot(path=str(artifacts / "lesson-equation-stanford.png"))
    run_analysis(page)
    assert "generated code:" in page.inner_text("#simplified .ops-explained")
    tab(page, "ops")
    assert "shared subexpressions:" in page.inner_text("#tab-ops .ops-explained")
    # the PUMA's exact D11 (tens of thousands of pixels on one line before) wraps too
    page.select_option("#arm-select", "puma560")
    wait_derived(page, live_server, "puma560")
    tab(page, "equations")
    page.select_option("#function-select", "D11")
    page.wait_for_function("() => document.querySelector('#equation-exact[data-function=\"D11\"]"
                           " #math-exact') && !document.querySelector('#equation').dataset.stale")
    scroll, width, height, terms = page.evaluate(NO_SIDEWAYS, "math-exact")
    assert terms > 50 and scroll <= width + 1, (scroll, width, terms)
    page.wait_for_selector("#math-simplified", timeout=120_000)
    page.locator("#tab-equations").screenshot(path=str(artifacts / "lesson-equation-puma.png"))
    assert not page.errors


# -------------------------------------------------------------------------- the zero map's legend


def test_the_zero_map_legend_explains_each_colour(context, live_server, artifacts):
    vocabulary = httpx.get(f"{live_server}/api/vocabulary").json()
    page = open_page(context, live_server, "stanford")
    shown = set(page.eval_on_selector_all("#zeromap .cell", "cs => cs.map(c => c.dataset.shown)"))
    for entry in vocabulary["zero_classes"]:
        if entry["id"] in shown:  # on hover
            assert page.get_attribute(f"#zero-legend .key[data-class='{entry['id']}']",
                                      "title") == entry["description"]
    assert not page.is_visible("#zero-legend-help dl")
    page.click("#zero-legend-help > summary")
    listed = page.eval_on_selector_all("#zero-legend-help dd", "ds => ds.map(d => [d.dataset.class,"
                                       " d.textContent])")
    ids = [i for i, _ in listed]
    assert set(ids) == {e["id"] for e in vocabulary["zero_classes"] + vocabulary["overlay"]}
    assert set(ids[:len(shown)]) == shown  # this map's classes first
    for entry in vocabulary["zero_classes"]:
        assert dict(listed)[entry["id"]] == entry["description"]
    assert all(text for _, text in listed)  # the overlay's too
    # a cell's own reason (the server's words, less the "Eq. 6" its class says) on hover
    title = page.get_attribute("#grid-d4jk .cell[data-name='D433']", "title")
    reason = page.evaluate("window.termscope.state.zeros.D433.reason")
    assert reason.startswith("Eq. 6: ") and reason.removeprefix("Eq. 6: ") in title
    assert title.count("Eq. 6") == 1
    page.locator("#tab-zeros").screenshot(path=str(artifacts / "lesson-zero-legend.png"))
    # it stays open across a redraw (an analysis recolours the map)
    run_analysis(page)
    tab(page, "zeros")
    page.wait_for_selector("#zeromap .cell[data-shown='significant']")
    assert page.is_visible("#zero-legend-help dl")
    assert not page.errors


# ---------------------------------------------------------------------- accessibility and comfort


def test_tabs_keyboard_skip_link_and_glossary(context, live_server, artifacts):
    vocabulary = httpx.get(f"{live_server}/api/vocabulary").json()
    page = open_page(context, live_server, "stanford")
    tabs = page.locator("nav.tabs [role=tab]")
    assert page.get_attribute("nav.tabs", "role") == "tablist"
    selected = lambda: page.eval_on_selector_all(
        "nav.tabs [role=tab]", "ts => ts.map(t => [t.dataset.tab, t.getAttribute('aria-selected'),"
        " t.tabIndex])")
    assert selected()[0] == ["zeros", "true", 0]
    assert all(s == "false" and i == -1 for _, s, i in selected()[1:])
    # the skip link is the first stop of the Tab order and lands on the tabs, past the editor
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.className") == "skip"
    page.keyboard.press("Enter")
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.id") == "tab-button-zeros"
    # arrow keys move between tabs and show them; the panel is labelled by its tab
    page.keyboard.press("ArrowRight")
    assert page.evaluate("document.activeElement.id") == "tab-button-equations"
    assert page.is_visible("#tab-equations") and not page.is_visible("#tab-zeros")
    assert page.get_attribute("#tab-equations", "aria-labelledby") == "tab-button-equations"
    page.keyboard.press("End")
    assert page.evaluate("document.activeElement.dataset.tab") == "glossary"
    page.keyboard.press("ArrowRight")  # wraps round
    assert page.evaluate("document.activeElement.dataset.tab") == "zeros"
    page.keyboard.press("ArrowLeft")
    assert selected()[-1] == ["glossary", "true", 0]
    assert tabs.count() == 7  # zeros, equations, analysis, ops, control, paper, glossary
    # the glossary: the paper's functions and every term kind of the vocabulary
    text = page.inner_text("#glossary")
    for term in ("D_ij", "D_ijk", "D_i", "effective inertia", "Coriolis", "centripetal"):
        assert term in text
    for kind in vocabulary["term_kinds"]:
        shown = page.inner_text(f"#glossary-kinds dt[data-kind='{kind['id']}']")
        assert shown.strip() == kind["label"]
    page.locator("#tab-glossary").screenshot(path=str(artifacts / "lesson-glossary.png"))
    # the import button is reachable by keyboard
    page.focus("#import")
    assert page.evaluate("document.activeElement.id") == "import"
    assert not page.errors


def test_dark_mode_and_800_px(browser, live_server, artifacts):
    ctx = browser.new_context(viewport={"width": 800, "height": 900}, color_scheme="dark")
    ctx.route("**/viser/**", lambda route: route.abort())
    try:
        page = open_page(ctx, live_server, "stanford")
        background = page.evaluate("getComputedStyle(document.body).backgroundColor")
        panel = page.evaluate("getComputedStyle(document.querySelector('.left')).backgroundColor")
        luminance = lambda rgb: sum(int(v) for v in rgb[rgb.index("(") + 1:-1].split(",")[:3])
        assert luminance(background) < 120 and luminance(panel) < 150, (background, panel)
        assert luminance(page.evaluate("getComputedStyle(document.body).color")) > 500
        # no sideways scrolling of the page at 800 px; the editor's table scrolls on its own,
        # its joint column staying on screen
        assert page.evaluate("document.documentElement.scrollWidth") <= 800
        scroller = page.locator("#editor .scroll")
        assert page.evaluate("s => s.scrollWidth > s.clientWidth", scroller.element_handle())
        before = page.locator("tr[data-joint='3'] td:first-child").bounding_box()["x"]
        page.evaluate("s => { s.scrollLeft = 400; }", scroller.element_handle())
        after = page.locator("tr[data-joint='3'] td:first-child").bounding_box()["x"]
        assert abs(after - before) < 1
        theta = page.locator("[data-path='joints.2.theta']").bounding_box()["x"]
        assert theta < before  # scrolled out of sight, under the sticky column
        page.screenshot(path=str(artifacts / "lesson-800-dark.png"))
        run_analysis(page)
        assert page.evaluate("document.documentElement.scrollWidth") <= 800
        page.screenshot(path=str(artifacts / "lesson-800-dark-analysis.png"), full_page=True)
        assert not page.errors
    finally:
        ctx.close()


AXE = Path(__file__).resolve().parent / "vendor" / "axe.min.js"


COLOUR_RULES = ["color-contrast", "link-in-text-block"]
"""axe-core's rules that read colours: all that a colour scheme can change (the structure,
names and roles are the light scheme's, checked there with every rule)."""


def axe_violations(page, base: str, context=None, *, colours_only: bool = False) -> list[dict]:
    """axe-core's serious and critical violations on the page as it stands (``colours_only``:
    its colour rules alone, for a second colour scheme)."""
    page.route(f"{base}/__tests__/axe.min.js", lambda route: route.fulfill(
        path=str(AXE), content_type="text/javascript"))
    if not page.evaluate("() => Boolean(window.axe)"):
        page.add_script_tag(url=f"{base}/__tests__/axe.min.js")
    options = {"resultTypes": ["violations"]}
    if colours_only:
        options["runOnly"] = {"type": "rule", "values": COLOUR_RULES}
    results = page.evaluate("([ctx, options]) => window.axe.run(ctx || document, options)",
                            [context, options])
    return [{"id": v["id"], "impact": v["impact"], "help": v["help"],
             "nodes": [n["target"] for n in v["nodes"]][:5]}
            for v in results["violations"] if v["impact"] in ("serious", "critical")]


@pytest.mark.parametrize("scheme", ["light", "dark"])
def test_axe_finds_no_serious_violation(browser, live_server, artifacts, scheme):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, color_scheme=scheme)
    ctx.route("**/viser/**", lambda route: route.abort())
    colours_only = scheme == "dark"  # the rest is the light scheme's, checked there

    def violations() -> list[dict]:
        return axe_violations(page, live_server, colours_only=colours_only)

    try:
        page = open_page(ctx, live_server, "stanford")
        found = {}
        found["zeros"] = violations()
        page.click("#grid-dij .cell[data-name='D11']")
        page.wait_for_selector("#math-simplified", timeout=60_000)
        found["equations"] = violations()
        run_analysis(page)
        found["analysis"] = violations()
        for name in ("ops", "glossary"):
            tab(page, name)
            found[name] = violations()
        # a stale view and an editing error are states a lecturer sees too
        field = page.locator("[data-path='joints.1.mass']")
        field.fill("-1")
        field.press("Enter")
        page.wait_for_selector(".field-error", timeout=30_000)
        found["invalid"] = violations()
        (artifacts / f"lesson-axe-{scheme}.txt").write_text(repr(found))
        assert not any(found.values()), found
    finally:
        ctx.close()


# ------------------------------------------------------------------------------------ the 3D view


# (tests/browser/test_view_panel.py: viser's panel never covers the arm; the camera frames
# the whole arm at every pose, at 1400×900 and 800 px)


def test_a_limit_that_is_not_an_angle_marks_that_field_not_the_joint(context, live_server):
    """Text in a revolute limit ("limits[0]: 'abc' is not an angle") marks the limit typed into;
    every field of the joint's row was marked, type box and inertias included."""
    page = open_page(context, live_server, "puma560")
    field = page.locator("[data-path='joints.1.limits.0']")
    field.fill("abc")
    field.press("Enter")
    page.wait_for_selector(".field-error", timeout=30_000)
    marked = page.eval_on_selector_all("#editor [aria-invalid='true']",
                                       "fs => fs.map(f => f.dataset.path)")
    assert marked == ["joints.1.limits.0"]
    assert "not an angle" in field_error_of(page, "joints.1.limits.0")
    # the field shows degrees: the message says so (the file's "use a number (radians)" misled)
    assert "type degrees (90)" in field_error_of(page, "joints.1.limits.0")
    assert "radians" not in page.inner_text("#validation")
    assert page.input_value("[data-path='joints.1.limits.0']") == "abc"
    assert not page.errors
