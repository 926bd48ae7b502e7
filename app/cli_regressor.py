"""The CLI's regressor commands: ``termscope regressor ARM``, ``excite ARM``, ``identify ARM
--samples S.json`` and ``codegen ARM --regressor`` / ``--regrouped``.

``regressor`` prints the base parameters (``app/dynamics/base_parameters.py``): their
expressions in the standard parameters and values for the arm, the count, and which standard
parameters are identifiable alone, only in combinations, or not at all; ``--json`` answers
``{"standard": [names], "base": [{"name", "expression", "value", …}], "count": N, …}``.
``excite`` optimises a periodic exciting trajectory (``app/dynamics/excitation.py``),
``identify`` estimates the base parameters from measured (q, q̇, q̈, τ) by least squares
(``app/dynamics/identification.py``). ``codegen --regressor`` prints the base regressor
Y_B(q, q̇, q̈), F = Y_B β, and ``codegen --regrouped`` F with the base parameters as
constants (``app/analysis/regressor_code.py``). ``app/cli.py`` registers them; bad input is a
FieldError naming its field, as everywhere in the CLI.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from app.command_input import InputError, arm_of, read_json
from app.dynamics.arm import Arm
from app.dynamics.excitation import excite
from app.dynamics.identification import identify, measurements
from app.dynamics.regressor import DRIVES, check_drives
from app.dynamics.regrouping import regressor_summary

DRIVES_HELP = ("the drive's columns: arm (a joint's rotor J_a and friction b, f where the arm "
               "has them, the default), all (every joint), none (the links' parameters only)")


def add_drives(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--drives", default="arm", choices=list(DRIVES), help=DRIVES_HELP)


def add_parsers(sub: Any, add_arm: Any) -> None:
    """The ``regressor`` subcommand's arguments."""
    p = sub.add_parser("regressor", help="base parameters: what joint torques identify, "
                                         "F = Y(q, qd, qdd) pi (docs/identification.md)")
    add_arm(p)
    add_drives(p)
    p.add_argument("--basis", default="pseudo-inertia", choices=["pseudo-inertia", "inertia"],
                   help="the standard parameters: the paper's pseudo-inertia entries Jxx1 ... "
                        "m1 (default) or Khalil's inertia tensor XX1 ... M1")
    p.add_argument("--json", action="store_true",
                   help='print {"standard", "base": [{"name", "expression", "value"}], "count"}')
    _add_identify_parser(sub, add_arm)
    _add_excite_parser(sub, add_arm)


def _add_identify_parser(sub: Any, add_arm: Any) -> None:
    p = sub.add_parser("identify", help="the base parameters identified from measured torques "
                                        "by least squares (docs/identification.md)")
    add_arm(p)
    p.add_argument("--samples", required=True,
                   help='JSON file {"q": [[...]], "qd": .., "qdd": .., "tau": ..} (N rows of '
                        'n values)')
    add_drives(p)
    p.add_argument("--weighted", action="store_true",
                   help="weight each joint's rows by its residual standard deviation")
    p.add_argument("--basis", default="pseudo-inertia", choices=["pseudo-inertia", "inertia"],
                   help="base parameters over Jxx1 ... m1 (default) or Khalil's XX1 ... M1 "
                        "(the beta of codegen --regrouped --beta-inputs)")
    p.add_argument("--json", action="store_true",
                   help='print {"base": [{"name", "estimate", "std", ...}], "count", ...}')


def _add_excite_parser(sub: Any, add_arm: Any) -> None:
    p = sub.add_parser("excite", help="an exciting trajectory for identification: periodic "
                                      "Fourier series of least cond(W_B) within the bounds")
    add_arm(p)
    p.add_argument("--duration", type=float, default=10.0, help="the period T, s (default 10)")
    p.add_argument("--harmonics", type=int, default=5, help="harmonics per joint (default 5)")
    p.add_argument("--velocity", type=float, default=1.0,
                   help="bound on |qd_i|, rad/s or m/s (default 1)")
    p.add_argument("--acceleration", type=float, default=1.0,
                   help="bound on |qdd_i|, rad/s^2 or m/s^2 (default 1)")
    p.add_argument("--samples", type=int, default=500,
                   help="samples over the period in the answer (default 500)")
    p.add_argument("--seed", type=int, default=0, help="the random candidates' seed")
    p.add_argument("--write", help='write the samples {"q", "qd", "qdd"} to this JSON file '
                                   "(the samples file of termscope evaluate)")
    add_drives(p)
    p.add_argument("--json", action="store_true",
                   help='print {"condition_number", "coefficients", "t", "q", "qd", "qdd", ...}')


def cmd_excite(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    if not 2 <= args.samples <= 100_000:
        raise InputError(("samples",), "from 2 to 100000 samples")
    result = excite(arm, period=args.duration, harmonics=args.harmonics,
                    velocity=args.velocity, acceleration=args.acceleration,
                    drives=check_drives(args.drives), seed=args.seed)  # type: ignore[arg-type]
    answer = {"arm": arm.name, **result.as_dict(args.samples)}
    if args.write:
        try:
            Path(args.write).write_text(json.dumps({key: answer[key]
                                                    for key in ("q", "qd", "qdd")}))
        except OSError as error:
            raise InputError(("write",), f"cannot write {args.write}: {error}") from None
    return answer


def print_excite(result: dict[str, Any]) -> None:
    print(f"{result['arm']}: exciting trajectory, period {result['period']:g} s, "
          f"{result['harmonics']} harmonics per joint; cond(W_B) of the "
          f"{result['base_count']} base parameters {result['condition_number']:.4g} "
          f"(best random start {result['initial_condition_number']:.4g})")
    print("q_i(t) = q0_i + sum_l [a_il sin(l w t) - b_il cos(l w t)] / (l w), w = 2 pi / T")
    coefficients = result["coefficients"]
    for i, (q0, a, b) in enumerate(zip(coefficients["q0"], coefficients["a"],
                                       coefficients["b"]), 1):
        print(f"  joint {i}: q0 {q0:.4g}; a " + ", ".join(f"{x:.4g}" for x in a)
              + "; b " + ", ".join(f"{x:.4g}" for x in b))


class _BetaInputs(argparse.Action):
    """``--beta-inputs``: sets ``beta_inputs`` and implies ``--regrouped``."""

    def __call__(self, parser: Any, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        namespace.beta_inputs = True
        if namespace.regressor is None:
            namespace.regressor = "regrouped"


def add_codegen_options(parser: argparse.ArgumentParser) -> None:
    """``codegen``'s ``--regressor`` (and its ``--drives``)."""
    parser.add_argument("--regressor", dest="regressor", action="store_const",
                        const="regressor", default=None,
                        help="the base regressor Y_B(q, qd, qdd), n x N with F = Y_B beta, "
                             "instead of F")
    parser.add_argument("--regrouped", dest="regressor", action="store_const",
                        const="regrouped",
                        help="F with the base parameters as constants (Khalil's regrouping: "
                             "the fewest operations of the exact F)")
    parser.add_argument("--beta-inputs", dest="beta_inputs", action=_BetaInputs, nargs=0,
                        default=False,
                        help="with --regrouped (implied): the base parameters as a fourth "
                             "argument beta[N], e.g. identified (termscope identify --basis "
                             "inertia), instead of the arm file's values")
    add_drives(parser)


def regressor_answer(arm: Arm, drives: str = "arm", basis: str = "pseudo-inertia"
                     ) -> dict[str, Any]:
    """``termscope regressor``'s answer for ``arm``."""
    return regressor_summary(arm, check_drives(drives), basis)  # type: ignore[arg-type]


def cmd_regressor(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    return regressor_answer(arm, args.drives, args.basis)


def regressor_code_answer(arm: Arm, args: argparse.Namespace) -> dict[str, Any]:
    """``termscope codegen --regressor``'s answer (refusing the options of F's code)."""
    from app.analysis.regressor_code import (  # sympy: at use (cli start-up)
        generate_regressor,
        generate_regrouped,
    )

    which = args.regressor  # "regressor" or "regrouped"
    for option in ("function", "threshold", "error"):
        if getattr(args, option, None) is not None:
            what = "base regressor" if which == "regressor" else "F"
            raise InputError((which,), f"--{which} generates the exact {what}: give "
                                                f"it without --{option}")
    drives = check_drives(args.drives)
    if which == "regressor":
        if getattr(args, "beta_inputs", False):
            raise InputError(("beta_inputs",), "--beta-inputs is for --regrouped: "
                                                        "the regressor has no parameters")
        return generate_regressor(arm, lang=args.lang, drives=drives).as_dict()  # type: ignore[arg-type]
    return generate_regrouped(arm, lang=args.lang, drives=drives,  # type: ignore[arg-type]
                              inputs=getattr(args, "beta_inputs", False)).as_dict()


def cmd_identify(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    q, qd, qdd, tau = measurements(arm, read_json(args.samples, "samples"))
    result = identify(arm, q, qd, qdd, tau, check_drives(args.drives),  # type: ignore[arg-type]
                      weighted=args.weighted, basis=args.basis)
    return {"arm": arm.name, **result.as_dict()}


def print_identify(result: dict[str, Any]) -> None:
    print(f"{result['arm']}: {result['count']} base parameters from {result['states']} states"
          f"{' (weighted)' if result['weighted'] else ''}; cond(W_B) = "
          f"{result['condition_number']:.3g}; residual RMS per joint: "
          + ", ".join(f"{x:.3g}" for x in result["residual_rms"]))
    for entry in result["base"]:
        relative = entry["relative_std_percent"]
        spread = f"{relative:.2g} %" if relative is not None else "-"
        print(f"  {entry['name']:10s} {entry['estimate']:12.6g}  std {entry['std']:.2g} "
              f"({spread})   arm file {entry['arm_value']:.6g}")


def print_regressor(result: dict[str, Any]) -> None:
    ident = result["identifiable"]
    test = result["rank_test"]
    print(f"{result['arm']}: {result['count']} base parameters of {len(result['standard'])} "
          f"standard (drives: {result['drives']}; rank test over {test['states']} random "
          f"states, kept >= {test['smallest_kept']:.2g} vs dropped <= "
          f"{test['largest_dropped']:.2g})")
    for label, key in (("identifiable alone", "alone"),
                       ("only in combinations", "only_in_combinations"),
                       ("unidentifiable (no effect)", "unidentifiable")):
        print(f"{label} ({len(ident[key])}): {', '.join(ident[key]) or '-'}")
    rules = result["regrouping_rules"]
    print(f"Khalil's closed-form rules account for {rules['explained']} of the "
          f"{rules['null_space']} combinations without effect (the rest: special geometry, "
          "found by the QR)" if rules["explained"] < rules["null_space"] else
          f"Khalil's closed-form rules account for all {rules['null_space']} combinations "
          "without effect")
    print("base parameters (= expression; value for this arm):")
    for entry in result["base"]:
        print(f"  {entry['name']} = {entry['expression']}   [{entry['value']:.6g}]")


COMMANDS = {"regressor": cmd_regressor, "identify": cmd_identify, "excite": cmd_excite}
PRINTERS = {"regressor": print_regressor, "identify": print_identify, "excite": print_excite}
