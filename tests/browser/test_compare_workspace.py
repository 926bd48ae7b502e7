"""Significance over the workspace box (no motion) and Compare (a pinned snapshot beside the
live result), in the browser.

Every number the page shows here is checked against what POST /api/significance answers for
the same request, fetched by the test itself. Screenshots go to artifacts/browser/compare-*.png
and workspace-*.png (git-ignored).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import httpx
import pytest

from tests.browser.test_explorer import open_page
from tests.browser.test_lesson import axe_violations

pytestmark = pytest.mark.browser

# analysis.js thresholdFromSlider
SLIDER_TO_EPS = "v => Number((10 ** (-4 + v / 25)).toPrecision(12))"


def pct(value: float) -> str:
    """The page's percentage (format.js pct): 3 significant digits, U+2212 minus (shares are
    at least 10⁻³ % here, so never in its powers-of-ten form)."""
    percent = 100 * value
    if percent == 0:
        return "0 %"
    assert abs(percent) >= 1e-3, percent
    sign = "\u2212" if percent < 0 else ""
    return f"{sign}{abs(percent):.3g} %"


def api_significance(base: str, body: dict) -> dict:
    answer = httpx.post(f"{base}/api/significance", json=body, timeout=120)
    assert answer.status_code == 200, answer.text
    return answer.json()


DRIVE_KINDS = ("actuator_inertia", "viscous_friction", "coulomb_friction")


def assert_kind_totals(page, api: dict, labels: dict[str, str]) -> None:
    """#kind-totals lists every kind the arm has a term of, with the API's total, and names
    those it has none of (``absent_kinds``) apart, without a percentage."""
    absent = api["absent_kinds"]
    listed = page.eval_on_selector_all("#kind-totals .key", "keys => keys.map(k => "
                                       "[k.dataset.kind, k.textContent.trim()])")
    assert listed == [[k, f"{labels[k]} {pct(v)}"] for k, v in api["totals"].items()
                      if k not in absent]
    if absent:
        apart = page.locator("#kinds-absent")
        assert apart.get_attribute("data-kinds") == " ".join(absent)
        assert apart.text_content() == "not in this arm: " + ", ".join(labels[k] for k in absent)
    else:
        assert page.locator("#kinds-absent").count() == 0


def set_threshold(page, eps: float) -> None:
    page.evaluate("eps => window.termscope.set({threshold: eps})", eps)


def wait_report(page, *, arm: str, eps: float, sampling: str = "motion") -> None:
    """Until the page shows the report for `arm` at ε over `sampling`, none in flight."""
    page.wait_for_function(
        """([arm, eps, sampling]) => {
            const s = window.termscope.state.significance;
            return s && s.arm.name === arm && s.threshold === eps && s.sampling === sampling
                && !document.querySelector('#run-significance').disabled;  // none in flight
        }""", arg=[arm, eps, sampling], timeout=120_000)


def edit(page, selector: str, value: str) -> None:
    page.fill(selector, value)
    page.press(selector, "Enter")


CARD = """card => {
    const q = (s) => card.querySelector(s);
    const ops = (row) => Object.fromEntries([...card.querySelectorAll(`tr[data-ops='${row}'] td`)]
        .map(td => [td.dataset.op, Number(td.dataset.value)]));
    return {
        conditions: q('ul.conditions').textContent,
        stale: card.classList.contains('stale'),
        shares: Object.fromEntries([...card.querySelectorAll('.compare-shares tbody tr')]
            .map(tr => [tr.dataset.kind, Number(tr.querySelector('td').dataset.value)])),
        sharesText: [...card.querySelectorAll('.compare-shares tbody td')]
            .map(td => td.firstChild.textContent),
        kept: Number(q('p.kept').dataset.value),
        keptText: q('p.kept').textContent,
        ops: {exact: ops('exact'), simplified: ops('simplified')},
        ranking: [...card.querySelectorAll('.compare-ranking tbody tr')]
            .map(tr => [tr.dataset.term, Number(tr.querySelector('td[data-value]').dataset.value)]),
    };
}"""


def card(page, role: str) -> dict:
    return page.eval_on_selector(f"#compare-{role}", CARD)


def assert_card_is(shown: dict, api: dict) -> None:
    """The card's numbers are the API's: kind shares (of the kinds the arm has: the absent
    ones are named under the table, not listed at 0 %), terms kept, op counts, top 10."""
    present = {k: v for k, v in api["totals"].items() if k not in api["absent_kinds"]}
    assert shown["shares"] == pytest.approx(present, rel=1e-12)
    assert shown["sharesText"] == [pct(api["totals"][k]) for k in shown["shares"]]
    assert shown["kept"] == len(api["simplified"]["kept"])
    assert shown["ops"] == {k: api["simplified"]["ops"][k] for k in ("exact", "simplified")}
    expected = [[f"F{r['joint']}|{r['label']}", r["share"]] for r in api["ranking"][:10]]
    assert [t for t, _ in shown["ranking"]] == [t for t, _ in expected]
    assert [s for _, s in shown["ranking"]] == pytest.approx([s for _, s in expected], rel=1e-12)


# ----------------------------------------------------------------------------------- the box


def test_workspace_analysis_is_the_apis_with_the_box_stated(browser, live_server, artifacts):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, accept_downloads=True)
    try:
        page = open_page(ctx, live_server, "stanford", view=False)
        page.click("nav.tabs button[data-tab='analysis']")
        page.check("input[name='sampling'][value='workspace']")
        assert page.is_hidden("#motion-editor")
        # bounds in the editor's units: joint 1 in °/s, joint 3 (prismatic) in m/s²
        assert page.input_value("[data-ws='velocity-1']") == "57.3"  # 1 rad/s
        assert "°/s" in page.text_content("#box-editor tbody tr:nth-child(1)")
        assert "m/s²" in page.text_content("#box-editor tbody tr:nth-child(3)")
        assert "0.3048 … 1.27 m" in page.text_content("#box-editor tbody tr:nth-child(3)")
        edit(page, "[data-ws='velocity-1']", "90")
        edit(page, "[data-ws='acceleration-3']", "0.5")
        edit(page, "[data-ws='samples']", "200")
        edit(page, "[data-ws='velocity-2']", "-5")  # refused beside the field, nothing kept
        assert page.text_content("#velocity-2-error") == "must be ≥ 0"
        described = page.get_attribute("[data-ws='velocity-2']", "aria-describedby")
        assert described == "velocity-2-error"
        edit(page, "[data-ws='seed']", "-1")
        assert page.text_content("#seed-error") == "a whole number ≥ 0"
        edit(page, "[data-ws='seed']", "0")
        assert page.text_content("#seed-error") == ""
        assert page.input_value("[data-ws='velocity-2']") == "57.3"  # the box as kept
        set_threshold(page, 0.05)
        page.click("#run-significance")
        wait_report(page, arm="Stanford arm", eps=0.05, sampling="workspace")
        sent = page.evaluate("() => window.termscope.state.significance.spec")
        box = {"samples": 200, "seed": 0, "velocity": [math.pi / 2, 1, 1, 1, 1, 1],
               "acceleration": [1, 1, 0.5, 1, 1, 1]}
        assert sent["samples"] == 200 and sent["seed"] == 0
        assert sent["velocity"] == pytest.approx(box["velocity"], rel=1e-12)
        assert sent["acceleration"] == pytest.approx(box["acceleration"], rel=1e-12)
        api = api_significance(live_server, {"arm": "stanford", "workspace": box,
                                             "threshold": 0.05})
        # the ranking shown is the API's, row by row
        rows = page.eval_on_selector_all(  # a term by the API's label (data-label), shown as q̈₂
            "#ranking tbody tr",
            "rows => rows.map(r => [...r.cells].map(c => c.dataset.label || c.textContent.trim()))")
        assert len(rows) == 25
        labels = {k["id"]: k["label"] for k in
                  httpx.get(f"{live_server}/api/vocabulary").json()["term_kinds"]}
        assert rows == [[str(i + 1), f"F{r['joint']}", r["label"], labels[r["kind"]],
                         pct(r["share"])] for i, r in enumerate(api["ranking"][:25])]
        assert_kind_totals(page, api, labels)
        # Stanford's file gives no rotor and no friction: the drive's kinds are named apart
        assert api["absent_kinds"] == list(DRIVE_KINDS)
        # the box's conditions, in the editor's units, on the results
        words = page.text_content("#along-words")
        for part in ("over the workspace box", "|q̇| ≤ 90 °/s (joint 1), 57.3 °/s (joints 2, 4–6)",
                     "1 m/s (joint 3)", "0.5 m/s² (joint 3)", "200 samples (seed 0)"):
            assert part in words, (part, words)
        assert "over the 200 samples of the workspace box" in page.text_content("#share-hint")
        assert "over the box: q within the joint limits, |q̇| ≤ 90 °/s" in page.text_content(
            "#simplified-error")
        # no time axis: per-sample distributions, F̂ and the error among them
        plot = page.evaluate("""() => { const d = document.querySelector('#plot-F1');
            return {types: [...new Set(d.data.map(t => t.type))], names: d.data.map(t => t.name),
                    n: d.data[0].y.length, x: d.layout.xaxis.title?.text || '',
                    title: d.layout.title.text}; }""")
        assert plot["types"] == ["box"] and plot["n"] == 200 and "t (s)" not in plot["x"]
        assert "F̂1 simplified" in plot["names"] and "|F1 − F̂1|" in plot["names"]
        assert "distribution over the 200 samples" in plot["title"]
        # the error axis is read from 0, its own ticks (not synced to the left axis's grid)
        ticks = page.eval_on_selector_all("#plot-F1 .y2tick text",
                                          "ts => ts.map(t => t.textContent)")
        assert ticks and ticks[0] == "0", ticks
        assert page.is_disabled("#run-speeds")
        assert "motion in time" in page.text_content("#run-why")
        page.screenshot(path=str(artifacts / "workspace-1400.png"), full_page=False)
        page.locator("#tab-analysis").screenshot(path=str(artifacts / "workspace-tab-1400.png"))
        # CSV of a plotted series: one row per sample, with its q; the exact F1 is the API's
        with page.expect_download() as info:
            page.click("#csv-F1")
        rows = list(csv.reader(io.StringIO(Path(info.value.path()).read_text(encoding="utf-8"))))
        header, body = rows[0], rows[1:]
        assert header[:4] == ["sample", "q1 (rad)", "q2 (rad)", "q3 (m)"]
        assert len(body) == 200
        exact = header.index("F1 exact (N·m)")
        assert [float(r[exact]) for r in body] == pytest.approx(api["forces"][0]["F"], rel=1e-12)
        assert [float(r[1]) for r in body] == pytest.approx([q[0] for q in api["q"]], rel=1e-12)
        # ε restyles the distributions at once, without a request (the tables follow the server)
        seen: list[str] = []
        page.on("request", lambda r: seen.append(r.url) if "/api/significance" in r.url else None)
        titles, ms = page.evaluate("""() => {
            const s = document.querySelector('#threshold');
            const began = performance.now();
            s.value = '83'; s.dispatchEvent(new Event('input'));
            const plot = (j) => document.querySelector('#plot-F' + j);
            return [[1, 2, 3].map(j => ({title: plot(j).layout.title.text,
                                         names: plot(j).data.map(t => t.name)})),
                    performance.now() - began];
        }""")
        (artifacts / "workspace-restyle.txt").write_text(
            f"slider to restyled box plots (6 joints, 200 samples): {ms:.0f} ms\n")
        assert seen == []
        eps = page.evaluate(f"() => ({SLIDER_TO_EPS})(83)")
        assert all("ε = 0.209" in t["title"] for t in titles)
        assert any(name.endswith("(dropped)") for t in titles for name in t["names"])
        wait_report(page, arm="Stanford arm", eps=eps, sampling="workspace")
        # a saved report of a box result names the box, and no motion it was not computed along
        page.click("#save-report")
        page.wait_for_selector("#permalink:not([hidden])")
        saved = httpx.get(live_server + page.get_attribute("#permalink", "href").replace(
            "/reports/", "/api/reports/")).json()
        assert saved["title"] == "Stanford arm over the workspace box (200 samples)"
        assert saved["motion"] is None
        page.set_viewport_size({"width": 800, "height": 900})
        page.wait_for_timeout(300)
        page.locator("#tab-analysis").screenshot(path=str(artifacts / "workspace-tab-800.png"))
        width = page.evaluate("() => document.documentElement.scrollWidth")
        assert width <= 800, f"the page scrolls sideways at 800 px ({width} px)"
        assert not page.errors
    finally:
        ctx.close()


# ----------------------------------------------------------------------------------- compare


def test_pin_two_arms_then_two_thresholds_side_by_side(browser, live_server, artifacts):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, accept_downloads=True)
    try:
        page = open_page(ctx, live_server, "stanford", view=False)
        page.click("nav.tabs button[data-tab='analysis']")
        assert page.is_disabled("#pin-result")
        assert "analyse significance first" in page.text_content("#pin-why")
        set_threshold(page, 0.05)
        page.click("#run-significance")
        wait_report(page, arm="Stanford arm", eps=0.05)
        motion = page.evaluate("() => window.termscope.state.significance.motion")
        stanford = api_significance(live_server, {"arm": "stanford", "motion": motion,
                                                  "threshold": 0.05})
        page.click("#pin-result")
        assert page.is_visible("#compare")
        assert page.get_attribute("#pin-result", "aria-pressed") == "true"
        pinned = card(page, "pinned")
        assert_card_is(pinned, stanford)
        for part in ("Stanford arm", f"along a quintic motion {motion['from']} → {motion['to']}",
                     "threshold ε = 0.05", "parameters: symbolic"):
            assert part in pinned["conditions"], (part, pinned["conditions"])
        assert "snapshot" in page.text_content("#compare-pinned")
        # another arm: the live card follows it, the pinned one stays as it was
        page.select_option("#arm-select", "puma560")
        wait_report(page, arm="PUMA 560", eps=0.05)
        page.wait_for_function("arm => document.querySelector('#compare-live').dataset.arm === arm",
                               arg="PUMA 560")
        puma_motion = page.evaluate("() => window.termscope.state.significance.motion")
        puma = api_significance(live_server, {"arm": "puma560", "motion": puma_motion,
                                              "threshold": 0.05})
        live = card(page, "live")
        assert not live["stale"] and "PUMA 560" in live["conditions"]
        # PUMA 560 has drives: every kind listed with its total, none named apart
        labels = {k["id"]: k["label"] for k in
                  httpx.get(f"{live_server}/api/vocabulary").json()["term_kinds"]}
        assert puma["absent_kinds"] == [] and set(DRIVE_KINDS) <= set(puma["totals"])
        assert_kind_totals(page, puma, labels)
        assert_card_is(live, puma)
        assert card(page, "pinned") == pinned
        assert not page.eval_on_selector("#compare-pinned", "c => c.classList.contains('stale')")
        # differences are highlighted and said in words (Δ) on the live card
        assert page.locator("#compare-live td.differs .delta").count() > 0
        assert page.locator("#compare-pinned td.differs").count() > 0
        assert page.is_visible("#plot-compare-shares")
        with page.expect_download() as info:  # the plotted series as CSV, both results
            page.click("#csv-compare-shares")
        rows = list(csv.reader(io.StringIO(Path(info.value.path()).read_text(encoding="utf-8"))))
        assert rows[0] == ["kind", "pinned: Stanford arm, ε = 0.05 (share of the load)",
                           "live: PUMA 560, ε = 0.05 (share of the load)"]
        kinds = httpx.get(f"{live_server}/api/vocabulary").json()["term_kinds"]
        assert [r[0] for r in rows[1:]] == [k["label"] for k in kinds]
        assert [float(v) for r in rows[1:] for v in r[1:]] == pytest.approx(
            [t[k["id"]] for k in kinds for t in (stanford["totals"], puma["totals"])], rel=1e-12)
        left, right = (page.locator(f"#compare-{r}").bounding_box() for r in ("pinned", "live"))
        assert left["x"] + left["width"] <= right["x"] and abs(left["y"] - right["y"]) < 1  # beside
        page.screenshot(path=str(artifacts / "compare-arms-1400.png"))
        page.set_viewport_size({"width": 1400, "height": 1900})  # the panel, clear of the header
        page.locator("#compare").screenshot(path=str(artifacts / "compare-arms-panel-1400.png"))
        page.set_viewport_size({"width": 800, "height": 2400})
        page.wait_for_timeout(300)
        page.locator("#compare").screenshot(path=str(artifacts / "compare-arms-panel-800.png"))
        width = page.evaluate("() => document.documentElement.scrollWidth")
        assert width <= 800, f"the page scrolls sideways at 800 px ({width} px)"
        page.set_viewport_size({"width": 1400, "height": 900})
        # unpin: the single view; pin PUMA at 0.05 and move ε
        page.click("#pin-result")
        assert page.is_hidden("#compare") and page.is_visible("#plot-F1")
        page.click("#pin-result")
        before = card(page, "pinned")
        assert_card_is(before, puma)
        moved = page.evaluate("""() => {
            const s = document.querySelector('#threshold');
            s.value = '83'; s.dispatchEvent(new Event('input'));
            return document.querySelector('#compare-live p.kept').dataset.value;
        }""")
        eps = page.evaluate(f"() => ({SLIDER_TO_EPS})(83)")
        # at once, from the report in hand: the live card keeps fewer terms, the pinned one stays
        assert int(moved) < before["kept"]
        assert card(page, "pinned") == before
        wait_report(page, arm="PUMA 560", eps=eps)
        page.wait_for_function("() => !document.querySelector('#compare-live .pending')")
        at_eps = api_significance(live_server, {"arm": "puma560", "motion": puma_motion,
                                                "threshold": eps})
        live = card(page, "live")
        assert_card_is(live, at_eps)
        assert live["ops"]["simplified"] != before["ops"]["simplified"]
        assert "threshold ε = 0.209" in live["conditions"]
        assert card(page, "pinned") == before
        assert "threshold ε = 0.05" in before["conditions"]
        assert "Δ" in live["keptText"]
        page.set_viewport_size({"width": 1400, "height": 1900})
        page.locator("#compare").screenshot(path=str(artifacts / "compare-thresholds-1400.png"))
        # an edit marks the live card stale until its result is in, never the snapshot
        edit(page, "[data-path='joints.2.mass']", "18")
        marks = page.evaluate("""() => ['live', 'pinned'].map(r =>
            document.querySelector('#compare-' + r).dataset.stale || '')""")
        assert marks[0].startswith("computed for the arm before your edit") and marks[1] == ""
        page.wait_for_function("""() => {
            const live = document.querySelector('#compare-live');
            return !live.classList.contains('stale') && live.textContent.includes('(edited)');
        }""", timeout=120_000)
        assert card(page, "pinned") == before
        page.click("#pin-result")
        assert page.is_hidden("#compare")
        assert page.evaluate("() => window.termscope.state.pinned") is None
        assert not page.errors
    finally:
        ctx.close()


def test_compare_view_has_no_serious_axe_violation(browser, live_server, artifacts):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    ctx.route("**/viser/**", lambda route: route.abort())
    try:
        page = open_page(ctx, live_server, "stanford", view=False)
        page.click("nav.tabs button[data-tab='analysis']")
        page.check("input[name='sampling'][value='workspace']")
        edit(page, "[data-ws='samples']", "100")
        set_threshold(page, 0.05)
        page.click("#run-significance")
        wait_report(page, arm="Stanford arm", eps=0.05, sampling="workspace")
        page.focus("#pin-result")
        page.keyboard.press("Enter")  # by keyboard
        page.wait_for_selector("#compare-live table")
        set_threshold(page, 0.1)
        wait_report(page, arm="Stanford arm", eps=0.1, sampling="workspace")
        found = {"light": axe_violations(page, live_server)}
        page.emulate_media(color_scheme="dark")
        set_threshold(page, 0.2)  # redrawn in the dark scheme, differences highlighted
        wait_report(page, arm="Stanford arm", eps=0.2, sampling="workspace")
        page.set_viewport_size({"width": 1400, "height": 1900})
        found["dark"] = axe_violations(page, live_server)
        page.locator("#compare").screenshot(path=str(artifacts / "compare-thresholds-dark.png"))
        (artifacts / "compare-axe.txt").write_text(repr(found))
        assert not any(found.values()), found
    finally:
        ctx.close()
