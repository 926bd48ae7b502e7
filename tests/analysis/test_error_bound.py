"""The worst error over a box (app/analysis/error_bound.py), checked by an independent search.

The independent search here shares nothing with the module's but the simplified model: the
exact forces come from Pinocchio's recursive Newton–Euler (tests/oracle.py), the box is
sampled densely by another generator (ten times more points, no vertex bias), and its local
searches are scipy's Powell (derivative-free) from its own best points. Whatever it
finds must not exceed what the module reports (the module's maxima are attained, so they can
only be too low), and the reported points must give the reported values.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from oracle import friction_torques, pinocchio_model
from scipy.optimize import minimize

from app.analysis.error_bound import (
    Box,
    error_along,
    error_over_box,
    largest_trig,
    model_forces,
    workspace_box,
)
from app.analysis.motion import workspace_samples
from app.analysis.simplify import simplified_bound, simplified_forces, simplify_at_threshold
from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.model import derive


def _x(point: dict) -> np.ndarray:
    return np.concatenate([point["q"], point["qd"], point["qdd"]])


def _call(forces, x: np.ndarray, n: int) -> np.ndarray:
    x = np.atleast_2d(x)
    return np.asarray(forces(x[:, :n], x[:, n:2 * n], x[:, 2 * n:]))


def independent_maxima(g, box: Box, *, count: int, seed: int, starts: int = 2
                       ) -> np.ndarray:
    """Per output, max |g| found by uniform sampling and Powell from the best samples."""
    rng = np.random.default_rng(seed)
    n = box.n
    x = np.concatenate([rng.uniform(box.low, box.high, (count, n)),
                        rng.uniform(-box.velocity, box.velocity, (count, n)),
                        rng.uniform(-box.acceleration, box.acceleration, (count, n))], axis=1)
    values = np.abs(g(x))
    found = values.max(axis=0)
    for i in range(values.shape[1]):
        for index in np.argsort(-values[:, i])[:starts]:
            result = minimize(lambda y, i=i: -abs(g(y[None])[0, i]), x[index], method="Powell",
                              bounds=box.bounds(), options={"maxfev": 3000, "xtol": 1e-6})
            found[i] = max(found[i], -result.fun)
    return found


def puma_links() -> Arm:
    """The PUMA 560 without its drives (rotors, friction): the landscape these tests were
    written for (arms/puma560.yaml has drives; benchmarks/bench_box_search.py checks the
    search on those against an independent one of its own)."""
    arm = load_arm("puma560")
    return arm.model_copy(update={"joints": tuple(
        j.model_copy(update={"rotor": None, "friction": None}) for j in arm.joints)})


@pytest.fixture(scope="module")
def puma_one_percent():
    arm = puma_links()
    model = derive(arm, "numeric")
    samples = workspace_samples(arm)  # the codegen default: 500 samples, |qd|, |qdd| <= 1
    reduced = simplify_at_threshold(model, samples, 0.01)
    exact, approximate = model_forces(model), simplified_forces(model, reduced)
    box = workspace_box(arm)
    return box, samples, exact, approximate, error_over_box(exact, approximate, box, samples)


TOLERANCE = 5e-3
"""How far an independent search may exceed a reported maximum: the landscapes have close
local maxima (PUMA joint 3's error: 0.07939, 0.07943, 0.07948 N m on three hills), and a
searched maximum is not a proven one (error_bound.py)."""


def pinocchio_forces(arm):
    """F = rnea(q, q̇, q̈) from Pinocchio, row by row (its armature is the rotors' J_a), plus
    the joints' friction b q̇ + f sign(q̇) written out in tests/oracle.py (Pinocchio's rnea
    applies none): the oracle's exact forces."""
    model = pinocchio_model(arm)
    data = model.createData()

    def forces(q, qd, qdd):
        rigid = np.array([pin.rnea(model, data, a, b, c).copy() for a, b, c in zip(q, qd, qdd)])
        return rigid + friction_torques(arm, qd)

    return forces


@pytest.fixture(scope="module")
def independent(puma_one_percent):
    box, _, _, approximate, _ = puma_one_percent
    exact = pinocchio_forces(puma_links())
    n = box.n
    difference = lambda x: _call(exact, x, n) - _call(approximate, x, n)
    errors = independent_maxima(difference, box, count=40_000, seed=12345)
    peaks = independent_maxima(lambda x: _call(exact, x, n), box, count=40_000, seed=54321)
    return errors, peaks


@pytest.mark.slow
def test_reported_worst_is_at_least_what_an_independent_search_finds(puma_one_percent,
                                                                     independent):
    reported = puma_one_percent[-1]
    errors, peaks = independent
    slack = 1e-9 * np.array(reported.peaks)  # round-off: joint 6's error is ~1e-19 N m
    assert np.all(errors <= np.array(reported.errors) * (1 + TOLERANCE) + slack), (
        errors, reported.errors)
    assert np.all(peaks <= np.array(reported.peaks) * (1 + TOLERANCE)), (peaks, reported.peaks)
    # the independent numerators over the reported denominators: never above the worst
    assert max(e / p for e, p in zip(errors, reported.peaks)) <= reported.worst * (1 + 1e-6)


def test_the_independent_check_catches_a_weak_search(puma_one_percent, independent):
    """Negative control of the test above: 200 samples and no local search report too little,
    and the independent search shows it."""
    box, _, exact, approximate, _ = puma_one_percent
    weak = error_over_box(exact, approximate, box, count=200, starts=0)
    errors, _ = independent
    assert max(e / p for e, p in zip(errors, weak.peaks)) > weak.worst * 1.05


def test_reported_points_give_the_reported_values(puma_one_percent):
    box, _, exact, approximate, reported = puma_one_percent
    n = box.n
    error = reported.as_dict()
    j = error["joint"] - 1
    x = _x(error["at"])
    bounds = np.array(box.bounds())
    assert np.all(x >= bounds[:, 0] - 1e-12) and np.all(x <= bounds[:, 1] + 1e-12)  # in the box
    difference = abs(_call(exact, x, n)[0, j] - _call(approximate, x, n)[0, j])
    assert difference / reported.peaks[j] == pytest.approx(error["worst"], rel=1e-9)
    for entry in error["per_joint"]:
        i = entry["joint"] - 1
        peak_x, error_x = _x(entry["peak_at"]), _x(entry["error_at"])
        assert abs(_call(exact, peak_x, n)[0, i]) == pytest.approx(entry["peak"], rel=1e-9)
        gap = abs(_call(exact, error_x, n)[0, i] - _call(approximate, error_x, n)[0, i])
        assert gap == pytest.approx(entry["max_error"], rel=1e-9, abs=1e-14)
    assert error["bound"] is None  # error_over_box alone claims no proven bound
    assert error["box"]["velocity"] == [1.0] * 6 and error["box"]["acceleration"] == [1.0] * 6


def test_the_search_finds_more_than_the_samples_the_model_was_chosen_on(puma_one_percent):
    """Negative control: the worst over the samples alone understates the error over the box
    (3.1 % against 5.35 %)."""
    _, samples, exact, approximate, reported = puma_one_percent
    along = error_along(exact, approximate, samples)
    assert reported.worst > 1.3 * along.worst
    assert reported.worst > 0.05


def test_a_known_worst_inside_the_box_is_found():
    """ΔF = cos(q) q̇² peaks at q = 0, inside the box, not on a vertex or a sample: the local
    search must find 4 / 5 exactly (|q̇| ≤ 2, |q̈| ≤ 1, q ∈ [−1, 2])."""
    box = Box(np.array([-1.0]), np.array([2.0]), np.array([2.0]), np.array([1.0]))
    exact = lambda q, qd, qdd: np.cos(q - 0.0) * qd**2 + qdd
    approximate = lambda q, qd, qdd: qdd
    result = error_over_box(exact, approximate, box, count=20, seed=3)
    assert result.worst == pytest.approx(0.8, rel=1e-8)
    assert result.at["q"][0] == pytest.approx(0.0, abs=1e-4)
    assert abs(result.at["qd"][0]) == pytest.approx(2.0)
    # the samples alone (20 of them, no local search) fall short: the search is doing the work
    sampled = error_over_box(exact, approximate, box, count=20, seed=3, starts=0)
    assert sampled.worst < result.worst - 1e-6


def test_an_exact_model_has_no_error():
    arm = load_arm("planar_2r")
    model = derive(arm, "numeric")
    exact = model_forces(model)
    result = error_over_box(exact, exact, workspace_box(arm), count=200)
    assert result.worst == 0.0


def test_the_box_is_the_workspace_spec():
    arm = load_arm("stanford")
    box = workspace_box(arm, {"velocity": [1, 2, 0.5, 3, 3, 3], "acceleration": 4})
    assert box.velocity.tolist() == [1, 2, 0.5, 3, 3, 3]
    assert box.acceleration.tolist() == [4.0] * 6
    assert box.low[2] == pytest.approx(0.3048) and box.high[2] == pytest.approx(1.27)


@pytest.mark.slow
def test_the_proven_bound_is_above_everything_found(puma_one_percent, independent):
    """codegen's models carry a proven bound (monomial by monomial): above the searched worst,
    above what the independent search finds, and above the error at 40,000 random states."""
    box, samples, exact, approximate, reported = puma_one_percent
    arm = puma_links()
    model = derive(arm, "numeric")
    reduced = simplify_at_threshold(model, samples, 0.01)
    bound = simplified_bound(model, reduced, box, reported.peaks)
    errors, _ = independent
    assert bound >= reported.worst
    assert bound >= max(e / p for e, p in zip(errors, reported.peaks))
    rng = np.random.default_rng(7)
    x = box.sample(40_000, rng)
    n = box.n
    gap = np.abs(_call(exact, x, n) - _call(approximate, x, n)) / np.array(reported.peaks)
    assert gap.max() <= bound
    assert bound < 1  # and it says something


@pytest.mark.slow
def test_the_exact_model_has_a_bound_of_round_off(puma_one_percent):
    box, samples, _, _, reported = puma_one_percent
    model = derive(load_arm("puma560"), "numeric")
    exact = simplify_at_threshold(model, samples, 0.0)
    assert simplified_bound(model, exact, box, reported.peaks) < 1e-12


def test_largest_trig_is_exact():
    assert largest_trig("sin", 0.1, 0.2) == pytest.approx(np.sin(0.2))
    assert largest_trig("sin", 1.0, 2.0) == 1.0  # π/2 inside
    assert largest_trig("cos", -0.1, 0.1) == 1.0
    assert largest_trig("cos", 1.0, 2.0) == pytest.approx(abs(np.cos(1.0)))
    assert largest_trig("cos", 3.0, 3.2) == 1.0  # π inside
    assert largest_trig("sin", -10.0, -5.0) == 1.0
    grid = np.linspace(0.4, 1.3, 10001)
    assert largest_trig("cos", 0.4, 1.3) == pytest.approx(np.abs(np.cos(grid)).max())
