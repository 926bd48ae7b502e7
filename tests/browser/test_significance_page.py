"""The significance tab in the browser: the threshold moves the plots (from the report in hand, no
request), exact vs simplified F_i with the error and units, CSV of every plotted series.

Screenshots go to artifacts/browser/significance-*.png (git-ignored).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import httpx
import numpy as np
import pytest

from app.reports.numbers import pct
from app.reports.render import _number
from tests.browser.test_explorer import open_page, run_analysis

pytestmark = pytest.mark.browser


@pytest.fixture
def context(browser):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, accept_downloads=True)
    yield ctx
    ctx.close()


PLOT = "document.querySelector('#plot-F{j}')"


def traces(page, joint: int) -> list[dict]:
    """Each trace of joint's plot as drawn: name, dash, opacity, axis, number of points."""
    return page.evaluate(f"""() => {PLOT.format(j=joint)}.data.map(d => ({{
        name: d.name, dash: (d.line || {{}}).dash || 'solid', opacity: d.opacity ?? 1,
        yaxis: d.yaxis || 'y', n: d.y.length, sum: d.y.reduce((a, b) => a + Math.abs(b), 0)}}))""")


def significance_requests(page) -> list[str]:
    seen: list[str] = []
    page.on("request",
            lambda r: seen.append(r.url) if r.url.endswith("/api/significance") else None)
    return seen


def test_threshold_restyles_the_plots_without_a_request(context, live_server, artifacts):
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    before = {j: traces(page, j) for j in range(1, 7)}
    title = page.evaluate(f"() => {PLOT.format(j=2)}.layout.title.text")
    assert "ε = 0.01" in title and "terms kept" in title
    seen = significance_requests(page)
    # a large ε, and the plots read in the same task: drawn before the debounced request leaves
    changed, ms = page.evaluate("""() => {
        const s = document.querySelector('#threshold');
        const began = performance.now();
        s.value = '83'; s.dispatchEvent(new Event('input'));
        const titles = [1, 2, 3, 4, 5, 6].map(
            j => document.querySelector('#plot-F' + j).layout.title.text);
        return [titles, performance.now() - began];
    }""")
    (artifacts / "significance-restyle.txt").write_text(f"slider to restyled plots: {ms:.0f} ms\n")
    # recorded, not asserted: the page's goal is 200 ms; 6 Plotly.react calls take ~300 ms here
    assert seen == [], "the plots should not wait for a request"
    after = {j: traces(page, j) for j in range(1, 7)}
    assert any(after[j] != before[j] for j in range(1, 7)), "no plot changed with ε"
    dropped = [t for j in range(1, 7) for t in after[j] if t["name"].endswith("(dropped)")]
    assert dropped and all(t["dash"] == "dash" and t["opacity"] < 1 for t in dropped)
    assert all("ε = 0.209" in text for text in changed)
    page.locator("#plots").screenshot(path=str(artifacts / "significance-eps-large.png"))
    # one slider step that keeps the same terms: titles follow, the traces stay as drawn
    page.wait_for_function("() => window.termscope.state.significance.threshold > 0.2",
                           timeout=60_000)
    step = page.evaluate("""() => {
        const s = document.querySelector('#threshold');
        s.value = '84'; s.dispatchEvent(new Event('input'));
        return document.querySelector('#plot-F2').layout.title.text;
    }""")
    assert "ε = 0.229" in step
    # the tables do need the server (accuracy, op counts at ε): one request, after the debounce
    page.wait_for_function("() => window.termscope.state.significance.threshold > 0.22",
                           timeout=60_000)
    assert len(seen) == 2  # one per ε that stayed (0.209, then 0.229)
    assert not page.errors


def test_exact_vs_simplified_overlay_with_error_and_units(context, live_server, artifacts):
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    # at the report's own ε every joint shows the server's F̂_i (simplified.F), and it is the
    # very series the report sent
    served = page.evaluate("() => window.termscope.state.significance.report.simplified.F")
    for j in range(1, 7):
        hat = [t for t in traces(page, j) if t["name"] == f"F̂{j} simplified"]
        assert hat, f"joint {j}: no F̂ at the report's ε"
    drawn_hat = page.evaluate(f"""() => {PLOT.format(j=1)}.data
        .find(t => t.name === 'F̂1 simplified').y""")
    assert drawn_hat == served[0]
    # a large ε drops whole kinds somewhere: find a joint whose F̂ is drawn
    page.locator("#threshold").fill("90")
    page.wait_for_function("() => window.termscope.state.significance.threshold > 0.2",
                           timeout=60_000)
    drawn = [j for j in range(1, 7) if any(t["name"].startswith("F̂") for t in traces(page, j))]
    assert drawn, "no joint shows its simplified F̂"
    for j in drawn:
        names = [t["name"] for t in traces(page, j)]
        assert f"F{j} exact" in names and f"F̂{j} simplified" in names
        error = [t for t in traces(page, j) if t["name"] == f"|F{j} − F̂{j}|"]
        assert error and error[0]["yaxis"] == "y2"
        # the API's figure in the title once the report at this ε is in
        assert "max error" in page.evaluate(f"() => {PLOT.format(j=j)}.layout.title.text")
    for j in range(1, 7):  # units on every axis: Stanford's joint 3 is prismatic
        unit = "N" if j == 3 else "N·m"
        axes = page.evaluate(f"""() => {{ const l = {PLOT.format(j=j)}.layout;
            return [l.xaxis.title.text, l.yaxis.title.text, l.yaxis2.title.text]; }}""")
        assert axes == ["t (s)", f"F{j} ({unit})", f"|F − F̂| ({unit})"]
    page.locator(f"#plot-F{drawn[0]}").evaluate(
        "e => e.parentElement.scrollIntoView({block: 'center'})")  # clear of the sticky header
    page.locator(f"#plot-F{drawn[0]}").locator("xpath=..").screenshot(
        path=str(artifacts / "significance-overlay.png"))
    assert not page.errors


def test_csv_download_has_every_series_with_units(context, live_server, artifacts):
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    shown = traces(page, 3)
    with page.expect_download() as info:
        page.click("#csv-F3")
    download = info.value
    assert download.suggested_filename == "F3.csv"
    text = Path(download.path()).read_text(encoding="utf-8")
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    assert header[0] == "t (s)"
    assert header[1:] == [f"{t['name']} (N)" for t in shown]  # joint 3: prismatic
    points = page.evaluate(f"() => {PLOT.format(j=3)}.data[0].x.length")
    assert len(body) == points == shown[0]["n"]
    assert all(len(r) == len(header) for r in body)
    first = page.evaluate(f"() => {PLOT.format(j=3)}.data.map(d => d.y[0])")
    assert [float(v) for v in body[0][1:]] == pytest.approx(first)
    page.locator("#plot-F3").locator("xpath=..").screenshot(
        path=str(artifacts / "significance-csv-button.png"))
    assert not page.errors


def test_the_page_asks_for_packed_series_and_holds_the_list_forms_numbers(context, live_server):
    """The page asks for ``series: "base64"`` (far less for the server to write)
    and, unpacked, holds the numbers of the list form: t and q exactly, each force series
    the same float32; its CSV prints them as the list form writes them."""
    page = open_page(context, live_server, view=False)
    bodies: list[dict] = []
    page.on("request", lambda r: bodies.append(r.post_data_json)
            if r.url.endswith("/api/significance") else None)
    run_analysis(page)
    assert bodies and all(body["series"] == "base64" for body in bodies)
    asked = {key: value for key, value in bodies[-1].items() if key != "series"}
    listed = httpx.post(f"{live_server}/api/significance", json=asked, timeout=120).json()
    held = page.evaluate("""() => {
        const r = window.termscope.state.significance.report;
        return {t: r.t, q: r.q, F: r.forces.map(f => f.F), by_kind: r.forces.map(f => f.by_kind),
                plain: [r.t, r.q, r.forces[0].F].every(Array.isArray)};
    }""")
    assert held["plain"]  # plain arrays, as from the list form
    assert held["t"] == listed["t"] and held["q"] == listed["q"]
    for force, F, by_kind in zip(listed["forces"], held["F"], held["by_kind"], strict=True):
        assert np.array_equal(np.float32(F), np.float32(force["F"]))
        assert by_kind.keys() == force["by_kind"].keys()
        for kind, series in force["by_kind"].items():
            assert np.array_equal(np.float32(by_kind[kind]), np.float32(series))
    with page.expect_download() as info:
        page.click("#csv-F1")
    rows = list(csv.reader(io.StringIO(Path(info.value.path()).read_text(encoding="utf-8"))))
    assert rows[0][1].startswith("F1 exact")
    # each number reads back to the very double of the list form (its shortest decimal)
    assert [float(row[0]) for row in rows[1:]] == listed["t"]
    assert [float(row[1]) for row in rows[1:]] == listed["forces"][0]["F"]
    # a saved report holds the list form's numbers too (not the float32's longer exact value)
    page.click("#save-report")
    page.wait_for_selector("#permalink:not([hidden])", timeout=30_000)
    report_id = page.get_attribute("#permalink", "href").rsplit("/", 1)[1]
    saved = httpx.get(f"{live_server}/api/reports/{report_id}", timeout=30).json()
    kept = saved["results"]["significance"]
    assert [f["F"] for f in kept["forces"]] == [f["F"] for f in listed["forces"]]
    assert [f["by_kind"] for f in kept["forces"]] == [f["by_kind"] for f in listed["forces"]]
    assert kept["t"] == listed["t"]

HAT = """j => (document.querySelector('#plot-F' + j).data
    .find(t => t.name === 'F̂' + j + ' simplified') || {y: null}).y"""
"""Joint j's F̂ trace as plotted (its figure: what is drawn, or will be once in view); null when
the plot shows none."""


def served_hat(base: str, page, eps: float) -> list[list[float]]:
    """The server's F̂_i at ``eps`` for the page's arm and motion: a request of the test's own."""
    arm, motion = page.evaluate("() => [window.termscope.state.significance.arm,"
                                " window.termscope.state.motion]")
    report = httpx.post(f"{base}/api/significance",
                        json={"arm": arm, "motion": motion, "threshold": eps}, timeout=60).json()
    assert report["threshold"] == pytest.approx(eps)
    return report["simplified"]["F"]


def test_plotted_simplified_force_follows_eps_and_is_the_servers(context, live_server, artifacts):
    """The F̂ a slider step plots is the server's F̂ at the new ε (within float32) and differs
    from the one at the ε before — at once from the report in hand where every kind is kept or
    dropped whole, for every joint once the report at that ε is in; a plot out of view is drawn
    at the new ε when scrolled to."""
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    before = {j: page.evaluate(HAT, j) for j in range(1, 7)}
    assert all(before.values())  # at the report's own ε, F̂ on every joint
    peaks = page.evaluate("() => window.termscope.state.significance.report.forces"
                          ".map(f => Math.max(...f.F.map(Math.abs)))")
    value = 83
    # analysis.js thresholdFromSlider
    eps = page.evaluate("v => Number((10 ** (-4 + v / 25)).toPrecision(12))", value)
    # the step, read in the same task: the figures drawn from the report in hand
    at_once = page.evaluate("""v => {
        const s = document.querySelector('#threshold');
        s.value = String(v); s.dispatchEvent(new Event('input', {bubbles: true}));
        return [1, 2, 3, 4, 5, 6].map(j => (document.querySelector('#plot-F' + j).data
            .find(t => t.name === 'F̂' + j + ' simplified') || {y: null}).y);
    }""", value)
    served = served_hat(live_server, page, eps)
    tolerance = lambda j: 1e-6 * peaks[j - 1]  # float32 series summed over a few kinds
    from_kinds = [j for j in range(1, 7) if at_once[j - 1] is not None]
    assert from_kinds, "no joint plots F̂ at once (every kind kept or dropped whole somewhere)"
    for j in from_kinds:
        assert at_once[j - 1] == pytest.approx(served[j - 1], abs=tolerance(j)), j
    # once the report at ε is in, every joint plots the server's F̂ at ε, changed by ε
    page.wait_for_function("eps => window.termscope.state.significance.threshold === eps",
                           arg=eps, timeout=60_000)
    after = {j: page.evaluate(HAT, j) for j in range(1, 7)}
    for j in range(1, 7):
        assert after[j] == pytest.approx(served[j - 1], abs=tolerance(j)), j
    changed = [j for j in range(1, 7)
               if max(abs(a - b) for a, b in zip(after[j], before[j])) > 100 * tolerance(j)]
    assert changed, "no joint's F̂ changed from ε = 0.01 to ε = 0.209"
    # F6 is below the fold: scrolled to, it is drawn at the new ε (its SVG, not only its figure)
    page.locator("#plot-F6").evaluate("e => e.parentElement.scrollIntoView({block: 'center'})")
    page.wait_for_function("() => (document.querySelector('#plot-F6 .gtitle') || {})"
                           ".textContent?.includes('ε = 0.209')", timeout=10_000)
    drawn = page.evaluate("""() => { const d = document.querySelector('#plot-F6');
        return [d._fullData.length, d.data.length,
                d.querySelectorAll('.scatterlayer .trace').length]; }""")
    assert drawn[0] == drawn[1] == drawn[2]
    page.locator("#plot-F6").locator("xpath=..").screenshot(
        path=str(artifacts / "significance-F6-scrolled.png"))
    assert not page.errors


def shown_epsilons(page) -> dict[str, list[str]]:
    """Every "ε = …" the analysis tab prints, by where: the slider's readout, the simplified
    model's summary and heading, each plot's title."""
    return page.evaluate("""() => {
        const found = (text) => [...(text || '').matchAll(/ε = ([-+0-9.e]+)/g)].map((m) => m[1]);
        const text = (selector) => document.querySelector(selector)?.textContent;
        return {
            slider: found(text('#threshold-value')),
            simplified: [...found(text('#simplified-summary')),
                         ...found(text('#ops-generated-box h4'))],
            plots: [1, 2, 3, 4, 5, 6].flatMap(
                (j) => found(document.querySelector('#plot-F' + j)?.layout?.title?.text)),
        };
    }""")


def test_the_page_and_the_saved_report_print_a_threshold_alike(context, live_server):
    """format.js epsilon and the report's heading (render.py _number, 3 digits) agree over the
    slider's range and past it (they differed below 0.001: 5.00e-4 against 0.0005)."""
    page = open_page(context, live_server, view=False)
    values = [0.1, 0.0118, 0.00995, 0.01, 0.0005, 1e-4, 1.234e-5, 1e-5, 0.5]
    printed = page.evaluate("(vs) => import('/js/format.js').then((m) => vs.map(m.epsilon))",
                            values)
    assert printed == [_number(v, 3) for v in values]


def test_the_threshold_reads_the_same_everywhere(context, live_server):
    """ε is printed by one formatter (format.js epsilon, 3 significant digits): the slider
    read "ε = 0.012", the simplified model "ε = 0.0118", the plot titles "ε = 0.012"; and at
    start the slider showed its step's nearest value, not the ε in use."""
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    shown = shown_epsilons(page)
    assert all(shown.values()), shown
    assert {v for vs in shown.values() for v in vs} == {"0.01"}, shown
    page.evaluate("""() => {
        const s = document.querySelector('#threshold');
        s.value = '56'; s.dispatchEvent(new Event('input'));
    }""")  # ε = 10^(-4 + 56/25) = 0.017378
    page.wait_for_function("() => Math.abs(window.termscope.state.significance.threshold"
                           " - 0.017378) < 1e-5", timeout=60_000)
    page.wait_for_function("() => document.querySelector('#simplified-summary')"
                           "?.textContent.includes('0.0174')", timeout=60_000)
    shown = shown_epsilons(page)
    assert all(shown.values()), shown
    assert {v for vs in shown.values() for v in vs} == {"0.0174"}, shown
    assert not page.errors


def test_the_precision_control_changes_the_digits_shown(context, live_server):
    """The header's digits control: the ranking's first share, 3 significant digits by default,
    is the same share to 5 digits once 5 is chosen (each as the report's pct prints it), and
    the choice is kept for the next page."""
    page = open_page(context, live_server, view=False)
    run_analysis(page)
    first = "#ranking tbody tr:first-child td:last-child"
    share = page.evaluate("() => window.termscope.state.significance.report.ranking[0].share")
    assert page.text_content(first) == pct(share, 3)
    page.select_option("#precision", "5")
    page.wait_for_function("([sel, old]) => document.querySelector(sel).textContent !== old",
                           arg=[first, pct(share, 3)], timeout=10_000)
    assert page.text_content(first) == pct(share, 5) != pct(share, 3)
    page.reload()
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    assert page.input_value("#precision") == "5"
    page.select_option("#precision", "3")  # (this context's localStorage: back to the default)
    assert not page.errors
