"""The control endpoints (app/web/routes/control.py): one closed-loop run, the sweep of ε as a
job with progress events, and bad input named at its field.

The numbers are app.analysis.simulate's, checked there against Pinocchio (aba, crba, energy);
here: that the API answers what the analysis computes for the same request (the CLI's
``run_simulation``), that the series are thinned without being altered, that a sweep's rows
are its runs' and that its progress is shown as it runs.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.analysis.simulate import run_simulation
from app.arm_files import load_arm

MOTION = {"type": "quintic", "from": "stretched", "to": "elbow", "duration": 1}
"""The planar 2R's default motion, 1 s: 1000 steps, a run in tens of milliseconds."""


def test_a_run_answers_what_the_analysis_computes(client) -> None:
    answer = client.post("/api/simulate", json={
        "arm": "planar_2r", "motion": MOTION, "threshold": 0.05, "points": 101})
    assert answer.status_code == 200, answer.text
    data = answer.json()
    ours = run_simulation(load_arm("planar_2r"), MOTION, threshold=0.05, series=True)
    for key in ("max", "rms"):  # (another process's compiled code: the last bits may differ)
        assert data["tracking_error"][key] == pytest.approx(ours["tracking_error"][key],
                                                            rel=1e-9)
    assert data["model"]["mul"] == ours["model"]["mul"] and data["model"]["kind"] == "threshold"
    # every 10th of the 1001 states, to 6 digits; the error is q_desired - q before rounding
    assert len(data["t"]) == 101 and data["t"][-1] == pytest.approx(1.0)
    q, desired, error = (np.array(data[k]) for k in ("q", "q_desired", "error"))  # 6 digits
    np.testing.assert_allclose(q, np.array(ours["q"])[::10], rtol=1e-5, atol=1e-12)
    exact_error = (np.array(ours["q_desired"]) - np.array(ours["q"]))[::10]
    np.testing.assert_allclose(error, exact_error, rtol=1e-5, atol=1e-15)
    np.testing.assert_allclose(desired, np.array(ours["q_desired"])[::10], rtol=1e-5)
    assert np.abs(error).max(axis=0) == pytest.approx(data["tracking_error"]["max"], rel=0.05)


def test_a_sweep_runs_as_a_job_with_progress(client) -> None:
    started = client.post("/api/simulate/sweep", json={
        "arm": "planar_2r", "motion": MOTION, "thresholds": [0.05, 0.3], "points": 50,
        "controller": "pd-gravity"})
    assert started.status_code == 202, started.text
    job = started.json()["id"]
    with client.stream("GET", f"/api/simulate/jobs/{job}/events") as stream:
        events = [json.loads(line[5:]) for line in stream.iter_lines()
                  if line.startswith("data:")]
    assert events[-1]["status"] == "done"
    progress = [e["progress"] for e in events if e["status"] == "running"]
    assert progress == sorted(progress) and any(0 < p < 1 for p in progress)
    assert any("lockstep" in e["stage"] for e in events)
    status = client.get(f"/api/simulate/jobs/{job}").json()
    result = status["result"]
    assert status["status"] == "done" and result["controller"]["law"] == "pd-gravity"
    assert [row["threshold"] for row in result["rows"]] == [None, 0.05, 0.3]
    assert len(result["runs"]) == 3 and len(result["t"]) == 50
    for row, run in zip(result["rows"], result["runs"]):
        assert row["max"] == max(run["tracking_error"]["max"])
        assert len(run["error"]) == 50 and len(run["error"][0]) == 2
    # fewer operations for a larger ε
    ops = [row["mul"] + row["add"] for row in result["rows"][1:]]
    assert ops[0] >= ops[1]


@pytest.mark.parametrize(("body", "loc"), [
    ({"omega": 0}, ["body", "omega"]),
    ({"controller": "lqr"}, ["body", "controller"]),
    ({"threshold": 0.1, "error": 0.01}, ["body", "error"]),
    ({"keep_inertia": "diagonal"}, ["body", "keep_inertia"]),
    ({"step": 1e-4, "motion": {**MOTION, "duration": 2}}, ["body", "step"]),
    ({"points": 5000}, ["body", "points"]),
    ({"motion": {"type": "quintic", "from": "nowhere", "to": "elbow"}}, ["body", "motion"]),
    ({"eval": "__import__('os')"}, ["body", "eval"]),
])
def test_bad_input_names_its_field(client, body: dict, loc: list) -> None:
    answer = client.post("/api/simulate", json={"arm": "planar_2r", "motion": MOTION, **body})
    assert answer.status_code == 422, answer.text
    assert answer.json()["detail"][0]["loc"][:len(loc)] == loc


def test_a_sweep_is_bounded(client) -> None:
    too_many = client.post("/api/simulate/sweep", json={
        "arm": "planar_2r", "motion": MOTION, "thresholds": [0.01] * 13})
    assert too_many.status_code == 422
    assert too_many.json()["detail"][0]["loc"] == ["body", "thresholds"]
    long = client.post("/api/simulate/sweep", json={
        "arm": "planar_2r", "motion": {**MOTION, "duration": 6}, "thresholds": [0.01] * 12})
    assert long.status_code == 422 and long.json()["detail"][0]["loc"] == ["body", "thresholds"]


def test_only_simulation_jobs_are_found(client) -> None:
    derivation = client.post("/api/derivations", json={"arm": "planar_2r"}).json()
    assert client.get(f"/api/simulate/jobs/{derivation['id']}").status_code == 404
    assert client.get("/api/simulate/jobs/nope/events").status_code == 404


def _sweep(client, body: dict) -> dict:
    """A sweep's result once its job is done (its events followed to the end)."""
    started = client.post("/api/simulate/sweep", json=body)
    assert started.status_code == 202, started.text
    job = started.json()["id"]
    with client.stream("GET", f"/api/simulate/jobs/{job}/events") as stream:
        for _ in stream.iter_lines():
            pass
    status = client.get(f"/api/simulate/jobs/{job}").json()
    assert status["status"] == "done", status
    return status["result"]


def test_a_puma_sweep_against_pinocchio(client) -> None:
    """The sweep's exact-model run against an independent closed loop: the PUMA 560 (rotors,
    friction, torque limits) on a quintic of 0.5 s under PD with the sweep's gains ω_n² m̂_i,
    2ζω_n m̂_i, m̂_i from Pinocchio's crba (armature = J_a) at the start, integrated by RK4 with
    Pinocchio's aba (friction taken off τ, clipped alike): the same states at the answer's
    instants (to its 6 digits), the same max tracking error. In computed torque the exact
    model tracks the 2 s quintic to ≤ 1e-5 rad (the issue's bound; ~1e-11 is found)."""
    import pinocchio as pin
    from oracle import pinocchio_model, pinocchio_pd_run

    from app.analysis.simulate import arm_torque_limits, desired_motion

    arm = load_arm("puma560")
    motion = {"type": "quintic", "from": "zero",
              "to": ["60deg", "90deg", "-90deg", "45deg", "45deg", "90deg"], "duration": 2}
    tracked = client.post("/api/simulate", json={"arm": "puma560", "motion": motion,
                                                 "points": 11}).json()
    assert max(tracked["tracking_error"]["max"]) <= 1e-5
    short = {**motion, "duration": 0.5}  # (PD lags, and clips joint 2: both loops alike)
    result = _sweep(client, {"arm": "puma560", "motion": short, "thresholds": [0.2],
                             "points": 51, "controller": "pd"})
    desired, step, steps = desired_motion(arm, short, 1e-3)
    model = pinocchio_model(arm)
    data = model.createData()
    limits = arm_torque_limits(arm)
    inertia = np.diag(pin.crba(model, data, desired.q[0]))  # (crba adds the armature)
    kp, kd = 20.0**2 * inertia, 2 * 20.0 * inertia
    states = pinocchio_pd_run(arm, desired, step, steps, kp, kd, limits)
    index = np.round(np.array(result["t"]) / step).astype(int)
    np.testing.assert_allclose(result["runs"][0]["q"], states[index], rtol=6e-6, atol=1e-9)
    error = np.abs(desired.q[::2] - states).max(axis=0)
    assert max(error) > 1e-3  # PD lags: a check with something to see
    np.testing.assert_allclose(result["runs"][0]["tracking_error"]["max"], error, rtol=1e-6)
