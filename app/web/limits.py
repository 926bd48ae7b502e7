"""Bounded work per request: sample counts within ``max_samples`` and answers within
``max_answer_bytes``, refused as 422 naming the field and the limit.

An answer's size is predicted before any work where it follows from the request (rows ×
numbers per row, at :data:`BYTES_PER_NUMBER`), and measured after otherwise, so a 133-byte
request cannot ask for a 62 MB answer.
"""

from __future__ import annotations

from typing import Any

from app.analysis.motion import GivenSamples, Motion, WorkspaceSpec, parse_motion, parse_workspace
from app.dynamics.errors import FieldError, Loc
from app.web.settings import Settings

BYTES_PER_NUMBER = 20
"""A float in JSON as Python writes it ("-0.12345678901234567,"), a little generous."""


def motion_count(motion: Any) -> tuple[int, Loc]:
    """The number of samples a motion document asks for, and the field that sets it."""
    spec = parse_motion(motion)
    if isinstance(spec, GivenSamples) and spec.samples is None:
        return len(spec.t), ("motion", "t")
    return int(spec.samples), ("motion", "samples")


def check_count(count: int, loc: Loc, settings: Settings) -> None:
    if count > settings.max_samples:
        raise FieldError(loc, f"{count} samples; at most {settings.max_samples} "
                              "(TERMSCOPE_MAX_SAMPLES)")


def checked_motion(motion: Any, settings: Settings) -> tuple[Motion, int]:
    """The motion document parsed (once: the analysis takes the spec as it is) and its sample
    count; FieldError naming the field when it does not parse or is over the limit."""
    spec = parse_motion(motion)
    count, loc = motion_count(spec)
    check_count(count, loc, settings)
    return spec, count


def checked_workspace(workspace: Any, settings: Settings) -> tuple[WorkspaceSpec | None, int]:
    """The workspace document parsed (None stays None: no workspace asked for) and its sample
    count (the default's when None); FieldError when it is over the limit."""
    spec = parse_workspace(workspace)
    check_count(spec.samples, ("workspace", "samples"), settings)
    return (spec if workspace is not None else None), spec.samples


def check_predicted(numbers: int, loc: Loc, settings: Settings) -> None:
    """Refuse before computing an answer of about ``numbers`` numbers that would be over
    ``max_answer_bytes``."""
    predicted = numbers * BYTES_PER_NUMBER
    if predicted > settings.max_answer_bytes:
        raise FieldError(loc, f"the answer would be about {predicted / 1e6:.3g} MB, over "
                              f"the limit of {settings.max_answer_bytes} bytes "
                              "(TERMSCOPE_MAX_ANSWER_BYTES): ask for fewer samples")


def significance_numbers(count: int, n: int) -> int:
    """Numbers in a significance report of ``count`` samples on ``n`` joints: t, q, and per
    joint F, the five kinds' series and (with a threshold) F̂ (the term tables are small)."""
    return count * (1 + n + 7 * n)


def evaluation_numbers(rows: int, n: int) -> int:
    """Numbers in an evaluation: per row F (n), D_ij (n²), D_ijk (n³), D_i (n)."""
    return rows * (2 * n + n * n + n**3)


MAX_SIMULATION_STEPS = 10_000
"""Integrator steps of one closed-loop run asked over the web (10 s at 1 kHz: a 2 s PUMA run
takes 0.2–0.4 s)."""
MAX_SWEEP_STEPS = 60_000
"""Steps of all the runs of a sweep together (13 models of a 4 s motion at 1 kHz; the sweep
of 10 PUMA models of 2 s takes 5–8 s)."""


def check_simulation(duration: float, step: float, runs: int, points: int, n: int,
                     settings: Settings) -> None:
    """Refuse a simulation of too many steps (at ``step``, ``runs`` models in lockstep) or
    whose series (``points`` per run: q and the error, n numbers each) would be over
    ``max_answer_bytes``."""
    steps = max(1, int(duration / step + 0.5))
    if steps > MAX_SIMULATION_STEPS:
        raise FieldError(("step",), f"{steps} steps of a {duration:g} s motion: at most "
                                    f"{MAX_SIMULATION_STEPS} (a larger step or a shorter motion)")
    if steps * runs > MAX_SWEEP_STEPS:
        raise FieldError(("thresholds",), f"{runs} models of {steps} steps: at most "
                                          f"{MAX_SWEEP_STEPS} steps in all (fewer thresholds, "
                                          "a larger step or a shorter motion)")
    check_predicted((2 * runs + 2) * points * n + points, ("points",), settings)
