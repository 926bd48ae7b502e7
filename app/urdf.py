"""URDF robots as arm files: the chain from a base link to a tip link, fixed joints merged.

Parsing is yourdfpy's (maintained, pip-installable, reads URDF without meshes or a ROS
install; pinocchio's own parser is the tests' oracle and must stay independent, and
urdf_parser_py's PyPI release is years old). The text is first checked with defusedxml, which
refuses DTDs and entities, so nothing is expanded or fetched.

Hostile input costs bounded work: right after the XML is read, and before yourdfpy or any walk,
the file is held to a budget (:data:`MAX_URDF_LINKS`, :data:`MAX_URDF_JOINTS`,
:data:`MAX_URDF_ELEMENTS`) and its links and joints must form one tree: unique link and joint
names, every joint between links of the file, no link with two parents, no cycle, one root.
Each refusal names the link or joint at fault.

The conversion (docs/arm-files.md, "URDF"):

* Links joined by fixed joints are one rigid body: their inertials are merged exactly into the
  first one's frame (total mass; centre of mass; inertia about it by the parallel-axis theorem,
  ``mass.lumped_mass_properties``), so a tool frame or a base plate is no branch.
* The chain runs from the root link (or ``base``) to the single movable leaf (or ``tip``); each
  movable joint becomes a joint in the origin + axis form, its origin the product of the fixed
  transforms from the previous moving body's frame. Movable joints off the chain (a gripper's
  fingers below ``tip``) are held at 0 and their links merged, which the source records.
* ``continuous`` joints get limits ±π; ``mimic`` joints on the chain, and ``floating`` and
  ``planar`` joints anywhere used, are refused, naming them.
* A chain joint's ``<dynamics damping friction>`` becomes its ``friction`` (viscous, Coulomb),
  as Pinocchio reads them into ``model.damping`` and ``model.friction``; omitted when both
  are 0, and the source names the joints that carry it.
* Gravity is −9.81 m/s² along the root link's z; with ``base`` below the root the arm gets a
  ``base`` placement (the base link's pose at q = 0), gravity staying in the root's axes.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from defusedxml import ElementTree as SafeElementTree

from app.dynamics.arm import MAX_JOINTS, Arm, ArmError, arm_from_data
from app.dynamics.frames import rpy_angles
from app.dynamics.mass import lumped_mass_properties

MAX_URDF_CHARS = 1_000_000
"""The largest URDF text accepted (the API's limit too)."""
MAX_URDF_LINKS = 1_000
MAX_URDF_JOINTS = 1_000
"""The most ``<link>`` and ``<joint>`` elements a URDF may have: far more than any robot's
(an arm holds at most MAX_JOINTS = 8 moving joints; fixed joints and held branches merge
into its links), and few enough that parsing and the walks stay well under a second."""
MAX_URDF_ELEMENTS = 20_000
"""The most XML elements of any kind (visuals, materials, simulator tags, ...) in a URDF."""

_NUMBER = re.compile(r"\s*[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\s*", re.ASCII)
"""A number as URDF writes one (ASCII: float() would also read "٣", "1_0" and "nan")."""

_TYPES = {"revolute": "R", "continuous": "R", "prismatic": "P"}


class UrdfError(ArmError):
    """A URDF that cannot be an arm: at ``("arm", ...)`` like every arm error."""


class BranchError(UrdfError):
    """Movable joints branch and no tip was given: ``tips`` are the links the chain can end
    at (the branching body's end links, then the leaf links below each branch), so that a page
    can offer them rather than advice for the command line."""

    def __init__(self, loc: tuple[str | int, ...], message: str, tips: list[str]) -> None:
        super().__init__(loc, message)
        self.tips = tips

    def __reduce__(self) -> tuple[object, ...]:
        return type(self), (self.loc, self.message, self.tips)


MAX_TIPS = 24
"""The most candidate tip links a branch error lists (a hand with many fingers)."""


@dataclass
class _Body:
    """Links rigidly joined by fixed joints (and movable joints held at 0), in the frame of
    ``head``: pose of each member link, and their inertials."""

    head: str
    poses: dict[str, np.ndarray] = field(default_factory=dict)
    parts: list[tuple[float, np.ndarray, np.ndarray]] = field(default_factory=list)


def parse_urdf(text: str) -> Any:
    """yourdfpy's robot of a URDF text (no meshes), read once the text is within the budget
    and its links and joints form one tree; UrdfError naming the fault otherwise."""
    if len(text) > MAX_URDF_CHARS:
        raise UrdfError(("arm",), f"the URDF is longer than {MAX_URDF_CHARS} characters")
    try:
        root = SafeElementTree.fromstring(text.encode("utf-8"), forbid_dtd=True)
    except Exception as error:  # defusedxml's refusals and XML syntax errors alike
        raise UrdfError(("arm",), f"the URDF is not plain XML: {error}") from None
    _check_budget(root)
    _tree_root(root.findall("link"), root.findall("joint"), _xml_name, _xml_ends)
    # imported here: yourdfpy pulls in trimesh and scipy.spatial (0.6 s), which every CLI
    # command would otherwise pay for, URDF or not
    import yourdfpy

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            urdf = yourdfpy.URDF.load(io.BytesIO(text.encode("utf-8")), build_scene_graph=False,
                                      load_meshes=False, build_collision_scene_graph=False,
                                      load_collision_meshes=False)
    except Exception as error:  # the parser's own errors: a bad document, not a bug
        raise UrdfError(("arm",), f"the URDF does not parse: {error}") from None
    _check_finite(urdf.robot)
    return urdf.robot


def _check_budget(root: Any) -> None:
    """The file's elements, links and joints within their budgets (before any further work)."""
    for what, limit in (("joint", MAX_URDF_JOINTS), ("link", MAX_URDF_LINKS)):
        count = len(root.findall(what))
        if count > limit:
            raise UrdfError(("arm",), f"the URDF has {count} {what}s; at most {limit} are "
                                      f"read (an arm has at most {MAX_JOINTS} moving joints)")
    elements = sum(1 for _ in root.iter())
    if elements > MAX_URDF_ELEMENTS:
        raise UrdfError(("arm",), f"the URDF has {elements} XML elements; at most "
                                  f"{MAX_URDF_ELEMENTS} are read")


def _xml_name(element: Any) -> str | None:
    return element.get("name")


def _xml_ends(element: Any) -> tuple[str | None, str | None]:
    """A ``<joint>`` element's parent and child link names (None where missing)."""
    ends = []
    for role in ("parent", "child"):
        end = element.find(role)
        ends.append(None if end is None else end.get("link"))
    return ends[0], ends[1]


def _tree_root(links: Iterable[Any], joints: Iterable[Any], name_of: Callable[[Any], str | None],
               ends_of: Callable[[Any], tuple[str | None, str | None]]) -> str:
    """The root link of ``links`` and ``joints`` (XML elements or yourdfpy's objects, read
    through ``name_of`` and ``ends_of``) when they form one tree; else UrdfError naming the
    first fault: a missing or repeated name, a joint to a link not in the file, a link with
    two parents, a cycle, several roots. Linear in their number, so it runs before any walk."""
    names: list[str] = []
    known: set[str] = set()
    for link in links:
        name = name_of(link)
        if not name:
            raise UrdfError(("arm",), "a <link> has no name")
        if name in known:
            raise UrdfError(("arm",), f"link {name!r} is defined twice")
        names.append(name)
        known.add(name)
    joint_names: set[str] = set()
    parent_joint: dict[str, str] = {}  # child link -> the joint above it
    parent_link: dict[str, str] = {}  # child link -> its parent link
    for joint in joints:
        name = name_of(joint)
        if not name:
            raise UrdfError(("arm",), "a <joint> has no name")
        if name in joint_names:
            raise UrdfError(("arm",), f"joint {name!r} is defined twice")
        joint_names.add(name)
        parent, child = ends_of(joint)
        for role, link in (("parent", parent), ("child", child)):
            if not link:
                raise UrdfError(("arm",), f"joint {name!r} has no {role} link")
            if link not in known:
                raise UrdfError(("arm",), f"joint {name!r} names {role} link {link!r}, which "
                                          "is not in the file")
        if parent == child:
            raise UrdfError(("arm",), f"joint {name!r} joins link {child!r} to itself: the "
                                      "joints form a cycle")
        if child in parent_joint:
            raise UrdfError(("arm",), f"link {child!r} has two parents: joints "
                                      f"{parent_joint[child]!r} and {name!r}")
        parent_joint[child] = name
        parent_link[child] = parent
    if not names:
        raise UrdfError(("arm",), "the URDF has no links")
    roots = [name for name in names if name not in parent_joint]
    children: dict[str, list[str]] = {}
    for child, parent in parent_link.items():
        children.setdefault(parent, []).append(child)
    reached, stack = set(roots), list(roots)
    while stack:  # each link has one parent at most: each is reached once
        for child in children.get(stack.pop(), ()):
            reached.add(child)
            stack.append(child)
    if len(reached) < len(names):
        # a link no root reaches has a parent, and so on up: a cycle within len(names) steps
        link = next(name for name in names if name not in reached)
        path: dict[str, int] = {}
        while link not in path:
            path[link] = len(path)
            link = parent_link[link]
        cycle = list(path)[path[link]:][::-1]  # in the joints' direction, parent to child
        position = {name: index for index, name in enumerate(names)}
        first = min(range(len(cycle)), key=lambda i: position[cycle[i]])  # as in the file
        cycle = cycle[first:] + cycle[:first]
        joints_on = ", ".join(repr(parent_joint[name]) for name in cycle[1:] + cycle[:1])
        links_on = " → ".join(repr(name) for name in [*cycle, cycle[0]])
        raise UrdfError(("arm",), f"joints {joints_on} form a cycle (links {links_on}); a "
                                  "robot is one tree")
    if len(roots) != 1:
        raise UrdfError(("arm",), f"the URDF has {len(roots)} root links "
                                  f"({', '.join(roots[:5])}); a robot is one tree")
    return roots[0]


def _check_finite(robot: Any) -> None:
    """Every number the conversion reads is finite (a NaN in a file is named, not computed)."""
    for joint in robot.joints:
        values = [joint.origin, joint.axis]
        if joint.limit is not None:
            values += [joint.limit.lower, joint.limit.upper]
        if not all(np.all(np.isfinite(np.asarray(v, float))) for v in values if v is not None):
            raise UrdfError(("arm",), f"joint {joint.name!r} has a number that is not finite")
    for link in robot.links:
        inertial = link.inertial
        if inertial is None:
            continue
        values = [inertial.origin, inertial.mass, inertial.inertia]
        if not all(np.all(np.isfinite(np.asarray(v, float))) for v in values if v is not None):
            raise UrdfError(("arm",), f"link {link.name!r} has an inertial number that is not "
                                      "finite")


def _inertial(link: Any) -> tuple[float, np.ndarray, np.ndarray] | None:
    inertial = link.inertial
    if inertial is None or not inertial.mass:
        return None
    origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float)
    R = origin[:3, :3]
    tensor = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia)
    return float(inertial.mass), origin[:3, 3].copy(), R @ tensor @ R.T


def _add_inertial(body: _Body, link: Any, pose: np.ndarray) -> None:
    """A link's inertial, expressed in the body's frame through ``pose`` (4×4), into the body's
    parts to lump (mass, centre of mass, inertia about it rotated as R I Rᵀ)."""
    part = _inertial(link)
    if part is not None:
        m, c, tensor = part
        R = pose[:3, :3]
        body.parts.append((m, R @ c + pose[:3, 3], R @ tensor @ R.T))


def _chop(values: np.ndarray, scale: float = 1.0) -> list[float]:
    return [0.0 if abs(v) <= 1e-12 * scale else float(v) for v in np.ravel(values)]


def _placement(X: np.ndarray) -> dict[str, list[float]]:
    return {"xyz": _chop(X[:3, 3]), "rpy": _chop(np.array(rpy_angles(X[:3, :3])))}


class _Tree:
    """The links and joints of a robot, checked to be one tree (so every walk ends)."""

    def __init__(self, robot: Any) -> None:
        # checked again on yourdfpy's reading, in case its parser saw another tree than ours
        self.root = _tree_root(robot.links, robot.joints, lambda item: item.name,
                               lambda joint: (joint.parent, joint.child))
        self.robot = robot
        self.links = {link.name: link for link in robot.links}
        self.children: dict[str, list[Any]] = {name: [] for name in self.links}
        for joint in robot.joints:
            self.children[joint.parent].append(joint)
        self.parent_joint = {joint.child: joint for joint in robot.joints}

    def leaves(self, link: str) -> list[str]:
        """The links without children at or below ``link``, in the URDF's order (depth first),
        not through a mimic joint (which the chain cannot hold)."""
        found, stack = [], [link]
        while stack and len(found) < MAX_TIPS:
            name = stack.pop()
            below = [joint.child for joint in self.children[name] if joint.mimic is None]
            if not below:
                found.append(name)
            stack.extend(reversed(below))
        return found

    def path_from_root(self, link: str) -> list[Any]:
        joints = []
        while link in self.parent_joint:
            joint = self.parent_joint[link]
            joints.append(joint)
            link = joint.parent
        return joints[::-1]


def _dynamics(joint: Any) -> tuple[float, float]:
    """A joint's ``<dynamics>`` damping and friction (0 where not given), as Pinocchio reads
    them: the viscous and Coulomb friction at the joint. yourdfpy keeps them as text."""
    dynamics = joint.dynamics
    values = []
    for name in ("damping", "friction"):
        text = None if dynamics is None else getattr(dynamics, name)
        if text is None:
            values.append(0.0)
            continue
        text = str(text)
        if not _NUMBER.fullmatch(text):
            raise UrdfError(("arm",), f"joint {joint.name!r}: <dynamics {name}={text[:40]!r}> "
                                      "is not a number")
        value = float(text)
        if not math.isfinite(value):
            raise UrdfError(("arm",), f"joint {joint.name!r}: <dynamics {name}> is not finite")
        if value < 0:
            raise UrdfError(("arm",), f"joint {joint.name!r}: <dynamics {name}> must be >= 0, "
                                      f"not {value:g}")
        values.append(value + 0.0)  # -0.0 as 0.0
    return values[0], values[1]


def _origin(joint: Any) -> np.ndarray:
    return np.eye(4) if joint.origin is None else np.asarray(joint.origin, float)


def _refuse(joint: Any) -> None:
    if joint.type in ("floating", "planar"):
        raise UrdfError(("arm",), f"joint {joint.name!r} is {joint.type}: only revolute, "
                                  "continuous, prismatic and fixed joints make an arm")
    if joint.type not in (*_TYPES, "fixed"):
        raise UrdfError(("arm",), f"joint {joint.name!r} has unknown type {joint.type!r}")


def _branch_tips(tree: _Tree, body: _Body, branches: list[Any]) -> list[str]:
    """Where the chain can end at a branch: a link of the branching body itself that has no
    fixed link below it (its movable joints then held at 0: the Panda's panda_hand), then the
    leaf links below each branching joint (each finger's end), none through a mimic joint (the
    Panda's right finger mimics the left: no chain ends there)."""
    own = [name for name in body.poses
           if not any(j.type == "fixed" for j in tree.children[name])]
    tips = list(dict.fromkeys(own + [leaf for joint in branches if joint.mimic is None
                                     for leaf in tree.leaves(joint.child)]))
    return tips[:MAX_TIPS]


def urdf_arm_data(text: str, *, base: str | None = None, tip: str | None = None
                  ) -> dict[str, Any]:
    """The arm document (as an arm file has it) of the chain ``base`` → ``tip`` of a URDF."""
    robot = parse_urdf(text)
    tree = _Tree(robot)
    start = base or tree.root
    for name, value in (("base", base), ("tip", tip)):
        if value is not None and value not in tree.links:
            raise UrdfError(("arm", name), f"no link {value!r} in the URDF")
    # the joints from the root down to the tip: the chain's way where movable joints branch
    to_tip = tree.path_from_root(tip) if tip is not None else []
    if tip is not None and tip != start and start not in {joint.parent for joint in to_tip}:
        raise UrdfError(("arm", "tip"), f"link {tip!r} is not below link {start!r}")
    toward_tip = {joint.name for joint in to_tip}
    notes: list[str] = []
    chain_joints: list[Any] = []
    bodies: list[_Body] = []

    def gather(head: str) -> tuple[_Body, list[Any]]:
        """The rigid body of ``head`` and the movable joints leaving it."""
        body = _Body(head)
        movable: list[Any] = []
        stack = [(head, np.eye(4))]
        while stack:
            name, pose = stack.pop()
            body.poses[name] = pose
            _add_inertial(body, tree.links[name], pose)
            for joint in tree.children[name]:
                _refuse(joint)
                if joint.type == "fixed":
                    stack.append((joint.child, pose @ _origin(joint)))
                else:
                    movable.append((joint, pose))
        return body, movable

    head = start
    while True:
        body, movable = gather(head)
        if tip is not None and tip in body.poses:
            onward = []
        elif tip is not None:
            onward = [(j, p) for j, p in movable if j.name in toward_tip]
        else:
            onward = movable
        if len(onward) > 1:
            names = ", ".join(repr(j.name) for j, _ in onward[:5]) + (
                f", and {len(onward) - 5} more" if len(onward) > 5 else "")
            tips = _branch_tips(tree, body, [j for j, _ in onward])
            raise BranchError(("arm",), f"movable joints branch at link {head!r} ({names}): "
                                        "name the chain's last link (--tip LINK on the command "
                                        "line, tip in the API), one of "
                                        + ", ".join(repr(t) for t in tips), tips)
        held = [(j, p) for j, p in movable if not onward or j is not onward[0][0]]
        for joint, pose in held:  # off the chain: held at 0, their links merged into this body
            stack_body = _hold(tree, joint, pose, body)
            notes.append(f"joint {joint.name!r} (off the chain) held at 0 and links "
                         f"{', '.join(sorted(stack_body))} merged into {head!r}")
        bodies.append(body)
        if not onward:
            break
        joint, pose = onward[0]
        if joint.mimic is not None:
            raise UrdfError(("arm",), f"joint {joint.name!r} mimics {joint.mimic.joint!r}: "
                                      "mimic joints are not supported on the chain")
        chain_joints.append((joint, pose))
        if len(chain_joints) > MAX_JOINTS:  # refused now, not after walking the rest
            raise UrdfError(("arm", "joints"), f"the chain from link {start!r} has more than "
                                               f"{MAX_JOINTS} movable joints (the "
                                               f"{MAX_JOINTS + 1}th: {joint.name!r}); an arm "
                                               f"has at most {MAX_JOINTS} (choose --base/--tip)")
        head = joint.child
    if not chain_joints:
        raise UrdfError(("arm",), f"no movable joint below link {start!r}")

    joints = []
    with_friction: list[str] = []
    for index, ((joint, pose), body) in enumerate(zip(chain_joints, bodies[1:]), start=1):
        X = pose @ _origin(joint)
        if not body.parts:
            raise UrdfError(("arm", "joints", index - 1, "mass"),
                            f"link {body.head!r} (with the links fixed to it) has no mass; "
                            "an arm's links need mass > 0")
        mass, com, tensor = lumped_mass_properties(body.parts)
        scale = float(np.abs(np.diag(tensor)).max()) or 1.0
        entries = _chop(tensor, scale)
        axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), float)
        entry: dict[str, Any] = {
            "type": _TYPES[joint.type], "origin": _placement(X), "axis": _chop(axis),
            "mass": float(mass), "com": _chop(com),
            "inertia": {"xx": entries[0], "yy": entries[4], "zz": entries[8],
                        "xy": entries[1], "xz": entries[2], "yz": entries[5]},
        }
        limit = joint.limit
        if joint.type == "continuous":
            entry["limits"] = [-math.pi, math.pi]
        elif limit is not None and limit.lower is not None and limit.upper is not None \
                and limit.lower < limit.upper:
            entry["limits"] = [float(limit.lower), float(limit.upper)]
        viscous, coulomb = _dynamics(joint)
        if viscous or coulomb:
            entry["friction"] = {"viscous": viscous, "coulomb": coulomb}
            with_friction.append(repr(joint.name))
        joints.append(entry)
        merged = sorted(set(body.poses) - {body.head})
        if merged:
            notes.append(f"links {', '.join(merged)} merged into {body.head!r}")
    if with_friction:
        notes.append(f"damping/friction from <dynamics> on joints {', '.join(with_friction)} "
                     "(as friction: viscous/coulomb)")

    data: dict[str, Any] = {"name": (robot.name or "URDF robot")[:200], "joints": joints,
                            "gravity": [0.0, 0.0, -9.81]}
    if start != tree.root:
        pose = np.eye(4)
        for joint in tree.path_from_root(start):
            if joint.type != "fixed":
                notes.append(f"joint {joint.name!r} above the base held at 0")
            pose = pose @ _origin(joint)
        if not np.allclose(pose, np.eye(4), atol=1e-12):
            data["base"] = _placement(pose)
    names = ", ".join(f"{i} = {joint.name!r}" for i, (joint, _) in enumerate(chain_joints, 1))
    end = bodies[-1].head
    data["source"] = (f"Imported from the URDF of {robot.name!r}: the chain from link "
                      f"{start!r} to {end!r}; joints {names}. Gravity −9.81 m/s² along the "
                      f"root link {tree.root!r}'s z. " + "; ".join(notes)
                      + ("." if notes else ""))[:10_000]
    return data


def _hold(tree: _Tree, joint: Any, pose: np.ndarray, body: _Body) -> set[str]:
    """Merge the subtree of ``joint`` (held at q = 0) into ``body``; the links merged."""
    merged: set[str] = set()
    stack = [(joint, pose)]
    while stack:
        current, parent_pose = stack.pop()
        _refuse(current)
        child_pose = parent_pose @ _origin(current)
        name = current.child
        merged.add(name)
        body.poses[name] = child_pose
        _add_inertial(body, tree.links[name], child_pose)
        stack += [(j, child_pose) for j in tree.children[name]]
    return merged


def urdf_arm(text: str, *, base: str | None = None, tip: str | None = None) -> Arm:
    """The arm of a URDF text (see the module docstring); ArmError naming what is wrong."""
    return arm_from_data(urdf_arm_data(text, base=base, tip=tip))
