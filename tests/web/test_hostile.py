"""Hostile requests answered as a 4xx naming the field or the setting, never a 500 nor a
wrong answer: numbers out of range or not numbers at all (durations, speeds, workspace
bounds, view forces, arm values that would overflow, unicode digits, numeric text and
booleans), stored reports that always open and escape what they plot, owner tokens for the
report listing, answers capped in bytes (before and after computing, the answer cache),
report sizes and quotas, storage faults (a full disk, a corrupted database), bad settings,
security headers, cross-origin writes, non-UTF-8 bodies, 500s that keep the connection,
IPv6 clients counted by /64, the Host allowlist, admin tokens, the paged listing. The same
kind of requests under load (the queue, view sessions, viewers) are in
test_hostile_load.py."""

from __future__ import annotations

import asyncio
import copy
import json
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest
import uvicorn
from fastapi import FastAPI
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from sqlalchemy import event
from starlette.testclient import WebSocketDenialResponse

from app.arm_files import load_arm
from app.dynamics.evaluate import SampleError, check_samples
from app.dynamics.vocabulary import vocabulary
from app.reports.store import ReportStore
from app.server import StartupError, create_app, read_settings
from app.view import install
from app.web.clients import client_key, client_of, install_clients
from app.web.engine import LRU
from app.web.errors import install_error_handlers
from app.web.guard import same_origin
from app.web.jobs import CURRENT_CLIENT
from app.web.settings import Settings

from .helpers import ROOT, free_port, make_settings

MOTION = {"type": "quintic", "from": [0, 0], "to": [1, 1], "duration": 1.0, "samples": 50}
ADMIN = "admin-token-for-the-tests-0123456789"


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """The app with its 3D view (the view-force and header tests need it) and an admin token."""
    data = tmp_path_factory.mktemp("hostile")
    app = create_app(make_settings(data, view=True, admin_token=ADMIN))
    with TestClient(app) as test_client:
        yield test_client


def planar(**joint2: object) -> dict:
    arm = copy.deepcopy(load_arm("planar_2r").model_dump(mode="json"))
    arm["joints"][1].update(joint2)
    return arm


def locs(response: httpx.Response) -> list[list]:
    assert response.status_code == 422, response.text
    return [item["loc"] for item in response.json()["detail"]]


def saved_report(client: TestClient, **body: object) -> dict:
    response = client.post("/api/reports", json={"arm": "planar_2r", **body})
    assert response.status_code == 201, response.text
    return response.json()


# --- huge durations and speeds -----------------------------------------------------------------
@pytest.mark.parametrize("route, extra", [("/api/significance", {}),
                                          ("/api/significance", {"threshold": 0.05}),
                                          ("/api/simplify", {}),
                                          ("/api/codegen", {"threshold": 0.05})])
@pytest.mark.parametrize("field", ["duration", "speed"])
def test_huge_duration_or_speed_names_the_field(client, route, extra, field):
    motion = {**MOTION, field: 1e155}
    response = client.post(route, json={"arm": "planar_2r", "motion": motion, **extra})
    assert locs(response) == [["body", "motion", field]]


def test_tiny_spline_times_are_an_input_error(client):
    motion = {"type": "spline", "via": [[0, 0], [1, 1]], "times": [0, 1e-300]}
    response = client.post("/api/significance", json={"arm": "planar_2r", "motion": motion})
    assert locs(response)[0][:2] == ["body", "motion"]


# --- huge workspace bounds ---------------------------------------------------------------------
@pytest.mark.parametrize("route, extra", [("/api/significance", {"motion": MOTION}),
                                          ("/api/simplify", {}), ("/api/codegen", {})])
@pytest.mark.parametrize("field", ["velocity", "acceleration"])
def test_huge_workspace_bounds_name_the_field(client, route, extra, field):
    body = {"arm": "planar_2r", "threshold": 0.05, "workspace": {field: 1e308}, **extra}
    if route == "/api/simplify":
        body.pop("threshold")
    assert locs(client.post(route, json=body)) == [["body", "workspace", field]]


# --- a saved report that could never open ------------------------------------------------------
BAD_SIGNIFICANCE = [({"forces": 5}, ["forces"]), ({"totals": "abc"}, ["totals"]),
                    ({"simplified": {"accuracy": [1]}}, ["simplified", "accuracy"]),
                    ({"ranking": [{"label": "a", "joint": [1]}]}, ["ranking", 0, "joint"])]


@pytest.mark.parametrize("significance, field", BAD_SIGNIFICANCE)
def test_bad_results_are_refused_at_save(client, significance, field):
    response = client.post("/api/reports", json={"arm": "planar_2r",
                                                 "results": {"significance": significance}})
    assert ["body", "results", "significance", *field] in locs(response)


@pytest.mark.parametrize("significance, field", BAD_SIGNIFICANCE)
def test_reports_stored_before_the_check_still_open(client, significance, field):
    significance = {"simplified": {"kept": ["a"]}, **significance}  # the ranking is read there
    store: ReportStore = client.app.state.store
    row = store.save("old", {"arm": planar(), "mode": "numeric", "motion": None,
                             "thresholds": None, "results": {"significance": significance},
                             "computed": {"n": 2}})
    page = client.get(f"/reports/{row.id}")
    assert page.status_code == 200 and "<h1>old</h1>" in page.text
    assert "This section could not be shown" in page.text  # the bad section, not the page
    assert "Zero map" in page.text or "Arm:" in page.text  # the other sections still shown


JUNK = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=8)
    | st.floats(allow_nan=False, allow_infinity=False),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.sampled_from(["significance", "speeds", "forces", "t", "totals", "ranking", "joint",
                         "simplified", "kept", "accuracy", "ops", "terms", "by_kind", "F",
                         "gravity", "kinds", "label", "max", "rms", "x"]), inner, max_size=5),
    max_leaves=20)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(junk=JUNK)
def test_any_stored_body_opens(client, junk):
    store: ReportStore = client.app.state.store
    for document in ({"results": junk}, {"results": {"significance": junk, "speeds": junk}},
                     {"arm": junk, "computed": junk, "motion": junk, "results": junk}):
        row = store.save("junk", document)
        assert client.get(f"/reports/{row.id}").status_code == 200


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(junk=JUNK)
def test_any_body_saved_through_the_api_opens(client, junk):
    for results in ({"significance": junk}, {"speeds": junk}, {"other": junk}):
        saved = client.post("/api/reports", json={"arm": "planar_2r", "results": results})
        assert saved.status_code in (201, 422), saved.text
        if saved.status_code == 201:
            page = client.get(saved.json()["url"])
            assert page.status_code == 200
            assert "This section could not be shown" not in page.text  # checked at save


def test_a_damaged_row_opens_and_the_api_says_503(client):
    store: ReportStore = client.app.state.store
    row = store.save("damaged", {})
    with store.engine.begin() as connection:
        connection.exec_driver_sql("UPDATE reports SET document = 'not json' WHERE id = ?",
                                   (row.id,))
    assert client.get(f"/reports/{row.id}").status_code == 200
    assert client.get(f"/api/reports/{row.id}").status_code == 503


# --- bad view forces ---------------------------------------------------------------------------
@pytest.mark.parametrize("forces, loc", [
    ([{"joint": 1, "by_kind": [1]}], ["forces", 0, "by_kind"]),
    ("x", ["forces"]),
    ([{"joint": 1, "by_kind": {"gravity": 5}}], ["forces", 0, "by_kind", "gravity"]),
    ([{"gravity": 5}], ["forces", 0, "joint"]),
    ([{"joint": 1e300}], ["forces", 0, "joint"]),
    ([{"joint": "1"}], ["forces", 0, "joint"]),
    ([{"joint": 3}], ["forces", 0, "joint"]),
    ([{"joint": 1, "by_kind": {"gravity": [1, 2, 3]}}], ["forces", 0, "by_kind", "gravity"]),
])
def test_bad_view_forces_name_the_field(client, forces, loc):
    session = client.post("/api/view/sessions", json={})
    assert session.status_code == 201
    response = client.put(f"/api/view/sessions/{session.json()['id']}",
                          json={"arm": "planar_2r", "t": [0, 1], "q": [[0, 0], [1, 1]],
                                "forces": forces})
    assert ["body", *loc] in locs(response)
    client.delete(f"/api/view/sessions/{session.json()['id']}")


def test_non_finite_joint_is_422(client):
    session = client.post("/api/view/sessions", json={}).json()
    body = ('{"arm": "planar_2r", "t": [0, 1], "q": [[0, 0], [1, 1]], '
            '"forces": [{"joint": Infinity}]}')
    response = client.put(f"/api/view/sessions/{session['id']}", content=body,
                          headers={"content-type": "application/json"})
    assert ["body", "forces", 0, "joint"] in locs(response)
    client.delete(f"/api/view/sessions/{session['id']}")


# --- unicode digits ----------------------------------------------------------------------------
def test_unicode_digits_in_function_names(client):
    response = client.post("/api/expressions", json={"arm": "planar_2r", "functions": ["D١١"]})
    assert locs(response) == [["body", "functions", 0]]
    for route, extra in (("/api/codegen", {}), ("/api/simplify", {"motion": MOTION})):
        response = client.post(route, json={"arm": "planar_2r", "function": "D١١", **extra})
        assert locs(response) == [["body", "function"]]


@pytest.mark.parametrize("key", [" 1", "01", "１", "1 ", "+1"])
def test_lock_keys_are_ascii_joint_numbers(client, key):
    response = client.post("/api/lock", json={"arm": "planar_2r", "lock": {key: 0}})
    assert locs(response) == [["body", "lock", key]]


def test_unicode_digits_in_angles(client):
    motion = {**MOTION, "to": ["٣deg", 0]}
    response = client.post("/api/significance", json={"arm": "planar_2r", "motion": motion})
    assert locs(response) == [["body", "motion", "to", 0]]
    arm = planar(alpha="٣deg")
    assert locs(client.post("/api/arms/validate", json={"arm": arm})) == [
        ["body", "arm", "joints", 1, "alpha"]]


# --- reports have owners -----------------------------------------------------------------------
def test_listing_and_deleting_need_the_owner_token(client):
    mine, theirs = saved_report(client, title="mine"), saved_report(client, title="theirs")
    assert len(mine["owner_token"]) >= 40 and len(mine["id"]) >= 20
    assert client.get("/api/reports").json() == []
    listed = client.get("/api/reports", headers={"X-Owner-Token": mine["owner_token"]}).json()
    assert [entry["id"] for entry in listed] == [mine["id"]]
    everything = client.get("/api/reports", headers={"Authorization": f"Bearer {ADMIN}"})
    assert {mine["id"], theirs["id"]} <= {entry["id"] for entry in everything.json()}
    url = f"/api/reports/{mine['id']}"
    assert client.delete(url).status_code == 403
    assert client.delete(url, headers={"X-Owner-Token": theirs["owner_token"]}).status_code == 403
    assert client.delete(url, headers={"Authorization": "Bearer " + mine["owner_token"]}
                         ).status_code == 204
    assert client.delete(f"/api/reports/{theirs['id']}",
                         headers={"Authorization": f"Bearer {ADMIN}"}).status_code == 204
    assert client.delete(url, headers={"X-Owner-Token": mine["owner_token"]}).status_code == 404


def test_saving_with_a_token_keeps_one_owner(client):
    first = saved_report(client, title="first")
    again = client.post("/api/reports", json={"arm": "planar_2r", "title": "again"},
                        headers={"X-Owner-Token": first["owner_token"]}).json()
    assert again["owner_token"] == first["owner_token"] and again["id"] != first["id"]
    listed = client.get("/api/reports", headers={"X-Owner-Token": first["owner_token"]})
    assert {entry["id"] for entry in listed.json()} == {first["id"], again["id"]}
    weak = client.post("/api/reports", json={"arm": "planar_2r"},
                       headers={"Authorization": "Bearer 1234"})
    assert weak.status_code == 403


def test_only_the_token_hash_is_stored(client):
    created = saved_report(client, title="hashed")
    with sqlite3.connect(Path(client.app.state.settings.data_dir) / "termscope.sqlite") as db:
        owner, document = db.execute("SELECT owner, document FROM reports WHERE id = ?",
                                     (created["id"],)).fetchone()
    assert len(owner) == 64 and created["owner_token"] not in owner + document


def test_a_database_without_the_owner_column_is_migrated(tmp_path):
    with sqlite3.connect(tmp_path / "termscope.sqlite") as db:
        db.execute("CREATE TABLE reports (id VARCHAR(64) PRIMARY KEY, title VARCHAR(200), "
                   "created DATETIME, document TEXT)")
        db.execute("INSERT INTO reports VALUES ('old-report-id', 'old', "
                   "'2025-01-01 00:00:00', '{}')")
    with TestClient(create_app(make_settings(tmp_path, admin_token=ADMIN))) as client:
        assert client.get("/reports/old-report-id").status_code == 200
        assert client.delete("/api/reports/old-report-id").status_code == 403  # no owner
        listed = client.get("/api/reports", headers={"X-Owner-Token": ADMIN}).json()
        assert [entry["id"] for entry in listed] == ["old-report-id"]
        assert saved_report(client)["owner_token"]


# --- small requests, huge answers --------------------------------------------------------------
def test_evaluate_rows_are_refused_before_computing(client):
    rows = [[0.1] * 7] * 20_000
    started = time.monotonic()
    response = client.post("/api/evaluate", json={"arm": "iiwa7", "samples": {
        "q": rows, "qd": rows, "qdd": rows}})
    assert locs(response) == [["body", "samples", "q"]]
    assert "TERMSCOPE_MAX_ANSWER_BYTES" in response.json()["detail"][0]["msg"]
    assert time.monotonic() - started < 30  # refused, not computed (computed: 9.5 s + 57 MB)


def test_significance_samples_within_the_setting(client):
    response = client.post("/api/significance", json={"arm": "planar_2r",
                                                      "motion": {**MOTION, "samples": 100_000}})
    assert locs(response) == [["body", "motion", "samples"]]
    assert "TERMSCOPE_MAX_SAMPLES" in response.json()["detail"][0]["msg"]


def test_answers_over_the_byte_limit_are_refused(tmp_path):
    app = create_app(make_settings(tmp_path, max_answer_bytes=10_000))
    with TestClient(app) as small:
        response = small.post("/api/significance", json={"arm": "planar_2r", "motion": MOTION})
    assert locs(response) == [["body", "motion", "samples"]]


def test_answers_larger_than_predicted_are_refused_after(tmp_path):
    # 2 samples predict ~2 kB; the term tables of the Stanford arm make it ~25 kB
    app = create_app(make_settings(tmp_path, max_answer_bytes=20_000))
    motion = {"type": "quintic", "from": "home", "to": "reach", "duration": 2, "samples": 2}
    with TestClient(app) as small:
        response = small.post("/api/significance", json={"arm": "stanford", "motion": motion})
    assert locs(response) == [["body", "motion"]]
    assert "20000 bytes" in response.json()["detail"][0]["msg"]


# --- the answer cache bounded in bytes ---------------------------------------------------------
def test_answer_cache_is_bounded_in_bytes():
    cache = LRU(max_bytes=1000)
    for k in range(10):
        cache.put(k, bytes(300))
    assert cache.bytes <= 1000 and len(cache) == 3
    assert cache.get(9) is not None and cache.get(0) is None
    cache.put("huge", bytes(5000))  # larger than the budget: not kept, nothing dropped
    assert cache.get("huge") is None and len(cache) == 3


# --- overflow would give wrong answers ---------------------------------------------------------
@pytest.mark.parametrize("route, extra", [("/api/zeros", {}), ("/api/expressions", {}),
                                          ("/api/significance/speeds", {"motion": MOTION}),
                                          ("/api/arms/validate", {})])
def test_overflowing_arm_values_are_input_errors(client, route, extra):
    response = client.post(route, json={"arm": planar(a=1e200), **extra})
    assert locs(response) == [["body", "arm", "joints", 1, "a"]]
    assert "1e+06" in response.json()["detail"][0]["msg"]


# --- storage faults ----------------------------------------------------------------------------
def test_a_full_disk_answers_json_503_and_delete_frees_space(tmp_path):
    app = create_app(make_settings(tmp_path))
    big = {"note": "x" * 20_000}
    with TestClient(app) as client:
        first = saved_report(client, results=big)

        def full(connection, record):  # SQLITE_FULL past the pages used now, as a full disk
            pages = connection.execute("PRAGMA page_count").fetchone()[0]
            connection.execute(f"PRAGMA max_page_count = {pages + 2}")
        event.listen(app.state.store.engine, "connect", full)
        app.state.store.engine.dispose()
        answers = [client.post("/api/reports", json={"arm": "planar_2r", "results": big})
                   for _ in range(3)]
        failed = answers[-1]
        assert failed.status_code == 503 and failed.headers["content-type"].startswith(
            "application/json")
        assert "database" in failed.json()["detail"]
        deleted = client.delete(f"/api/reports/{first['id']}",
                                headers={"X-Owner-Token": first["owner_token"]})
        assert deleted.status_code == 204
        assert client.get("/api/health").status_code == 200


@pytest.fixture
def tiny_disk(tmp_path: Path) -> Iterator[Path]:
    """A 2 MB tmpfs (needs root and mount rights; skipped without)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)],
                          capture_output=True)
    if done.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def test_on_a_really_full_disk_delete_frees_space(tiny_disk):
    app = create_app(make_settings(tiny_disk / "data"))
    with TestClient(app) as client:
        saved, answer = [], None
        for _ in range(400):  # until the disk is full
            answer = client.post("/api/reports", json={"arm": "planar_2r",
                                                       "results": {"note": "x" * 8000}})
            if answer.status_code != 201:
                break
            saved.append(answer.json())
        assert answer is not None and answer.status_code == 503, answer.text
        assert "full" in answer.json()["detail"]
        for report in saved[:20]:
            deleted = client.delete(f"/api/reports/{report['id']}",
                                    headers={"X-Owner-Token": report["owner_token"]})
            assert deleted.status_code == 204, deleted.text
        assert client.post("/api/reports", json={"arm": "planar_2r"}).status_code == 201


def test_a_corrupted_database_shows_in_health(tmp_path):
    app = create_app(make_settings(tmp_path))
    with TestClient(app) as client:
        saved_report(client)
        app.state.store.engine.dispose()
        path = tmp_path / "termscope.sqlite"
        for suffix in ("-wal", "-shm"):
            Path(f"{path}{suffix}").unlink(missing_ok=True)
        path.write_bytes(b"this is not a database" * 200)
        health = client.get("/api/health")
        assert health.status_code == 503 and health.json()["status"] == "unavailable"
        listed = client.get("/api/reports", headers={"X-Owner-Token": "x" * 43})
        assert listed.status_code == 503 and "database" in listed.json()["detail"]


@pytest.mark.parametrize("environment, named", [
    ({"TERMSCOPE_DATA_DIR": "{file}/data"}, "data folder"),
    ({"DATABASE_URL": "nosuchdb://x"}, "database nosuchdb://x"),
    ({"TERMSCOPE_PORT": "not a port"}, "TERMSCOPE_PORT"),
    ({"TERMSCOPE_ADMIN_TOKEN": " " * 16}, "TERMSCOPE_ADMIN_TOKEN"),
])
def test_serve_with_a_bad_setting_exits_2_with_one_line(tmp_path, environment, named):
    garbage = tmp_path / "garbage"
    garbage.write_text("not a folder")
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT), "TERMSCOPE_VIEW": "0",
           "TERMSCOPE_DATA_DIR": str(tmp_path / "data"),
           **{k: v.format(file=garbage) for k, v in environment.items()}}
    done = subprocess.run([sys.executable, "-m", "app.cli", "serve", "--port", "0"], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], done.stderr


# --- security headers --------------------------------------------------------------------------
def test_security_headers_on_every_page(client):
    report = saved_report(client)
    for path in ("/", "/api/health", f"/reports/{report['id']}", "/viser/", "/no-such-page"):
        headers = client.get(path).headers
        assert headers["x-content-type-options"] == "nosniff", path
        assert headers["referrer-policy"] == "same-origin", path
        assert "frame-ancestors 'self'" in headers["content-security-policy"], path
    for path in ("/", f"/reports/{report['id']}"):
        policy = client.get(path).headers["content-security-policy"]
        script = next(p for p in policy.split(";") if p.strip().startswith("script-src"))
        assert "'unsafe-inline'" not in script and "'unsafe-eval'" not in script


def test_the_page_has_no_inline_script():
    page = (ROOT / "static" / "index.html").read_text()
    assert "<script>" not in page and " on" + "click=" not in page
    for tag in page.split("<script")[1:]:
        assert "src=" in tag.split(">")[0]


# --- links planted in report plots -------------------------------------------------------------
def test_stored_labels_are_escaped_in_plots(client):
    link = '<a href="https://evil.example">click</a>'
    store: ReportStore = client.app.state.store
    row = store.save("planted", {"results": {
        "significance": {"t": [0, 1], "forces": [{"joint": link, "F": [1, 2]}]},
        "speeds": {"speeds": [1, 2], "kinds": {link: [0.1, 0.2]}}}})
    page = client.get(f"/reports/{row.id}").text
    assert "<a href" not in page
    data = json.loads(page.split('id="report-data">')[1].split("</script>")[0])
    assert "significance" not in data  # a joint that is not a whole number is not drawn
    # the planted kind stays data (a key no kind of the vocabulary has: plots.js draws none);
    # every name a plot draws is the vocabulary's
    assert link in data["speeds"]["kinds"]
    assert [k["label"] for k in data["kinds"]] == [k["label"] for k in vocabulary()["term_kinds"]]
    # and such a label is refused at save now: joints are integers
    response = client.post("/api/reports", json={"arm": "planar_2r", "results": {
        "significance": {"forces": [{"joint": link}]}}})
    assert ["body", "results", "significance", "forces", 0, "joint"] in locs(response)


# --- Also: UTF-8 only, numbers as numbers, 500s that keep the connection -----------------------
def test_a_utf16_body_is_refused(client):
    body = json.dumps({"arm": "planar_2r"}).encode("utf-16")
    for encoded in (body, body[2:]):  # with and without its byte-order mark
        response = client.post("/api/zeros", content=encoded,
                               headers={"content-type": "application/json"})
        assert locs(response) == [["body"]]
        assert "UTF-8" in response.json()["detail"][0]["msg"]


@pytest.mark.parametrize("route, body, loc", [
    ("/api/evaluate", {"samples": {"q": [["0.1", "0.2"]], "qd": [[0, 0]], "qdd": [[0, 0]]}},
     ["samples", "q"]),
    ("/api/significance", {"motion": MOTION, "threshold": True}, ["threshold"]),
    ("/api/significance", {"motion": MOTION, "threshold": "0.05"}, ["threshold"]),
    ("/api/significance/speeds", {"motion": MOTION, "speeds": ["1"]}, ["speeds", 0]),
    ("/api/simplify", {"motion": MOTION, "accuracy": True}, ["accuracy"]),
    ("/api/significance", {"motion": {**MOTION, "samples": "50"}}, ["motion", "samples"]),
    ("/api/significance", {"motion": {**MOTION, "duration": True}}, ["motion", "duration"]),
])
def test_no_numeric_text_or_booleans_for_numbers(client, route, body, loc):
    found = locs(client.post(route, json={"arm": "planar_2r", **body}))
    assert any(item[:len(loc) + 1] == ["body", *loc] for item in found), found


@pytest.mark.parametrize("q", [[["0.1", 0.0]], [[True, 0.0]], np.array([["0.1", "0"]])])
def test_the_core_reads_no_numeric_text_as_samples(q):
    # the CLI's samples files reach the core without the API's schema
    with pytest.raises(SampleError) as raised:
        check_samples(2, q, [[0.0, 0.0]], [[0.0, 0.0]])
    assert raised.value.loc == ("samples", "q")
    assert check_samples(2, [[1, 0.5]], [[0, 0]], np.zeros((1, 2)))[0].dtype == float


def test_cross_origin_writes_are_refused(client):
    response = client.post("/api/view/sessions", content="{}",
                           headers={"Origin": "https://evil.example",
                                    "content-type": "text/plain"})
    assert response.status_code == 403 and "cross-origin" in response.json()["detail"]
    assert client.post("/api/zeros", json={"arm": "planar_2r"},
                       headers={"Origin": "null"}).status_code == 403
    same = client.post("/api/zeros", json={"arm": "planar_2r"},
                       headers={"Origin": "http://testserver"})
    assert same.status_code == 200
    assert client.get("/api/arms", headers={"Origin": "https://evil.example"}).status_code == 200


@pytest.mark.parametrize("origin, host, same", [
    ("http://127.0.0.1:8000", "127.0.0.1:8000", True),
    ("https://termscope.example", "termscope.example", True),  # TLS ended by a proxy
    ("https://termscope.example:443", "termscope.example", True),
    ("http://127.0.0.1:8001", "127.0.0.1:8000", False),
    ("https://evil.example", "termscope.example", False),
    ("https://termscope.example.evil.example", "termscope.example", False),
    ("null", "termscope.example", False),
    ("not a url", "termscope.example", False),
    ("http://termscope.example:99999", "termscope.example", False),
])
def test_same_origin(origin, host, same):
    assert same_origin(origin, host) is same


@pytest.mark.slow
def test_a_500_answers_json_and_keeps_the_connection(tmp_path):
    app = create_app(make_settings(tmp_path))

    @app.get("/api/test-bug")
    def bug() -> None:
        raise RuntimeError("a bug planted by the test")

    app.router.routes.insert(0, app.router.routes.pop())  # before the static files at /

    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error",
                                           lifespan="on"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 30
        while not server.started and time.monotonic() < deadline:
            time.sleep(0.05)
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as http:
            failed = http.get("/api/test-bug")
            assert failed.status_code == 500 and failed.json()["error_id"]
            assert failed.headers["x-content-type-options"] == "nosniff"
            assert failed.headers.get("connection") != "close"
            again = http.get("/api/health")  # the same keep-alive connection
            assert again.status_code == 200
            pool = http._transport._pool
            assert len(pool.connections) == 1
    finally:
        server.should_exit = True
        thread.join(timeout=30)


# --- the queue, view sessions and viewers under load are in test_hostile_load.py ---------------


# === answer caps, stored reports, connections, clients, hosts, tokens =========================
def _small_answers(tmp_path: Path, **overrides: object) -> TestClient:
    return TestClient(create_app(make_settings(tmp_path, **overrides)))


def test_all_expressions_stop_at_the_answer_cap(tmp_path):
    """A 55-byte request can ask for 46 MB (iiwa7, symbolic); here the Stanford arm's
    153 numeric functions (0.4 MB) against a 10 kB cap: refused at ``functions`` as soon as
    the printed functions pass it, not printed in full first."""
    with _small_answers(tmp_path, max_answer_bytes=10_000) as small:
        started = time.monotonic()
        response = small.post("/api/expressions", json={"arm": "stanford", "mode": "numeric"})
        assert locs(response) == [["body", "functions"]]
        message = response.json()["detail"][0]["msg"]
        assert "TERMSCOPE_MAX_ANSWER_BYTES" in message and "of 153" in message
        assert "numeric mode" not in message  # it is numeric already
        assert time.monotonic() - started < 30
        assert small.post("/api/expressions", json={"arm": "stanford", "mode": "numeric",
                                                     "functions": ["D111"]}).status_code == 200


def test_every_json_answer_passes_one_cap(tmp_path):
    """Routes with no check of their own (the schema, the zero table) pass the one check
    where answers are sent; pages and files are not JSON answers."""
    with _small_answers(tmp_path, max_answer_bytes=10_000) as small:
        schema = small.get("/openapi.json")
        assert schema.status_code == 422
        item = schema.json()["detail"][0]
        assert item["type"] == "answer_too_large" and item["loc"] == ["path"]
        assert "TERMSCOPE_MAX_ANSWER_BYTES" in item["msg"]
        assert schema.headers["x-content-type-options"] == "nosniff"
        zeros = small.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"})  # 19 kB
        assert locs(zeros) == [["body"]]
        assert small.get("/api/arms").status_code == 200  # small answers pass
        assert small.get("/vendor/plotly.min.js").status_code == 200  # a file, 4 MB


def test_expressions_run_under_the_job_time_limit(tmp_path):
    """Printing runs in a worker of the job pool: past TERMSCOPE_JOB_TIME_LIMIT the worker
    is stopped and the request answered 422 naming the limit (it ran unbounded: 63 s)."""
    with _small_answers(tmp_path) as api:
        assert api.post("/api/zeros", json={"arm": "puma560"}).status_code == 200  # derived
        api.app.state.pool.time_limit = 0.5  # printing all 36+216 functions takes seconds
        try:
            started = time.monotonic()
            response = api.post("/api/expressions", json={"arm": "puma560"})
            elapsed = time.monotonic() - started
        finally:
            api.app.state.pool.time_limit = 60
        assert locs(response) == [["body", "functions"]]
        assert "TERMSCOPE_JOB_TIME_LIMIT" in response.json()["detail"][0]["msg"]
        assert elapsed < 20
        printed = [job for job in api.app.state.pool._jobs.values() if job.task == "expressions"]
        assert printed and printed[-1].status == "failed"


def _report_bytes(client: TestClient) -> int:
    return client.app.state.store.usage()


def test_one_report_is_bounded_in_bytes(tmp_path):
    """A 36-byte save stored 25.8 MB (iiwa7, symbolic): its equations now stop printing at
    half of TERMSCOPE_MAX_REPORT_BYTES, the others listed as left out (the report saved, its
    page saying so), and saved results count too (413)."""
    with _small_answers(tmp_path, max_report_bytes=60_000) as api:
        saved = api.post("/api/reports", json={"arm": "stanford", "mode": "numeric"})
        assert saved.status_code == 201, saved.text
        assert _report_bytes(api) <= 60_000
        report = api.get(f"/api/reports/{saved.json()['id']}").json()
        omitted = report["computed"]["equations_omitted"]
        assert omitted["names"] and omitted["setting"] == "TERMSCOPE_MAX_REPORT_BYTES"
        assert not set(omitted["names"]) & set(report["computed"]["equations"])
        page = api.get(saved.json()["url"]).text
        assert f"{len(omitted['names'])} more nonzero functions are not printed" in page
        api.delete(f"/api/reports/{saved.json()['id']}",
                   headers={"X-Owner-Token": saved.json()["owner_token"]})
        results = api.post("/api/reports", json={"arm": "planar_2r",
                                                 "results": {"note": "x" * 70_000}})
        assert results.status_code == 413 and "60000 bytes" in results.json()["detail"]
        assert _report_bytes(api) == 0  # nothing stored
        assert saved_report(api)["id"]


def test_a_stored_report_reads_back_within_the_answer_cap(tmp_path):
    """The report cap stays below the answer cap: a report saved at its limit is read back
    (GET /api/reports/<id>, one JSON answer) without passing TERMSCOPE_MAX_ANSWER_BYTES."""
    with _small_answers(tmp_path, max_answer_bytes=40_000) as api:
        limit, setting = api.app.state.settings.report_bytes_limit
        assert limit < 40_000 and "TERMSCOPE_MAX_ANSWER_BYTES" in setting
        base = saved_report(api, title="t")
        size = api.app.state.store.usage()
        note = "x" * (limit - size - 40)  # its results make it just under the limit
        kept = api.post("/api/reports", json={"arm": "planar_2r", "title": "t",
                                              "results": {"note": note}})
        assert kept.status_code == 201, kept.text
        assert api.get(f"/api/reports/{kept.json()['id']}").status_code == 200
        over = api.post("/api/reports", json={"arm": "planar_2r", "title": "t",
                                              "results": {"note": note + "x" * 100}})
        assert over.status_code == 413 and setting in over.json()["detail"]
        assert base["id"]


def test_reports_have_a_quota_per_client_and_in_all(tmp_path):
    """One client saved ~45 MB/s: now at most TERMSCOPE_REPORT_BYTES_PER_CLIENT (429, until
    it deletes some), everyone at most TERMSCOPE_REPORT_BYTES_TOTAL (507)."""
    app = create_app(make_settings(tmp_path, report_bytes_per_client=60_000,
                                   report_bytes_total=70_000))
    body = {"arm": "planar_2r", "results": {"note": "x" * 10_000}}
    with TestClient(app, client=("203.0.113.9", 4000)) as hostile, \
            TestClient(app, client=("198.51.100.2", 4000)) as other:
        saved = []
        for _ in range(20):
            answer = hostile.post("/api/reports", json=body)
            if answer.status_code != 201:
                break
            saved.append(answer.json())
        assert answer.status_code == 429, answer.text
        assert "TERMSCOPE_REPORT_BYTES_PER_CLIENT" in answer.json()["detail"]
        assert 2 <= len(saved) <= 3  # ~20 kB each
        assert app.state.store.usage("203.0.113.9") <= 60_000
        while (answer := other.post("/api/reports", json=body)).status_code == 201:
            pass
        assert answer.status_code == 507, answer.text
        assert "TERMSCOPE_REPORT_BYTES_TOTAL" in answer.json()["detail"]
        assert app.state.store.usage() <= 70_000
        first = saved[0]
        assert hostile.delete(f"/api/reports/{first['id']}",
                              headers={"X-Owner-Token": first["owner_token"]}).status_code == 204
        assert hostile.post("/api/reports", json=body).status_code == 201  # room again


def test_quotas_hold_for_saves_at_once(tmp_path):
    """Twelve saves of one client at once: the sum is read and the row written under one
    lock, so they do not pass the quota together."""
    app = create_app(make_settings(tmp_path, report_bytes_per_client=70_000))
    body = {"arm": "planar_2r", "results": {"note": "x" * 10_000}}

    async def burst() -> list[int]:
        transport = httpx.ASGITransport(app=app, client=("203.0.113.9", 4000))
        async with httpx.AsyncClient(transport=transport, base_url="http://test",
                                     timeout=60) as client:
            await client.post("/api/reports", json={"arm": "planar_2r"})  # models derived
            answers = await asyncio.gather(*(client.post("/api/reports", json=body)
                                             for _ in range(12)))
        return [answer.status_code for answer in answers]

    with TestClient(app):  # the lifespan: the pool
        codes = asyncio.run(burst())
    assert set(codes) == {201, 429} and codes.count(201) >= 2, codes
    assert app.state.store.usage("203.0.113.9") <= 70_000


# --- IPv6 clients by /64 -----------------------------------------------------------------------
def test_an_ipv6_64_is_one_client_for_the_view_sessions():
    """17 addresses took all 100 view sessions; the addresses of one /64 are one client."""
    app = FastAPI()
    install_error_handlers(app)
    install(app, Settings(view_sessions=100, view_sessions_per_client=6,
                          view_release_seconds=0.0))
    created = []
    for host in range(17):
        with TestClient(app, client=(f"2001:db8:1:2::{host + 1:x}", 4000)) as one:
            answer = one.post("/api/view/sessions", json={})
            created.append(answer.status_code)
    assert created.count(201) == 6 and created[6:] == [429] * 11
    with TestClient(app, client=("2001:db8:1:3::1", 4000)) as next_64:
        assert next_64.post("/api/view/sessions", json={}).status_code == 201
    with TestClient(app, client=("::ffff:203.0.113.9", 4000)) as mapped, \
            TestClient(app, client=("203.0.113.9", 4000)) as plain:
        for _ in range(6):
            assert mapped.post("/api/view/sessions", json={}).status_code == 201
        assert plain.post("/api/view/sessions", json={}).status_code == 429  # the same one


@pytest.mark.parametrize("host, key", [
    ("203.0.113.9", "203.0.113.9"), ("2001:db8:1:2:aaaa::1", "2001:db8:1:2::/64"),
    ("2001:DB8:1:2::ffff", "2001:db8:1:2::/64"), ("::ffff:198.51.100.2", "198.51.100.2"),
    ("fe80::1%eth0", "fe80::/64"), ("testclient", "testclient")])
def test_client_keys(host, key):
    assert client_key(host) == key
    assert client_of({"client": (host, 1)}) == key


def test_the_job_limits_see_the_64():
    """The per-client job limit counts CURRENT_CLIENT, which the client middleware sets."""
    app = FastAPI()
    install_clients(app)

    @app.get("/who")
    async def who() -> str | None:
        return CURRENT_CLIENT.get()

    for host in ("2001:db8:9:9::1", "2001:db8:9:9:ffff::2"):
        with TestClient(app, client=(host, 4000)) as one:
            assert one.get("/who").json() == "2001:db8:9:9::/64"


# --- the Host allowlist (DNS rebinding) --------------------------------------------------------
@pytest.fixture(scope="module")
def default_hosts(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """An app with TERMSCOPE_ALLOWED_HOSTS unset: the loopback names and the bound host."""
    app = create_app(make_settings(tmp_path_factory.mktemp("hosts"), allowed_hosts="",
                                   host="10.0.0.5"))
    with TestClient(app, base_url="http://127.0.0.1:8000") as test_client:
        yield test_client


def test_a_dns_rebinding_request_is_refused(default_hosts):
    """evil.example resolving to 127.0.0.1: its page's request names its own host in Host and
    Origin, which the Origin check finds same-origin; the Host allowlist refuses it."""
    body = {"arm": "planar_2r"}
    rebound = {"Host": "evil.example:8000", "Origin": "http://evil.example:8000"}
    assert same_origin(rebound["Origin"], rebound["Host"])  # what let it through
    refused = default_hosts.post("/api/zeros", json=body, headers=rebound)
    assert refused.status_code == 400
    assert "TERMSCOPE_ALLOWED_HOSTS" in refused.json()["detail"]
    assert refused.headers["x-content-type-options"] == "nosniff"
    assert default_hosts.get("/api/health", headers={"Host": "evil.example"}).status_code == 400
    for host in ("127.0.0.1:8000", "localhost:8000", "localhost", "[::1]:8000", "10.0.0.5"):
        assert default_hosts.get("/api/health", headers={"Host": host}).status_code == 200, host
    assert default_hosts.post("/api/zeros", json=body).status_code == 200  # 127.0.0.1:8000


def test_allowed_hosts_setting(tmp_path):
    assert Settings(allowed_hosts="", host="0.0.0.0").hosts == ["localhost", "127.0.0.1",
                                                                 "[::1]"]
    assert Settings(allowed_hosts="", host="::1").hosts == ["localhost", "127.0.0.1", "[::1]"]
    assert Settings(allowed_hosts="Termscope.example, *.lab.example").hosts == [
        "termscope.example", "*.lab.example"]
    for bad in ("evil.*", "a*b.example", "*example"):
        with pytest.raises(ValidationError, match="allowed_hosts"):
            Settings(allowed_hosts=bad)
    with _small_answers(tmp_path, allowed_hosts="*") as anyone:
        assert anyone.get("/api/health", headers={"Host": "evil.example"}).status_code == 200
    with _small_answers(tmp_path / "b", allowed_hosts="*.lab.example") as named:
        assert named.get("/api/health", headers={"Host": "a.lab.example"}).status_code == 200
        assert named.get("/api/health", headers={"Host": "localhost"}).status_code == 400


def test_a_websocket_with_another_host_is_refused(tmp_path):
    app = create_app(make_settings(tmp_path, allowed_hosts="", view=True))
    with TestClient(app, base_url="http://127.0.0.1:8000") as test_client:
        sid = test_client.post("/api/view/sessions", json={}).json()["id"]
        with pytest.raises(WebSocketDenialResponse) as denied, test_client.websocket_connect(
                f"/viser/ws/{sid}", headers={"Host": "evil.example",
                                             "Origin": "http://evil.example"}):
            pass
        assert denied.value.status_code == 400


# --- admin tokens ------------------------------------------------------------------------------
@pytest.mark.parametrize("token, why", [
    (" " * 16, "only whitespace"), ("\t" * 40, "only whitespace"), ("x" * 31, "31 characters"),
    ("admin token with spaces in it, 40 chars", "visible ASCII"),
    ("é" * 40, "visible ASCII")])
def test_a_weak_admin_token_is_a_settings_error(token, why):
    """A token of 16 spaces could never be presented (headers are stripped): it silently
    disabled the admin. Now the server does not start, naming the setting."""
    with pytest.raises(ValidationError, match=why):
        Settings(admin_token=token)
    with pytest.raises(StartupError, match=f"TERMSCOPE_ADMIN_TOKEN: .*{why}") as raised:
        read_settings(admin_token=token)
    assert token.strip() == "" or token not in str(raised.value)  # not echoed


def test_admin_tokens_that_are_fine():
    assert Settings(admin_token=ADMIN).admin_token == ADMIN
    assert Settings(admin_token="").admin_token is None  # TERMSCOPE_ADMIN_TOKEN= : no admin
    assert Settings().admin_token is None


# --- paging the report listing -----------------------------------------------------------------
def test_the_admin_listing_is_paged(tmp_path):
    """It stopped at 1,000 reports with no way to the rest: now ``limit`` a page and a Link
    to the next one, every report once, newest first."""
    with _small_answers(tmp_path, admin_token=ADMIN) as api:
        store: ReportStore = api.app.state.store
        ids = [store.save(f"r{k}", {"k": k}, "owner-token-" + "x" * 40).id for k in range(7)]
        admin = {"Authorization": f"Bearer {ADMIN}"}
        seen, url, pages = [], "/api/reports?limit=3", 0
        while url:
            page = api.get(url, headers=admin)
            assert page.status_code == 200
            seen += [entry["id"] for entry in page.json()]
            link = page.headers.get("link")
            url = link.split(";")[0].strip("<>") if link else None
            assert not link or link.endswith('rel="next"')
            pages += 1
        assert seen == ids[::-1] and pages == 3
        assert "link" not in api.get("/api/reports", headers=admin).headers  # under 1,000
        for query, loc in (("limit=0", "limit"), ("limit=1001", "limit"),
                           ("after=nonsense", "after"), ("after=12.", "after")):
            response = api.get(f"/api/reports?{query}", headers=admin)
            assert locs(response) == [["query", loc]], query


# --- strict numbers in reports and codegen -----------------------------------------------------
@pytest.mark.parametrize("thresholds", [False, True, "0.05", [True], {"significance": False},
                                        {"significance": "0.05"}, [[0.05]]])
def test_report_thresholds_are_numbers(client, thresholds):
    """Schemathesis found ``thresholds: false`` accepted (as 0) though the schema says a
    number: the field is strict now, its error at the field."""
    response = client.post("/api/reports", json={"arm": "planar_2r", "thresholds": thresholds})
    assert all(loc[:2] == ["body", "thresholds"] for loc in locs(response)), locs(response)


@pytest.mark.parametrize("thresholds", [0.05, 1, [0.01, None], {"significance": 0.05},
                                        {"significance": None}, None])
def test_report_thresholds_that_are_fine(client, thresholds):
    saved = saved_report(client, thresholds=thresholds)
    assert client.get(f"/api/reports/{saved['id']}").json()["thresholds"] == thresholds


@pytest.mark.parametrize("error", [True, "0.01"])
def test_codegen_error_is_a_number(client, error):
    response = client.post("/api/codegen", json={"arm": "planar_2r", "error": error})
    assert locs(response)[0][:2] == ["body", "error"]
