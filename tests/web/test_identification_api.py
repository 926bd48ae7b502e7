"""``POST /api/regressor``: the base parameters as ``termscope regressor --json`` answers them,
the library arms' counts, an arm object, and bad input at its field (422)."""

from __future__ import annotations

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
