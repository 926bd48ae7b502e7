"""Significance: the terms add up to F, kinds are the paper's, shares and accuracy behave."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest
from random_arms import random_arm

from app.analysis.codegen import force_program, generate
from app.analysis.error_bound import workspace_box
from app.analysis.motion import parse_motion, sample_motion, workspace_samples
from app.analysis.report import significance_report
from app.analysis.significance import (
    accuracy,
    kept_terms,
    speed_sweep,
    term_values,
)
from app.analysis.terms import KINDS, force_terms
from app.arm_files import load_arm
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive, with_arm
from app.dynamics.parameters import parameter_values


@pytest.fixture(scope="module")
def puma():
    arm = load_arm("puma560")
    motion = sample_motion(arm, parse_motion({"type": "quintic", "from": "qr", "to": "qn",
                                              "duration": 1.5, "samples": 300}))
    return arm, derive(arm, "numeric"), motion


def test_terms_sum_to_the_generalised_forces(puma):
    _, model, motion = puma
    tv = term_values(model, motion)
    F = evaluate(model, motion.q, motion.qd, motion.qdd).F
    assert np.allclose(tv.F, F, rtol=1e-12, atol=1e-12)


def test_terms_on_random_arms_sum_to_F():
    rng = np.random.default_rng(5)
    for _ in range(5):
        arm = random_arm(rng, int(rng.integers(1, 5)))
        model = derive(arm, "numeric")
        samples = workspace_samples(arm, {"samples": 50, "seed": 1})
        F = evaluate(model, samples.q, samples.qd, samples.qdd).F
        assert np.allclose(term_values(model, samples).F, F, rtol=1e-10, atol=1e-10)


def test_kinds_follow_the_paper(puma):
    _, model, _ = puma
    drive = {"Ja2": "actuator_inertia", "Bv2": "viscous_friction", "Fc2": "coulomb_friction"}
    for term in force_terms(model, 2, include_zero=True):
        if term.name in drive:  # the drive's terms, kinds of their own
            expected = drive[term.name]
        elif len(term.function) == 2:
            expected = "effective_inertia" if term.function[1] == 2 else "coupling_inertia"
        elif len(term.function) == 3:
            _, j, k = term.function
            expected = "centripetal" if j == k else "coriolis"
            assert term.multiplicity == (1 if j == k else 2)
        else:
            expected = "gravity"
        assert term.kind == expected


def test_report_is_ranked_and_consistent(puma):
    _, model, motion = puma
    report = significance_report(model, motion, threshold=0.02)
    shares = [entry["share"] for entry in report["ranking"]]
    assert shares == sorted(shares, reverse=True)
    assert set(report["totals"]) == set(KINDS)
    assert abs(sum(report["totals"].values()) - 1) < 1e-9
    for force in report["forces"]:
        summed = np.sum([force["by_kind"][k] for k in KINDS], axis=0)
        assert np.allclose(summed, force["F"], atol=1e-8)
    simplified = report["simplified"]
    ops = simplified["ops"]
    # the exact code is the cheaper of the closed form and Newton–Euler (the PUMA's: Newton–
    # Euler); the simplified model is the closed form with terms dropped, cheaper than it
    program = force_program(model.as_numeric, quick=True)
    assert ops["exact"] == program.ops.as_dict() and ops["exact_form"] == program.form == "rnea"
    assert ops["exact_closed_form"] == program.alternatives["lagrange"]
    assert ops["exact"]["mul"] < ops["exact_closed_form"]["mul"]
    assert ops["simplified"]["mul"] < ops["exact_closed_form"]["mul"]
    assert len(simplified["kept"]) + len(simplified["dropped"]) == len(report["ranking"])


def test_higher_threshold_keeps_fewer_terms_and_loses_accuracy(puma):
    _, model, motion = puma
    tv = term_values(model, motion)
    previous_kept, previous_error = None, -1.0
    for threshold in (0.0, 0.01, 0.05, 0.2):
        kept = kept_terms(tv, threshold)
        count = sum(len(k) for k in kept)
        error = max(a["max"] for a in accuracy(tv, kept).values())
        if previous_kept is not None:
            assert count <= previous_kept
        assert error >= previous_error - 1e-12
        previous_kept, previous_error = count, error
    assert max(a["max"] for a in accuracy(tv, kept_terms(tv, 0.0)).values()) < 1e-12


@pytest.mark.slow
def test_symbolic_model_with_values_gives_the_same_report(puma):
    arm, model, motion = puma
    symbolic = derive(arm, "symbolic")
    a = significance_report(model, motion, ops=False)
    b = significance_report(symbolic, motion, values=parameter_values(arm), ops=False)
    assert np.allclose([f["peak"] for f in a["forces"]], [f["peak"] for f in b["forces"]])


def test_a_model_dropped_from_every_cache_is_freed():
    """What is computed from a model (compiled evaluator, term layouts, generated programs,
    its numeric model) is cached weakly by the model: once its holders drop it, it is freed."""
    arm = random_arm(np.random.default_rng(2), 3)
    samples = workspace_samples(arm, {"samples": 40, "seed": 1})
    symbolic = derive(arm, "symbolic")
    rebased = with_arm(symbolic, arm.model_copy(update={"name": "other"}))
    numeric = derive(arm, "numeric")
    for model in (symbolic, rebased, numeric):
        evaluate(model, samples.q, samples.qd, samples.qdd)
        significance_report(model, samples, threshold=0.05, workspace=samples)
        generate(model.as_numeric)
    refs = [weakref.ref(m) for m in (symbolic, rebased, numeric, rebased.as_numeric)]
    del model, symbolic, rebased, numeric
    gc.collect()
    assert [ref() for ref in refs] == [None] * len(refs)


# -- significance by physical weight (docs/significance.md) ------------------------------------

def _quintic(arm, speed=1.0):
    return sample_motion(arm, parse_motion({"type": "quintic", "from": "home", "to": "reach",
                                            "duration": 2.0, "samples": 300,
                                            "speed": speed}))


@pytest.fixture(scope="module")
def stanford():
    arm = load_arm("stanford")
    return arm, derive(arm, "numeric")


def test_shares_are_against_the_peak_load_and_at_most_one(stanford):
    arm, model = stanford
    report = significance_report(model, _quintic(arm), ops=False)
    tv = term_values(model, _quintic(arm))
    for i, force in enumerate(report["forces"]):
        load = float(np.abs(tv.values[i]).sum(axis=1).max())
        assert force["reference_kind"] == "peak_load"
        assert force["reference"] == pytest.approx(load)
        assert force["reference"] >= force["peak"] * (1 - 1e-12)
        for term in force["terms"]:
            assert 0 <= term["share"] <= 1 + 1e-12
            assert term["share"] == pytest.approx(term["peak"] / load)
            assert term["of_peak_F"] == pytest.approx(term["peak"] / force["peak"])
    assert report["forces"][2]["unit"] == "N" and report["forces"][0]["unit"] == "N·m"
    # of_peak_F (the threshold criterion) exceeds 100 % where terms cancel; share does not
    assert max(e["of_peak_F"] for e in report["ranking"]) > 1
    assert max(e["share"] for e in report["ranking"]) <= 1


def test_totals_weigh_joints_by_their_load(stanford):
    """Σ_i RMS_kind,i / Σ_i Σ_kinds RMS_kind,i; a plain mean over joints would let joint 6
    (a few mN m) weigh as much as joint 3."""
    arm, model = stanford
    report = significance_report(model, _quintic(arm), ops=False)
    rms = [f["kind_rms"] for f in report["forces"]]
    grand = sum(sum(r.values()) for r in rms)
    for kind in KINDS:
        assert report["totals"][kind] == pytest.approx(sum(r[kind] for r in rms) / grand)
    plain_mean = np.mean([f["kind_shares"]["gravity"] for f in report["forces"]])
    assert abs(report["totals"]["gravity"] - plain_mean) > 0.05  # the two really differ


def test_a_torque_limit_is_the_reference_and_shares_then_grow_with_speed():
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    motion = lambda s: sample_motion(arm, parse_motion({"type": "quintic", "from": "qr",
                                                         "to": "qn", "duration": 2.0,
                                                         "samples": 200, "speed": s}))
    slow, fast = (significance_report(model, motion(s), ops=False) for s in (1.0, 2.0))
    for force, joint in zip(slow["forces"], arm.joints):
        assert force["reference_kind"] == "torque_limit"
        assert force["reference"] == joint.torque_limit
    # an inertia term's share scales as s², gravity's not at all
    share = lambda report, label: next(e["share"] for e in report["ranking"]
                                       if e["label"] == label)
    assert share(fast, "D22 qdd2") == pytest.approx(4 * share(slow, "D22 qdd2"), rel=1e-9)
    assert share(fast, "D2") == pytest.approx(share(slow, "D2"), rel=1e-9)


def test_speed_sweep_shows_what_time_scaling_changes(stanford):
    """q̇ ∝ s, q̈ ∝ s²: velocity and inertia terms scale alike (their ratio is constant),
    velocity against gravity grows as s²."""
    arm, model = stanford
    speeds = (0.1, 1.0, 3.0)
    sweep = speed_sweep(model, {s: _quintic(arm, s) for s in speeds})
    assert sweep["speeds"] == list(speeds)
    for ratio in (sweep["ratios"]["velocity_to_inertia"],
                  sweep["joints"][1]["velocity_to_inertia"]):
        assert ratio[1] == pytest.approx(ratio[0], rel=1e-9)
        assert ratio[2] == pytest.approx(ratio[0], rel=1e-9)
    for ratio in (sweep["ratios"]["velocity_to_gravity"],
                  sweep["joints"][1]["velocity_to_gravity"]):
        assert ratio[1] == pytest.approx(100 * ratio[0], rel=1e-9)
        assert ratio[2] == pytest.approx(9 * ratio[1], rel=1e-9)
    # joint 1's axis is vertical: no gravity, so no velocity-to-gravity ratio
    assert sweep["joints"][0]["velocity_to_gravity"] == [None, None, None]
    assert sweep["joints"][2]["unit"] == "N"
    rms = sweep["joints"][1]["rms"]
    assert rms["effective_inertia"][2] == pytest.approx(9 * rms["effective_inertia"][1])
    assert rms["gravity"][0] == pytest.approx(rms["gravity"][2])


def test_the_simplified_model_reports_its_error_over_the_box(stanford):
    arm, model = stanford
    workspace = workspace_samples(arm, {"samples": 300})
    report = significance_report(model, _quintic(arm), threshold=0.05, workspace=workspace,
                                 box=workspace_box(arm), ops=False)
    error = report["simplified"]["error"]
    assert error["box"]["along"] == "box" and error["box"]["velocity"] == [1.0] * 6
    # over the box the kept terms (chosen along one motion) err more than along it
    along = max(a["max"] for a in report["simplified"]["accuracy"]["motion"].values())
    assert error["worst"] > along
    # no proven bound for the kept-terms model (only codegen's carry one)
    assert set(error["at"]) == {"q", "qd", "qdd"} and error["bound"] is None


def test_without_a_box_the_error_is_along_the_motion(stanford):
    arm, model = stanford
    motion = _quintic(arm)
    report = significance_report(model, motion, threshold=0.05, ops=False)
    error = report["simplified"]["error"]
    assert error["box"] == {"velocity": None, "acceleration": None, "along": "motion",
                            "samples": len(motion.q)}
    along = max(a["max"] for a in report["simplified"]["accuracy"]["motion"].values())
    assert error["worst"] == pytest.approx(along, rel=1e-9)  # the same samples, the same max


def test_the_simplified_forces_along_the_motion_are_the_kept_terms(puma):
    """simplified.F (F̂_i, what the page overlays) is Eq. 1 with the dropped terms left out:
    its error against F_i is the report's own accuracy, and it is not F_i itself."""
    _, model, motion = puma
    report = significance_report(model, motion, threshold=0.02, ops=False)
    simplified = report["simplified"]
    assert len(simplified["F"]) == model.n
    for force, hat in zip(report["forces"], simplified["F"]):
        exact, hat = np.asarray(force["F"]), np.asarray(hat)
        assert hat.shape == exact.shape
        peak = np.abs(exact).max()
        stated = simplified["accuracy"]["motion"][f"F{force['joint']}"]["max"]
        if peak == 0:  # a joint with no load along this motion: nothing to drop
            assert np.abs(hat).max() == 0 and stated == 0
            continue
        assert np.abs(exact - hat).max() / peak == pytest.approx(stated, abs=1e-8)
    assert any(np.abs(np.asarray(f["F"]) - np.asarray(h)).max() > 1e-6
               for f, h in zip(report["forces"], simplified["F"]))  # something was dropped
