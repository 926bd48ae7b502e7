"""Reports: saved, listed, read back, deleted; the HTML page escapes user text and prints."""

from __future__ import annotations

from fastapi.testclient import TestClient

from app.reports.render import label_mathml, render_report
from app.server import create_app

from .helpers import QUINTIC, make_settings

EVIL = '<script>alert("x")</script>&<img src=x onerror=alert(1)>'


def _significance(client) -> dict:
    return client.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC,
                                                   "threshold": 0.05}).json()


def test_report_round_trip(client, stanford):
    stanford["name"] = EVIL
    stanford["source"] = EVIL
    results = {"significance": _significance(client), "note": EVIL}
    saved = client.post("/api/reports", json={"title": EVIL, "arm": stanford, "motion": QUINTIC,
                                              "thresholds": {"epsilon": 0.05},
                                              "results": results})
    assert saved.status_code == 201
    created = saved.json()
    assert created["url"] == f"/reports/{created['id']}"
    assert len(created["id"]) >= 20  # secrets.token_urlsafe(16)
    assert client.get("/api/reports").json() == []  # no owner token, no list
    owner = {"Authorization": f"Bearer {created['owner_token']}"}
    listed = client.get("/api/reports", headers=owner).json()
    assert any(entry["id"] == created["id"] and entry["title"] == EVIL for entry in listed)
    report = client.get(f"/api/reports/{created['id']}").json()
    assert report["title"] == EVIL and report["results"] == results
    assert report["computed"]["zeros"]["classes"]["D111"] == "eq5"
    assert report["computed"]["equations"]["D11"]["mathml"].startswith("<math")
    page = client.get(created["url"])
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    html = page.text
    assert "<script>alert" not in html and "<img src=x" not in html
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt;" in html  # markupsafe: " as &#34;
    assert "@media print" in html and '<script src="/vendor/plotly.min.js">' in html
    assert 'id="plot-F1"' in html and "D_ij (row i, column j; D_ij = D_ji)" in html
    assert html.count("<math") >= len(report["computed"]["equations"])
    assert "Simplified equations" in html
    standalone = client.get(created["url"], params={"standalone": "true"}).text
    assert '<script src="/vendor/plotly.min.js">' not in standalone
    assert len(standalone) > len(html) + 1_000_000  # plotly inlined
    vendor = client.get("/vendor/plotly.min.js")
    assert vendor.status_code == 200 and "plotly" in vendor.text[:2000].lower()
    assert client.delete(f"/api/reports/{created['id']}").status_code == 403  # anonymous
    assert client.delete(f"/api/reports/{created['id']}", headers=owner).status_code == 204
    assert client.get(f"/api/reports/{created['id']}").status_code == 404
    assert client.delete(f"/api/reports/{created['id']}", headers=owner).status_code == 404


def test_report_with_non_finite_results_is_422(client):
    body = '{"arm": "stanford", "results": {"x": NaN}}'
    response = client.post("/api/reports", content=body,
                           headers={"content-type": "application/json"})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "results"]


def test_report_bad_arm_is_422(client):
    response = client.post("/api/reports", json={"arm": {"name": "x", "joints": []}})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "arm", "joints"]


def test_reports_survive_a_new_app_on_the_same_database(tmp_path):
    with TestClient(create_app(make_settings(tmp_path))) as client:
        created = client.post("/api/reports", json={"title": "kept", "arm": "stanford"}).json()
    assert (tmp_path / "termscope.sqlite").exists()
    with TestClient(create_app(make_settings(tmp_path))) as client:
        assert client.get(f"/api/reports/{created['id']}").json()["title"] == "kept"


def test_label_mathml_escapes_unknown_text():
    assert label_mathml("2 D123 qd2 qd3").count("<msub>") == 3
    assert "<script" not in label_mathml("<script>")
    page = render_report({"title": "t", "arm": {"name": "a", "joints": []},
                          "results": {"significance": {"simplified": {"kept": ["<b>"]},
                                                       "ranking": [{"label": "<b>",
                                                                    "joint": 1}]}},
                          "computed": {"n": 1}})
    assert "<mi>&lt;b&gt;</mi>" in page and "<mi><b>" not in page
