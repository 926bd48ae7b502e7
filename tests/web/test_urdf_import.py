"""POST /api/arms/import: a URDF text answers the arm object."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.urdf import MAX_URDF_CHARS

DATA = Path(__file__).resolve().parents[1] / "data" / "urdf"


def test_import_answers_the_arm_object(client: TestClient) -> None:
    text = (DATA / "panda.urdf").read_text()
    response = client.post("/api/arms/import", json={"urdf": text, "tip": "panda_hand"})
    assert response.status_code == 200, response.text
    arm = response.json()
    assert len(arm["joints"]) == 7 and arm["joints"][0]["axis"] == [0.0, 0.0, 1.0]
    expected = load_arm(DATA / "panda.urdf", tip="panda_hand").model_dump(mode="json")
    assert arm == expected
    # the arm object is accepted wherever an arm is taken
    valid = client.post("/api/arms/validate", json={"arm": arm})
    assert valid.status_code == 200 and valid.json()["n"] == 7


def test_import_refuses_naming_the_field(client: TestClient) -> None:
    text = (DATA / "panda.urdf").read_text()
    branching = client.post("/api/arms/import", json={"urdf": text})
    assert branching.status_code == 422
    detail = branching.json()["detail"][0]
    assert detail["loc"] == ["body", "urdf"] and "panda_finger_joint1" in detail["msg"]
    tip = client.post("/api/arms/import", json={"urdf": text, "tip": "nope"})
    assert tip.status_code == 422 and tip.json()["detail"][0]["loc"] == ["body", "tip"]
    entity = client.post("/api/arms/import", json={
        "urdf": '<!DOCTYPE r [<!ENTITY e "x">]><robot name="&e;"/>'})
    assert entity.status_code == 422 and "not plain XML" in entity.json()["detail"][0]["msg"]
    big = client.post("/api/arms/import", json={"urdf": "x" * (MAX_URDF_CHARS + 1)})
    assert big.status_code == 422 and big.json()["detail"][0]["loc"] == ["body", "urdf"]


def test_a_branching_urdf_lists_the_links_the_chain_can_end_at(client: TestClient) -> None:
    """The Panda's fingers branch below panda_link7: the 422 names the links the chain can end
    at (ctx.tips, which the page offers as buttons), and each of them imports (not the right
    finger: its joint mimics the left one's)."""
    text = (DATA / "panda.urdf").read_text()
    detail = client.post("/api/arms/import", json={"urdf": text}).json()["detail"][0]
    tips = detail["ctx"]["tips"]
    assert tips == ["panda_hand", "panda_leftfinger"]
    assert all(repr(tip) in detail["msg"] for tip in tips)
    for tip, joints in zip(tips, (7, 8), strict=True):
        answer = client.post("/api/arms/import", json={"urdf": text, "tip": tip})
        assert answer.status_code == 200, (tip, answer.text)
        assert len(answer.json()["joints"]) == joints
