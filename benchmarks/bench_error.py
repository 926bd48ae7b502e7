"""Error-over-the-box benchmarks: the time of the box search per model, and the
figures README and docs/paper-reproduction.md quote, each with its box.

    .venv/bin/python -m benchmarks.bench_error

Goal: the box search (peaks of F and of F − F̂, error_bound.py) for the PUMA 560 1 % model
≤ 10 s on this 2-core machine. Why 10 s: `termscope codegen puma560 --threshold 0.01` took
~3 s before it reported an error; a search that more than triples that would make the
command a wait, and `--error` runs it once per threshold tried (~10 times). The reference
measured in the same run is the code generation of the same model (simplification, Horner,
CSE), so a slow machine slows both.
"""

from __future__ import annotations

import time

from app.analysis.choose import choose_by_error
from app.analysis.codegen import build_program
from app.analysis.error_bound import error_over_box, model_forces, workspace_box
from app.analysis.lock import lock_joints
from app.analysis.motion import workspace_samples
from app.analysis.simplify import simplified_forces, simplify_at_threshold
from app.arm_files import load_arm
from app.dynamics.model import derive
from benchmarks.timing import timed, verdict

GOAL_SECONDS = 10.0


def _box_text(box) -> str:
    return (f"q within the joint limits, |qd| <= {box.velocity.max():g}, "
            f"|qdd| <= {box.acceleration.max():g}")


def main() -> None:
    print("== error over the box ==")
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    samples = workspace_samples(arm)  # what `termscope codegen --threshold` uses: 500 samples
    box = workspace_box(arm)
    names = [f"F{i}" for i in range(1, 7)]

    def generate_code():
        reduced = simplify_at_threshold(model, samples, 0.01)
        return reduced, build_program(model, reduced.polynomials, names, basis=reduced.basis)

    _, reference = timed(generate_code, 1)
    reduced, program = generate_code()
    exact, approximate = model_forces(model), simplified_forces(model, reduced)
    _, search = timed(lambda: error_over_box(exact, approximate, box, samples), 3)
    error = error_over_box(exact, approximate, box, samples)
    print(f"PUMA 560, 1 % threshold model ({program.ops.mul} mul + {program.ops.add} add = "
          f"{program.ops.mul + program.ops.add} operations): box search median {search:.1f} s "
          f"(goal <= {GOAL_SECONDS:g} s) {verdict(search <= GOAL_SECONDS)}; its code generation "
          f"in the same run {reference:.1f} s (ratio {search / reference:.1f})")
    print(f"  worst error {error.worst:.2%} of max |F_{error.joint}| at joint {error.joint}, box "
          f"{_box_text(box)} ({error.samples} seed samples, {error.starts} local searches per "
          f"joint and maximum); q = {[round(v, 3) for v in error.at['q']]}, "
          f"qd = {error.at['qd']}, qdd = {[round(v, 3) for v in error.at['qdd']]}")

    start = time.perf_counter()
    choice = choose_by_error(model, samples, box, 0.01)
    seconds = time.perf_counter() - start
    chosen = choice.chosen
    full = build_program(model, chosen.reduced.polynomials, names, basis=chosen.reduced.basis)
    print(f"PUMA 560 within 1 % over the box ({_box_text(box)}): threshold "
          f"{chosen.threshold:.3g}, {full.ops.mul} mul + {full.ops.add} add = "
          f"{full.ops.mul + full.ops.add} operations, {full.ops.trig} trig, worst error "
          f"{chosen.error.worst:.2%} (joint {chosen.error.joint}); {len(choice.tried)} models "
          f"tried in {seconds:.1f} s (Armstrong, Khatib & Burdick 1986: 305 operations at a "
          f"1 % significance criterion, no error bound stated)")

    locked = lock_joints(load_arm("stanford"), {"4": 0, "5": 0, "6": 0})
    model = derive(locked, "numeric")
    samples, box = workspace_samples(locked), workspace_box(locked)
    reduced = simplify_at_threshold(model, samples, 0.01)
    start = time.perf_counter()
    error = error_over_box(model_forces(model), simplified_forces(model, reduced), box, samples)
    seconds = time.perf_counter() - start
    print(f"Stanford joints 1-3 (wrist fixed), 1 % threshold model: worst error "
          f"{error.worst:.2%} (joint {error.joint}) over the box {_box_text(box)}; box search "
          f"{seconds:.1f} s")


if __name__ == "__main__":
    main()
