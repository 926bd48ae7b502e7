"""Integers past the float range (JSON's 1 followed by 400 zeros, which Python's json and
PyYAML read as an int that float() refuses with OverflowError) are input errors naming the
field: the CLI exits 2 with one line, as for any bad input, not 1 with an internal error."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.arm_files import arm_document, load_arm
from app.cli import main
from app.dynamics.arm import ArmError, arm_from_data, finite_number, parse_angle

BIG = "1" + "0" * 400
"""A JSON integer past the float range."""


def test_the_number_is_past_the_float_range() -> None:
    with pytest.raises(OverflowError):
        float(json.loads(BIG))


@pytest.mark.parametrize("read", [finite_number, parse_angle])
def test_number_readers_refuse_it_as_out_of_range(read) -> None:
    with pytest.raises(ValueError, match="must be finite: the number is out of range"):
        read(10**400)
    with pytest.raises(ValueError, match="must be finite: the number is out of range"):
        read(-(10**400))


@pytest.mark.parametrize(("field", "named"), [("a", "joints[2].a"), ("alpha", "joints[2].alpha"),
                                              ("mass", "joints[2].mass")])
def test_arm_field(field: str, named: str) -> None:
    data = arm_document(load_arm("planar_2r"))
    data["joints"][1][field] = 10**400
    with pytest.raises(ArmError) as caught:
        arm_from_data(data)
    assert str(caught.value).startswith(f"{named}: must be finite")


def _arm_text() -> str:
    """planar_2r's arm file (JSON, which is YAML too) with joint 2's ``a`` the word BIG."""
    data = arm_document(load_arm("planar_2r"))
    data["joints"][1]["a"] = "BIG"
    return json.dumps(data).replace('"BIG"', "BIG")


@pytest.mark.parametrize(("name", "text", "arguments", "named"), [
    ("arm.json", _arm_text(), ["convert", "FILE"], "joints[2].a"),
    ("arm.yaml", _arm_text(), ["convert", "FILE"], "joints[2].a"),
    ("m.json", '{"type": "quintic", "from": [0, 0], "to": [1, 1], "duration": BIG}',
     ["significance", "planar_2r", "--motion", "FILE"], "motion.duration"),
    ("m.json", '{"type": "samples", "t": [0, 1], "q": [[0, 0], [BIG, 0]]}',
     ["significance", "planar_2r", "--motion", "FILE"], "motion.q[1][0]"),
    ("s.json", '{"q": [[BIG, 0]], "qd": [[0, 0]], "qdd": [[0, 0]]}',
     ["evaluate", "planar_2r", "--samples", "FILE"], "samples.q"),
    ("w.json", '{"velocity": BIG}', ["simplify", "planar_2r", "--workspace", "FILE"],
     "workspace.velocity"),
])
def test_cli_exits_2_naming_the_field(name: str, text: str, arguments: list[str], named: str,
                                      tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / name
    path.write_text(text.replace("BIG", BIG), encoding="utf-8")
    assert main([str(path) if argument == "FILE" else argument for argument in arguments]) == 2
    error = capsys.readouterr().err
    assert error.startswith(f"termscope: {named}: ") and "must be finite" in error, error
    assert "internal error" not in error


def test_a_lock_value_from_a_python_caller() -> None:
    """lock_joints called from Python (not through the API's schema) with such an integer:
    the LockError names the joint, as for any bad lock value."""
    from app.analysis.lock import LockError, lock_joints

    with pytest.raises(LockError, match="must be finite") as caught:
        lock_joints(load_arm("planar_2r"), {1: 10**400})
    assert caught.value.loc == ("lock", "1")
