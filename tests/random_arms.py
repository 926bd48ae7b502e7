"""Random arms for oracle and property tests: 1–8 joints, any R/P mix, offsets, full inertias."""

from __future__ import annotations

import numpy as np

from app.dynamics.arm import Arm


def random_inertia(rng: np.random.Generator) -> dict[str, float]:
    """A random physical inertia tensor: R diag(principal) R^T with the triangle inequality."""
    a, b = rng.uniform(0.01, 0.5, size=2)
    c = rng.uniform(abs(a - b) + 1e-3, a + b)  # principal moments of a real body
    principal = np.diag([b + c - a, a + c - b, a + b - c]) / 2 * 2  # any positive split
    principal = np.diag([a, b, c])
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    tensor = q @ principal @ q.T
    return {"xx": tensor[0, 0], "yy": tensor[1, 1], "zz": tensor[2, 2],
            "xy": tensor[0, 1], "xz": tensor[0, 2], "yz": tensor[1, 2]}


def random_arm(rng: np.random.Generator, n: int | None = None, *, prismatic_first: bool = False,
               nice_angles: bool = False) -> Arm:
    """A random arm; ``nice_angles`` draws twists from multiples of 90° (like real arms)."""
    n = n or int(rng.integers(1, 9))
    joints = []
    for index in range(n):
        kind = "P" if (index == 0 and prismatic_first) or rng.random() < 0.3 else "R"
        alpha = (rng.integers(-1, 3) * np.pi / 2) if nice_angles else rng.uniform(-np.pi, np.pi)
        joints.append({
            "type": kind,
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


def random_samples(rng: np.random.Generator, n: int, count: int = 5):
    """(q, qd, qdd), each (count, n)."""
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.normal(size=(count, n)),
            rng.normal(size=(count, n)))
