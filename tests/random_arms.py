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


def random_arm(rng: np.random.Generator, n: int | None = None, *, prismatic_first: bool = False,
               nice_angles: bool = False, prismatic_probability: float = 0.3) -> Arm:
    """A random arm of ``n`` joints (1–8 when not given).

    ``nice_angles`` draws the twists alpha from multiples of 90° (as on real arms); otherwise
    they are arbitrary angles. Offsets theta and d, link lengths a, masses, centres of mass,
    full inertia tensors and the direction of gravity are always random.
    """
    n = n or int(rng.integers(1, 9))
    joints = []
    for index in range(n):
        prismatic = (index == 0 and prismatic_first) or rng.random() < prismatic_probability
        alpha = (rng.integers(-1, 3) * np.pi / 2) if nice_angles else rng.uniform(-np.pi, np.pi)
        joints.append({
            "type": "P" if prismatic else "R",
            "theta": float(rng.uniform(-np.pi, np.pi)),
            "d": float(rng.uniform(-0.5, 0.5)),
            "a": float(rng.uniform(-0.5, 0.5)),
            "alpha": float(alpha),
            "mass": float(rng.uniform(0.2, 10.0)),
            "com": [float(x) for x in rng.uniform(-0.3, 0.3, size=3)],
            "inertia": random_inertia(rng),
        })
    gravity = rng.normal(size=3)
    gravity = 9.81 * gravity / np.linalg.norm(gravity)
    return Arm.model_validate({"name": f"random {n}", "joints": joints,
                               "gravity": [float(g) for g in gravity]})


def random_samples(rng: np.random.Generator, n: int, count: int = 5
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd), each (count, n): q uniform in [−π, π] (metres for P joints), qd, qdd normal."""
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.normal(size=(count, n)),
            rng.normal(size=(count, n)))
