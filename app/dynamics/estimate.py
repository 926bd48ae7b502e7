"""How long deriving an arm's structure will take, estimated before a worker is spent on it.

Two cost models, one per representation the core chooses
(``app.dynamics.representation.choose_representation``):

* ``factored`` (a generic fixed angle, or transforms too large expanded): the shared graph
  grows polynomially, ~n² times the number of generic angles; the worker's task measured
  0.05–6 s for 3–8 joints in every form with every angle generic on a shared 2-core machine
  (``FACTORED_SECONDS``; ``python -m benchmarks.run dense`` prints the times): never near
  the time limit, so such arms are not refused.
* ``expanded``: as below.

The expanded symbolic derivation (Eqs. 2–4) works on products of the link transforms A_j⋯A_n, whose
entries are expanded polynomials; its time grows with their size. The probe builds those
products of the arm's own symbolic parameter table (``kinematics.link_transform``, the
engine's canonical expansion) and counts their terms: milliseconds, and bounded — once the
count passes ``HOPELESS_TERMS`` the product stops, the arm being far beyond any time limit.
Generic twists (not multiples of 90°), nonzero offsets and lengths all show in that count.

The fit (``LOG_SECONDS``, ``EXPONENT``) was measured on random arms of tests/random_arms.py,
standard DH, full inertias, with 0–n generic twists, numeric mode (derive + zeros +
describe_model, the worker's task) on a shared 2-core machine (3–8 other processes
running). It is rough: an arm is refused when the estimate passes the time limit
and ``MIN_REFUSED``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from app.dynamics.arm import Arm
from app.dynamics.parameters import arm_parameters
from app.dynamics.representation import choose_representation, generic_angles
from app.dynamics.representation import transform_terms as _transform_terms

HOPELESS_TERMS = 2000
"""Terms of the transform products past which the probe stops (estimate > 9 minutes)."""
LOG_SECONDS = -13.085
EXPONENT = 2.551
"""The least-squares fit ln t = LOG_SECONDS + EXPONENT ln terms over 17 arms (2–6 joints,
0–5 generic twists, PUMA 560, Stanford): within a factor 3.5 of every measured time, higher
than the measured one for the sparse library arms (×4–6) and lower for a 6-joint arm with
one generic twist (×1/3.4)."""
FACTORED_SECONDS = 0.006
"""Seconds per n² (generic angles + 2) of a factored arm's task (derive symbolic, the numeric
model, zeros, describe_model): 0.006 × 64 × 42 ≈ 16 s for the densest 8-joint URDF-style arm
(measured 5.5 s), 1.7 s for a 6-joint modified-DH arm (measured 1.7 s): within a factor 3
of the 15 arms measured (``benchmarks/bench_dense.py``'s arms of seed 0, 3–8 joints, three
forms; in-process task times, which ``python -m benchmarks.run dense`` prints)."""
MIN_REFUSED = 10.0
"""Seconds below which no arm is refused, whatever the time limit: the fit is for slow arms
(it overestimates the quick ones) and the time limit catches a wrong guess."""


@dataclass(frozen=True)
class Estimate:
    """A derivation's estimated time, and the term count it came from."""

    seconds: float
    terms: int
    capped: bool  # the probe stopped at HOPELESS_TERMS: seconds is a lower bound
    representation: str = "expanded"
    """The core's representation of the arm (``expanded`` or ``factored``)."""

    def hopeless(self, time_limit: float) -> bool:
        return self.seconds > max(time_limit, MIN_REFUSED)

    def text(self) -> str:
        return f"more than {self.seconds:.0f} s" if self.capped else f"about {self.seconds:.0f} s"


def transform_terms(arm: Arm, cap: int = HOPELESS_TERMS) -> tuple[int, bool]:
    """Σ_j terms of A_j⋯A_n (each product expanded, as the derivation keeps them), and whether
    the count stopped at ``cap`` (``representation.transform_terms``)."""
    return _transform_terms(arm, cap)


def estimate(arm: Arm) -> Estimate:
    """The estimated seconds of deriving ``arm``'s structure (symbolic; numeric mode derives
    the symbolic model first, so the same), with declared symmetries counted twice (a second
    derivation without them is needed for the zeros). A factored arm by the factored model
    (module docstring), its terms the generic angles' count."""
    representation, _ = choose_representation(arm)
    if representation == "factored":
        angles = len(generic_angles(arm_parameters(arm, "symbolic")))
        return Estimate(FACTORED_SECONDS * arm.n ** 2 * (angles + 2), angles, False, "factored")
    terms, capped = transform_terms(arm)
    seconds = math.exp(LOG_SECONDS + EXPONENT * math.log(max(terms, 1)))
    if any(joint.symmetry for joint in arm.joints):
        seconds *= 2
    return Estimate(seconds, terms, capped)
