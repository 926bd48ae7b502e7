"""Random arms for oracle and property tests: 1–8 joints, any R/P mix, offsets, full inertias.

Every draw goes through the arm schema (``Arm.model_validate``), so a random arm is a valid
arm file: positive masses, physical inertia tensors (positive definite, triangle inequality).
"""

from __future__ import annotations

import numpy as np

from app.dynamics.arm import Arm


def random_inertia(rng: np.random.Generator) -> dict[str, float]:
    """A random physical inertia tensor R diag(a, b, c) R^T, full (all products nonzero).

    The principal moments satisfy the triangle inequality (|a − b| < c < a + b), as every rigid
    body's do; a rotation keeps it (I_xx + I_yy − I_zz = 2∫z² dm ≥ 0 in any axes).
    """
    a, b = rng.uniform(0.01, 0.5, size=2)
    c = rng.uniform(abs(a - b) + 1e-3, a + b)
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    tensor = rotation @ np.diag([a, b, c]) @ rotation.T
    return {"xx": float(tensor[0, 0]), "yy": float(tensor[1, 1]), "zz": float(tensor[2, 2]),
            "xy": float(tensor[0, 1]), "xz": float(tensor[0, 2]), "yz": float(tensor[1, 2])}


FORMS = ("standard", "modified", "transform")
"""Joint forms: standard DH, modified DH, origin (xyz, rpy) + axis (URDF)."""

_AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]


def _quarter(rng: np.random.Generator) -> float:
    return float(rng.integers(-1, 3) * np.pi / 2)


def _transform_joint(rng: np.random.Generator, nice_angles: bool) -> dict:
    """An origin (xyz, rpy) and axis: right angles and principal axes when ``nice_angles``
    (about half the axes principal otherwise too, as URDF files mostly have them)."""
    if nice_angles:
        rpy = [_quarter(rng) if rng.random() < 0.6 else 0.0 for _ in range(3)]
        axis = list(_AXES[int(rng.integers(0, 6))])
    else:
        rpy = [float(x) for x in rng.uniform(-np.pi, np.pi, size=3)]
        axis = (list(_AXES[int(rng.integers(0, 6))]) if rng.random() < 0.5
                else [float(x) for x in rng.normal(size=3)])
    xyz = [float(x) if rng.random() < 0.7 else 0.0 for x in rng.uniform(-0.4, 0.4, size=3)]
    return {"origin": {"xyz": xyz, "rpy": rpy}, "axis": axis}


def random_payload(rng: np.random.Generator) -> dict:
    """A tool: mass, centre of mass and a full inertia tensor."""
    return {"mass": float(rng.uniform(0.1, 3.0)),
            "com": [float(x) for x in rng.uniform(-0.2, 0.2, size=3)],
            "inertia": random_inertia(rng)}


def random_base(rng: np.random.Generator, nice_angles: bool = False) -> dict:
    """A base placement in the world."""
    rpy = ([_quarter(rng) for _ in range(3)] if nice_angles
           else [float(x) for x in rng.uniform(-np.pi, np.pi, size=3)])
    return {"xyz": [float(x) for x in rng.uniform(-1, 1, size=3)], "rpy": rpy}


def random_arm(rng: np.random.Generator, n: int | None = None, *, prismatic_first: bool = False,
               nice_angles: bool = False, prismatic_probability: float = 0.3,
               form: str = "standard", base: bool = False, tool: bool = False,
               rotors: bool = False, friction: bool = False) -> Arm:
    """A random arm of ``n`` joints (1–8 when not given), in one of :data:`FORMS`.

    ``nice_angles`` draws the twists alpha (or the origins' rpy and the axes) from multiples of
    90° (as on real arms); otherwise they are arbitrary angles. Offsets theta and d, link
    lengths a, masses, centres of mass, full inertia tensors and the direction of gravity are
    always random; ``base`` and ``tool`` add a random base placement and payload, ``rotors``
    a motor (rotor inertia, gear ratio) on every other joint, ``friction`` viscous and
    Coulomb friction on every other joint from the first.
    """
    n = n or int(rng.integers(1, 9))
    joints = []
    for index in range(n):
        prismatic = (index == 0 and prismatic_first) or rng.random() < prismatic_probability
        alpha = (rng.integers(-1, 3) * np.pi / 2) if nice_angles else rng.uniform(-np.pi, np.pi)
        joint = {
            "type": "P" if prismatic else "R",
            "theta": float(rng.uniform(-np.pi, np.pi)),
            "d": float(rng.uniform(-0.5, 0.5)),
            "a": float(rng.uniform(-0.5, 0.5)),
            "alpha": float(alpha),
            "mass": float(rng.uniform(0.2, 10.0)),
            "com": [float(x) for x in rng.uniform(-0.3, 0.3, size=3)],
            "inertia": random_inertia(rng),
        }
        if rotors and index % 2 == 0:
            joint["rotor"] = {"inertia": float(rng.uniform(1e-5, 1e-3)),
                              "gear_ratio": float(rng.uniform(10, 150))}
        if friction and index % 2 == 1:
            joint["friction"] = {"viscous": float(rng.uniform(0.5, 5)),
                                 "coulomb": float(rng.uniform(0.5, 5))}
        if form == "transform":
            for key in ("theta", "d", "a", "alpha"):
                del joint[key]
            joint.update(_transform_joint(rng, nice_angles))
        joints.append(joint)
    gravity = rng.normal(size=3)
    gravity = 9.81 * gravity / np.linalg.norm(gravity)
    data = {"name": f"random {n} ({form})", "joints": joints,
            "gravity": [float(g) for g in gravity],
            "convention": "modified" if form == "modified" else "standard"}
    if base:
        data["base"] = random_base(rng, nice_angles)
    if tool:
        data["tool"] = random_payload(rng)
    return Arm.model_validate(data)


def random_samples(rng: np.random.Generator, n: int, count: int = 5
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd), each (count, n): q uniform in [−π, π] (metres for P joints), qd, qdd normal."""
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.normal(size=(count, n)),
            rng.normal(size=(count, n)))


ORACLE_CASES = [(form, n, variant) for form in FORMS for n in range(1, 9)
                for variant in (0, 1) if variant == 0 or n <= 6]
"""The generated-code and regressor oracles' cases: every form at 1–8 joints, a second variant
up to 6 joints (tests/analysis/test_codegen_oracle.py, tests/dynamics/test_regressor.py)."""


def oracle_case_arm(seed: int, form: str, n: int, variant: int
                    ) -> tuple[Arm, np.random.Generator]:
    """The random arm of one case (seeded by ``seed`` and the case) and the generator its
    samples use: generic or right-angle twists, P joints, and the variant's mix of base, tool,
    rotors and friction."""
    rng = np.random.default_rng([seed, FORMS.index(form), n, variant])
    k = n + variant
    arm = random_arm(rng, n, form=form, nice_angles=k % 3 == 0, prismatic_first=k % 4 == 1,
                     base=k % 2 == 0, tool=k % 3 != 1, rotors=k % 2 == 1, friction=k % 4 < 2)
    return arm, rng


def check_cases_cover_every_form(arms: list[Arm], cases: list[tuple[str, int, int]]) -> None:
    """Each form has arms of 1–8 joints, some and not all with a base, a tool, rotors,
    friction, a P joint (AssertionError otherwise)."""
    for form in FORMS:
        mine = [arm for (f, _, _), arm in zip(cases, arms) if f == form]
        assert {arm.n for arm in mine} == set(range(1, 9))
        for has in (lambda a: a.base is not None, lambda a: a.tool is not None,
                    lambda a: any(j.rotor for j in a.joints),
                    lambda a: any(j.friction for j in a.joints), lambda a: "P" in a.joint_types):
            assert 0 < sum(map(has, mine)) < len(mine)


def relative_error(ours: np.ndarray, reference: np.ndarray) -> float:
    """max |ours − reference| over max(1, max |reference|)."""
    return float(np.abs(ours - reference).max() / max(1.0, float(np.abs(reference).max())))
