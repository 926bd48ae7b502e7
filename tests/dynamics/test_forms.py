"""The schema and structure of the joint forms, base and tool."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.dynamics.arm import ArmError, arm_from_data
from app.dynamics.frames import arm_geometry, joint_matrices
from app.dynamics.model import derive, with_arm
from app.dynamics.parameters import arm_parameters, structure_key
from app.web.engine import values_key

INERTIA = {"xx": 0.1, "yy": 0.1, "zz": 0.1}


def arm(**fields) -> dict:
    joints = fields.pop("joints", None) or [
        {"type": "R", "a": 0.3, "alpha": "90deg", "mass": 1.0, "com": [0.1, 0, 0],
         "inertia": INERTIA},
        {"type": "R", "a": 0.2, "d": 0.1, "mass": 1.0, "inertia": INERTIA}]
    return {"name": "t", "joints": joints, **fields}


def urdf_joint(**fields) -> dict:
    return {"type": "R", "mass": 1.0, "inertia": INERTIA, **fields}


def test_the_convention_changes_the_transform_as_published() -> None:
    """Modified DH: A = Rx(α) Tx(a) Rz(θ) Tz(d), written out here independently."""
    data = arm(convention="modified")
    modified, standard = arm_from_data(data), arm_from_data(arm())
    q = 0.7
    c, s = math.cos(q), math.sin(q)
    rx = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])  # Rx(90°)
    tx = np.eye(4)
    tx[0, 3] = 0.3
    rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(joint_matrices(arm_geometry(modified)[0], q), rx @ tx @ rz,
                               atol=1e-15)
    assert not np.allclose(joint_matrices(arm_geometry(standard)[0], q), rx @ tx @ rz)
    assert structure_key(modified) != structure_key(standard)


def test_an_origin_and_axis_joint_is_a_rotation_about_the_axis() -> None:
    """T(xyz) R(rpy) Rot(u, q), Rot by Rodrigues' formula (independent of frames.py)."""
    u = np.array([1.0, 2.0, 2.0]) / 3
    joint = urdf_joint(origin={"xyz": [0.1, 0.2, 0.3], "rpy": [0.4, -0.5, 0.6]},
                       axis=[1, 2, 2])
    geometry = arm_geometry(arm_from_data(arm(joints=[joint])))[0]
    q = -1.1
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    rotation = np.eye(3) + math.sin(q) * K + (1 - math.cos(q)) * K @ K
    r, p, y = 0.4, -0.5, 0.6
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    expected = np.eye(4)
    expected[:3, :3] = Rz @ Ry @ Rx @ rotation
    expected[:3, 3] = [0.1, 0.2, 0.3]
    np.testing.assert_allclose(joint_matrices(geometry, q), expected, atol=1e-14)


def test_right_angles_snap_and_are_recorded() -> None:
    joint = urdf_joint(origin={"xyz": [0, 0, 0.1], "rpy": [1.57079632679, 0, "90deg"]},
                       axis=[0, 1e-12, 1])
    result = arm_from_data(arm(joints=[joint], base={"rpy": [0, 0, 3.14159265359]}))
    assert result.joints[0].origin.rpy == (math.pi / 2, 0.0, math.pi / 2)
    assert result.joints[0].axis == (0.0, 0.0, 1.0)
    assert result.base.rpy[2] == math.pi
    assert set(result.snapped) == {"base.rpy.yaw", "joints[1].origin.rpy.roll",
                                   "joints[1].axis"}
    # exact: no symbol pairs for the snapped angles, all ±1/0 structure
    params = arm_parameters(result, "symbolic")
    assert not any(str(s).startswith(("croll", "cyaw", "cpsi")) for s in params.values)
    # not snapped: 1e-6 off a right angle
    loose = arm_from_data(arm(joints=[urdf_joint(origin={"rpy": [1.5708, 0, 0]})]))
    assert loose.joints[0].origin.rpy[0] == 1.5708 and not loose.snapped


@pytest.mark.parametrize(("joint", "loc", "message"), [
    (urdf_joint(origin={"xyz": [0, 0, 1]}, alpha=0.3), ("arm", "joints", 0, "alpha"),
     "no DH alpha"),
    (urdf_joint(axis=[0, 0, 0]), ("arm", "joints", 0, "axis"), "must not be zero"),
    (urdf_joint(origin={"rpy": ["pi/2", 0, 0]}), ("arm", "joints", 0, "origin", "rpy", 0),
     "not an angle"),
    (urdf_joint(origin={"xyz": [0, 0]}), ("arm", "joints", 0, "origin", "xyz"), ""),
])
def test_bad_transform_joints_name_the_field(joint: dict, loc: tuple, message: str) -> None:
    with pytest.raises(ArmError) as caught:
        arm_from_data(arm(joints=[joint]))
    assert caught.value.loc[:len(loc)] == loc, caught.value.loc
    assert message in caught.value.message


def test_bad_base_and_tool_name_the_field() -> None:
    with pytest.raises(ArmError) as caught:
        arm_from_data(arm(tool={"mass": 0, "inertia": INERTIA}))
    assert caught.value.loc == ("arm", "tool", "mass")
    with pytest.raises(ArmError) as caught:
        arm_from_data(arm(base={"xyz": [0, 0, "up"]}))
    assert caught.value.loc[:3] == ("arm", "base", "xyz")
    with pytest.raises(ArmError) as caught:
        arm_from_data(arm(convention="craig"))
    assert caught.value.loc == ("arm", "convention")


def test_base_and_tool_change_what_they_should() -> None:
    """A base turns gravity into frame 0; a tool lumps into the last link; both are part of
    a numeric model's values (a model of the arm without them is not reused)."""
    plain = arm_from_data(arm())
    turned = arm_from_data(arm(base={"xyz": [1, 2, 3], "rpy": [0, "90deg", 0]}))
    assert [float(g) for g in arm_parameters(turned).gravity] == [9.81, 0.0, 0.0]
    tooled = arm_from_data(arm(tool={"mass": 2.0, "com": [0, 0, 0.1], "inertia": INERTIA}))
    link = arm_parameters(tooled).J[-1]
    assert float(link[3, 3]) == 3.0  # the link's 1 kg and the tool's 2 kg
    assert float(link[2, 3]) == pytest.approx(0.2)  # m z̄ of the tool
    for other in (turned, tooled):
        assert values_key(other) != values_key(plain)
        with pytest.raises(ValueError):
            with_arm(derive(plain, "numeric"), other)
    moved = arm_from_data(arm(base={"xyz": [1, 2, 3]}))
    assert structure_key(moved) == structure_key(plain)  # a shift changes no dynamics
