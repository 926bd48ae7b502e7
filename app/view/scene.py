"""One browser's 3D scene: viser handles for the arm's glyphs, updated once per shown sample.

Each viser client gets its own ``ArmScene`` in ``client.scene`` (never the shared
``server.scene``), so two browser sessions never see each other's arm.
"""

from __future__ import annotations

import contextlib
from typing import Any, Literal

import numpy as np

from app.dynamics.vocabulary import KIND_WORDS, KINDS, hex_to_rgb
from app.view.geometry import Glyphs, box_mesh, camera_framing, cylinder_mesh, label_texts
from app.view.ghost import GhostArm

JOINT_RGB = (200, 205, 215)
PRISMATIC_RGB = (230, 190, 110)
LINK_RGB = (70, 80, 95)
COM_RGB = (20, 20, 20)


LARGE_LABELS = 1.75
"""viser's label scale in presentation mode: its 11 px labels at ~19 px, readable from the back
of a room (the page's ``present``, static/js/present.js)."""

FREE_BAND = (-1.0, 1.0)
"""The image rows the arm is framed in: all of them. viser's own panel is not shown in the
page (app.view.relay.EMBED_STYLE: the page carries the view's controls and legend), so
nothing lies over the view."""

framed: dict[int, np.ndarray] = {}
"""The box each client's camera was last aimed at (by id of the client handle)."""


def within(bounds: np.ndarray, framed_box: np.ndarray | None) -> bool:
    """Whether ``bounds`` fits in ``framed_box`` and is not much smaller (then the view is kept)."""
    if framed_box is None:
        return False
    low, high = bounds
    f_low, f_high = framed_box
    slack = 0.1 * (f_high - f_low).max()
    fits = bool(np.all(low >= f_low - slack) and np.all(high <= f_high + slack))
    return fits and (high - low).max() > 0.5 * (f_high - f_low).max()


def _anchor(leftwards: bool) -> Literal["top-left", "top-right"]:
    """viser's anchor of a label that reads leftwards of its point (its top right corner
    there) or rightwards."""
    return "top-right" if leftwards else "top-left"


class ArmScene:
    """The handles of one client's scene for one set of glyphs (one arm and motion)."""

    def __init__(self, client: Any, glyphs: Glyphs, joint_types: str, title: str, *,
                 aim_camera: bool = False, ghost: Glyphs | None = None,
                 large: bool = False) -> None:
        """``ghost``: another motion's glyphs at the same samples, drawn as a translucent
        second arm (app/view/ghost.py: the Control tab's desired motion). ``large``: the
        labels at :data:`LARGE_LABELS` (presentation mode)."""
        self.client = client
        self.glyphs = glyphs
        self.shown = -1
        scene = client.scene
        g = glyphs
        n = len(joint_types)
        size = g.size
        self.root = "/arm"
        scene.add_grid("/arm/grid", width=2.5 * size, height=2.5 * size, cell_size=size / 4,
                       plane="xy")
        if aim_camera or not within(g.bounds, framed.get(id(client))):
            # a client's first scene, or an arm the last framing does not hold: frame the whole
            # arm at every pose (a motion inside the framed box keeps the user's view)
            fov, aspect = 75 * np.pi / 180, 1.1  # viser's default; the page's frame is ~520 × 460
            with contextlib.suppress(Exception):  # (unknown until the client has sent its camera)
                fov, aspect = float(client.camera.fov), float(client.camera.aspect)
            with contextlib.suppress(Exception):
                position, look_at = camera_framing(g.bounds, fov, aspect, band=FREE_BAND)
                client.camera.position = tuple(position)
                client.camera.look_at = tuple(look_at)  # after position (viser's rule)
                framed[id(client)] = g.bounds
        vertices, faces = cylinder_mesh(0.09 * size, 0.05 * size)
        scene.add_mesh_simple("/arm/base", vertices, faces, color=(90, 95, 105),
                              position=(0.0, 0.0, -0.025 * size), side="double")
        self.revolute = [i for i, c in enumerate(joint_types) if c == "R"]
        self.prismatic = [i for i, c in enumerate(joint_types) if c == "P"]
        k = 0
        self.r_joints = self.p_joints = None
        if self.revolute:
            vertices, faces = cylinder_mesh(0.035 * size, 0.11 * size)
            self.r_joints = scene.add_batched_meshes_simple(
                "/arm/joints_R", vertices, faces, g.joint_wxyz[k, self.revolute],
                g.joint_pos[k, self.revolute], batched_colors=JOINT_RGB, side="double")
        if self.prismatic:
            vertices, faces = box_mesh((0.06 * size, 0.06 * size, 0.16 * size))
            self.p_joints = scene.add_batched_meshes_simple(
                "/arm/joints_P", vertices, faces, g.joint_wxyz[k, self.prismatic],
                g.joint_pos[k, self.prismatic], batched_colors=PRISMATIC_RGB, side="double")
        self.links = scene.add_line_segments("/arm/links", g.links[k], LINK_RGB,
                                             thickness=0.018 * size)
        self.ghost = None if ghost is None else GhostArm(scene, ghost, joint_types, size)
        self.frames = scene.add_batched_axes("/arm/frames", g.frame_wxyz[k], g.frame_pos[k],
                                             axes_length=0.08 * size, axes_radius=0.004 * size)
        self.coms = scene.add_point_cloud("/arm/com", g.com[k], COM_RGB,
                                          point_size=0.03 * size, point_shape="circle")
        colours = np.array([hex_to_rgb(KIND_WORDS[kind].colour) for kind in KINDS] * n,
                           dtype=np.uint8)
        vertices, faces = box_mesh()
        self.bars = scene.add_batched_meshes_simple(
            "/arm/bars", vertices, faces, g.bar_wxyz[k], g.bar_pos[k],
            batched_scales=g.bar_scale[k], batched_colors=colours, side="double",
            cast_shadow=False, receive_shadow=False)
        # each joint's label carries the numbers its bars show (F_i and the largest term)
        self.texts = label_texts(g.magnitudes, joint_types,
                                 [KIND_WORDS[kind].label for kind in KINDS])
        self.labels = [scene.add_label(f"/arm/label_{i + 1}", self.texts[k][i],
                                       position=tuple(g.label_pos[k, i] + 0.0),
                                       anchor=_anchor(g.label_leftwards[k, i]),
                                       font_screen_scale=LARGE_LABELS if large else 1.0)
                       for i in range(n)]
        # no GUI in viser's panel (not shown in the page, which has the title, the time, the
        # playback controls and the legend): nothing to send per frame but the scene
        client.gui.reset()
        self.shown = 0

    def show(self, k: int) -> None:
        """Put every glyph at sample ``k`` (one atomic batch of property updates)."""
        g = self.glyphs
        with self.client.atomic():
            if self.r_joints is not None:
                self.r_joints.batched_wxyzs = g.joint_wxyz[k, self.revolute]
                self.r_joints.batched_positions = g.joint_pos[k, self.revolute]
            if self.p_joints is not None:
                self.p_joints.batched_wxyzs = g.joint_wxyz[k, self.prismatic]
                self.p_joints.batched_positions = g.joint_pos[k, self.prismatic]
            self.links.points = g.links[k]
            if self.ghost is not None:
                self.ghost.show(k)
            self.frames.batched_wxyzs = g.frame_wxyz[k]
            self.frames.batched_positions = g.frame_pos[k]
            self.coms.points = g.com[k]
            self.bars.batched_wxyzs = g.bar_wxyz[k]
            self.bars.batched_positions = g.bar_pos[k]
            self.bars.batched_scales = g.bar_scale[k]
            for i, label in enumerate(self.labels):
                label.position = g.label_pos[k, i]
                if label.text != self.texts[k][i]:
                    label.text = self.texts[k][i]
                anchor = _anchor(g.label_leftwards[k, i])
                if label.anchor != anchor:
                    label.anchor = anchor
        self.shown = k

    def remove(self) -> None:
        """Take this scene's nodes off the client (before drawing another arm)."""
        self.client.scene.reset()
