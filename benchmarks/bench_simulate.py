"""Closed-loop simulation benchmarks: a 2 s PUMA 560 run at 1 kHz against a Python loop of
Pinocchio, a sweep of 10 controller models, and the trade-off of tracking error against the
model's operations (PUMA 560, Stanford arm).

    .venv/bin/python -m benchmarks.bench_simulate

Conditions: the PUMA 560 of arms/puma560.yaml (rotors, viscous and Coulomb friction, its
torque limits), a joint-space quintic from the pose zero to (60°, 90°, −90°, 45°, 45°, 90°)
in 2 s (every joint moves), computed torque with ω_n = 20 rad/s, ζ = 1, RK4 at a 1 ms step:
2000 steps, 8001 evaluations of the plant's forward dynamics and of the controller.

Goals: one simulation ≤ 1 s (the exact model, and the model simplified at 1 %); a sweep of 10
models (the exact one and 9 thresholds: each simplified, its code generated for the counts,
then simulated) ≤ 10 s: the PUMA's above, and every library arm's as the Control tab runs it
(the page's default motion, the arm's first two poses in 2 s, static/js/motion.js; M̂'s
diagonal kept whole, the tab's default; ``control.sweep_answer``, what the job runs, on a model
derived outside the timing, its caches cold as in a worker).

The reference measured in the same run is the same plant and controller as a Python loop over
Pinocchio's ``aba`` (the plant, friction taken off τ) and ``rnea`` (the computed torque,
friction added), RK4 alike: Pinocchio's C++ per call, Python around it, so the ratio says what
our evaluation costs beside a compiled library's whatever the machine's load. The two runs'
trajectories are compared too (same plant, same law). The sweep's CPU time (this process's) is
printed beside its wall time: on a shared machine under load the wall time is the CPU time
plus the wait for a core.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from app.analysis.control import sweep_answer
from app.analysis.motion import sample_motion
from app.analysis.simulate import (
    OMEGA,
    STEP,
    ZETA,
    arm_torque_limits,
    desired_motion,
    simulate,
    threshold_controller,
    tradeoff,
)
from app.arm_files import library_arms, load_arm
from app.dynamics.model import derive
from benchmarks.timing import timed, verdict

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "tests"))
from oracle import pinocchio_model  # the tests' Pinocchio model of the arm

GOAL_RUN = 1.0
GOAL_SWEEP = 10.0
PUMA_MOTION = {"type": "quintic", "from": "zero",
               "to": ["60deg", "90deg", "-90deg", "45deg", "45deg", "90deg"], "duration": 2}
STANFORD_MOTION = {"type": "quintic", "from": "home",
                   "to": ["30deg", "60deg", 1.0, "45deg", "45deg", "90deg"], "duration": 2}
"""The paper's home -> reach with joints 4 and 6 moving too (reach holds them at 0)."""
THRESHOLDS = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2)


def pinocchio_run(arm, desired, step: float, steps: int, limits: np.ndarray) -> np.ndarray:
    """The same closed loop with Pinocchio: plant ``aba``, controller ``rnea`` (computed
    torque with the exact model), RK4 with the controller at every stage; q (steps + 1, n)."""
    import pinocchio as pin

    model = pinocchio_model(arm)
    data = model.createData()
    kp, kd = OMEGA**2, 2 * ZETA * OMEGA
    qd_, vd_, ad_ = desired.q, desired.qd, desired.qdd
    viscous = np.array([j.friction.viscous if j.friction else 0.0 for j in arm.joints])
    coulomb = np.array([j.friction.coulomb if j.friction else 0.0 for j in arm.joints])

    def acceleration(i: int, q, v):
        a = ad_[i] + kd * (vd_[i] - v) + kp * (qd_[i] - q)
        friction = viscous * v + coulomb * np.sign(v)
        tau = np.clip(pin.rnea(model, data, q, v, a) + friction, -limits, limits)
        return pin.aba(model, data, q, v, tau - friction).copy()

    q, v = desired.q[0].copy(), desired.qd[0].copy()
    out = np.empty((steps + 1, arm.n))
    h, half = step, step / 2
    for k in range(steps):
        out[k] = q
        a1 = acceleration(2 * k, q, v)
        v2 = v + half * a1
        a2 = acceleration(2 * k + 1, q + half * v, v2)
        v3 = v + half * a2
        a3 = acceleration(2 * k + 1, q + half * v2, v3)
        v4 = v + h * a3
        a4 = acceleration(2 * k + 2, q + h * v3, v4)
        q = q + (h / 6) * (v + 2 * v2 + 2 * v3 + v4)
        v = v + (h / 6) * (a1 + 2 * a2 + 2 * a3 + a4)
    out[steps] = q
    return out


def page_motion(arm) -> dict:
    """The page's default motion (static/js/motion.js ``defaultMotion``): the arm's first two
    poses, else zero to its one pose; quintic, 2 s, 300 samples."""
    names = list(arm.poses)
    if not names:
        raise ValueError(f"{arm.name}: no poses (the page would pick joint values)")
    start, end = names[:2] if len(names) >= 2 else ([0.0] * arm.n, names[0])
    return {"type": "quintic", "from": start, "to": end, "duration": 2.0, "samples": 300}


def library_sweeps() -> bool:
    """Every library arm's default sweep in the Control tab, timed against the 10 s goal."""
    print(f"the Control tab's default sweep per library arm (exact + {len(THRESHOLDS)} "
          "thresholds, computed torque, M̂'s diagonal kept, the arm's first two poses in 2 s, "
          f"RK4 {STEP:g} s) | goal <= {GOAL_SWEEP:g} s:")
    ok = True
    for name in library_arms():
        arm = load_arm(name)
        model = derive(arm, "numeric")
        motion = page_motion(arm)
        start, cpu = time.perf_counter(), time.process_time()
        answer = sweep_answer(arm, motion, THRESHOLDS, keep_inertia="diagonal", model=model)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        ok &= wall <= GOAL_SWEEP
        simplified = [row for row in answer["rows"] if row["threshold"] is not None]
        worst = max((row["max"] for row in simplified if row["max"] is not None), default=None)
        print(f"  {name:12s} {motion['from']!s:>10s} -> {motion['to']!s:10s} {wall:5.1f} s wall, "
              f"{cpu:5.1f} s cpu | {verdict(wall <= GOAL_SWEEP)} | exact "
              f"{answer['rows'][0]['mul'] + answer['rows'][0]['add']} ops; simplified "
              f"{min(r['mul'] + r['add'] for r in simplified)}-"
              f"{max(r['mul'] + r['add'] for r in simplified)} ops, worst max error "
              f"{worst:.2g}")
    return ok


def _table(name: str, rows: list[dict]) -> None:
    print(f"  {name}: threshold | mul add trig | max / rms tracking error (rad or m, worst "
          "joint) | clipped stages | joints without feedback at the start")
    for row in rows:
        label = "exact" if row["threshold"] is None else f"{row['threshold']:g}"
        form = " (Newton-Euler)" if row.get("form") == "rnea" else ""
        print(f"    {label:>8s} | {row['mul']:4d} {row['add']:4d} {row['trig']:3d}{form:15s} | "
              f"{row['max']:9.3g} / {row['rms']:9.3g} | {row['clipped']} | "
              f"{row['no_feedback']}")


def main() -> bool:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"== closed-loop simulation (python {sys.version.split()[0]}, {os.cpu_count()} "
          f"cores, load average {load}) ==")
    arm = load_arm("puma560")
    model = derive(arm, "numeric")
    desired, step, steps = desired_motion(arm, PUMA_MOTION, STEP)
    limits = arm_torque_limits(arm)
    print(f"PUMA 560, quintic zero -> (60, 90, -90, 45, 45, 90) deg in 2 s, computed torque, "
          f"omega_n {OMEGA:g} rad/s, zeta {ZETA:g}, RK4 step {step:g} s: {steps} steps, "
          f"{4 * steps + 1} evaluations")
    simulate(model, desired, step, 10, limits=limits)  # compiled once, outside the timing
    ours, _ = timed(lambda: simulate(model, desired, step, steps, limits=limits), 3)
    sim = simulate(model, desired, step, steps, limits=limits)
    controller = threshold_controller(model, sample_motion(arm, PUMA_MOTION), 0.01)
    simplified, _ = timed(lambda: simulate(model, desired, step, steps, controller=controller,
                                           limits=limits), 3)
    reference, _ = timed(lambda: pinocchio_run(arm, desired, step, steps, limits), 3)
    pin_q = pinocchio_run(arm, desired, step, steps, limits)
    ok_run = ours <= GOAL_RUN and simplified <= GOAL_RUN
    print(f"  exact model: {ours:.3f} s (best of 3), the 1 % model "
          f"({controller.ops['mul']} mul, {controller.ops['add']} add): {simplified:.3f} s | "
          f"reference Pinocchio aba + rnea loop {reference:.3f} s | ratio "
          f"{ours / reference:.2f} | goal <= {GOAL_RUN:g} s: {verdict(ok_run)}")
    print(f"  the same closed loop both ways: max |q - q_pinocchio| = "
          f"{np.abs(sim.q - pin_q).max():.2g} rad; exact tracking error "
          f"{max(sim.tracking_error()['max']):.2g} rad")
    start, cpu = time.perf_counter(), time.process_time()
    rows = tradeoff(arm, PUMA_MOTION, THRESHOLDS)
    sweep, sweep_cpu = time.perf_counter() - start, time.process_time() - cpu
    ok_sweep = sweep <= GOAL_SWEEP
    print(f"  sweep of {len(rows)} models (exact + {len(THRESHOLDS)} thresholds, each "
          f"simplified along the motion, its code generated for the counts, all simulated in "
          f"lockstep): {sweep:.1f} s wall, {sweep_cpu:.1f} s cpu | goal <= {GOAL_SWEEP:g} s: "
          f"wall {verdict(ok_sweep)}, cpu {verdict(sweep_cpu <= GOAL_SWEEP)}")
    print("trade-off: tracking error against the controller model's operations (computed "
          "torque, the model simplified along the motion's 500 samples, exact plant):")
    _table("PUMA 560 (quintic above, torque limits of the arm file)", rows)
    start = time.perf_counter()
    stanford = tradeoff(load_arm("stanford"), STANFORD_MOTION, THRESHOLDS)
    print(f"  ({time.perf_counter() - start:.1f} s)")
    _table("Stanford arm (quintic home -> (30, 60 deg, 1.0 m, 45, 45, 90 deg) in 2 s, no "
           "torque limits)", stanford)
    ok_library = library_sweeps()
    return ok_run and ok_sweep and ok_library


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
