"""The report page (app/reports/render.py, Jinja2 templates with autoescape) says what the
browser page says: escaped user text, angles in degrees, the motion in words, numbers in the
page's one format (3 significant digits, U+2212 minus, × 10ⁿ, shares as percentages), the
distinct-function zero count (71 of 153 for Stanford), the zero map's cells named as the page
names them, equations as
MathML collected on the parameters as the page shows them (term by term for reports saved
before that form), plots drawn by the page's own plot code; and any stored body still opens,
section by section."""

from __future__ import annotations

import copy
import json
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.dynamics.collect import collect_on_parameters
from app.dynamics.model import derive
from app.dynamics.vocabulary import vocabulary
from app.reports.numbers import fmt, given, pct, term_label
from app.reports.render import (
    CSS,
    STATIC_JS,
    UNREADABLE,
    distinct_names,
    mathml_terms,
    motion_text,
    plot_script,
    render_report,
    report_csp,
    script_hash,
)
from app.server import create_app
from app.web.settings import Settings

EVIL = '<script>alert("x")</script>'


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    settings = Settings(data_dir=tmp_path_factory.mktemp("data"), view=False, workers=1,
                        database_url=None, allowed_hosts="testserver")
    with TestClient(create_app(settings)) as c:
        yield c


def _stanford() -> dict:
    return copy.deepcopy(load_arm("stanford").model_dump(mode="json"))


def _saved(client: TestClient, **body: object) -> dict:
    created = client.post("/api/reports", json=body)
    assert created.status_code == 201, created.text
    return client.get(f"/api/reports/{created.json()['id']}").json()


def test_autoescape_holds_for_title_and_arm_name():
    arm = _stanford()
    arm["name"] = EVIL
    arm["source"] = EVIL
    page = render_report({"title": EVIL, "arm": arm, "motion": {"type": EVIL, "from": EVIL},
                          "thresholds": {EVIL: 0.05}, "mode": EVIL})
    assert "<script>alert" not in page
    assert page.count("&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt;") >= 6
    # the only scripts are the page's own: the plot data block (none here) and nothing else
    assert re.findall(r"<script[^>]*>", page) == ['<script type="application/json" '
                                                  'id="report-data">']


def test_revolute_alpha_in_degrees():
    arm = _stanford()  # joint 1: revolute, α = -π/2, limits ±170°
    page = render_report({"title": "t", "arm": arm})
    row = re.search(r"<tr><td>1</td><td>R</td>(.*?)</tr>", page).group(1)
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    assert cells[3] == "−90°"  # α, with a minus sign
    assert cells[0] == "0°"  # θ
    assert cells[-1] == "−170° … 170°"
    assert "α (°)" in page and "α (rad)" not in page
    prismatic = re.search(r"<tr><td>3</td><td>P</td>(.*?)</tr>", page).group(1)
    assert " m</td>" in prismatic and "°</td>" in prismatic  # limits in m, α in °


def test_the_arm_table_shows_a_joints_drive_when_there_is_one():
    """The PUMA's rotors and friction get a column; the Stanford arm, without
    drives, keeps its table as it was."""
    puma = load_arm("puma560").model_dump(mode="json")
    page = render_report({"title": "t", "arm": puma})
    row = re.search(r"<tr><td>2</td><td>R</td>(.*?)</tr>", page).group(1)
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    # J_a computed (3 significant digits), J_m, G, b and f as given (as the editor shows them)
    assert cells[-1] == "J_a 4.75 (J_m 0.000409, G 107.815); b 9.497, f 10.62"
    assert "drive (J_a = G² J_m" in page
    assert "drive (J_a" not in render_report({"title": "t", "arm": _stanford()})


def test_motion_in_words_and_json_collapsed():
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 2.0,
              "samples": 300, "speed": 1.0}
    assert motion_text(motion, {}) == ("quintic from pose home to pose reach in 2 s, "
                                       "300 samples, speed ×1")
    page = render_report({"title": "t", "arm": _stanford(), "motion": motion})
    assert "<p>quintic from pose home to pose reach in 2 s, 300 samples, speed ×1.</p>" in page
    assert re.search(r"<details><summary>as stored \(JSON\)</summary><pre>\{\n "
                     r"&#34;type&#34;: &#34;quintic&#34;", page)
    arm = _stanford()
    poses = motion_text({"type": "quintic", "from": [0, 1.5707963267948966, 0.5, 0, 0, 0],
                         "to": "reach", "duration": 1, "samples": 10}, arm)
    assert poses.startswith("quintic from (0°, 90°, 0.5 m, 0°, 0°, 0°) to pose reach in 1 s")


def test_kinds_the_arm_has_no_term_of_are_named_apart_not_tabulated():
    totals = {"gravity": 0.75, "effective_inertia": 0.25, "viscous_friction": 0.0,
              "coulomb_friction": 0.0}
    significance = {"totals": totals, "absent_kinds": ["viscous_friction", "coulomb_friction"],
                    "forces": [], "ranking": []}
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    table = page.split("Share of each kind of term")[1].split("</table>")[0]
    assert "gravity" in table and "effective inertia" in table
    assert "friction" not in table.lower()
    assert ("Not in this arm (no term of the kind): viscous friction, Coulomb friction."
            in page)
    # a stored report from before absent_kinds: every kind tabulated, as it was
    del significance["absent_kinds"]
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    assert "Not in this arm" not in page
    assert "friction" in page.split("Share of each kind of term")[1].split("</table>")[0].lower()


def test_operation_counts_name_the_form_of_the_exact_code():
    counts = {"exact": {"mul": 212, "add": 147, "trig": 8}, "exact_form": "rnea",
              "exact_closed_form": {"mul": 285, "add": 186, "trig": 6},
              "simplified": {"mul": 149, "add": 91, "trig": 6}}
    significance = {"totals": {}, "forces": [], "ranking": [], "threshold": 0.01,
                    "simplified": {"kept": [], "dropped": [], "ops": counts}}
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    table = page.split("Operation counts of the generated code")[1].split("</table>")[0]
    rows = re.findall(r"<tr><td>([^<]*)</td><td[^>]*>(\d+)</td>", table)
    assert rows == [("F exact, Newton–Euler", "212"), ("F exact, closed form", "285"),
                    ("F simplified (closed form)", "149")], rows
    # a report from before exact_form: the exact row as it was named then
    del counts["exact_form"], counts["exact_closed_form"]
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    assert "<td>F exact</td>" in page and "Newton–Euler" not in page


def test_numbers_rounded_to_significant_digits():
    significance = {"threshold": 0.000300000000000002, "totals": {"gravity": 0.123456789},
                    "forces": [{"joint": 1, "peak": 12.3456, "rms": 0.000300000000000002,
                                "terms": [{"label": "D1", "kind": "gravity",
                                           "peak": 0.000300000000000002, "rms": 1.0,
                                           "share": 0.5}]}],
                    "simplified": {"kept": ["D1"], "accuracy": {"motion": {"F1": {
                        "max": 0.000300000000000002, "rms": 2.0000000000000004}}}},
                    "ranking": [{"joint": 1, "label": "D1"}]}
    page = render_report({"title": "t", "arm": _stanford(), "thresholds": {"significance":
                          0.000300000000000002}, "results": {"significance": significance}})
    text = page.split("<h2>Thresholds</h2>")[1].split("<details>")[0] + page.split(
        "</details>")[-1]  # all but the JSON as stored
    text = re.sub(r"<script.*?</script>", "", text, flags=re.S)  # and the plots' data
    assert "0.000300000000000002" not in text and "2.0000000000000004" not in text
    assert "ε = 0.0003)" in page and "peak 12.3, RMS 3 × 10⁻⁴" in page
    # shares and errors relative to the peak as percentages, as on the page (format.js pct)
    assert '<td class="num">12.3 %</td>' in page and '<td class="num">200 %</td>' in page
    assert '<td class="num">50 %</td>' in page and '<td class="num">0.03 %</td>' in page
    assert "0.1235" not in text and "0.5</td>" not in text


def test_force_values_carry_their_unit():
    significance = {"forces": [{"joint": 1, "peak": 2.5, "rms": 1.25, "unit": "N·m",
                                "reference": 10.0, "reference_kind": "torque_limit"},
                               {"joint": 3, "peak": 4.0, "rms": 2.0, "unit": "N"}]}
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    assert "F1: peak 2.5 N·m, RMS 1.25 N·m; shares against its torque limit 10 N·m" in page
    assert "F3: peak 4 N, RMS 2 N</h3>" in page


@pytest.mark.slow
def test_distinct_zero_count_equals_the_page_for_stanford(client):
    report = _saved(client, arm="stanford", mode="symbolic")
    page = render_report(report)
    # the page's zero map counts distinct functions (static/js/zeromap.js, distinctNames)
    zeros = client.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"}).json()
    names = distinct_names(6)
    assert len(names) == 153 == len(set(names))
    zero = sum(1 for x in names if zeros["classes"].get(x, "nonzero") != "nonzero")
    assert zero == 71
    assert "71 of 153 distinct functions are identically zero (" in page
    assert "of 258" not in page and "118 of" not in page
    assert "parameter mode symbolic (nonzero parameters as symbols)" in page


def test_equations_typeset_collected_on_the_parameters(client):
    """The report writes each exact function as the page does by default: collected on the
    parameters (app.dynamics.collect), one wrapping group per parameter monomial."""
    report = _saved(client, arm="stanford", mode="symbolic")
    d11 = report["computed"]["equations"]["D11"]
    model = derive(load_arm("stanford"), "symbolic")
    form = collect_on_parameters(model.function("D11"), model.variables, model.params.symbols)
    assert d11["collected"]["groups"] == form.mathml_pieces()
    page = render_report(report)
    block = page.split('<div class="eq collected" role="group" aria-label="D11">')[1]
    block = block.split("</div>")[0]
    assert block.startswith('<span class="lhs"><math xmlns="http://www.w3.org/1998/Math/MathML">'
                            "<msub><mi>D</mi><mn>11</mn></msub><mo>=</mo></math></span>")
    assert block.count('<span class="group') == len(form.groups)
    assert block.count('<span class="group wrapped">') == sum(len(g.terms) > 1
                                                             for g in form.groups)
    assert block.count("<math") == 1 + sum(len(g) for g in form.mathml_pieces())
    assert "0.0592686288*C2" not in page and "eqtext" not in page  # no code text


def test_a_report_saved_without_the_collected_form_is_typeset_term_by_term(client):
    report = _saved(client, arm="stanford", mode="symbolic")
    for entry in report["computed"]["equations"].values():
        del entry["collected"]  # as saved before the collected form
    d11 = report["computed"]["equations"]["D11"]
    terms = mathml_terms(d11["mathml"])
    assert terms is not None and len(terms) > 5
    page = render_report(report)
    block = page.split('<div class="eq wrapped" title="D11: ')[1].split('<div class="eq')[0]
    assert block.count('<div class="term"><math') == len(terms)
    assert "<msub><mi>D</mi><mn>11</mn></msub><mo>=</mo>" in block  # "D11 =" first
    assert mathml_terms("<math><mi>x</mi></math>") is None


@pytest.mark.parametrize("junk", [
    {"arm": "not an arm", "computed": [], "results": {"significance": {"forces": 7}}},
    {"arm": {"joints": [{"alpha": "x", "limits": "ab"}]}, "motion": {"type": 3, "from": {}},
     "computed": {"n": "six", "classes": {"D11": []}}, "thresholds": [1, None]},
    {"results": {"significance": {"totals": 5, "simplified": {"kept": 3}},
                 "speeds": {"speeds": [1, "x"], "kinds": 3}},
     "computed": {"n": 2, "classes": {"D11": "eq5"}, "equations": {"D11": 5}}},
    None, [], "text",
])
def test_junk_bodies_still_render_section_by_section(junk):
    page = render_report(junk)
    assert page.startswith("<!doctype html>") and page.rstrip().endswith("</html>")
    if isinstance(junk, dict) and junk.get("computed", {}) not in ([], None):
        assert UNREADABLE in page


def test_unreadable_section_keeps_its_title_and_the_others():
    page = render_report({"title": "kept", "arm": {"name": "a", "joints": []},
                          "computed": {"n": 2, "classes": {"D11": "eq5"},
                                       "equations": {"D11": 5}}})
    assert "<h1>kept</h1>" in page and "Zero map" in page
    assert "<h2>Exact equations</h2><p class=\"unreadable\">" + UNREADABLE in page


@pytest.mark.slow
def test_csp_hash_matches_the_inline_plot_script(client):
    report = _saved(client, arm="planar_2r", results={"significance": {
        "t": [0, 1], "forces": [{"joint": 1, "F": [0, 1]}]}})
    page = render_report(report)
    scripts = re.findall(r"<script>(.*?)</script>", page, re.S)
    assert len(scripts) == 1
    assert script_hash(scripts[0]) in report_csp()


def test_templates_ship_with_the_package():
    templates = Path(__file__).resolve().parents[2] / "app" / "reports" / "templates"
    assert {"report.html", "macros.html", "unreadable.html"} <= {
        p.name for p in templates.glob("*.html")}


def test_the_report_plots_with_the_pages_own_plot_code():
    """One plot script, inlined: the page's modules (format.js, plots.js, report-plots.js)
    without their import lines and export keywords, every builder the page exports there."""
    script = plot_script()
    plots = (STATIC_JS / "plots.js").read_text(encoding="utf-8")
    exported = re.findall(r"^export (?:function|const) (\w+)", plots, re.M)
    assert {"forceTraces", "forceTitle", "forceLayout", "keptAt", "speedPlots"} <= set(exported)
    for name in exported:
        assert re.search(rf"^(?:function|const) {name}\b", script, re.M), name
    assert not re.search(r"^\s*(?:import|export)\b", script, re.M)
    assert script.count("drawReportPlots();") == 1
    page = render_report({"title": "t", "arm": _stanford(), "results": {"significance": {
        "t": [0, 1], "threshold": 0.05, "forces": [
            {"joint": j, "F": [0, 1], "by_kind": {"gravity": [0, 1], "nonsense": [1, 2]},
             "terms": [{"kind": "gravity", "peak": 1, "of_peak_F": 1}]} for j in (1, 3)]}}})
    assert re.findall(r"<script>(.*?)</script>", page, re.S) == [script]
    assert 'id="plot-F1"' in page and 'id="plot-F3"' in page and 'id="plot-F2"' not in page
    data = json.loads(re.search(r'id="report-data">(.*?)</script>', page, re.S).group(1))
    # the vocabulary's kinds as GET /api/vocabulary answers them: the page's labels and colours
    assert data["kinds"] == vocabulary()["term_kinds"]
    assert data["joint_types"] == "RRPRRR"  # Stanford: F3 in N
    assert data["significance"]["forces"][0]["by_kind"] == {"gravity": [0.0, 1.0]}


def test_a_report_without_results_has_no_plot_script():
    page = render_report({"title": "t", "arm": _stanford()})
    assert "<h2>Plots</h2>" not in page and "<script>" not in page


def _contrast(a: str, b: str) -> float:
    def luminance(colour: str) -> float:
        value = colour.lstrip("#")
        value = "".join(c * 2 for c in value) if len(value) == 3 else value
        channels = [int(value[i:i + 2], 16) / 255 for i in (0, 2, 4)]
        r, g, b = (c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4
                   for c in channels)
        return 0.2126 * r + 0.7152 * g + 0.0722 * b
    high, low = sorted((luminance(a), luminance(b)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def test_zero_class_fills_carry_readable_text():
    """The zero map's fills in the report: text at WCAG AA contrast (4.5:1), as on the page
    (axe-core found "zero by Eq. 6", white on #6b7a8f, at 4.37:1)."""
    fills = re.findall(r"\.c-[\w-]+\{background:(#[0-9a-f]{6});color:(#[0-9a-f]{3,6})\}", CSS)
    assert len(fills) >= 6
    for fill, text in fills:
        assert _contrast(fill, text) >= 4.5, (fill, text)


def test_the_saving_time_reads_to_the_minute_in_utc() -> None:
    html = render_report({"id": "r1", "title": "t", "created": "2026-12-15 19:12:06.530819+01:00",
                          "arm": {}, "results": {}})
    assert "saved 2026-12-15 18:12 UTC" in html and "06.530819" not in html


def test_the_threshold_reads_as_on_the_page():
    """ε to 3 significant digits (the page's format.js epsilon): the slider's 0.011834 is
    0.0118 in the heading, as in the page's plot titles the report draws."""
    significance = {"threshold": 0.011834, "forces": [], "ranking": [],
                    "simplified": {"kept": [], "dropped": []}}
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    assert "threshold ε = 0.0118)" in page


def test_the_zero_map_names_its_cells_as_the_page_does():
    """Each cell the function's name on its class's fill, as the page's zero map draws it
    (zeromap.js functionName): the lower triangle of D_ij is D12, not D21, and no cell is a
    bare "0"; rows and columns numbered; the class and the server's reason in the title."""
    classes = {"D11": "nonzero", "D12": "eq5", "D21": "eq5", "D22": "nonzero",
               "D1": "nonzero", "D2": "eq6"}
    classes |= {f"D{i}{j}{k}": "nonzero" for i in (1, 2) for j in (1, 2) for k in (1, 2)}
    classes["D112"] = classes["D121"] = "geometry"
    computed = {"n": 2, "classes": classes,
                "zeros": {"reasons": {"D12": "Eq. 5: joint 2 is revolute"}}}
    page = render_report({"title": "t", "arm": {}, "computed": computed})
    block = page.split("<b>D_ij (row i, column j; D_ij = D_ji)</b>")[1].split("</table>")[0]
    rows = re.findall(r"<tr>(.*?)</tr>", block)
    assert re.findall(r"<th>(\d*)</th>", rows[0]) == ["", "1", "2"]
    assert [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in rows[1:]] == [
        ["D11", "D12"], ["D12", "D22"]]
    assert block.count('class="c-eq5" title="D12: zero by Eq. 5 — joint 2 is revolute"') == 2
    assert "D21" not in block and ">0<" not in page
    sliced = page.split("<b>D_1jk (row j, column k; D_1jk = D_1kj)</b>")[1].split("</table>")[0]
    assert [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in re.findall(
        r"<tr>(.*?)</tr>", sliced)[1:]] == [["D111", "D112"], ["D112", "D122"]]
    assert "<b>D_i (gravity loads)</b>" in page and ">D2</td>" in page


def test_the_motion_in_words_says_the_time_its_axis_spans():
    """At speed ×3 a 2 s motion is run in 0.667 s: the report says so, as the page does."""
    words = motion_text({"type": "quintic", "from": "home", "to": "reach", "duration": 2,
                         "samples": 100, "speed": 3}, {})
    assert words == ("quintic from pose home to pose reach in 0.667 s (2 s at speed ×3), "
                     "100 samples, speed ×3")


@pytest.mark.parametrize(("value", "shown", "share"), [
    (0.123456, "0.123", "12.3 %"), (-0.000285, "−2.85 × 10⁻⁴", "−0.0285 %"),
    (12345.6, "1.23 × 10⁴", "1230000 %"), (0.95, "0.95", "95 %"), (1e-7, "10⁻⁷", "10⁻⁵ %"),
    (0.00099999, "10⁻³", "0.1 %"), (9999.9, "10000", "1000000 %"), (-2, "−2", "−200 %"),
    (0.0, "0", "0 %"), (None, "–", "–"), (float("nan"), "–", "–"),
])
def test_numbers_in_the_pages_format(value, shown, share):
    assert fmt(value) == shown and pct(value) == share


def test_given_values_read_as_the_editor_shows_them():
    assert [given(v) for v in (0.000409, 107.815, -1.5e-5, 0.4318, 1e-7, 3)] == [
        "0.000409", "107.815", "−0.000015", "0.4318", "10⁻⁷", "3"]


def test_the_ranking_writes_terms_in_the_glossarys_symbols():
    """As the page's ranking (format.js termLabel): q̈₂ and q̇₂², not qdd2 and qd2^2."""
    significance = {"forces": [{"joint": 1, "peak": 1.0, "rms": 0.5, "terms": [
        {"label": "D122 qd2^2", "kind": "centripetal", "peak": 1.0, "rms": 0.5, "share": 0.1},
        {"label": "Ja2 qdd2", "kind": "actuator_inertia", "peak": 1.0, "rms": 0.5,
         "share": 0.1}]}]}
    page = render_report({"title": "t", "arm": _stanford(),
                          "results": {"significance": significance}})
    assert "<td>D₁₂₂ q̇₂²</td>" in page and "<td>Jₐ,₂ q̈₂</td>" in page
    tables = page.split("<h2>Significance along the motion</h2>")[1].split("<script")[0]
    assert "qd2^2" not in tables and "qdd2" not in tables
    assert term_label("Fc2 sign(qd2)") == "f₂ sign(q̇₂)"
