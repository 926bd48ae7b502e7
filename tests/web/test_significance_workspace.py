"""POST /api/significance over the workspace box instead of a motion.

The terms are weighed over the workspace samples (docs/motions.md, "Workspace sampling": q
uniform within the joint limits, |q̇_i| ≤ velocity_i, |q̈_i| ≤ acceleration_i), as
``termscope significance ARM --workspace`` does; the forces are checked against Pinocchio's
recursive Newton–Euler at the same samples (the paper's Eq. 1, F = Σ D_ij q̈_j + Σ Σ D_ijk
q̇_j q̇_k + D_i, evaluated independently).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from oracle import pinocchio_model

from app.analysis.motion import workspace_samples
from app.arm_files import load_arm

WORKSPACE = {"samples": 40, "velocity": [math.pi / 2, 1, 0.5, 2, 2, 2], "acceleration": 1.5,
             "seed": 3}


def test_workspace_instead_of_motion_weighs_the_box_samples(client):
    answer = client.post("/api/significance", json={"arm": "stanford", "workspace": WORKSPACE,
                                                    "threshold": 0.05})
    assert answer.status_code == 200, answer.text
    report = answer.json()
    arm = load_arm("stanford")
    samples = workspace_samples(arm, WORKSPACE)
    assert report["t"] == list(range(40))  # a sample index, not a time
    np.testing.assert_allclose(report["q"], samples.q, atol=1e-9)
    # every sample inside the box it was asked for
    limits = np.array([j.limits for j in arm.joints], float)
    assert np.all(samples.q >= limits[:, 0]) and np.all(samples.q <= limits[:, 1])
    assert np.all(np.abs(samples.qd) <= np.array(WORKSPACE["velocity"]) + 1e-12)
    assert np.all(np.abs(samples.qdd) <= 1.5 + 1e-12)
    model = pinocchio_model(arm)
    data = model.createData()
    exact = np.array([pin.rnea(model, data, q, qd, qdd) for q, qd, qdd
                      in zip(samples.q, samples.qd, samples.qdd)])
    served = np.array([force["F"] for force in report["forces"]]).T
    np.testing.assert_allclose(served, exact, rtol=1e-6, atol=1e-6 * np.abs(exact).max())
    # the simplified model's error: searched over the same box, its bounds as sent
    error = report["simplified"]["error"]
    assert error["box"]["along"] == "box"
    np.testing.assert_allclose(error["box"]["velocity"], WORKSPACE["velocity"])
    assert error["box"]["acceleration"] == [1.5] * 6
    # the same ranking as along a motion is not what it gives: the box is another condition
    motion = client.post("/api/significance", json={"arm": "stanford", "motion": {
        "type": "quintic", "from": "home", "to": "reach", "duration": 2, "samples": 40}}).json()
    assert [r["share"] for r in motion["ranking"][:5]] != [r["share"] for r in
                                                          report["ranking"][:5]]


def test_neither_motion_nor_workspace_names_the_motion(client):
    answer = client.post("/api/significance", json={"arm": "stanford"})
    assert answer.status_code == 422
    item = answer.json()["detail"][0]
    assert item["loc"] == ["body", "motion"] and "workspace" in item["msg"]
    bad = client.post("/api/significance", json={"arm": "stanford",
                                                 "workspace": {"velocity": [1, 1]}})
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["loc"][:3] == ["body", "workspace", "velocity"]
