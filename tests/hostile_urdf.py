"""Hostile URDF texts and the words their refusal must contain (tests/test_urdf_hostile.py,
tests/web/test_urdf_hostile.py): cycles, two parents, repeated names, unknown links and files
past the budget, each refused naming the link or joint at fault."""

from __future__ import annotations

INERTIAL = ('<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" '
            'ixz="0" iyz="0"/></inertial>')


def link(name: str) -> str:
    return f'<link name="{name}">{INERTIAL}</link>'


def joint(name: str, parent: str, child: str, kind: str = "revolute") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="0 0 1"/></joint>')


def robot(*parts: str) -> str:
    return f'<robot name="hostile">{"".join(parts)}</robot>'


def chain(joints: int) -> str:
    """A chain of ``joints`` fixed joints in as few characters as URDF allows (9,000 in
    under 1 MB, the API's limit)."""
    links = "".join(f'<link name="l{i}"/>' for i in range(joints + 1))
    body = "".join(f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/>'
                   "</joint>" for i in range(joints))
    return robot(links, body)


CASES: dict[str, tuple[str, str]] = {
    # a cycle below the root: its first link has a second parent (the walks looped forever)
    "cycle of 2 below the root": (
        robot(link("base"), link("a"), link("b"), joint("j0", "base", "a"),
              joint("j1", "a", "b"), joint("j2", "b", "a")),
        "link 'a' has two parents: joints 'j0' and 'j2'"),
    "cycle of 3 fixed joints below the root": (
        robot(link("base"), link("a"), link("b"), link("c"), joint("j0", "base", "a", "fixed"),
              joint("j1", "a", "b", "fixed"), joint("j2", "b", "c", "fixed"),
              joint("j3", "c", "a", "fixed")),
        "link 'a' has two parents: joints 'j0' and 'j3'"),
    # a cycle with no root at all, and one no root reaches
    "cycle of 2 without a root": (
        robot(link("a"), link("b"), joint("j1", "a", "b"), joint("j2", "b", "a")),
        "joints 'j1', 'j2' form a cycle (links 'a' → 'b' → 'a')"),
    "cycle of 3 beside the tree": (
        robot(link("base"), link("l1"), link("a"), link("b"), link("c"),
              joint("j0", "base", "l1"), joint("ja", "a", "b"), joint("jb", "b", "c"),
              joint("jc", "c", "a")),
        "joints 'ja', 'jb', 'jc' form a cycle (links 'a' → 'b' → 'c' → 'a')"),
    "a joint from a link to itself": (
        robot(link("base"), link("a"), joint("j0", "base", "a"), joint("loop", "a", "a")),
        "joint 'loop' joins link 'a' to itself"),
    # base holds b directly and through a: b's mass was counted twice
    "two parents": (
        robot(link("base"), link("a"), link("b"), joint("j1", "base", "a"),
              joint("j2", "a", "b", "fixed"), joint("j3", "base", "b", "fixed")),
        "link 'b' has two parents: joints 'j2' and 'j3'"),
    "duplicate link": (
        robot(link("base"), link("a"), link("a"), joint("j1", "base", "a")),
        "link 'a' is defined twice"),
    "duplicate joint": (
        robot(link("base"), link("a"), link("b"), joint("j1", "base", "a"),
              joint("j1", "a", "b")),
        "joint 'j1' is defined twice"),
    "unknown link": (
        robot(link("base"), link("a"), joint("j1", "base", "a"), joint("j2", "a", "ghost")),
        "joint 'j2' names child link 'ghost', which is not in the file"),
    "9,000-joint chain": (chain(9000), "the URDF has 9000 joints; at most 1000 are read"),
    "2,000 links": (robot(*(link(f"l{i}") for i in range(2000))),
                    "the URDF has 2000 links; at most 1000 are read"),
    "30,000 elements": (robot(link("base"), link("a"), joint("j1", "base", "a"),
                              '<material name="m"/>' * 30_000),
                        "XML elements; at most 20000 are read"),
}
