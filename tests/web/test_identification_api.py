"""``POST /api/regressor``: the base parameters as ``termscope regressor --json`` answers them,
the library arms' counts, an arm object, and bad input at its field (422); ``POST
/api/identify``; ``POST /api/identify/simulate``: a job (202, its status and its events)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.arm_files import arm_document, load_arm


@pytest.mark.parametrize(("arm", "drives", "count"), [
    ("puma560", "arm", 52), ("puma560", "none", 36), ("stanford", "arm", 33)])
def test_regressor_counts(client, arm: str, drives: str, count: int) -> None:
    response = client.post("/api/regressor", json={"arm": arm, "drives": drives})
    assert response.status_code == 200
    answer = response.json()
    assert answer["count"] == count == len(answer["base"])
    assert answer["regrouping_rules"]["null_space"] == len(answer["standard"]) - count
    assert {"name", "expression", "value", "coefficients"} <= set(answer["base"][0])


def test_regressor_of_an_arm_object_in_khalils_basis(client) -> None:
    arm = arm_document(load_arm("planar_2r"))
    answer = client.post("/api/regressor", json={"arm": arm, "basis": "inertia"}).json()
    assert answer["standard"][:2] == ["XX1", "XY1"] and answer["count"] == 6


@pytest.mark.parametrize(("body", "loc"), [
    ({"arm": "puma560", "drives": "some"}, ["body", "drives"]),
    ({"arm": "puma560", "basis": "other"}, ["body", "basis"]),
    ({"arm": "puma560", "extra": 1}, ["body", "extra"])])
def test_bad_input_is_422_at_its_field(client, body: dict, loc: list) -> None:
    response = client.post("/api/regressor", json=body)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == loc


def test_regressor_typesets_each_base_parameter_and_says_why(client) -> None:
    """PUMA 560: every base parameter's expression as LaTeX and MathML, of the coefficients
    answered (Jzz2R's −½ J_a,2 as a fraction); link 1's parameters without effect with the
    first-link rule's reason, the regrouped ones naming the base parameter they enter."""
    answer = client.post("/api/regressor", json={"arm": "puma560"}).json()
    first = answer["base"][0]
    assert first["name"] == "Jxx1R"
    assert first["latex"].startswith("J_{1,xx} + J_{1,zz} + J_{a,1}")
    assert r"\frac{J_{a,2}}{2}" in first["latex"] and r"0.3001 m\bar{y}_{3}" in first["latex"]
    assert first["mathml"].startswith("<math") and "<mfrac>" in first["mathml"]
    assert all(b["mathml"].count("<msub>") >= len(b["coefficients"]) for b in answer["base"])
    why = answer["why"]
    assert set(answer["identifiable"]["unidentifiable"]) <= set(why)
    assert "fixed axis 1" in why["Jxy1"] and "gravity is along axis 1" in why["mx1"]
    assert why["m6"].startswith("identifiable only in combination") and "Jxx1R" in why["m6"]
    assert not set(answer["identifiable"]["alone"]) & set(why)


def _events(client, job: str) -> list[dict]:
    """Every event of the job's stream, to its end."""
    with client.stream("GET", f"/api/identify/simulate/jobs/{job}/events") as stream:
        assert stream.status_code == 200
        return [json.loads(line[5:]) for line in stream.iter_lines() if line.startswith("data:")]


def _simulate(client, **body):
    """The simulated identification's result: 202 and a job id, its events to the end, then
    its status with the result."""
    response = client.post("/api/identify/simulate", json={"arm": "planar_2r", **body})
    assert response.status_code == 202, response.text
    job = response.json()["id"]
    assert _events(client, job)[-1]["status"] == "done"
    status = client.get(f"/api/identify/simulate/jobs/{job}").json()
    assert status["status"] == "done" and status["progress"] == 1.0, status
    return status["result"]


def test_a_simulated_identification_is_a_job_with_progress(client) -> None:
    """202 with the id at once; the events rise from 0 to 1 through the search's stages (its
    random starts, its line searches with the best cond so far), the torques and the least
    squares, and end done; the status then carries the result."""
    response = client.post("/api/identify/simulate", json={
        "arm": "planar_2r", "noise": 0.05, "samples": 100, "evaluations": 40})
    assert response.status_code == 202, response.text
    created = response.json()
    assert created["status"] in {"queued", "running"} and set(created) == {"id", "status"}
    events = _events(client, created["id"])
    assert events[-1]["status"] == "done"
    progress = [e["progress"] for e in events if e["status"] == "running"]
    assert progress == sorted(progress) and len(set(progress)) >= 5
    stages = [e["stage"] for e in events]
    for part in ("random starts", "line searches, cond", "torques of the model",
                 "least squares", "identified"):
        assert any(part in stage for stage in stages), (part, stages)
    status = client.get(f"/api/identify/simulate/jobs/{created['id']}").json()
    assert status["result"]["count"] == 6 and status["error"] is None
    assert status["result"]["excitation"]["condition_number"] <= \
        status["result"]["excitation"]["initial_condition_number"]


def test_only_identification_jobs_are_found(client) -> None:
    derivation = client.post("/api/derivations", json={"arm": "planar_2r"}).json()
    assert client.get(f"/api/identify/simulate/jobs/{derivation['id']}").status_code == 404
    assert client.get("/api/identify/simulate/jobs/nope").status_code == 404
    assert client.get("/api/identify/simulate/jobs/nope/events").status_code == 404


def _with_drives(name: str) -> dict:
    """A library arm with a rotor and friction at its last joint (the drive's columns)."""
    arm = arm_document(load_arm(name))
    arm["joints"][-1].update(rotor={"inertia": 2e-4, "gear_ratio": 50},
                             friction={"viscous": 0.2, "coulomb": 0.5})
    return arm


def test_noise_free_simulated_identification_recovers_the_true_base_parameters(client) -> None:
    """Torques of Eq. 1 (the derived model, drives included) identified with the regressor's
    Y_B: equal to 1e-8 of the largest base parameter, on the Stanford arm (33) and a planar
    arm with a drive at joint 2 (6 + J_a,2, b_2, f_2: 9); the trajectory search skipped."""
    for arm, count in (("stanford", 33), (_with_drives("planar_2r"), 9)):
        answer = _simulate(client, arm=arm, noise=0, samples=60, evaluations=0)
        assert answer["count"] == len(answer["base"]) == count
        scale = max(abs(b["true"]) for b in answer["base"])
        assert max(abs(b["estimate"] - b["true"]) for b in answer["base"]) <= 1e-8 * scale
        assert answer["max_error_relative"] <= 1e-8
        assert all(b["true"] == pytest.approx(b["arm_value"]) for b in answer["base"])
    assert {"Bv2", "Fc2"} <= {b["name"] for b in answer["base"]}


def test_noisy_simulated_identification_is_seeded_and_within_its_deviations(client) -> None:
    """The same seed gives the same answer; the noise shows in the residual (≈ its level)
    and the errors mostly within 2σ; another seed another estimate."""
    body = {"noise": 0.05, "samples": 200, "evaluations": 10, "seed": 3}
    one, again = _simulate(client, **body), _simulate(client, **body)
    assert one["base"] == again["base"]
    assert all(0.03 < r < 0.07 for r in one["residual_rms"])
    assert one["within_two_std"] >= one["count"] - 1 and one["condition_number"] > 1
    other = _simulate(client, **{**body, "seed": 4})
    assert other["base"][0]["estimate"] != one["base"][0]["estimate"]


def test_identify_from_samples_recovers_the_simulated_arm(client) -> None:
    """POST /api/identify on the torques of POST /api/evaluate: the arm's own β."""
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.normal(size=(12, 2)).tolist() for _ in range(3))
    tau = client.post("/api/evaluate", json={"arm": "planar_2r", "samples": {
        "q": q, "qd": qd, "qdd": qdd}}).json()["F"]
    response = client.post("/api/identify", json={"arm": "planar_2r", "samples": {
        "q": q, "qd": qd, "qdd": qdd, "tau": tau}})
    assert response.status_code == 200, response.text
    answer = response.json()
    assert answer["count"] == 6 and answer["states"] == 12
    for entry in answer["base"]:
        assert entry["estimate"] == pytest.approx(entry["arm_value"], rel=1e-8, abs=1e-10)


ROWS = [[0.0, 0.0]] * 12


@pytest.mark.parametrize(("path", "body", "loc"), [
    ("/api/identify", {"samples": {"q": ROWS, "qd": ROWS, "qdd": ROWS}},
     ["body", "samples", "tau"]),
    ("/api/identify", {"samples": {"q": ROWS, "qd": ROWS, "qdd": ROWS, "tau": [[0.0]] * 12}},
     ["body", "samples", "tau"]),
    ("/api/identify", {"samples": {"q": ROWS, "qd": [[0.0, "1"]] * 12, "qdd": ROWS,
                                   "tau": ROWS}}, ["body", "samples", "qd", 0, 1]),
    ("/api/identify", {"samples": {"q": ROWS[:2], "qd": ROWS[:2], "qdd": ROWS[:2],
                                   "tau": ROWS[:2]}}, ["body", "samples", "q"]),
    ("/api/identify/simulate", {"noise": -1}, ["body", "noise"]),
    ("/api/identify/simulate", {"noise": 0.1, "samples": 5001}, ["body", "samples"]),
    ("/api/identify/simulate", {"noise": 0.1, "samples": 5}, ["body", "samples"]),
    ("/api/identify/simulate", {"noise": 0.1, "harmonics": 0}, ["body", "harmonics"]),
    ("/api/identify/simulate", {}, ["body", "noise"])])
def test_identification_bad_input_is_422_at_its_field(client, path: str, body: dict,
                                                      loc: list) -> None:
    response = client.post(path, json={"arm": "planar_2r", **body})
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == loc
