"""The Paper tab: a walk through Bejczy & Paul's §2–§5 on the arm on screen.

Every number the page shows is checked against the API's own answer for the same request,
fetched here (never a literal): the function counts of /api/zeros, the paper's 35 zeros with
their classes (and their highlight on the zero map), joints 1–3 with the wrist locked
(/api/codegen with `lock`, and the page's own lock through POST /api/lock), D11 simplified over
the workspace (/api/simplify), and the kind shares at a slow and a fast speed
(/api/significance/speeds). The same walk on the PUMA 560 says which claims are
Stanford-specific. One browser session; screenshots in artifacts/browser/paper-*.png.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import httpx
import pytest
from pagelog import LOG_REQUESTS, hold_first_request
from test_lesson import axe_violations

pytestmark = pytest.mark.browser


def canonical(i: int, j: int, k: int | None = None) -> str:
    """The zero map's name of cell (i, j) or (i, j, k) (static/js/zeromap.js functionName)."""
    if k is None:
        return f"D{min(i, j)}{max(i, j)}"
    return f"D{i}{min(j, k)}{max(j, k)}"


def expected_counts(n: int, classes: dict[str, str]) -> dict[str, dict[str, int]]:
    """Per family: cells, zero cells, distinct functions, distinct zero (the API's classes)."""
    r = range(1, n + 1)
    families = {"dij": [canonical(i, j) for i in r for j in r],
                "dijk": [canonical(i, j, k) for i in r for j in r for k in r],
                "di": [f"D{i}" for i in r]}
    zero = lambda fn: classes.get(fn, "nonzero") != "nonzero"
    out = {}
    for family, cells in families.items():
        names = set(cells)
        distinct_zero = sum(map(zero, names))
        out[family] = {"total": len(cells), "total-zero": sum(map(zero, cells)),
                       "distinct": len(names), "distinct-zero": distinct_zero,
                       "left": len(names) - distinct_zero}
    out["all"] = {key: sum(f[key] for f in out.values()) for key in out["dij"]}
    return out


def shown_counts(page) -> dict[str, dict[str, int]]:
    return page.eval_on_selector_all("#paper-counts tbody tr", """rows => Object.fromEntries(
        rows.map(r => [r.dataset.family, Object.fromEntries([...r.querySelectorAll('[data-count]')]
            .map(c => [c.dataset.count, Number(c.textContent)]))]))""")


def ops_rows(page, table: str) -> list[list[str]]:
    return page.eval_on_selector_all(f"{table} tbody tr",
                                     "rows => rows.map(r => [...r.cells].map(c => c.textContent))")


def step(page, number: int, arm_name: str) -> None:
    """Show step `number` and wait for its result computed for `arm_name` (not stale)."""
    page.click(f"#paper .paper-nav [data-goto='{number}']")
    page.wait_for_function(
        "([n, arm]) => { const b = document.querySelector(`#paper-result-${n}`);"
        " return b && b.dataset.done === '1' && b.dataset.arm === arm && !b.dataset.busy"
        " && !b.classList.contains('stale'); }", arg=[number, arm_name], timeout=120_000)


def wait_done(page, title: str) -> None:
    page.wait_for_function("title => (window.termscope.state.done || '').startsWith(title + '|')",
                           arg=title, timeout=120_000)


def post(base: str, path: str, body: dict) -> dict:
    response = httpx.post(f"{base}{path}", json=body, timeout=120)
    assert response.status_code == 200, response.text
    return response.json()


SCROLL_TO_TABS = """() => {
    const header = document.querySelector('header.top');
    const covered = getComputedStyle(header).position === 'sticky' ? header.offsetHeight : 0;
    window.scrollTo(0, document.querySelector('#tabs').getBoundingClientRect().top
        + window.scrollY - covered - 4);
}"""
"""Scroll the tab bar to the top of the window, below the header when the header is sticky."""


def shot(page, artifacts, name: str) -> None:
    page.evaluate(SCROLL_TO_TABS)
    page.screenshot(path=str(artifacts / f"paper-{name}.png"))


def _open_arm(browser, live_server, name: str):
    """A 1400 × 900 page on the library arm ``name``, derived (the 3D view left out: not about
    it): its context, page, the page's errors as they come, and the arm."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    ctx.route("**/viser/**", lambda route: route.abort())
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    arm = httpx.get(f"{live_server}/api/arms/{name}").json()
    page.goto(f"{live_server}/?arm={name}")
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    wait_done(page, arm["name"])
    return ctx, page, errors, arm


def test_paper_walk_on_stanford_then_puma(browser, live_server, artifacts):
    ctx, page, errors, stanford = _open_arm(browser, live_server, "stanford")
    page.click("nav.tabs [data-tab='paper']")
    assert page.get_attribute("#tab-button-paper", "aria-selected") == "true"
    assert page.is_visible("#tab-paper")
    arm = page.evaluate("window.termscope.state.arm")  # the arm object the page sends
    mode = page.evaluate("window.termscope.state.mode")

    # 1. §2: the counts of D_ij, D_ijk, D_i, as the zero map counts them
    zeros = post(live_server, "/api/zeros", {"arm": arm, "mode": mode})
    step(page, 1, stanford["name"])
    full = expected_counts(6, zeros["classes"])
    assert shown_counts(page) == full
    shot(page, artifacts, "1-counts")

    # 2. the paper's 35 zeros with their classes, and their highlight on the zero map
    step(page, 2, stanford["name"])
    # the claim column quotes §4; the wrist symmetry is termscope's assumption, said as such
    claim = page.inner_text("#paper-step-2 .claim")
    assert ("“for the last four joints of the Stanford-Scheinman arm the following functions"
            " are identically zero”") in claim
    assert "an assumption the paper's text does not spell out" in claim
    paper = zeros["paper"]
    listed = paper["found"] + paper["missing"]
    assert page.inner_text("#paper-found").startswith(f"{len(paper['found'])} of {paper['listed']}")
    chips = page.eval_on_selector_all("#paper-zero-list li",
                                      "cs => cs.map(c => [c.dataset.name, c.dataset.class])")
    assert chips == [[fn, zeros["classes"][fn]] for fn in listed]
    assert len(chips) == paper["listed"]
    assert page.get_attribute("#paper-step-2 .verdict", "data-verdict") == (
        "agrees" if not paper["missing"] else "differs")
    shot(page, artifacts, "2-zeros")
    page.click("#paper-highlight")
    page.wait_for_selector("#zeromap.paper-focus .cell.paper")
    assert page.is_visible("#tab-zeros") and page.is_visible("#paper-focus-bar")
    outlined = page.eval_on_selector_all(
        "#zeromap .cell.paper", "cs => cs.map(c => [c.dataset.name, c.dataset.class])")
    assert {name for name, _ in outlined} == set(listed)
    assert all(zeros["classes"][name] == cls for name, cls in outlined)
    fills = page.eval_on_selector_all(
        "#zeromap .cell[data-zero='true']",
        "cs => cs.map(c => [c.classList.contains('paper'), getComputedStyle(c).backgroundColor])")
    panel = page.evaluate("() => getComputedStyle(document.querySelector('.left')).backgroundColor")
    assert all((colour != panel) == paper for paper, colour in fills)  # only the 35 coloured
    page.evaluate(SCROLL_TO_TABS)
    page.screenshot(path=str(artifacts / "paper-2-zero-map-highlight.png"))
    highlight_axe = axe_violations(page, live_server, "#tab-zeros")
    page.click("#paper-focus-back")
    assert page.is_visible("#paper-step-2")
    page.click("#paper-highlight")  # stop highlighting (the button toggles)
    page.wait_for_function("() => !document.querySelector('#zeromap.paper-focus')", arg=None)
    page.click("nav.tabs [data-tab='paper']")

    # 3. joints 1–3 with the wrist fixed: the API's count, then the page's own lock
    wrist = {"4": 0, "5": 0, "6": 0}
    code = post(live_server, "/api/codegen", {"arm": arm, "lock": wrist})["ops"]
    step(page, 3, stanford["name"])
    rows = ops_rows(page, "#paper-wrist-ops")
    assert [int(x) for x in rows[1][2:]] == [code["mul"], code["add"], code["trig"]]
    if (code["mul"], code["add"], code["trig"]) != (48, 26, 2):  # the paper's figure (§4)
        assert page.get_attribute("#paper-step-3 .verdict", "data-verdict") == "differs"
        link = page.get_attribute("#paper-step-3 .verdict a", "href")
        assert link == "/notes/paper-reproduction.md"
    assert "# The paper's claims" in httpx.get(f"{live_server}/notes/paper-reproduction.md").text
    shot(page, artifacts, "3-wrist")
    page.click("#paper-lock-wrist")
    locked = post(live_server, "/api/lock", {"arm": arm, "lock": wrist})
    page.wait_for_function("held => document.querySelector('#lock-state')?.dataset.locked === held",
                           arg="4,5,6", timeout=30_000)
    wait_done(page, locked["name"])
    assert page.evaluate("window.termscope.state.arm.joints.length") == 3
    held = page.eval_on_selector_all("#paper-lock .lock-joint.held",
                                     "js => js.map(j => j.dataset.joint)")
    assert held == ["4", "5", "6"]
    assert "Locked in the page" in page.inner_text("#lock-state")
    # every view follows the locked arm: the zero map has three joints' grids
    page.wait_for_function("() => document.querySelector('#grid-d3jk')"
                           " && !document.querySelector('#grid-d4jk')", arg=None, timeout=60_000)
    step(page, 3, locked["name"])
    rows = ops_rows(page, "#paper-wrist-ops")
    assert [int(x) for x in rows[1][2:]] == [code["mul"], code["add"], code["trig"]]
    step(page, 1, locked["name"])
    locked_arm = page.evaluate("window.termscope.state.arm")
    locked_zeros = post(live_server, "/api/zeros", {"arm": locked_arm, "mode": mode})
    counts = shown_counts(page)
    assert counts == expected_counts(3, locked_zeros["classes"])
    assert counts != full and counts["all"]["total"] == 3 ** 2 + 3 ** 3 + 3
    shot(page, artifacts, "3-locked")
    assert page.is_visible("#paper-locked-note")
    step(page, 2, locked["name"])  # the paper's list is the whole arm's: the step says so
    assert page.is_visible("#paper-zeros-locked")
    page.click("#lock-clear")
    wait_done(page, stanford["name"])
    assert page.evaluate("window.termscope.state.arm.joints.length") == 6
    assert page.evaluate("window.termscope.state.armName") == "stanford"
    # the user's own lock: joint 6 held at 90°
    page.check("#paper-lock [data-lock-joint='6']")
    page.fill("#paper-lock [data-lock-value='6']", "90")
    page.dispatch_event("#paper-lock [data-lock-value='6']", "change")
    page.click("#lock-apply")
    page.wait_for_function("held => document.querySelector('#lock-state')?.dataset.locked === held",
                           arg="6", timeout=30_000)
    assert "joint 6 at 90°" in page.inner_text("#lock-state")
    assert page.evaluate("window.termscope.state.arm.joints.length") == 5
    name6 = page.evaluate("window.termscope.state.arm.name")
    step(page, 1, name6)
    assert shown_counts(page)["all"]["total"] == 5 ** 2 + 5 ** 3 + 5
    page.click("#lock-clear")
    wait_done(page, stanford["name"])

    # 4. D11 simplified over the workspace (no assumption on the motion)
    simplified = post(live_server, "/api/simplify", {"arm": arm, "workspace": {}, "function": "D11",
                                                     "accuracy": 0.95})
    step(page, 4, stanford["name"])
    shown = float(page.get_attribute("#paper-d11-accuracy", "data-value"))
    assert shown == pytest.approx(simplified["accuracy"]["relative_to_peak"], rel=1e-9)
    rows = {r[0]: [int(x) for x in r[2:]] for r in ops_rows(page, "#paper-d11-ops")}
    ops = simplified["ops"]
    assert rows["exact"] == [ops["exact"][k] for k in ("mul", "add", "trig")]
    simple = next(v for k, v in rows.items() if k.startswith("simplified"))
    assert simple == [ops["simplified"][k] for k in ("mul", "add", "trig")]
    terms = page.get_attribute("#paper-d11-simplified", "data-terms")
    assert terms == str(simplified["monomials"]["kept"])
    shot(page, artifacts, "4-d11")

    # 5. slow vs fast: the kind shares at speed factors 0.1, 1 and 3 along the motion on screen
    motion = {k: v for k, v in page.evaluate("window.termscope.state.motion").items()
              if v is not None}
    sweep = post(live_server, "/api/significance/speeds",
                 {"arm": arm, "motion": motion, "speeds": [0.1, 1, 3]})
    step(page, 5, stanford["name"])
    cells = page.eval_on_selector_all("#paper-speeds tbody tr[data-kind] td[data-value]",
                                      "cs => cs.map(c => [c.closest('tr').dataset.kind,"
                                      " Number(c.dataset.speed), Number(c.dataset.value)])")
    # kinds zero at every speed (Stanford's file gives no drive) are named apart, not ranked
    loaded = [kind for kind, shares in sweep["kinds"].items() if any(shares)]
    assert len(cells) == 3 * len(loaded) < 3 * len(sweep["kinds"])
    absent = page.inner_text("#paper-speeds-absent")
    assert "actuator inertia" in absent and "Coulomb friction" in absent
    for kind, speed, value in cells:
        assert value == pytest.approx(sweep["kinds"][kind][sweep["speeds"].index(speed)], rel=1e-12)
    first = page.eval_on_selector("#paper-speeds tbody tr", "r => r.dataset.kind")
    assert first == max(sweep["kinds"], key=lambda k: sweep["kinds"][k][0])
    gravity = sweep["kinds"]["gravity"]
    assert gravity[0] > gravity[-1]  # gravity dominates slow motion, less so fast
    assert page.get_attribute("#paper-step-5 .verdict", "data-verdict") == "agrees"
    shot(page, artifacts, "5-speeds")

    # accessibility on the tab, and the 800 px layout
    found = {}
    for n in (1, 2, 3, 4, 5):
        step(page, n, stanford["name"])
        found[n] = axe_violations(page, live_server, "#tab-paper")
    page.emulate_media(color_scheme="dark")  # dark mode by prefers-color-scheme
    for n in (2, 3, 4, 5):
        step(page, n, stanford["name"])
        found[f"dark {n}"] = axe_violations(page, live_server, "#tab-paper", colours_only=True)
    shot(page, artifacts, "dark-5-speeds")
    page.emulate_media(color_scheme="light")
    found["zero map highlight"] = highlight_axe
    (artifacts / "paper-axe.txt").write_text(repr(found))
    assert not any(found.values()), found
    page.set_viewport_size({"width": 800, "height": 900})
    page.click("#paper .paper-nav [data-goto='2']")
    assert page.evaluate("() => { const t = document.querySelector('#tab-paper');"
                         " return t.scrollWidth <= t.clientWidth; }")
    shot(page, artifacts, "800px-2-zeros")
    page.click("#paper .paper-nav [data-goto='4']")
    assert page.evaluate("() => { const t = document.querySelector('#tab-paper');"
                         " return t.scrollWidth <= t.clientWidth; }")
    shot(page, artifacts, "800px-4-d11")
    page.set_viewport_size({"width": 1400, "height": 900})

    # the same walk on the PUMA 560: every step runs on it, the Stanford claims say so
    puma = httpx.get(f"{live_server}/api/arms/puma560").json()
    page.select_option("#arm-select", "puma560")
    wait_done(page, puma["name"])
    page.click("nav.tabs [data-tab='paper']")
    # the steps computed for the Stanford arm say so until they are computed for this one
    assert "computed for Stanford arm" in page.get_attribute("#paper-result-1", "data-stale")
    assert page.is_visible("#paper-intro [data-stanford-specific]")
    puma_arm = page.evaluate("window.termscope.state.arm")
    puma_zeros = post(live_server, "/api/zeros", {"arm": puma_arm, "mode": mode})
    assert puma_zeros["paper"] is None
    step(page, 1, puma["name"])
    assert shown_counts(page) == expected_counts(6, puma_zeros["classes"])
    step(page, 2, puma["name"])
    assert page.is_visible("#paper-result-2 [data-stanford-specific]")
    assert page.query_selector("#paper-zero-list") is None
    step(page, 3, puma["name"])
    assert page.is_visible("#paper-result-3 [data-stanford-specific]")
    puma_code = post(live_server, "/api/codegen", {"arm": puma_arm, "lock": wrist})["ops"]
    rows = ops_rows(page, "#paper-wrist-ops")
    assert [int(x) for x in rows[1][2:]] == [puma_code["mul"], puma_code["add"], puma_code["trig"]]
    step(page, 4, puma["name"])
    assert page.is_visible("#paper-result-4 [data-stanford-specific]")
    step(page, 5, puma["name"])
    shot(page, artifacts, "puma-5-speeds")
    page.click("#paper .paper-nav [data-goto='2']")
    shot(page, artifacts, "puma-2-zeros")

    # a new motion: step 5 says its result is for the previous one while the new one is asked
    # for; another arm then cancels that request (AbortController), which is never drawn
    page.evaluate(LOG_REQUESTS)
    # the first request is kept in flight (never answered), later ones go through
    hold_first_request(page, "**/api/significance/speeds")
    page.click("nav.tabs [data-tab='analysis']")
    page.fill("[data-motion='duration']", "3")
    page.press("[data-motion='duration']", "Enter")
    page.click("nav.tabs [data-tab='paper']")
    page.click("#paper .paper-nav [data-goto='5']")
    page.wait_for_function("() => window.requests.includes('fetch /api/significance/speeds')",
                           arg=None)
    assert "previous motion" in page.get_attribute("#paper-result-5", "data-stale")
    page.select_option("#arm-select", "stanford")
    page.wait_for_function("() => window.requests.includes('abort /api/significance/speeds')",
                           arg=None, timeout=30_000)
    wait_done(page, stanford["name"])
    step(page, 5, stanford["name"])
    assert page.get_attribute("#paper-result-5", "data-arm") == stanford["name"]
    assert not errors, errors
    ctx.close()


def test_step_5_on_a_motion_without_velocity_terms_says_so(browser, live_server):
    """The planar 2R arm's motion stretched → up (its default before) turns joint 1 alone with
    the arm stretched: centripetal and Coriolis are zero at every speed. Step 5 said "agrees …
    their share grows with speed" (0 → 0, "growing as the speed squared"); it says it cannot."""
    ctx, page, errors, planar = _open_arm(browser, live_server, "planar_2r")
    page.click("nav.tabs [data-tab='analysis']")
    page.select_option("[data-motion='to']", "up")
    page.wait_for_function("() => window.termscope.state.motion.to === 'up'")
    arm = page.evaluate("window.termscope.state.arm")
    motion = {k: v for k, v in page.evaluate("window.termscope.state.motion").items()
              if v is not None}
    sweep = post(live_server, "/api/significance/speeds",
                 {"arm": arm, "motion": motion, "speeds": [0.1, 1, 3]})
    assert not any(sweep["kinds"]["centripetal"]) and not any(sweep["kinds"]["coriolis"])
    page.click("nav.tabs [data-tab='paper']")
    step(page, 5, planar["name"])
    assert page.get_attribute("#paper-step-5 .verdict", "data-verdict") == "note"
    assert "cannot show them growing" in page.inner_text("#paper-step-5 .verdict")
    assert "growing as the speed squared" not in page.inner_text("#paper-speeds-summary")
    assert not errors, errors
    ctx.close()


FONT_PX = "sel => parseFloat(getComputedStyle(document.querySelector(sel)).fontSize)"


def test_presentation_mode_and_the_worked_derivation(browser, live_server, artifacts):
    """Presentation mode at 1920 × 1080: the key P and the "present" button enter it, one step a
    screen with text ≥ 24 px and nothing over it, → / ← page, Esc leaves; the view session is
    told (large labels). Step 7 works a function out term by term as POST /api/worked does, the
    Equations tab's button opens it on that function; axe finds nothing serious on every step
    in presentation mode, on the Stanford arm and the PUMA 560."""
    ctx, page, errors, stanford = _open_arm(browser, live_server, "stanford")
    page.set_viewport_size({"width": 1920, "height": 1080})
    # Eq. 1's q̈ is one combining diaeresis (U+0308), as the Glossary writes it
    formula = page.inner_text("#paper-step-1 .formula")
    assert "q\u0308" in formula and "\u0307\u0307" not in formula
    page.keyboard.press("p")
    page.wait_for_function("() => document.body.classList.contains('presenting')")
    assert page.is_visible("#tab-paper") and not page.is_visible("header.top")
    assert not page.is_visible("#editor-box") and page.is_visible("#viser-frame")
    step(page, 1, stanford["name"])
    for selector in ("#paper-step-1 .claim p", "#paper-counts td", "#paper-step-1 h3"):
        assert page.evaluate(FONT_PX, selector) >= 24, selector
    # the step's title is the top of the screen, not under anything
    assert page.evaluate("""() => { const h = document.querySelector('#paper-step-1 h3');
        const r = h.getBoundingClientRect();
        return r.top >= 0 && h.contains(document.elementFromPoint(r.left + 5, r.top + 5)); }""")
    frame = page.eval_on_selector("#viser-frame", "f => f.getBoundingClientRect().width")
    assert frame > 700  # the 3D view large beside the step
    session = page.get_attribute("#viser-frame", "data-session")
    page.wait_for_function("id => fetch(`/api/view/sessions/${encodeURIComponent(id)}`)"
                           ".then(r => r.json()).then(s => s.presenting === true)", arg=session)
    page.keyboard.press("ArrowRight")
    step(page, 2, stanford["name"])
    assert page.evaluate("window.termscope.state.paperStep") == 2
    assert page.evaluate(FONT_PX, "#paper-zero-list .chip") >= 24
    assert not page.is_visible("#paper-step-1")
    page.keyboard.press("ArrowLeft")
    assert page.evaluate("window.termscope.state.paperStep") == 1
    page.keyboard.press("Escape")
    page.wait_for_function("() => !document.body.classList.contains('presenting')")
    assert page.is_visible("header.top")
    page.wait_for_function("id => fetch(`/api/view/sessions/${encodeURIComponent(id)}`)"
                           ".then(r => r.json()).then(s => s.presenting === false)", arg=session)

    # step 7: D12 worked out, as the API answers; another function picked from its select
    page.click("#paper-present")
    page.wait_for_function("() => document.body.classList.contains('presenting')")
    arm = page.evaluate("window.termscope.state.arm")
    mode = page.evaluate("window.termscope.state.mode")
    worked = post(live_server, "/api/worked", {"arm": arm, "mode": mode, "function": "D12"})
    step(page, 7, stanford["name"])
    rows = page.eval_on_selector_all("#paper-worked-terms tbody tr",
                                     "rs => rs.map(r => [Number(r.dataset.p), r.dataset.zero])")
    assert rows == [[t["p"], str(t["zero"]).lower()] for t in worked["terms"]]
    assert page.get_attribute("#paper-step-7 .verdict", "data-verdict") == "agrees"
    assert page.is_visible("#paper-worked-sum math") and page.is_visible("#paper-worked-excluded")
    zero_row = page.inner_text("#paper-worked-terms tr[data-zero='true'] .worked-why")
    assert worked["terms"][0]["reason"] in zero_row
    page.select_option("#paper-worked-select", "D212")
    page.wait_for_function("() => document.querySelectorAll('#paper-worked-terms tbody tr').length"
                           " && [...document.querySelectorAll('#paper-worked-terms tbody tr')]"
                           ".every(r => r.dataset.zero === 'true')", timeout=60_000)
    assert "Eq. 5" in page.inner_text("#paper-step-7 .verdict")
    page.screenshot(path=str(artifacts / "paper-present-7.png"))
    page.keyboard.press("Escape")
    # the Equations tab's button: the function on screen there, worked out on the Paper tab
    page.click("nav.tabs [data-tab='equations']")
    page.select_option("#function-select", "D23")
    page.click("#work-it")
    assert page.evaluate("[window.termscope.state.tab, window.termscope.state.paperStep]") == [
        "paper", 7]
    page.wait_for_function("() => document.querySelector('#paper-worked-select')?.value === 'D23'"
                           " && document.querySelector('#paper-result-7').dataset.done === '1'",
                           timeout=60_000)

    # the whole walk in presentation mode, axe clean, on the Stanford arm and the PUMA 560
    found = {}
    page.keyboard.press("p")
    for name, title in (("stanford", stanford["name"]), ("puma560", None)):
        if name != "stanford":
            page.keyboard.press("Escape")
            page.select_option("#arm-select", name)
            title = httpx.get(f"{live_server}/api/arms/{name}").json()["name"]
            wait_done(page, title)
            page.keyboard.press("p")
        for n in range(1, 8):
            step(page, n, title)
            found[f"{name} {n}"] = axe_violations(page, live_server, "#tab-paper")
        page.screenshot(path=str(artifacts / f"paper-present-{name}-7.png"))
    (artifacts / "paper-present-axe.txt").write_text(repr(found))
    assert not any(found.values()), found
    assert not errors, errors
    ctx.close()


def test_a_what_if_row_applies_and_goes_back_and_the_claims_export(browser, live_server):
    """Step 2's what-if on Stanford: "…the symmetry were not declared?" puts the arm without its
    declared symmetries on screen (its 10 zeros by symmetry gone), "← back" the arm from before
    (10 again). The claims table downloads as a LaTeX tabular of the 7 steps and as CSV that
    parses, step 2's row the live result on the arm on screen."""
    ctx, page, errors, arm = _open_arm(browser, live_server, "stanford")
    page.click("nav.tabs [data-tab='paper']")
    step(page, 2, arm["name"])
    assert "zero by symmetry: 10" in page.inner_text("#paper-result-2")
    page.click("#whatif-symmetry")
    page.wait_for_function("() => window.termscope.state.arm.joints.every("
                           "j => !(j.symmetry || []).length)", timeout=30_000)
    step(page, 2, arm["name"])
    assert "zero by symmetry" not in page.inner_text("#paper-result-2")
    assert "on screen: the arm without its declared symmetries" in page.inner_text("#whatif-2")
    page.click("#whatif-back-2")
    page.wait_for_function("() => window.termscope.state.arm.joints.some("
                           "j => (j.symmetry || []).length)", timeout=30_000)
    step(page, 2, arm["name"])
    assert "zero by symmetry: 10" in page.inner_text("#paper-result-2")
    assert not page.locator("#whatif-back-2").count()
    with page.expect_download() as info:
        page.click("#claims-latex")
    latex = Path(info.value.path()).read_text(encoding="utf-8")
    lines = latex.splitlines()
    assert lines[1].startswith("\\begin{tabular}") and lines[-1] == "\\end{tabular}"
    assert lines[3] == "step & section & claim & the paper & this page (arm) & verdict \\\\"
    body = [line for line in lines if re.match(r"^\d+ & ", line)]
    assert [int(line.split(" & ")[0]) for line in body] == list(range(1, 8))
    assert all(line.endswith("\\\\") and line.count(" & ") == 5 for line in body)
    assert "(Stanford arm)" in body[1] and "\\S{}2" in body[1]
    with page.expect_download() as info:
        page.click("#claims-csv")
    rows = list(csv.reader(io.StringIO(Path(info.value.path()).read_text(encoding="utf-8"))))
    assert rows[0] == ["step", "section", "claim", "the paper", "this page (arm)", "verdict"]
    assert [r[0] for r in rows[1:]] == [str(i) for i in range(1, 8)]
    assert rows[2][4].endswith("(Stanford arm)") and rows[2][5]
    assert "not computed yet" in rows[7][4]  # step 7 never opened
    assert not errors, errors
    ctx.close()
