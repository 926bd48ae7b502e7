"""The control commands of ``termscope``: ``forward`` (forward dynamics along samples) and
``simulate`` (closed-loop tracking of a motion on the exact plant).

``app/cli.py`` registers them (:data:`COMMANDS`, :data:`PRINTERS`, :func:`add_parsers`) and
runs them like its own: a FieldError exits 2 with one line naming the field. The simulation's
analysis is imported on use, as the CLI's other analysis commands do (start-up time).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

from app.command_input import InputError, arm_of, read_json
from app.dynamics.forward import FIELDS, forward_dynamics
from app.dynamics.model import derive

LAWS = ("computed-torque", "pd-gravity", "pd")
"""The control laws (``app/analysis/simulate.py``); repeated here so that ``--help`` needs
no analysis import."""


def cmd_forward(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    samples = read_json(args.samples, "samples")
    if not isinstance(samples, dict):
        raise InputError(("samples",), "expected an object with q, qd and tau")
    for key in FIELDS:
        if key not in samples:
            raise InputError(("samples", key), "missing")
    unknown = set(samples) - set(FIELDS)
    if unknown:
        raise InputError(("samples", sorted(unknown)[0]), "unknown field")
    model = derive(arm, "numeric")
    qdd = forward_dynamics(model, samples["q"], samples["qd"], samples["tau"])
    return {"qdd": qdd.tolist()}


def _torque_limits(text: str | None) -> list[float] | None:
    """``--torque-limit 97.6,186.4,...`` (``inf``: no limit on that joint)."""
    if text is None:
        return None
    values = []
    for index, item in enumerate(text.split(",")):
        item = item.strip()
        try:
            value = float(item)
        except ValueError:
            raise InputError(("torque_limit", index), f"{item!r} is not a number"
                                    ) from None
        if math.isnan(value) or value <= 0:
            raise InputError(("torque_limit", index), "must be > 0 (inf: no limit)")
        values.append(value)
    return values


def cmd_simulate(args: argparse.Namespace) -> dict[str, Any]:
    from app.analysis.simulate import run_simulation

    arm = arm_of(args)
    motion = read_json(args.motion, "motion")
    workspace = None
    if args.workspace is not None:
        workspace = read_json(args.workspace, "workspace") if args.workspace else {}
    return run_simulation(arm, motion, law=args.controller, threshold=args.threshold,
                          error=args.error, perturb=args.perturb, seed=args.seed,
                          workspace=workspace, step=args.step, omega=args.omega,
                          zeta=args.zeta, limits=_torque_limits(args.torque_limit),
                          series=not args.summary, keep_inertia=args.keep_inertia)


def _print_simulate(result: dict[str, Any]) -> None:
    model, law = result["model"], result["controller"]
    integrator = result["integrator"]
    what = {"exact": "the exact model",
            "threshold": f"the model simplified at threshold {model.get('threshold', 0):g}"
                         + (f", its inertia ({model['keep_inertia']}) kept whole"
                            if model.get("keep_inertia") else ""),
            "error": f"the fewest-operation model within error {model.get('target', 0):g} "
                     f"(threshold {model.get('threshold', 0):g})",
            "perturbed": f"the exact model of the arm perturbed by up to "
                         f"{model.get('perturb', 0):g} % (seed {model.get('seed')})",
            }[model["kind"]]
    ops = (f"{model['mul']} mul, {model['add']} add, {model['trig']} trig"
           if "mul" in model else "no counts")
    print(f"{law['law']} with {what} ({ops}); omega_n {law['omega']:g} rad/s, "
          f"zeta {law['zeta']:g}; RK4, step {integrator['step']:g} s, "
          f"{integrator['steps']} steps")
    if model.get("note"):
        print(f"  note: {model['note']}")
    errors = result["tracking_error"]
    for joint, (peak, rms) in enumerate(zip(errors["max"], errors["rms"]), 1):
        print(f"  joint {joint}: tracking error max {peak:.3g}, rms {rms:.3g}")
    limits = result["torque_limit"]
    clipped = [f"joint {j}: {c} of {limits['of']}" for j, c in
               enumerate(limits["clipped"], 1) if c]
    print("  torque clipped at " + "; ".join(clipped) if clipped
          else "  no torque clipped")
    for warning in result.get("warnings") or []:
        print(f"warning: {warning}")


COMMANDS: dict[str, Callable[[argparse.Namespace], Any]] = {
    "forward": cmd_forward, "simulate": cmd_simulate}
PRINTERS: dict[str, Callable[[dict[str, Any]], None]] = {"simulate": _print_simulate}
COMPACT = ("forward", "simulate")
"""Commands whose JSON is printed on one line (long series)."""


def add_parsers(sub, add_arm: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``forward`` and ``simulate`` subcommands (``add_arm``: the CLI's arm arguments)."""
    p = sub.add_parser("forward", help="forward dynamics: qdd from q, qd and tau along samples")
    add_arm(p)
    p.add_argument("--samples", required=True,
                   help='JSON file {"q": [[...]], "qd": [[...]], "tau": [[...]]}')
    p.add_argument("--json", action="store_true", help="machine-readable output (the default)")
    p = sub.add_parser("simulate", help="track a motion in closed loop on the exact plant, "
                                        "with an exact, simplified or perturbed model")
    add_arm(p)
    p.add_argument("--motion", required=True, help="motion JSON file (docs/motions.md)")
    p.add_argument("--controller", default="computed-torque", choices=LAWS,
                   help="control law (default computed-torque)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--threshold", type=float, default=None,
                       help="the controller's model simplified at this threshold")
    group.add_argument("--error", type=float, default=None,
                       help="the fewest-operation model within this worst error, e.g. 0.01")
    group.add_argument("--perturb", type=float, default=None, metavar="P",
                       help="the exact model of the arm with its inertial and drive "
                            "parameters perturbed by up to P percent (--seed)")
    p.add_argument("--keep-inertia", choices=("diagonal", "all"), default=None,
                   help="with --threshold: keep the model's inertia terms whole, M's diagonal "
                        "(D_ii qdd_i, J_a qdd_i) or all of M: the joints' loop gains")
    p.add_argument("--seed", type=int, default=0, help="the perturbation's seed (default 0)")
    p.add_argument("--workspace", nargs="?", const="", default=None,
                   help="choose the simplified model on the workspace's samples (and box) "
                        "instead of the motion's (optional JSON spec)")
    p.add_argument("--omega", type=float, default=20.0,
                   help="natural frequency of the error dynamics, rad/s (default 20)")
    p.add_argument("--zeta", type=float, default=1.0, help="damping ratio (default 1)")
    p.add_argument("--step", type=float, default=1e-3,
                   help="integrator step, s (default 0.001: 1 kHz)")
    p.add_argument("--torque-limit", default=None,
                   help="per-joint limits, comma-separated, e.g. 97.6,186.4,inf,... "
                        "(default: the arm's torque_limit)")
    p.add_argument("--summary", action="store_true",
                   help="leave the series (t, q, q_desired, tau) out of the JSON")
    p.add_argument("--json", action="store_true", help="machine-readable output")
