"""Integers past the float range in a request body (the raw JSON text ``1`` followed by 400
zeros, which the server's json reads as an int that float() refuses): 422 naming the field,
never a 500."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm

BIG = "1" + "0" * 400


def _post(client: TestClient, route: str, body: str) -> dict:
    """The 422 answer to ``body`` (the word BIG in it written as the number)."""
    response = client.post(route, content=body.replace("BIG", BIG),
                           headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text
    return response.json()["detail"][0]


def _arm(field: str) -> str:
    arm = load_arm("planar_2r").model_dump(mode="json")
    arm["joints"][1][field] = "BIG"
    return json.dumps(arm).replace('"BIG"', "BIG")


@pytest.mark.parametrize("field", ["a", "alpha"])
def test_arm_field(client: TestClient, field: str) -> None:
    detail = _post(client, "/api/arms/validate", '{"arm": ' + _arm(field) + '}')
    assert detail["loc"] == ["body", "arm", "joints", 1, field]
    assert "must be finite" in detail["msg"]


@pytest.mark.parametrize(("route", "body", "loc"), [
    ("/api/significance", '{"arm": "planar_2r", "motion": {"type": "quintic", "from": [0, 0], '
                          '"to": [1, 1], "duration": BIG, "samples": 50}}',
     ["body", "motion", "duration"]),
    ("/api/significance", '{"arm": "planar_2r", "motion": {"type": "samples", "t": [0, 1], '
                          '"q": [[0, 0], [BIG, 0]]}}', ["body", "motion", "q", 1, 0]),
    ("/api/simplify", '{"arm": "planar_2r", "workspace": {"velocity": BIG}}',
     ["body", "workspace", "velocity"]),
    ("/api/codegen", '{"arm": "planar_2r", "threshold": 0.05, "workspace": {"velocity": BIG}}',
     ["body", "workspace", "velocity"]),
])
def test_motion_and_workspace_fields(client: TestClient, route: str, body: str,
                                     loc: list) -> None:
    detail = _post(client, route, body)
    assert detail["loc"] == loc
    assert "must be finite" in detail["msg"]


def test_evaluate_samples(client: TestClient) -> None:
    """The API's samples are pydantic floats, which refuse the int already (a guard: the
    CLI's samples, read by the core, are tests/test_big_integers.py's)."""
    detail = _post(client, "/api/evaluate", '{"arm": "planar_2r", "samples": {"q": [[BIG, 0]], '
                                            '"qd": [[0, 0]], "qdd": [[0, 0]]}}')
    assert detail["loc"][:3] == ["body", "samples", "q"]
