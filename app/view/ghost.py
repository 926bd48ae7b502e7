"""The ghost: a translucent second arm following another motion beside the one drawn solid.

The Control tab plays the simulated arm (the solid one, ``scene.ArmScene``) and, as a ghost,
the desired motion it tracks, so a model's tracking error shows as the gap between the two.
The ghost is the same link geometry (``geometry.build_glyphs`` of the desired q) drawn as an
outline only: its links in a pale colour, its joint bodies translucent; no frames, centres of
mass, bars or labels, which belong to the arm that is simulated. Three property updates a
frame (links, joint poses), so it adds little to viser's per-frame cost.
"""

from __future__ import annotations

from typing import Any

from app.view.geometry import Glyphs, box_mesh, cylinder_mesh

GHOST_RGB = (80, 150, 235)
"""A blue that none of the solid arm's glyphs use (joints grey, links slate, bars the kinds')."""
GHOST_OPACITY = 0.35


class GhostArm:
    """The ghost's handles in one client's scene (under the solid arm's ``/arm`` root, so the
    scene's ``remove`` takes both away)."""

    def __init__(self, scene: Any, ghost: Glyphs, joint_types: str, size: float) -> None:
        """``size``: the solid arm's glyph unit (``Glyphs.size``), so both arms' bodies match."""
        self.glyphs = ghost
        self.bodies: list[tuple[Any, list[int]]] = []  # (handle, joint indices)
        shapes = (("R", cylinder_mesh(0.035 * size, 0.11 * size)),
                  ("P", box_mesh((0.06 * size, 0.06 * size, 0.16 * size))))
        for kind, (vertices, faces) in shapes:
            joints = [i for i, c in enumerate(joint_types) if c == kind]
            if not joints:
                continue
            handle = scene.add_batched_meshes_simple(
                f"/arm/ghost/joints_{kind}", vertices, faces, ghost.joint_wxyz[0, joints],
                ghost.joint_pos[0, joints], batched_colors=GHOST_RGB, opacity=GHOST_OPACITY,
                side="double", cast_shadow=False, receive_shadow=False)
            self.bodies.append((handle, joints))
        self.links = scene.add_line_segments("/arm/ghost/links", ghost.links[0], GHOST_RGB,
                                             thickness=0.012 * size)

    def show(self, k: int) -> None:
        """The ghost at sample ``k`` (inside the solid arm's atomic batch)."""
        g = self.glyphs
        for handle, joints in self.bodies:
            handle.batched_wxyzs = g.joint_wxyz[k, joints]
            handle.batched_positions = g.joint_pos[k, joints]
        self.links.points = g.links[k]
