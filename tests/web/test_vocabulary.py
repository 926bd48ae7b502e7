"""GET /api/vocabulary answers the core's words (app.dynamics.vocabulary) in the contract's
shape, and a report's HTML page uses the same labels and colours."""

from __future__ import annotations

import json

from app.dynamics.vocabulary import (
    COUNT_FORM_WORDS,
    COUNT_ROW_WORDS,
    KIND_WORDS,
    KINDS,
    MODE_WORDS,
    OVERLAY_WORDS,
    ZERO_CLASS_WORDS,
    ZERO_CLASSES,
)

from .helpers import QUINTIC


def test_vocabulary_answers_every_word_of_the_core(client) -> None:
    response = client.get("/api/vocabulary")
    assert response.status_code == 200
    body = response.json()
    assert list(body) == ["modes", "term_kinds", "zero_classes", "overlay", "count_forms",
                          "count_rows"]
    assert body["modes"] == [{"id": w.id, "label": w.label} for w in MODE_WORDS.values()]
    assert [m["id"] for m in body["modes"]] == ["numeric", "symbolic"]
    assert [k["id"] for k in body["term_kinds"]] == list(KINDS)
    assert body["term_kinds"][0] == {"id": "effective_inertia", "label": "effective inertia",
                                     "formula": "D_ii q̈_i", "colour": "#1f77b4",
                                     "unit": "kg·m²",
                                     "description": KIND_WORDS["effective_inertia"].description}
    for entry in body["term_kinds"]:
        word = KIND_WORDS[entry["id"]]
        assert entry == {"id": word.id, "label": word.label, "formula": word.formula,
                         "colour": word.colour, "unit": word.unit,
                         "description": word.description}
    assert [c["id"] for c in body["zero_classes"]] == list(ZERO_CLASSES) == [
        "eq5", "eq6", "geometry", "inertial_zeros", "symmetry", "parameters", "nonzero"]
    for entry in body["zero_classes"]:
        word = ZERO_CLASS_WORDS[entry["id"]]
        assert entry == {"id": word.id, "label": word.label, "colour": word.colour,
                         "description": word.description}
    assert body["zero_classes"][0]["label"] == "zero by Eq. 5"
    assert body["overlay"] == [
        {"id": "insignificant", "label": "insignificant (below ε)", "colour": "#f1d68a"},
        {"id": "significant", "label": "significant", "colour": "#5fb37c"}]
    assert body["overlay"] == [{"id": w.id, "label": w.label, "colour": w.colour}
                               for w in OVERLAY_WORDS.values()]
    assert [f["id"] for f in body["count_forms"]] == ["expanded", "cse", "code"]
    assert body["count_forms"] == [{"id": w.id, "label": w.label, "explain": w.explain}
                                   for w in COUNT_FORM_WORDS.values()]
    assert body["count_rows"] == [{"id": w.id, "label": w.label}
                                  for w in COUNT_ROW_WORDS.values()]
    assert body["count_rows"][1] == {"id": "exact_rnea", "label": "F exact, Newton–Euler"}


def test_report_cli_and_vocabulary_name_the_counts_alike(client) -> None:
    """The saved report's counts table and the CLI's line use the vocabulary's row names."""
    from app.cli import _ops_words
    from app.dynamics.vocabulary import count_row_label

    significance = client.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC,
                                                          "threshold": 0.05}).json()
    ops = significance["simplified"]["ops"]
    assert ops["exact_form"] == "rnea"  # Stanford: Newton–Euler is the cheaper exact code
    saved = client.post("/api/reports", json={"title": "counts", "arm": "stanford",
                                              "mode": "symbolic", "motion": QUINTIC,
                                              "results": {"significance": significance}})
    html = client.get(saved.json()["url"]).text
    line = _ops_words(ops)
    for label in ("F exact, Newton–Euler", "F exact, closed form", "F simplified (closed form)"):
        assert f"<td>{label}</td>" in html and label in line
    assert count_row_label("exact", "rnea") == "F exact, Newton–Euler"
    assert count_row_label("exact", "lagrange") == "F exact"
    assert count_row_label("simplified", "rnea") == "F simplified (closed form)"


def test_report_page_uses_the_vocabulary_colours(client) -> None:
    significance = client.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC,
                                                          "threshold": 0.05}).json()
    saved = client.post("/api/reports", json={"title": "colours", "arm": "stanford",
                                              "mode": "symbolic", "motion": QUINTIC,
                                              "results": {"significance": significance}})
    assert saved.status_code == 201
    html = client.get(saved.json()["url"]).text
    for word in ZERO_CLASS_WORDS.values():
        assert f".c-{word.id}{{background:{word.colour};" in html
        assert f">{word.label}</span>" in html  # the legend
    # the plots are drawn by the page's plot code from the vocabulary the report carries
    plotted = json.loads(html.split('id="report-data">')[1].split("</script>")[0])
    drawn = {kind["id"]: (kind["label"], kind["colour"]) for kind in plotted["kinds"]}
    for word in KIND_WORDS.values():
        assert f".k-{word.id}{{background:{word.colour}}}" in html
        assert drawn[word.id] == (word.label, word.colour)  # plots
    assert f'<i class="swatch k-gravity"></i>{KIND_WORDS["gravity"].label}' in html
    # the class and its own reason, as the page's cell title (zeromap.js cellTitle) gives it
    assert ('class="c-eq5" title="D111: zero by Eq. 5 — D_iii: does not exist physically for '
            'any arm"') in html
    owner = {"X-Owner-Token": saved.json()["owner_token"]}
    assert client.delete(f"/api/reports/{saved.json()['id']}", headers=owner).status_code == 204
