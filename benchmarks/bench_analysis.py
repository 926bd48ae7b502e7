"""Analysis benchmarks: significance over 500 samples of a 6-joint arm after its
derivation (goal ≤ 20 ms), simplification of one function (goal ≤ 1 s), and the operation
counts of generated code next to the published figures, all measured in this run.

    .venv/bin/python -m benchmarks.bench_analysis
"""

from __future__ import annotations

import time

from app.analysis.codegen import build_program, generate
from app.analysis.error_bound import error_over_box, model_forces, workspace_box
from app.analysis.lock import lock_joints
from app.analysis.motion import parse_motion, sample_motion, workspace_samples
from app.analysis.report import significance_report
from app.analysis.significance import speed_sweep
from app.analysis.simplify import simplified_forces, simplify_at_threshold, simplify_function
from app.arm_files import load_arm
from app.dynamics.evaluate import evaluator
from app.dynamics.model import derive
from benchmarks.timing import timed, verdict


def _pinocchio_rnea(arm, trajectory) -> float:
    """Median time of a Python loop of Pinocchio's rnea over the samples (the reference)."""
    try:
        import pinocchio as pin

        from tests.oracle import pinocchio_model
    except ImportError:  # pin is a test dependency
        return float("nan")
    model = pinocchio_model(arm)
    data = model.createData()

    def loop() -> None:
        for q, v, a in zip(trajectory.q, trajectory.qd, trajectory.qdd):
            pin.rnea(model, data, q, v, a)

    return timed(loop, 10)[1]


def main() -> None:
    print("== analysis ==")
    for name, motion in (("puma560", {"type": "quintic", "from": "qr", "to": "qn"}),
                         ("stanford", {"type": "quintic", "from": "home", "to": "reach"})):
        arm = load_arm(name)
        model = derive(arm, "numeric")
        evaluator(model)  # compiled once per derivation, outside the timing
        trajectory = sample_motion(arm, parse_motion({**motion, "duration": 2.0,
                                                      "samples": 500}))
        best, median = timed(
            lambda model=model, trajectory=trajectory: significance_report(model, trajectory), 20)
        reference = _pinocchio_rnea(arm, trajectory)
        print(f"significance, {arm.name}, 500 samples: best {best * 1e3:.1f} ms, "
              f"median {median * 1e3:.1f} ms (goal <= 20 ms) {verdict(median <= 0.020)}; "
              f"Pinocchio rnea over the same samples {reference * 1e3:.1f} ms "
              f"(ratio {median / reference:.1f}; significance gives every term, rnea only F)")

    arm = load_arm("stanford")
    model = derive(arm, "numeric")
    workspace = workspace_samples(arm, {"samples": 2000})
    best, median = timed(lambda: simplify_function(model, "D11", workspace, 0.95), 5)
    result = simplify_function(model, "D11", workspace, 0.95)
    ops = build_program(model, [result.simplified], ["D11"]).ops
    exact = build_program(model, [result.exact], ["D11"]).ops
    print(f"simplify Stanford D11 to 95 % over 2000 workspace samples: median "
          f"{median * 1e3:.0f} ms (goal <= 1 s) {verdict(median <= 1.0)}; "
          f"{result.monomials_exact} -> {result.monomials_kept} monomials, accuracy "
          f"{result.accuracy:.1%}; ops {exact.mul}/{exact.add}/{exact.trig} -> "
          f"{ops.mul}/{ops.add}/{ops.trig} (paper: ~100/75/10 -> 6/4/2)")

    spec = parse_motion({"type": "quintic", "from": "home", "to": "reach", "duration": 2.0,
                         "samples": 500})
    result = speed_sweep(model, {s: sample_motion(arm, spec.model_copy(update={"speed": s}))
                                 for s in (0.1, 1.0, 3.0)})
    sweep, ratios = result["kinds"], result["ratios"]
    velocity = [c + k for c, k in zip(sweep["centripetal"], sweep["coriolis"])]
    print("Stanford quintic home -> reach (2 s, 500 samples) at speed 0.1 / 1 / 3, joints "
          "weighted by load (docs/significance.md): gravity share "
          + " / ".join(f"{g:.3f}" for g in sweep["gravity"]) + ", centripetal + Coriolis "
          + " / ".join(f"{v:.3f}" for v in velocity) + "; velocity/gravity "
          + " / ".join(f"{r:.3g}" for r in ratios["velocity_to_gravity"]) + ", velocity/inertia "
          + " / ".join(f"{r:.3g}" for r in ratios["velocity_to_inertia"])
          + " (paper 5: gravity dominates slow motion; under time scaling only gravity "
          "against the rest changes)")

    locked = lock_joints(arm, {"4": 0, "5": 0, "6": 0})
    ops = generate(derive(locked, "numeric")).ops
    print(f"Stanford joints 1-3, wrist fixed, exact: {ops['mul']} mul, {ops['add']} add, "
          f"{ops['trig']} trig (paper: 48, 26, 2) "
          f"{verdict(ops['mul'] <= 48 and ops['add'] <= 26 and ops['trig'] == 2)}")

    puma = load_arm("puma560")
    model = derive(puma, "numeric")
    start = time.perf_counter()
    ops = generate(model).ops
    seconds = time.perf_counter() - start
    rne_mul, rne_add = 150 * 6 - 48, 131 * 6 - 48
    print(f"PUMA 560 exact inverse dynamics, generated: {ops['mul']} mul, {ops['add']} add, "
          f"{ops['trig']} trig in {seconds:.1f} s; recursive Newton-Euler {rne_mul}/{rne_add}: "
          f"ratio {ops['mul'] / rne_mul:.2f} / {ops['add'] / rne_add:.2f}")
    samples = workspace_samples(puma, {"samples": 2000})
    box = workspace_box(puma)
    for threshold in (0.01, 0.005):
        reduced = simplify_at_threshold(model, samples, threshold)
        program = build_program(model, reduced.polynomials, [f"F{i}" for i in range(1, 7)],
                                basis=reduced.basis)
        error = error_over_box(model_forces(model), simplified_forces(model, reduced), box,
                               samples)
        total = program.ops.mul + program.ops.add
        print(f"PUMA 560 at a {threshold:.1%} threshold, chosen on 2000 workspace samples: "
              f"{program.ops.mul} mul + {program.ops.add} add = {total} operations "
              f"(Armstrong, Khatib & Burdick 1986: 305), worst error {error.worst:.2%} of "
              f"max |F_{error.joint}| over the box q within the joint limits, |qd| <= 1, "
              f"|qdd| <= 1 (searched; benchmarks.bench_error for the command's 500 samples)")

if __name__ == "__main__":
    main()
