"""What the 3D view draws at each sample, precomputed once per arm and motion as numpy arrays.

For sample k: the DH frames T_0^p (p = 0..n), the links between frame origins (along z_{p-1}
by d_p, then along x_p by a_p, as the DH table builds them), the joint bodies (joint i sits at
the origin of frame i-1 with its axis z_{i-1}), the centres of mass, and one bar per term kind
at each joint, along the joint axis, of length proportional to that kind's part of F_i (Eq. 1:
effective inertia D_ii qdd_i, coupling inertia D_ij qdd_j, centripetal D_ijj qd_j²,
Coriolis D_ijk qd_j qd_k, gravity D_i).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.dynamics.arm import Arm
from app.dynamics.vocabulary import KINDS
from app.view.kinematics import (
    arm_scale,
    centres_of_mass,
    frame_poses,
    joint_frames,
    rotation_to_wxyz,
)

# The bars of a joint are in KINDS order (the significance report's ``by_kind``); their
# colours and labels are the vocabulary's (app.dynamics.vocabulary), as on the page's plots.


@dataclass(frozen=True)
class Glyphs:
    """Per-sample arrays of everything drawn; the first axis is the sample index."""

    t: np.ndarray               # (N,)
    frame_wxyz: np.ndarray      # (N, n+1, 4)
    frame_pos: np.ndarray       # (N, n+1, 3)
    links: np.ndarray           # (N, 2n, 2, 3) segments
    joint_wxyz: np.ndarray      # (N, n, 4): frame i-1's orientation, z along joint i's axis
    joint_pos: np.ndarray       # (N, n, 3)
    com: np.ndarray             # (N, n, 3)
    bar_wxyz: np.ndarray        # (N, n*K, 4)
    bar_pos: np.ndarray         # (N, n*K, 3) box centres
    bar_scale: np.ndarray       # (N, n*K, 3) box sizes
    label_pos: np.ndarray       # (N, n, 3) joint labels, stacked where joints coincide
    label_leftwards: np.ndarray  # (N, n) bool: the label reads to the left of its point
    magnitudes: np.ndarray      # (N, n, K) the term values drawn (N·m or N)
    size: float                 # glyph length unit, metres
    bounds: np.ndarray          # (2, 3) min and max corner of everything drawn, all samples

    @property
    def count(self) -> int:
        return int(self.t.shape[0])

    def index_at(self, time: float) -> int:
        """The sample shown at ``time``: the nearest one."""
        k = int(np.searchsorted(self.t, time))
        if k <= 0:
            return 0
        if k >= self.count:
            return self.count - 1
        return k if self.t[k] - time < time - self.t[k - 1] else k - 1


def magnitudes_from_forces(forces: list[dict] | None, n: int, count: int) -> np.ndarray:
    """(N, n, K) from a significance report's ``forces[i].by_kind`` series (zeros if absent)."""
    values = np.zeros((count, n, len(KINDS)))
    for entry in forces or []:
        i = int(entry["joint"]) - 1
        if not 0 <= i < n:
            raise ValueError(f"forces: joint {i + 1} is not a joint of this arm")
        for k, kind in enumerate(KINDS):
            series = (entry.get("by_kind") or {}).get(kind)
            if series is None:
                continue
            series = np.asarray(series, dtype=float)
            if series.shape != (count,):
                raise ValueError(f"forces[{i + 1}].by_kind.{kind}: {series.shape[0]} values "
                                 f"for {count} samples")
            values[:, i, k] = np.nan_to_num(series)
    return values


def build_glyphs(arm: Arm, t: np.ndarray, q: np.ndarray,
                 magnitudes: np.ndarray | None = None) -> Glyphs:
    """Precompute every glyph's pose for each of the N samples (t (N,), q (N, n))."""
    t = np.asarray(t, dtype=float).reshape(-1)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape != (t.shape[0], arm.n):
        raise ValueError(f"q must be {t.shape[0]} x {arm.n}, got {q.shape[0]} x {q.shape[1]}")
    n, count, K = arm.n, t.shape[0], len(KINDS)
    if magnitudes is None:
        magnitudes = np.zeros((count, n, K))
    size = arm_scale(arm, q[:1])
    T = frame_poses(arm, q)
    R, origin = T[:, :, :3, :3], T[:, :, :3, 3]
    frame_wxyz = rotation_to_wxyz(R)

    # Links: O_{p-1} → O_{p-1} + d_p z_{p-1} → O_p (standard DH), O_{p-1} → joint p's axis
    # frame → O_p (other conventions and forms).
    joints = joint_frames(arm, T)
    if arm.convention == "standard" and all(j.form == "dh" for j in arm.joints):
        d_eff = np.array([[j.d + (q[s, k] if j.type == "P" else 0.0)
                           for k, j in enumerate(arm.joints)] for s in range(count)])
        elbow = origin[:, :-1] + R[:, :-1, :, 2] * d_eff[..., None]
    else:
        elbow = joints[:, :, :3, 3]
    joint_R, joint_origin = joints[:, :, :3, :3], joints[:, :, :3, 3]
    joint_wxyz = rotation_to_wxyz(joint_R)
    links = np.empty((count, 2 * n, 2, 3))
    links[:, 0::2, 0], links[:, 0::2, 1] = origin[:, :-1], elbow
    links[:, 1::2, 0], links[:, 1::2, 1] = elbow, origin[:, 1:]

    # Bars: around joint i's axis, K rods side by side, from the end of the joint body outwards;
    # length ∝ the signed value over the joint's largest |value| over the motion.
    peak = np.abs(magnitudes).max(axis=(0, 2))
    peak[peak == 0] = 1.0
    relative = magnitudes / peak[None, :, None]                       # (N, n, K) in [-1, 1]
    length = relative * 0.35 * size
    # rods a room can see (a 0.018 size rod was a hairline at 1920 × 1080), K of them side by
    # side on a ring wide enough that they do not touch
    radius, start, width = 0.075 * size, 0.07 * size, 0.04 * size
    angles = 2 * np.pi * np.arange(K) / K
    local_offset = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(K)], 1)
    axis_R = joint_R                                          # (N, n, 3, 3) joint i's axis frame
    sign = np.where(length >= 0, 1.0, -1.0)
    extent = np.maximum(np.abs(length), 1e-4)
    centre_local = np.zeros((count, n, K, 3))
    centre_local[..., :2] = local_offset[None, None, :, :2]
    centre_local[..., 2] = sign * (start + extent / 2)
    bar_pos = joint_origin[:, :, None, :] + np.einsum("snij,snkj->snki", axis_R, centre_local)
    bar_scale = np.empty((count, n, K, 3))
    bar_scale[..., 0] = width
    bar_scale[..., 1] = width
    bar_scale[..., 2] = extent
    bar_wxyz = np.repeat(joint_wxyz[:, :, None, :], K, axis=2)

    com = centres_of_mass(arm, T)
    # Everything drawn at any sample, the base included: the camera frames this box, so the
    # whole arm stays in view at every pose of the motion.
    points = np.concatenate([origin.reshape(-1, 3), elbow.reshape(-1, 3), com.reshape(-1, 3),
                             np.zeros((1, 3))])
    margin = 0.12 * size  # joint bodies and bars stand out of the frame origins
    bounds = np.stack([points.min(axis=0) - margin, points.max(axis=0) + margin])
    label_pos = stacked_labels(joint_origin, size, bounds)
    label_leftwards = labels_leftwards(label_pos, bounds)
    return Glyphs(
        t=t, frame_wxyz=frame_wxyz, frame_pos=origin, links=links,
        joint_wxyz=joint_wxyz, joint_pos=joint_origin, com=com,
        bar_wxyz=bar_wxyz.reshape(count, n * K, 4), bar_pos=bar_pos.reshape(count, n * K, 3),
        bar_scale=bar_scale.reshape(count, n * K, 3), magnitudes=magnitudes, size=size,
        bounds=bounds, label_pos=label_pos, label_leftwards=label_leftwards,
    )


VIEW_DIRECTION = np.array([1.0, -1.0, 0.75]) / np.linalg.norm([1.0, -1.0, 0.75])
VIEW_RIGHT = np.cross(-VIEW_DIRECTION, [0.0, 0.0, 1.0]) / np.linalg.norm(
    np.cross(-VIEW_DIRECTION, [0.0, 0.0, 1.0]))
"""The image's rightward direction in the world, for a camera looking along -VIEW_DIRECTION."""


LINE = 0.14
"""A label line's height as a fraction of the framed box's radius: the camera fits that box to
the view (camera_framing), so the image is ~2.7 radii high, a 19 px line (the presentation's
labels) in a 900 px view ~0.08 of a radius and an 11 px line in the page's 460 px ~0.09, seen
at the view's 28° elevation; 0.14 leaves a gap in both."""


def stacked_labels(joint_pos: np.ndarray, size: float, bounds: np.ndarray) -> np.ndarray:
    """(N, n, 3) label points: each at its joint, those of joints at or near one point (a
    spherical wrist's three; a short link) stacked downwards one line apart, so none lies on
    another. A line is a fraction of the framed box (:data:`LINE`), which is what sets the
    labels' size on screen, not of the arm's own scale."""
    near = np.linalg.norm(joint_pos[:, :, None] - joint_pos[:, None, :], axis=-1) < 0.2 * size
    rank = np.tril(near, k=-1).sum(axis=2)                              # (N, n) earlier ones
    first = np.argmax(near, axis=2)                  # the first joint of each one's group
    anchor = np.take_along_axis(joint_pos, first[..., None], axis=1)  # a list under it
    radius = float(np.linalg.norm(bounds[1] - bounds[0])) / 2
    line = max(0.1 * size, LINE * radius)
    return anchor - rank[..., None] * np.array([0.0, 0.0, line])


def labels_leftwards(label_pos: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """(N, n) whether each label should read leftwards of its point: those right of the framed
    box's centre as the camera sees it (camera_framing), so a label of ~40 characters near the
    view's right edge runs back into the view instead of out of it."""
    centre = (np.asarray(bounds)[0] + np.asarray(bounds)[1]) / 2
    return (label_pos - centre) @ VIEW_RIGHT > 0


def camera_framing(bounds: np.ndarray, fov: float, aspect: float = 1.0,
                   band: tuple[float, float] = (-1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(position, look_at) of a camera that sees the whole box ``bounds`` (2, 3) from the
    front right, above: the box's bounding sphere fits the vertical field of view ``fov``
    (radians) and the horizontal one of ``aspect`` (width / height), with a little margin.
    ``band`` = (bottom, top) of the image rows the arm may use, from -1 (bottom) to 1 (top):
    a panel over the lower part of the view is kept off the arm by framing it above."""
    low, high = np.asarray(bounds, dtype=float)
    centre = (low + high) / 2
    radius = max(float(np.linalg.norm(high - low)) / 2, 0.05)
    bottom, top = band
    tan_v = np.tan(fov / 2)
    half = min(np.arctan(tan_v * (top - bottom) / 2), np.arctan(tan_v * aspect))
    distance = 1.08 * radius / np.sin(half)
    # aim below the centre so the centre shows at the band's middle row
    up = np.array([0.0, 0.0, 1.0]) - VIEW_DIRECTION[2] * VIEW_DIRECTION
    up /= np.linalg.norm(up)
    look_at = centre - up * distance * tan_v * (top + bottom) / 2
    return look_at + distance * VIEW_DIRECTION, look_at


def label_texts(magnitudes: np.ndarray, joint_types: str,
                kind_labels: list[str]) -> list[list[str]]:
    """Each joint's label at each sample: its number, F_i with its unit and the largest term
    (what the bars show, in numbers): "J2 · F 38.4 N·m · gravity −30.1". No motion: "J2".
    A joint no term loads at that sample has no largest term: "J2 · F 0 N·m" (at rest in a
    pose gravity does not load, every kind is 0)."""
    count, n, _ = magnitudes.shape
    if not np.any(magnitudes):
        return [[f"J{i + 1}" for i in range(n)]] * count
    total = magnitudes.sum(axis=2)
    largest = np.abs(magnitudes).argmax(axis=2)
    unit = ["N" if c == "P" else "N·m" for c in joint_types]

    def text(s: int, i: int) -> str:
        head = f"J{i + 1} · F {_num(total[s, i])} {unit[i]}"
        peak = magnitudes[s, i, largest[s, i]]
        return f"{head} · {kind_labels[largest[s, i]]} {_num(peak)}" if peak else head

    return [[text(s, i) for i in range(n)] for s in range(count)]


def _num(value: float) -> str:
    """Three significant digits, a true minus sign."""
    return f"{value:.3g}".replace("-", "−")


def cylinder_mesh(radius: float, length: float, sides: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """A closed cylinder along z, centred at the origin: (vertices, faces)."""
    angles = 2 * np.pi * np.arange(sides) / sides
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], 1)
    bottom = np.column_stack([ring, np.full(sides, -length / 2)])
    top = np.column_stack([ring, np.full(sides, length / 2)])
    vertices = np.vstack([bottom, top, [[0, 0, -length / 2]], [[0, 0, length / 2]]])
    faces = []
    for s in range(sides):
        u = (s + 1) % sides
        faces += [[s, u, sides + u], [s, sides + u, sides + s],
                  [2 * sides, u, s], [2 * sides + 1, sides + s, sides + u]]
    return vertices, np.array(faces)


def box_mesh(size: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """A box centred at the origin: (vertices, faces), outward-facing triangles."""
    hx, hy, hz = (s / 2 for s in size)
    vertices = np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)])
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return vertices, faces
