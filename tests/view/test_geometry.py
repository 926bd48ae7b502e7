"""The 3D view's numbers: DH forward kinematics, quaternions, links, joint bodies and bars."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from oracle import pinocchio_model
from random_arms import random_arm

from app.arm_files import load_arm
from app.dynamics.mass import effective_links
from app.view.geometry import KINDS, build_glyphs, magnitudes_from_forces
from app.view.kinematics import centres_of_mass, frame_poses, rotation_to_wxyz


def elementary(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha) as a product of four matrices (independent of the code)."""
    rz = np.eye(4)
    rz[:2, :2] = [[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]]
    tz = np.eye(4)
    tz[2, 3] = d
    tx = np.eye(4)
    tx[0, 3] = a
    rx = np.eye(4)
    rx[1:3, 1:3] = [[np.cos(alpha), -np.sin(alpha)], [np.sin(alpha), np.cos(alpha)]]
    return rz @ tz @ tx @ rx


def quaternion_matrix(wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = wxyz
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@pytest.mark.parametrize("seed", range(6))
def test_frame_poses_are_products_of_dh_transforms(seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = random_arm(rng)
    q = rng.uniform(-1, 1, size=(4, arm.n))
    T = frame_poses(arm, q)
    for s in range(4):
        expected = np.eye(4)
        np.testing.assert_allclose(T[s, 0], expected)
        for p, joint in enumerate(arm.joints):
            theta = joint.theta + (q[s, p] if joint.type == "R" else 0.0)
            d = joint.d + (q[s, p] if joint.type == "P" else 0.0)
            expected = expected @ elementary(theta, d, joint.a, joint.alpha)
            np.testing.assert_allclose(T[s, p + 1], expected, atol=1e-12)


def test_stanford_home_pose_puts_the_boom_where_the_table_says() -> None:
    arm = load_arm("stanford")
    T = frame_poses(arm, np.array([arm.poses["home"]]))
    # d1 up, d2 sideways along z1, then the boom d3 = 0.5 along z2 (vertical for this table).
    np.testing.assert_allclose(T[0, 3, :3, 3], [0.0, 0.154, 0.412 + 0.5], atol=1e-12)
    # The spherical wrist: frames 3, 4, 5 share an origin.
    np.testing.assert_allclose(T[0, 4, :3, 3], T[0, 3, :3, 3], atol=1e-12)
    np.testing.assert_allclose(T[0, 5, :3, 3], T[0, 3, :3, 3], atol=1e-12)


def test_quaternions_give_back_the_rotations() -> None:
    rng = np.random.default_rng(3)
    arm = random_arm(rng, 8)
    T = frame_poses(arm, rng.uniform(-3, 3, size=(20, 8)))
    R = T[:, :, :3, :3].reshape(-1, 3, 3)
    wxyz = rotation_to_wxyz(R)
    assert wxyz.shape == (R.shape[0], 4)
    np.testing.assert_allclose(np.linalg.norm(wxyz, axis=1), 1.0, atol=1e-12)
    for quat, rotation in zip(wxyz, R):
        np.testing.assert_allclose(quaternion_matrix(quat), rotation, atol=1e-9)
    # The four branches of the conversion (trace and each diagonal element largest).
    for rotation in (np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])):
        np.testing.assert_allclose(quaternion_matrix(rotation_to_wxyz(rotation)), rotation,
                                   atol=1e-12)


def test_links_follow_the_table_and_joints_sit_on_their_axes() -> None:
    arm = load_arm("stanford")
    t = np.linspace(0, 1, 5)
    q = np.tile(arm.poses["reach"], (5, 1)) + np.outer(t, [0.3, -0.2, 0.1, 0.5, 0.2, -0.4])
    g = build_glyphs(arm, t, q)
    T = frame_poses(arm, q)
    n = arm.n
    assert g.links.shape == (5, 2 * n, 2, 3)
    for p in range(n):
        start, elbow = g.links[:, 2 * p, 0], g.links[:, 2 * p, 1]
        end = g.links[:, 2 * p + 1, 1]
        np.testing.assert_allclose(start, T[:, p, :3, 3], atol=1e-12)
        np.testing.assert_allclose(end, T[:, p + 1, :3, 3], atol=1e-12)
        d = arm.joints[p].d + (q[:, p] if arm.joints[p].type == "P" else 0.0)
        # the first segment runs along z_{p} of frame p (the joint axis) by d
        np.testing.assert_allclose(elbow - start, T[:, p, :3, 2] * np.reshape(d, (-1, 1)),
                                   atol=1e-12)
    np.testing.assert_allclose(g.joint_pos, T[:, :-1, :3, 3])
    # centre of mass of link p: its com in frame p, mapped to the world
    com = np.array([*arm.joints[2].com, 1.0])
    np.testing.assert_allclose(g.com[:, 2], (T[:, 3] @ com)[:, :3], atol=1e-12)


def test_bars_lie_along_the_joint_axis_with_signed_scaled_length() -> None:
    arm = load_arm("stanford")
    count, n, K = 7, arm.n, len(KINDS)
    t = np.linspace(0, 1, count)
    q = np.tile(arm.poses["home"], (count, 1))
    rng = np.random.default_rng(0)
    magnitudes = rng.normal(size=(count, n, K)) * np.arange(1, n + 1)[None, :, None]
    g = build_glyphs(arm, t, q, magnitudes)
    T = frame_poses(arm, q)
    bars = g.bar_pos.reshape(count, n, K, 3)
    scales = g.bar_scale.reshape(count, n, K, 3)
    peak = np.abs(magnitudes).max(axis=(0, 2))
    for i in range(n):
        axis, origin = T[:, i, :3, 2], T[:, i, :3, 3]
        along = np.einsum("skx,sx->sk", bars[:, i] - origin[:, None], axis)
        assert np.all(np.sign(along) == np.sign(magnitudes[:, i]))
        np.testing.assert_allclose(scales[:, i, :, 2],
                                   np.maximum(np.abs(magnitudes[:, i]) / peak[i] * 0.35 * g.size,
                                              1e-4), rtol=1e-12)
    # the largest bar of each joint has the same length whatever the joint's units
    longest = scales[..., 2].max(axis=(0, 2))
    np.testing.assert_allclose(longest, longest[0])


def test_term_series_are_read_from_a_significance_report() -> None:
    forces = [{"joint": 2, "by_kind": {"gravity": [1.0, 2.0, 3.0], "coriolis": [0, -1, 0]}}]
    values = magnitudes_from_forces(forces, 3, 3)
    assert values.shape == (3, 3, len(KINDS))
    np.testing.assert_array_equal(values[:, 1, KINDS.index("gravity")], [1, 2, 3])
    np.testing.assert_array_equal(values[:, 1, KINDS.index("coriolis")], [0, -1, 0])
    assert not values[:, 0].any() and not values[:, 2].any()
    with pytest.raises(ValueError, match="joint 4"):
        magnitudes_from_forces([{"joint": 4, "by_kind": {}}], 3, 3)
    with pytest.raises(ValueError, match="2 values for 3 samples"):
        magnitudes_from_forces([{"joint": 1, "by_kind": {"gravity": [1, 2]}}], 3, 3)


def test_index_at_picks_the_nearest_sample() -> None:
    arm = load_arm("stanford")
    t = np.array([0.0, 0.5, 1.0, 2.0])
    g = build_glyphs(arm, t, np.tile(arm.poses["home"], (4, 1)))
    assert [g.index_at(x) for x in (-1, 0, 0.2, 0.3, 0.5, 1.4, 1.6, 2.0, 5)] == \
        [0, 0, 0, 1, 1, 2, 3, 3, 3]


def _in_view(point, position, look_at, fov, aspect, band=(-1, 1)) -> bool:
    """Whether ``point`` projects inside a pinhole camera's image (z up, no roll), within the
    rows ``band`` (bottom, top in -1..1)."""
    forward = (look_at - position) / np.linalg.norm(look_at - position)
    right = np.cross(forward, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    v = point - position
    depth = v @ forward
    if depth <= 0:
        return False
    tan_v = np.tan(fov / 2)
    row = (v @ up) / depth / tan_v
    return band[0] <= row <= band[1] and abs(v @ right) / depth <= tan_v * aspect


@pytest.mark.parametrize("name", ["stanford", "puma560", "iiwa7", "scara", "cylindrical"])
def test_the_camera_frames_the_whole_arm_at_every_pose(name: str) -> None:
    from app.view.geometry import camera_framing

    arm = load_arm(name)
    rng = np.random.default_rng(3)
    poses = [np.array(p) for p in arm.poses.values()]
    low = np.array([j.limits[0] if j.limits else -np.pi for j in arm.joints])
    high = np.array([j.limits[1] if j.limits else np.pi for j in arm.joints])
    q = np.vstack(poses + [rng.uniform(low, high) for _ in range(20)])
    glyphs = build_glyphs(arm, np.arange(len(q), dtype=float), q)
    for fov, aspect, band in ((75 * np.pi / 180, 1.13, (-1, 1)), (50 * np.pi / 180, 0.8, (-1, 1)),
                              (75 * np.pi / 180, 1.08, (-0.35, 1))):
        position, look_at = camera_framing(glyphs.bounds, fov, aspect, band)
        drawn = np.concatenate([glyphs.frame_pos.reshape(-1, 3), glyphs.links.reshape(-1, 3),
                                glyphs.com.reshape(-1, 3)])
        outside = [p for p in drawn if not _in_view(p, position, look_at, fov, aspect, band)]
        assert not outside, f"{name}: {len(outside)} points out of view"
        # and not lost in the distance: the box fills a fair part of the view
        radius = np.linalg.norm(glyphs.bounds[1] - glyphs.bounds[0]) / 2
        assert np.linalg.norm(position - look_at) < 3 * radius / np.tan(fov / 2)


def test_labels_carry_the_values_the_bars_show() -> None:
    from app.view.geometry import label_texts

    magnitudes = np.zeros((2, 2, len(KINDS)))
    assert label_texts(magnitudes, "RP", ["a"] * len(KINDS))[0] == ["J1", "J2"]
    magnitudes[1, 0, :5] = [1.0, 0.5, 0.0, 0.0, -30.14]  # the paper's five kinds, KINDS' first
    magnitudes[1, 1, 0] = 2.0
    labels = ["effective inertia", "coupling inertia", "centripetal", "Coriolis", "gravity",
              "actuator inertia", "viscous friction", "Coulomb friction"]
    assert KINDS[:5] == ("effective_inertia", "coupling_inertia", "centripetal", "coriolis",
                         "gravity")
    texts = label_texts(magnitudes, "RP", labels)
    assert texts[1] == ["J1 · F −28.6 N·m · gravity −30.1", "J2 · F 2 N · effective inertia 2"]
    # no term at a sample (at rest where gravity loads nothing): no largest kind to name
    assert texts[0] == ["J1 · F 0 N·m", "J2 · F 0 N"]


def test_labels_of_coincident_joints_are_stacked() -> None:
    arm = load_arm("stanford")  # joints 4, 5 and 6 share the wrist centre
    glyphs = build_glyphs(arm, np.zeros(1), np.array([arm.poses["home"]]))
    wrist = glyphs.label_pos[0, 3:]
    assert np.allclose(glyphs.joint_pos[0, 4], glyphs.joint_pos[0, 5])
    gaps = np.diff(wrist[:, 2])
    assert np.all(gaps < -0.05 * glyphs.size)  # one under the other
    assert np.allclose(glyphs.label_pos[0, 0], glyphs.joint_pos[0, 0])  # alone: at the joint


@pytest.mark.parametrize("form", ["standard", "modified", "transform"])
@pytest.mark.parametrize("seed", range(3))
def test_every_form_and_base_and_tool_place_the_mass_where_pinocchio_does(form: str,
                                                                          seed: int) -> None:
    """The arm's centre of mass in the world, from the view's frame poses and centres of mass
    (the last link's with its tool), equals Pinocchio's centerOfMass of the oracle model (base
    placement, conventions and joint forms built independently in tests/oracle.py); the same
    arm without its base is off by the base's offset (negative control)."""
    rng = np.random.default_rng(100 + seed)
    arm = random_arm(rng, 4, form=form, base=True, tool=True)
    q = rng.uniform(-np.pi, np.pi, size=(3, arm.n))
    model = pinocchio_model(arm)
    data = model.createData()
    masses = np.array([link.mass for link in effective_links(arm)])
    for values in q:
        T = frame_poses(arm, values[None])
        com = centres_of_mass(arm, T)[0]
        ours = masses @ com / masses.sum()
        reference = pin.centerOfMass(model, data, values)
        np.testing.assert_allclose(ours, reference, atol=1e-12)
    unplaced = arm.model_copy(update={"base": None})
    T = frame_poses(unplaced, q[-1:])
    off = masses @ centres_of_mass(unplaced, T)[0] / masses.sum()
    assert np.linalg.norm(off - reference) > 1e-3


@pytest.mark.parametrize("name", ["stanford", "puma560", "iiwa7", "scara"])
def test_labels_right_of_the_view_centre_read_leftwards(name: str) -> None:
    """A label reads away from the view's nearer edge: those of joints right of the framed
    box's centre, as the camera sees it, leftwards (their text would run out of the view),
    the others rightwards; the Stanford wrist's labels, at the right at home, leftwards."""
    from app.view.geometry import VIEW_DIRECTION, VIEW_RIGHT, camera_framing

    arm = load_arm(name)
    pose = arm.poses.get("home", [0.0] * arm.n)
    glyphs = build_glyphs(arm, np.zeros(1), np.array([pose]))
    position, look_at = camera_framing(glyphs.bounds, 75 * np.pi / 180, 1.1)
    assert abs(float(VIEW_RIGHT @ VIEW_DIRECTION)) < 1e-12 and VIEW_RIGHT[2] == 0
    # the image's x of each label point, by projecting it through the framed camera
    forward = (look_at - position) / np.linalg.norm(look_at - position)
    relative = glyphs.label_pos[0] - position
    image_x = (relative @ VIEW_RIGHT) / (relative @ forward)
    centre = (glyphs.bounds[0] + glyphs.bounds[1]) / 2
    centre_x = ((centre - position) @ VIEW_RIGHT) / ((centre - position) @ forward)
    assert np.array_equal(glyphs.label_leftwards[0], image_x > centre_x)
    if name == "stanford":
        assert glyphs.label_leftwards[0, 3:].all()
