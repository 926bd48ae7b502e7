"""The explorer in a real browser (Debian's chromium through Playwright), against a live app.

Screenshots go to artifacts/browser/ (git-ignored).
"""

from __future__ import annotations

import time
from pathlib import Path

import httpx
import numpy as np
import pytest
from pagelog import LOG_REQUESTS, close_webgl_notice, hold_first_request
from viewshot import changed, settled_view

pytestmark = pytest.mark.browser

PAPER_ZEROS = ("D333", "D344", "D366", "D444", "D455", "D466", "D555", "D566", "D644", "D666",
               "D446", "D556", "D334", "D335", "D336", "D345", "D346", "D356", "D434", "D435",
               "D436", "D534", "D535", "D536", "D634", "D635", "D636", "D433", "D533", "D633",
               "D45", "D56", "D34", "D36", "D6")
"""§4: the functions the paper lists as zero for the Stanford arm."""


@pytest.fixture
def context(browser):
    ctx = browser.new_context(viewport={"width": 1600, "height": 1000})
    yield ctx
    ctx.close()


def open_page(context, base: str, arm: str = "stanford", *, pick: bool = False,
              view: bool = True):
    """The page with a library arm, derived: picked from the list, or named in the URL.

    ``view=False`` keeps viser's client out of the page (its software WebGL rendering takes
    most of the CPU): for tests that are not about the 3D view.
    """
    if not view:
        context.route("**/viser/**", lambda route: route.abort())
    page = context.new_page()
    page.ws_times = []  # when each websocket message reached the page (viser's, relayed)
    page.on("websocket", lambda ws: ws.on("framereceived",
                                          lambda _: page.ws_times.append(time.monotonic())))
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("console", lambda message: errors.append(message.text)
            if "Content Security Policy" in message.text else None)  # a blocked script/style
    page.goto(f"{base}/" if pick else f"{base}/?arm={arm}")
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    if pick:
        page.select_option("#arm-select", arm)
    title = httpx.get(f"{base}/api/arms/{arm}").json()["name"]
    page.wait_for_function("title => (window.termscope.state.done || '').startsWith(title + '|')",
                           arg=title, timeout=60_000)
    page.errors = errors
    return page


def view_state(base: str, page) -> dict:
    sid = page.get_attribute("#viser-frame", "data-session")
    return httpx.get(f"{base}/api/view/sessions/{sid}").json()


def wait_drawn(base: str, page, samples: int | None = None, timeout: float = 30) -> dict:
    """Until this page's viser client has drawn the session's current arm and motion."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = view_state(base, page)
        if state["drawn"] >= 1 and (samples is None or state["samples"] == samples):
            return state
        time.sleep(0.2)
    raise AssertionError(f"the 3D view was not drawn: {state}")


def edit_field(page, path: str, text: str, *, changes: str | None = None) -> None:
    """Type ``text`` into the editor field ``data-path=path`` and commit it (Enter); with
    ``changes``, wait until that element's text differs from before."""
    before = page.text_content(changes) if changes else None
    field = page.locator(f"[data-path='{path}']")
    field.fill(text)
    field.press("Enter")
    if changes:
        page.wait_for_function(
            "([selector, old]) => document.querySelector(selector).textContent !== old",
            arg=[changes, before], timeout=60_000)


def run_analysis(page) -> None:
    page.click("nav.tabs button[data-tab='analysis']")
    page.click("#run-significance")
    page.wait_for_selector("#plot-F1 .main-svg", timeout=60_000)
    page.wait_for_selector("#ranking tbody tr")


def test_stanford_zero_map_shows_the_papers_35_zero_functions(context, live_server, artifacts):
    page = open_page(context, live_server, "stanford", pick=True, view=False)
    assert page.input_value("#mode-select") == "symbolic"
    # the picker names each arm's joint types once: not "SCARA (R R P R) (RRPR)"
    options = page.eval_on_selector_all("#arm-select option", "os => os.map(o => o.textContent)")
    assert "SCARA (RRPR)" in options and "Stanford arm (RRPRRR)" in options, options
    zero = page.eval_on_selector_all(
        "#zeromap .cell[data-zero='true']", "cells => cells.map(c => c.dataset.name)")
    missing = [name for name in PAPER_ZEROS if name not in zero]
    assert not missing, f"shown as nonzero: {missing}"
    # the paper's list is marked on the map (as `zeros --paper`), and the legend counts it
    page.wait_for_selector("#paper-key")
    marked = page.eval_on_selector_all(
        "#zeromap .cell[data-paper='true']", "cells => cells.map(c => c.dataset.name)")
    assert set(marked) == set(PAPER_ZEROS)  # D_ijk and D_ikj share one name and mark
    assert "35 of 35 found" in page.text_content("#paper-key")
    assert "paper (§4)" in page.get_attribute("#grid-d3jk .cell[data-name='D333']", "title")
    # Eq. 5 (i = max(j, k)) and Eq. 6 (prismatic joint 3 first) are told apart.
    assert page.get_attribute("#grid-d3jk .cell[data-name='D333']", "data-class") == "eq5"
    assert page.get_attribute("#grid-d4jk .cell[data-name='D433']", "data-class") == "eq6"
    assert page.get_attribute("#grid-dij .cell[data-name='D11']", "data-zero") == "false"
    title = page.get_attribute("#grid-d4jk .cell[data-name='D433']", "title")
    assert title.startswith("D433: zero by Eq. 6")
    page.locator("#tab-zeros").screenshot(path=str(artifacts / "zero-map.png"))
    # a zero map cell opens its equation, exact as MathML, with a LaTeX copy action
    page.click("#grid-dij .cell[data-name='D22']")
    page.wait_for_selector("#equation-exact math")
    assert page.locator("#equation-exact .copy-latex").is_enabled()
    page.wait_for_selector("#equation-simplified pre, #equation-simplified math", timeout=60_000)
    page.locator("#tab-equations").screenshot(path=str(artifacts / "equation.png"))
    assert not page.errors


def cell_titles(page) -> dict[str, tuple[str, str]]:
    """Every zero map cell's (label of the class it is shown in, tooltip), by function."""
    return dict(page.evaluate("""() => {
        const words = window.termscope.state.vocabulary;
        const all = [...words.zero_classes, ...words.overlay];
        const label = (id) => all.find((w) => w.id === id).label;
        return [...document.querySelectorAll('#zeromap .cell')].map((c) =>
            [c.dataset.name, [label(c.dataset.shown), c.title]]);
    }"""))


def test_zero_map_tooltips_say_class_and_reason_once(context, live_server):
    """A cell's tooltip names the function, its class and the reason once: it read
    "D11: nonzero — nonzero", "D433: zero by Eq. 6 — Eq. 6: joint 3 …", "zero by geometry —
    zero by the arm's kinematic geometry …"; once analysed, "significant — nonzero; …"."""
    page = open_page(context, live_server, "stanford", view=False)
    page.wait_for_selector("#paper-key")  # the paper's §4 list in: its cells say so

    def check(titles: dict[str, tuple[str, str]]) -> None:
        assert titles
        for name, (label, title) in titles.items():
            assert title.startswith(f"{name}: {label}"), title
            rest = title[len(f"{name}: {label}"):]
            assert label.lower() not in rest.lower(), title
            assert "nonzero" not in rest, title
            assert title.lower().count("zero by") <= 1, title
            for eq in ("Eq. 5", "Eq. 6"):
                assert title.count(eq) <= 1, title

    titles = cell_titles(page)
    check(titles)
    assert titles["D11"][1] == "D11: nonzero"
    assert titles["D433"][1] == ("D433: zero by Eq. 6 — joint 3 is prismatic and 3 = min(j, k), "
                                 "so U_p33 = 0; listed as zero in the paper (§4)")
    assert titles["D111"][1] == "D111: zero by Eq. 5 — D_iii: does not exist physically for any arm"
    # an arm zero by geometry: PUMA's D1 (gravity along joint 1's axis)
    page.select_option("#arm-select", "puma560")
    page.wait_for_function("() => (window.termscope.state.done || '').startsWith('PUMA')",
                           timeout=60_000)
    page.wait_for_selector("#grid-di .cell[data-name='D1'][data-class='geometry']", timeout=30_000)
    titles = cell_titles(page)
    check(titles)
    assert titles["D1"][1].startswith("D1: zero by geometry — the arm's kinematic geometry ")
    # analysed: a nonzero cell shown as (in)significant gives its share, not "nonzero" again
    run_analysis(page)
    page.click("nav.tabs button[data-tab='zeros']")
    page.wait_for_selector("#zeromap .cell[data-shown='significant']", timeout=30_000)
    titles = cell_titles(page)
    check(titles)
    overlaid = {name: title for name, (label, title) in titles.items()
                if label.startswith(("significant", "insignificant"))}
    assert overlaid
    for title in overlaid.values():
        assert title.split(" — ")[1].startswith("largest share of a term using it: "), title
    assert not page.errors


@pytest.mark.webgl
def test_analysis_plots_and_the_3d_view_moves_with_the_cursor(context, live_server, artifacts):
    page = open_page(context, live_server)
    run_analysis(page)
    assert page.locator("#plots .plot").count() == 6
    assert "F1" in page.inner_text("#plot-F1")
    assert page.locator("#accuracy tbody tr").count() == 6
    state = wait_drawn(live_server, page, samples=300)
    assert state["title"] == "Stanford arm"
    # the legend: Stanford's file has no rotor nor friction, whose kinds are named apart
    drives = "actuator_inertia viscous_friction coulomb_friction"
    assert page.get_attribute("#view-legend-absent", "data-kinds") == drives
    legend = page.eval_on_selector_all("#view-legend .key", "keys => keys.map(k => k.dataset.kind)")
    assert legend == ["effective_inertia", "coupling_inertia", "centripetal", "coriolis", "gravity"]
    close_webgl_notice(page, wait=5)

    def drawn(image: np.ndarray) -> float:  # the fraction of pixels off the background
        background = np.median(image.reshape(-1, 3), axis=0)
        return float((np.abs(image - background).sum(axis=2) > 40).mean())

    # swiftshader renders slowly: until the view is drawn and still
    first = settled_view(page, artifacts / "view-start.png", ok=lambda image: drawn(image) > 0.01)
    assert drawn(first) > 0.01, "the 3D view looks blank"
    page.locator("#tab-analysis").screenshot(path=str(artifacts / "analysis.png"))

    # scrub to 80 % of the motion: the arm moves, the page's cursor follows
    page.locator("#scrub").fill("800")
    page.wait_for_function("() => document.querySelector('#time-readout').textContent"
                           " === 't = 1.600 s'")
    deadline = time.monotonic() + 10
    while view_state(live_server, page)["index"] < 200 and time.monotonic() < deadline:
        time.sleep(0.1)
    moved = settled_view(page, artifacts / "view-scrubbed.png",
                         ok=lambda image: changed(image, first) > 0.003)
    change = changed(moved, first)
    assert change > 0.003, f"the 3D view did not change when scrubbed ({change:.4f})"
    cursor = "#plots .plotbox:first-child .cursor"
    page.wait_for_function(f"() => Math.abs(document.querySelector({cursor!r}).dataset.t - 1.6)"
                           " < 0.01")

    # play: the scene streams to the browser. The rate itself is a speed goal, measured by
    # tests/browser/measure_view.py, not here: the suite's load (two chromiums on two cores)
    # decides it; this checks that the view animates, steadily, while playing.
    # 10 per second over 2 s is 20 updates sent and 20 messages received within 2 s: counted
    # until both are there (sooner when the view keeps up), 2 s at most
    before = httpx.get(f"{live_server}/api/view/stats").json()["frames"]
    page.click("#play")
    began = time.monotonic()
    while True:
        page.wait_for_timeout(100)  # (not time.sleep: Playwright delivers events meanwhile)
        ended = time.monotonic()
        after = httpx.get(f"{live_server}/api/view/stats").json()
        received = sum(1 for stamp in page.ws_times if began <= stamp <= ended)
        if (after["frames"] - before >= 20 and received >= 20) or ended - began >= 2.0:
            break
    page.click("#play")
    fps = (after["frames"] - before) / (ended - began)
    assert fps >= 10, f"only {fps:.1f} scene updates per second"
    delivered = sum(1 for stamp in page.ws_times if began <= stamp <= ended) / (ended - began)
    assert delivered >= 10, f"the browser got {delivered:.1f} websocket messages per second"
    (artifacts / "view-rate.txt").write_text(
        f"scene updates sent: {fps:.1f}/s; websocket messages received by the page: "
        f"{delivered:.1f}/s; mean Python cost of one update: {after['mean_update_ms']:.3f} ms\n")
    # paused: the plots' cursor shows the time the 3D view shows
    page.wait_for_function("() => !window.termscope.state.view.clock.playing")
    shown = view_state(live_server, page)["t"]
    page.wait_for_function(f"() => Math.abs(document.querySelector({cursor!r}).dataset.t"
                           f" - {shown}) < 0.02")
    page.click("#editor-box > summary")  # fold the editor: plots and 3D view side by side
    page.evaluate("window.scrollTo(0, 0)")
    settled_view(page)  # the view redrawn at its new size
    page.screenshot(path=str(artifacts / "explorer.png"))
    assert not page.errors


def test_editing_a_parameter_changes_results_and_undo_restores(context, live_server, artifacts):
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    peak = page.text_content("#plot-F3 .gtitle")
    d1 = "#grid-di .cell[data-name='D1']"
    assert page.get_attribute(d1, "data-zero") == "true"  # gravity along joint 1's axis
    # tilt gravity: joint 1 now carries a gravity load, D1 is no longer zero
    edit_field(page, "gravity.0", "5", changes="#zero-count")
    assert page.get_attribute(d1, "data-zero") == "false"
    assert "edited" in page.inner_text("#arm-badge")
    # a heavier boom changes the gravity load on joint 3
    mass = page.locator("[data-path='joints.2.mass']")
    mass.fill("8.5")
    mass.press("Enter")
    page.wait_for_function(
        f"() => (document.querySelector('#plot-F3 .gtitle') || {{}}).textContent !== {peak!r}",
        timeout=60_000)
    # an invalid value is named inline
    mass = page.locator("[data-path='joints.2.mass']")
    mass.fill("-1")
    mass.press("Enter")
    page.wait_for_selector("#validation .error", timeout=30_000)
    assert "joint 3 m: " in page.inner_text("#validation")
    assert "invalid" in page.get_attribute("[data-path='joints.2.mass']", "class")
    page.locator("#editor-box").screenshot(path=str(artifacts / "editor-invalid.png"))
    page.click("#undo")
    page.wait_for_function("() => !document.querySelector('#validation .error')", timeout=30_000)
    assert page.input_value("[data-path='joints.2.mass']") == "8.5"
    # another parameter mode: a new derivation, with its progress bar
    page.evaluate("""() => {
        const bar = document.querySelector('#progress');
        window.sawProgress = [];
        new MutationObserver(() => { if (!bar.hidden) window.sawProgress.push(
            document.querySelector('#status-text').textContent); })
            .observe(bar, {attributes: true});
    }""")
    page.select_option("#mode-select", "numeric")
    page.wait_for_function("() => (window.termscope.state.done || '').includes('|numeric|')",
                           timeout=60_000)
    assert any(text.startswith("deriving") for text in page.evaluate("window.sawProgress"))
    # gone when done (the work the new model starts may show it a moment longer)
    page.wait_for_function("() => document.querySelector('#progress').hidden", timeout=30_000)
    assert not page.errors


def test_text_in_a_gravity_base_or_tool_field_is_named_and_the_editor_stays(context, live_server):
    """Text typed into a field outside the joint table (gravity, base placement, tool) is kept
    as typed and named by the error, and the editor is drawn whole (it stopped at the field:
    "value.toPrecision is not a function", every field after it gone). The list names the
    field by its label on screen ("g z", not the file's "gravity.2"), the path in its title."""
    page = open_page(context, live_server, "puma560", view=False)
    for path, label in (("gravity.2", "g z"), ("base.rpy.0", "base rpy roll"),
                        ("tool.mass", "tool m")):
        edit_field(page, path, "x")
        page.wait_for_selector("#validation .error", timeout=30_000)
        assert page.input_value(f"[data-path='{path}']") == "x"
        assert page.get_attribute(f"[data-path='{path}']", "aria-invalid") == "true"
        text = page.inner_text("#validation")
        assert text.startswith(f"{label}: "), text  # the field named as the user sees it
        assert path not in text
        assert path in page.get_attribute("#validation .error", "title")  # for the arm file
        assert page.locator("[data-path='joints.5.mass']").count() == 1  # the table is there
        page.click("#undo")
        page.wait_for_function("() => !document.querySelector('#validation .error')",
                               timeout=30_000)
    assert not page.errors


def test_an_emptied_field_is_named_not_read_as_zero(context, live_server):
    """A field emptied is an error naming it, and stays empty: it read as 0, so clearing g_z
    derived the arm without gravity and no word, and an emptied mass showed a 0 not typed."""
    page = open_page(context, live_server, "puma560", view=False)
    for path, named in (("gravity.2", "g z"), ("joints.1.mass", "joint 2 m")):
        edit_field(page, path, "")
        page.wait_for_selector("#validation .error", timeout=30_000)
        assert page.input_value(f"[data-path='{path}']") == ""
        assert page.get_attribute(f"[data-path='{path}']", "aria-invalid") == "true"
        assert f"{named}: expected a number" in page.inner_text("#validation")
        page.click("#undo")
        page.wait_for_function("() => !document.querySelector('#validation .error')",
                               timeout=30_000)
    assert page.input_value("[data-path='gravity.2']") == "-9.81"
    assert not page.errors


def test_an_emptied_drive_field_is_its_default(context, live_server):
    """The drive's fields are optional: emptied, one is what it shows for an arm without a
    drive (J_m, b, f_c: 0; G: 1), not an error as an emptied mass is."""
    page = open_page(context, live_server, "puma560", view=False)
    for path, shown in (("joints.1.friction.viscous", "0"), ("joints.1.rotor.gear_ratio", "1"),
                        ("joints.1.rotor.inertia", "0")):
        edit_field(page, path, "")
        page.wait_for_function(f"() => document.querySelector(\"[data-path='{path}']\").value"
                               f" === '{shown}'", timeout=30_000)
        assert page.get_attribute(f"[data-path='{path}']", "aria-invalid") != "true"
        page.wait_for_function("([p, v]) => p.split('.').reduce((o, k) => o[k], JSON.parse("
                               "sessionStorage.getItem('termscope.state.v1')).arm) === v",
                               arg=[path, float(shown)], timeout=30_000)  # the arm edited
    assert not page.query_selector("#validation .error")
    assert not page.errors


def test_reload_keeps_the_edited_arm_and_its_view_session(context, live_server):
    page = open_page(context, live_server, view=False)
    sid = page.get_attribute("#viser-frame", "data-session")
    name = page.locator("[data-path='name']")
    name.fill("my Stanford")
    name.press("Enter")
    page.wait_for_function("() => JSON.parse(sessionStorage.getItem('termscope.state.v1'))"
                           ".arm.name === 'my Stanford'")
    page.reload()
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    assert page.input_value("[data-path='name']") == "my Stanford"
    assert page.get_attribute("#viser-frame", "data-session") == sid
    # YAML export of the edited arm, and import of it back under another name
    with page.expect_download() as download:
        page.click("#export-yaml")
    text = Path(download.value.path()).read_text()
    assert "name: my Stanford" in text and "joints:" in text
    page.set_input_files("#import", files=[{"name": "arm.yaml", "mimeType": "text/yaml",
                                            "buffer": text.replace("my Stanford",
                                                                   "imported").encode()}])
    page.wait_for_function("() => document.querySelector(\"[data-path='name']\").value"
                           " === 'imported'")
    assert page.input_value("[data-path='joints.2.type']") == "P"


def test_leaving_the_page_releases_its_view_session(context, live_server, view_service,
                                                    monkeypatch):
    page = open_page(context, live_server, view=False)
    sid = page.get_attribute("#viser-frame", "data-session")
    monkeypatch.setattr(view_service, "release_seconds", 1.0)  # the grace period, for this test
    page.goto("about:blank")  # pagehide: the page's beacon (viser is kept out: no websocket)
    # watched in the service, not asked for: a GET of the session would cancel its release
    deadline = time.monotonic() + 15
    while sid in view_service.sessions and time.monotonic() < deadline:
        time.sleep(0.1)
    # without the beacon it would stay for the idle expiry (10 minutes)
    assert httpx.get(f"{live_server}/api/view/sessions/{sid}").status_code == 404


def test_save_report_gives_a_permalink_that_opens(context, live_server, artifacts):
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    # the threshold slider re-simplifies: a larger ε keeps fewer terms
    summary = page.inner_text("#simplified-summary")
    page.locator("#threshold").fill("90")
    page.wait_for_function(f"() => document.querySelector('#simplified-summary').textContent"
                           f" !== {summary!r}", timeout=30_000)
    kept = lambda text: int(text.split("keeps ")[1].split(" ")[0])
    assert kept(page.inner_text("#simplified-summary")) < kept(summary)
    page.click("nav.tabs button[data-tab='ops']")
    rows = page.eval_on_selector_all("#ops-generated tbody tr", """rows => rows.map(r =>
        [r.children[0].textContent, Number(r.children[2].textContent)])""")
    # Stanford's exact code is Newton–Euler's (cheaper than its closed form); the simplified
    # model is the closed form with terms dropped: fewer products than the exact closed form
    assert [label for label, _ in rows] == [
        "F exact, Newton–Euler", "F exact, closed form", "F simplified (closed form)"], rows
    assert 0 < rows[2][1] < rows[1][1] and rows[0][1] < rows[1][1], rows
    assert page.locator("#ops-exact tbody tr").count() == 7  # F1..F6 and all
    page.locator("#tab-ops").screenshot(path=str(artifacts / "ops.png"))
    page.click("nav.tabs button[data-tab='analysis']")
    # shares of each kind against the speed factor
    page.click("#run-speeds")
    page.wait_for_selector("#plot-speeds .main-svg", timeout=60_000)
    assert page.locator("#plot-speeds .scatterlayer .trace").count() == 5
    # §5 as the paper states it: velocity against gravity and against inertia, defined beside
    assert page.locator("#plot-speed-ratios .scatterlayer .trace").count() == 2
    assert "velocity/inertia stays flat" in page.inner_text("#speed-hint")
    assert "reference" in page.inner_text("#share-hint")
    assert "along the motion" in page.inner_text("#simplified-error")  # no box asked for
    page.click("#save-report")
    page.wait_for_selector("#permalink:not([hidden])", timeout=30_000)
    href = page.get_attribute("#permalink", "href")
    assert href.startswith("/reports/")
    token = page.evaluate("() => localStorage.getItem('termscope.ownerToken')")
    report_id = href.rsplit("/", 1)[1]
    mine = httpx.get(f"{live_server}/api/reports", headers={"X-Owner-Token": token}).json()
    assert report_id in [entry["id"] for entry in mine]  # the page kept its owner token
    assert page.errors == []  # no CSP violation on the page
    report = context.new_page()
    blocked: list[str] = []
    report.on("console", lambda message: blocked.append(message.text)
              if "Content Security Policy" in message.text else None)
    report.on("pageerror", lambda error: blocked.append(str(error)))
    response = report.goto(f"{live_server}{href}")
    assert response.status == 200
    assert "script-src 'self' 'sha256-" in response.headers["content-security-policy"]
    assert "Stanford arm" in report.content()
    # the report says what the page says: mode, distinct zero count
    zero_count = page.inner_text("#zero-count").split(" are identically zero")[0]
    assert zero_count.endswith("of 153 distinct functions")
    body = report.inner_text("body")
    assert f"{zero_count} are identically zero" in body
    assert "parameter mode symbolic (nonzero parameters as symbols)" in body
    assert "quintic from pose " in body and "α (°)" in body
    # equations typeset in MathML, collected on the parameters and wrapped: nothing scrolls
    # sideways
    assert report.locator(".eq.collected .group math").count() > 50
    assert report.evaluate("() => document.documentElement.scrollWidth <= innerWidth")
    report.locator(".eq.collected").first.screenshot(path=str(artifacts / "report-equation.png"))
    report.wait_for_selector("#plot-F1 .main-svg", timeout=30_000)  # the plot script ran
    assert report.locator("#plot-speeds .scatterlayer .trace").count() == 5
    report.screenshot(path=str(artifacts / "report.png"), full_page=False)
    standalone = context.new_page()
    standalone.on("console", lambda message: blocked.append(message.text)
                  if "Content Security Policy" in message.text else None)
    standalone.goto(f"{live_server}{href}?standalone=1")
    standalone.wait_for_selector("#plot-F1 .main-svg", timeout=30_000)  # inlined plotly
    assert blocked == []


@pytest.mark.webgl
def test_two_browser_contexts_have_their_own_arm_and_view(browser, live_server, artifacts):
    contexts = [browser.new_context(viewport={"width": 1600, "height": 1000}) for _ in range(2)]
    try:
        pages = [open_page(contexts[0], live_server, "stanford"),
                 open_page(contexts[1], live_server, "puma560")]
        states = [wait_drawn(live_server, page) for page in pages]
        assert states[0]["id"] != states[1]["id"]
        assert [s["title"] for s in states] == ["Stanford arm", "PUMA 560"]
        assert [s["clients"] for s in states] == [1, 1]
        for page, title, other in zip(pages, ["Stanford arm", "PUMA 560"],
                                      ["PUMA 560", "Stanford arm"]):
            page.wait_for_function("title => document.querySelector('#view-title')"
                                   ".textContent.startsWith(title + ':')", arg=title)
            assert other not in page.inner_text("#view-title")
            assert page.input_value("[data-path='name']") == title
        # playing one does not move the other
        pages[0].click("#play")
        deadline = time.monotonic() + 10
        while not view_state(live_server, pages[0])["playing"] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert view_state(live_server, pages[1])["playing"] is False
        pages[0].click("#play")
        for index, page in enumerate(pages):
            close_webgl_notice(page, wait=5)
            settled_view(page, artifacts / f"view-context-{index}.png")
    finally:
        for ctx in contexts:
            ctx.close()


def test_declared_symmetries_are_editable_and_decide_the_wrist_zeros(context, live_server):
    """Clearing link 6's declared symmetry makes D455 nonzero (paper §4 needs a symmetric
    wrist: link 6's Ixx = Iyy is what D455, D644, D446, D556, D45 rest on); a symmetry the
    values do not satisfy is named inline."""
    page = open_page(context, live_server, "stanford", pick=True, view=False)
    assert page.input_value("#mode-select") == "symbolic"  # numerically D455 stays 0 anyway
    d455 = "#grid-d4jk .cell[data-name='D455']"
    assert page.get_attribute(d455, "data-zero") == "true"
    assert page.input_value("[data-path='joints.5.symmetry']") == "com_on_z, Ixx=Iyy"
    edit_field(page, "joints.5.symmetry", "", changes="#zero-count")
    assert page.get_attribute(d455, "data-zero") == "false"
    # link 2's moments differ: declaring Ixx=Iyy there is refused, naming the field
    edit_field(page, "joints.1.symmetry", "Ixx=Iyy")
    page.wait_for_selector("#validation .error", timeout=30_000)
    assert "joint 2" in page.inner_text("#validation")
    assert "Ixx=Iyy" in page.inner_text("#validation")
    assert not page.errors


def test_spline_through_named_poses_is_analysed(context, live_server):
    """The motion editor's spline: via points by pose name; an unknown name is refused."""
    page = open_page(context, live_server, view=False)
    page.click("nav.tabs button[data-tab='analysis']")
    page.select_option("[data-motion='type']", "spline")
    via = page.locator("[data-motion='via']")
    assert via.input_value() == "home, reach, home"
    via.fill("home, reach, home, reach")
    via.press("Enter")
    page.fill("[data-motion='samples']", "240")
    page.press("[data-motion='samples']", "Enter")
    page.click("#run-significance")
    page.wait_for_function(
        "() => document.querySelector('#status-text').textContent"
        ".startsWith('analysed 240 samples in ')",
        timeout=60_000)
    # the status is written before Plotly has drawn: wait for the plot, not a fixed time
    page.wait_for_selector("#plot-F1 .main-svg", state="attached", timeout=30_000)
    assert page.locator("#plot-F1 .main-svg").count() >= 1
    via = page.locator("[data-motion='via']")
    via.fill("home, nowhere")
    via.press("Enter")
    page.click("#run-significance")
    page.wait_for_function(
        "() => /nowhere/.test(document.body.innerText)", timeout=60_000)
    assert not page.errors


def test_switching_arms_aborts_the_significance_request_in_flight(context, live_server):
    """A significance request superseded by another arm is aborted (not shown as an error) and
    its result never reaches the page's store: only the new arm's report is drawn."""
    scara = httpx.get(f"{live_server}/api/arms/scara").json()["name"]
    page = open_page(context, live_server, "stanford", view=False)
    page.evaluate(LOG_REQUESTS)
    page.evaluate("""() => {
        window.reports = [];  // the arm of every report the store was given
        window.termscope.subscribe(['significance'], (state) =>
            window.reports.push(state.significance ? state.significance.arm.name : null));
    }""")
    # Stanford's request stays in flight until the arm is switched
    held = hold_first_request(page, "**/api/significance")
    page.click("nav.tabs button[data-tab='analysis']")
    page.click("#run-significance")
    deadline = time.monotonic() + 30
    while not held and time.monotonic() < deadline:
        page.wait_for_timeout(50)
    assert held, "the significance request was not sent"
    assert page.is_disabled("#run-significance")
    page.select_option("#arm-select", "scara")  # (its poses home and reach fit the motion)
    page.wait_for_function("() => window.requests.includes('abort /api/significance')",
                           timeout=30_000)
    held[0].continue_()  # let it through late: the page has aborted it, nothing may arrive
    page.wait_for_function("name => window.termscope.state.significance"
                           " && window.termscope.state.significance.arm.name === name",
                           arg=scara, timeout=60_000)
    page.wait_for_selector("#plot-F4 .main-svg")
    page.wait_for_timeout(500)
    assert "Stanford arm" not in page.evaluate("window.reports")
    assert page.evaluate("window.reports")[-1] == scara
    assert page.locator("#plots .plot").count() == 4  # the SCARA's F1..F4, not the Stanford's six
    # aborted as soon as the arm changed, before the new arm was even validated
    log = page.evaluate("window.requests")
    switched = log.index("fetch /api/arms/scara")
    assert log.index("abort /api/significance") < log.index("fetch /api/arms/validate", switched)
    assert page.inner_text("#analysis-messages").strip() == ""
    assert page.is_enabled("#run-significance")
    assert not page.errors


def rgb(colour: str) -> str:
    """'#3b3f46' as the browser's computed style gives it: 'rgb(59, 63, 70)'."""
    r, g, b = (int(colour.lstrip("#")[k:k + 2], 16) for k in (0, 2, 4))
    return f"rgb({r}, {g}, {b})"


def test_zero_map_legend_colours_are_the_vocabularys(context, live_server, artifacts):
    """The zero map's colours and labels come from GET /api/vocabulary: the legend names each
    class a cell shows, with the vocabulary's label and colour (the cells' colour too)."""
    vocabulary = httpx.get(f"{live_server}/api/vocabulary").json()
    entries = {e["id"]: e for e in vocabulary["zero_classes"] + vocabulary["overlay"]}
    page = open_page(context, live_server, "stanford", view=False)
    page.wait_for_selector("#paper-key")  # the paper's §4 list in: its cells say so

    def check() -> set[str]:
        keys = page.eval_on_selector_all("#zero-legend .key", """keys => keys.map(k => [
            k.dataset.class, getComputedStyle(k.querySelector('.swatch')).backgroundColor,
            k.textContent])""")
        shown = set(page.eval_on_selector_all("#zeromap .cell",
                                              "cells => cells.map(c => c.dataset.shown)"))
        assert {key for key, _, _ in keys} == shown
        for key, colour, label in keys:
            assert colour == rgb(entries[key]["colour"]), key
            assert label == entries[key]["label"]
            cell = page.eval_on_selector(f"#zeromap .cell[data-shown='{key}']",
                                         "c => getComputedStyle(c).backgroundColor")
            assert cell == colour, key
        assert len({colour for _, colour, _ in keys}) == len(keys)  # one colour per class
        return shown

    assert {"eq5", "eq6", "geometry", "symmetry", "nonzero"} <= check()
    run_analysis(page)
    page.click("nav.tabs button[data-tab='zeros']")
    page.wait_for_selector("#zeromap .cell[data-shown='significant']")
    assert {"significant", "insignificant"} <= check()
    page.locator("#zero-legend").screenshot(path=str(artifacts / "zero-legend.png"))
    assert not page.errors


def test_urdf_import_convention_base_and_tool_in_the_editor(context, live_server, artifacts):
    """A .urdf file imported on the page (where the Panda's fingers branch, the links the
    chain can end at offered as buttons) becomes a 7-joint arm and is derived; the convention
    select, the base and the tool fields edit the arm (a tool on the planar arm changes joint
    1's gravity load)."""
    page = open_page(context, live_server, "planar_2r", view=False)
    d1 = "#grid-di .cell[data-name='D1']"
    edit_field(page, "tool.mass", "3")
    page.wait_for_function("() => (window.termscope.state.arm.tool || {}).mass === 3",
                           timeout=30_000)
    assert not page.locator("#validation .error").count()
    page.select_option("[data-path='convention']", "modified")
    page.wait_for_function("() => window.termscope.state.arm.convention === 'modified'",
                           timeout=30_000)
    edit_field(page, "base.rpy.1", "90")
    page.wait_for_function("() => Math.abs(window.termscope.state.arm.base.rpy[1] - Math.PI/2)"
                           " < 1e-12", timeout=30_000)
    page.wait_for_selector(d1)
    urdf = Path(__file__).resolve().parents[1] / "data" / "urdf" / "panda.urdf"
    page.set_input_files("#import", str(urdf))
    # the fingers branch: the page offers the links the chain can end at, no command-line advice
    page.wait_for_selector("#tip-choice button", timeout=30_000)
    assert page.eval_on_selector_all("#tip-choice button", "bs => bs.map(b => b.dataset.tip)") == [
        "panda_hand", "panda_leftfinger"]
    assert "--tip" not in page.inner_text("#validation")
    page.click("#tip-choice button[data-tip='panda_hand']")
    page.wait_for_function("() => (window.termscope.state.arm.joints || []).length === 7"
                           " && window.termscope.state.arm.name === 'panda'", timeout=60_000)
    assert "origin and axis" in page.inner_text("#editor-box")
    page.locator("#editor-box").screenshot(path=str(artifacts / "editor-urdf.png"))
    assert not page.errors


def test_the_error_axis_has_its_own_ticks_from_zero(context, live_server):
    """|F − F̂| on the right axis is read from 0: plotly 4 synced an overlaying axis's ticks to
    the left axis's grid lines, so it read 0.0038, 0.043 … 0.16 with no 0 (and 0.087 … 0.93 for
    an error that is 0 throughout)."""
    page = open_page(context, live_server, "stanford", view=False)
    run_analysis(page)
    page.wait_for_selector("#plot-F6 .main-svg", timeout=60_000)
    for joint in range(1, 7):
        ticks = page.eval_on_selector_all(f"#plot-F{joint} .y2tick text",
                                          "ts => ts.map(t => t.textContent)")
        assert ticks and ticks[0] == "0", (joint, ticks)
    assert not page.errors


IDENTIFY_STAGES = """() => {
    window.identifyStages = [];  // what the panel's progress showed while the job ran
    const stage = document.querySelector('#identify-stage');
    const bar = document.querySelector('#identify-progress');
    new MutationObserver(() => window.identifyStages.push(
        [stage.textContent, bar.hidden ? null : bar.value])).observe(
        stage, {childList: true, characterData: true, subtree: true});
}"""


def test_base_parameters_beside_the_zero_map_follow_edits_and_a_simulated_identification(
        context, live_server, artifacts):
    """Under the zero map: the planar 2R arm's 6 base parameters of 20, typeset (MathML), the
    unidentifiable ones with their reason; a simulated identification shows its job's progress
    (the bar rising through the search's stages) and plots identified against true; an edit
    marks both stale and the base parameters come back for the new arm
    (the identification stays marked until run again)."""
    page = open_page(context, live_server, "planar_2r", view=False)
    page.wait_for_function("() => window.termscope.state.base?.answer", timeout=30_000)
    assert page.text_content("#base-count") == "6 of 20"
    assert page.locator("#base-list tbody tr").count() == 6
    assert page.locator("#base-list td.expr math msub").count() >= 6
    assert "links 1 to 2 turn about parallel axes" in page.inner_text("#unidentifiable")
    page.fill("#identify-noise", "0.05")
    page.fill("#identify-samples", "120")
    page.evaluate(IDENTIFY_STAGES)
    page.click("#run-identify")
    page.wait_for_selector("#identified-plot .main-svg", timeout=60_000)
    # the job's progress under the button while it ran: the search's stages, the bar moving
    seen = page.evaluate("window.identifyStages")
    values = [value for _, value in seen if value is not None]
    assert any("line searches, cond" in text for text, _ in seen), seen
    assert any("least squares" in text for text, _ in seen), seen
    assert len(set(values)) >= 3 and values == sorted(values), seen
    assert any(0 < value < 1 for value in values), seen
    assert page.is_hidden("#identify-progress")  # gone once done
    assert page.locator("#identified-plot .point").count() >= 12  # β̂ ± σ and error / σ
    assert "within ±1σ" in page.inner_text(".identified-summary")
    page.locator("#identification").screenshot(path=str(artifacts / "identification.png"))
    value = page.text_content("#base-list tbody tr:first-child td.num")
    edit_field(page, "joints.1.mass", "3", changes="#base-list tbody tr:first-child td.num")
    assert page.text_content("#base-list tbody tr:first-child td.num") != value
    assert "stale" not in page.get_attribute("#base-parameters", "class")
    assert "before your edit" in page.get_attribute("#identified-result", "data-stale")
    assert not page.errors


def test_predict_then_reveal_scores_the_marks_with_their_reasons(context, live_server):
    """A class predicts the Stanford arm's zeros: the classes are hidden (no colours, legend or
    count), a click marks a distinct function (both cells of D12), and "reveal" scores the marks
    against the server's classes with each class's description and each function's reason."""
    page = open_page(context, live_server, view=False)
    page.wait_for_selector("#grid-dij .cell[data-name='D11']")
    page.click("#predict-start")
    assert page.locator("#zeromap .cell:not([data-shown='hidden'])").count() == 0
    assert page.locator("#zero-legend, #zero-legend-help").count() == 0
    for fn in ("D111", "D6", "D12"):  # Eq. 5, zero parameters, nonzero
        page.click(f"#zeromap .cell[data-name='{fn}'] >> nth=0")
    assert page.locator("#zeromap .cell.marked[data-name='D12']").count() == 2  # D12 and D21
    page.click("#zeromap .cell[data-name='D6']")  # a second click unmarks
    page.click("#zeromap .cell[data-name='D6']")
    assert "3 of 153" in page.inner_text("#zero-count")
    page.click("#predict-reveal")
    summary = page.locator("#predict-summary")
    answer = httpx.post(f"{live_server}/api/zeros", json={"arm": "stanford", "mode": "symbolic"})
    classes = answer.json()["classes"]
    # the zero ones, each distinct function once (D12 not D21, D123 not D132)
    zero = sum(1 for n, c in classes.items() if c != "nonzero" and (len(n) == 2 or n[-2] <= n[-1]))
    assert zero == 71
    assert (summary.get_attribute("data-hits"), summary.get_attribute("data-false-alarms"),
            summary.get_attribute("data-misses")) == ("2", "1", str(zero - 2))
    vocabulary = httpx.get(f"{live_server}/api/vocabulary").json()["zero_classes"]
    described = {c["id"]: c for c in vocabulary}
    hits = page.locator("#predict-score [data-outcome='hit'] dt")
    assert sorted(hits.evaluate_all("ds => ds.map(d => d.dataset.class)")) == sorted(
        {classes["D111"], classes["D6"]})
    for cls in {classes["D111"], classes["D6"]}:
        text = page.inner_text(f"#predict-score [data-outcome='hit'] dt[data-class='{cls}']")
        assert described[cls]["label"] in text and described[cls]["description"][:30] in text
    reason = page.inner_text("#predict-score li[data-name='D6']")
    assert reason.startswith("D6: ") and len(reason) > 12  # its own reason, not the label again
    assert page.get_attribute("#zeromap .cell[data-name='D12'] >> nth=0",
                              "data-outcome") == "false-alarm"
    assert page.locator("#zeromap .cell[data-outcome='miss']").count() >= zero - 2
    page.click("#predict-leave")
    page.wait_for_selector("#zero-legend")
    assert page.locator("#zeromap .cell[data-shown='hidden']").count() == 0
    assert not page.errors


STAGES = """() => {
    window.controlStages = [];  // what the Control tab's progress showed while the sweep ran
    const stage = document.querySelector('#control-stage');
    const bar = document.querySelector('#control-progress');
    new MutationObserver(() => window.controlStages.push(
        [stage.textContent, bar.hidden ? null : bar.value])).observe(
        stage, {childList: true, characterData: true, subtree: true});
}"""


def plotted(page, selector: str) -> list[dict]:
    """The traces Plotly drew in ``selector``: name, x and y."""
    return page.eval_on_selector(selector, "p => (p.data || []).map(t => ({name: t.name,"
                                           " x: Array.from(t.x || []), y: Array.from(t.y || [])}))")


def test_control_tab_sweep_plots_and_the_chosen_models_error(context, live_server, artifacts):
    """The Control tab on the planar 2R: the default sweep runs as a job whose progress the
    tab shows, then the trade-off (one point per simplified model, and the exact model) and the
    chosen model's error per joint are drawn, each trace the job's own numbers; choosing
    another model redraws the error plot with that model's run, and the 3D view is sent the
    simulated arm with the desired motion as its ghost while the tab is shown."""
    page = open_page(context, live_server, "planar_2r", view=False)
    page.click("nav.tabs button[data-tab='control']")
    assert page.input_value("#control-keep") == "diagonal"  # the tab's default
    page.wait_for_selector("#run-control:not([disabled])")
    page.evaluate(STAGES)
    page.click("#run-control")
    page.wait_for_selector("#control-results[data-done='1']", timeout=60_000)
    stages = page.evaluate("window.controlStages")
    assert any("lockstep" in text and value is not None and 0 < value < 1
               for text, value in stages), stages
    assert page.is_hidden("#control-progress")  # gone once done

    control = page.evaluate("window.termscope.state.control")
    rows, result = control["result"]["rows"], control["result"]
    assert [row["threshold"] for row in rows][:2] == [None, 0.0005] and len(rows) == 10
    tradeoff = {trace["name"]: trace for trace in plotted(page, "#control-tradeoff")}
    simplified = [row for row in rows if row["threshold"] is not None]
    assert tradeoff["exact"]["y"] == [rows[0]["max"]]
    assert tradeoff["simplified at ε"]["x"] == [r["mul"] + r["add"] for r in simplified]
    assert tradeoff["simplified at ε"]["y"] == [r["max"] for r in simplified]

    def error_traces_are(index: int) -> None:
        traces = plotted(page, "#control-error")
        assert [trace["name"] for trace in traces] == ["joint 1", "joint 2"]
        error = np.array(result["runs"][index]["error"])
        for j, trace in enumerate(traces):
            assert trace["x"] == result["t"]
            np.testing.assert_array_equal(trace["y"], error[:, j])

    chosen = control["chosen"]
    assert rows[chosen]["threshold"] == 0.01  # the 1 % model by default
    error_traces_are(chosen)
    page.locator("#tab-control").screenshot(path=str(artifacts / "control.png"))
    page.select_option("#control-model", "9")  # ε = 0.2
    page.wait_for_function("() => window.termscope.state.control.chosen === 9")
    page.wait_for_function("() => document.querySelector('#control-error .gtitle')"
                           ".textContent.includes('0.2')")
    error_traces_are(9)

    # the 3D view: the chosen model's simulated arm, the desired motion as its ghost
    def ghost_of_view() -> bool:
        deadline = time.monotonic() + 10
        while True:
            state = view_state(live_server, page)
            if state["samples"] == len(result["t"]) or time.monotonic() > deadline:
                return state["ghost"]
            time.sleep(0.2)

    assert ghost_of_view() is True
    page.click("nav.tabs button[data-tab='zeros']")  # off the tab: the arm alone
    page.wait_for_function("() => document.querySelector('#view3d').dataset.ghost === ''")
    assert view_state(live_server, page)["ghost"] is False
    assert not page.errors
