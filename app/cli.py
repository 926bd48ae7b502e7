"""The ``termscope`` command line: each command calls one core function and prints its result.

Bad input (an arm file, samples, a motion: a FieldError) exits with status 2 and one line naming
the field. Any other exception is a bug: exit status 1 and one line with an error id; the
traceback is written to ``termscope-<id>.log`` in the temporary folder.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import traceback
import uuid
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import yaml

from app import cli_regressor, control_commands
from app.arm_files import arm_document
from app.command_input import InputError, arm_of, read_json
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.dynamics.paper import paper_applies, paper_check
from app.dynamics.summary import describe_model
from app.dynamics.vocabulary import count_row_label
from app.dynamics.zeros import classify_zeros, zero_names

COMMANDS: dict[str, Callable[[argparse.Namespace], Any]] = {}


def command(name: str):
    def register(function):
        COMMANDS[name] = function
        return function
    return register


def _mode(args: argparse.Namespace) -> str:
    return "symbolic" if args.symbolic else "numeric"


@command("convert")
def cmd_convert(args: argparse.Namespace) -> dict[str, Any]:
    return arm_document(arm_of(args))


def _print_convert(result: dict[str, Any]) -> None:
    sys.stdout.write(yaml.safe_dump(result, sort_keys=False, allow_unicode=True))


@command("derive")
def cmd_derive(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    start = time.perf_counter()
    model = derive(arm, _mode(args))
    # the text output does not show the expanded F_i: they are built for --json only
    summary = describe_model(model, forces=args.json)
    summary["seconds_with_analysis"] = round(time.perf_counter() - start, 4)
    return summary


def _print_derive(result: dict[str, Any]) -> None:
    print(f"{result['arm']} ({result['joint_types']}, {result['mode']}): derived in "
          f"{result['seconds']} s, {result['representation']} "
          f"({result['representation_reason']})")
    for name, entry in result["functions"].items():
        ops = entry["ops"]["cse"]
        if entry["zero"]:
            print(f"  {name} = 0   [{entry['class']}] {entry['reason']}")
        else:
            print(f"  {name} = {entry['expression']}   "
                  f"[{ops['mul']} mul, {ops['add']} add, {ops['trig']} trig after CSE]")
    total = result["F_ops"]["all"]
    expanded = total["expanded"] if total["expanded"] is not None else "not expanded"
    print(f"F (all joints): expanded {expanded}, after CSE {total['cse']}")


@command("zeros")
def cmd_zeros(args: argparse.Namespace) -> dict[str, Any]:
    model = derive(arm_of(args), _mode(args))
    info = classify_zeros(model)
    names = zero_names(info)
    result: dict[str, Any] = {
        "zero": names, "reasons": {name: info[name].reason for name in names},
        "classes": {name: info[name].kind for name in names},
        "rests_on": {name: list(info[name].rests_on) for name in names}}
    if getattr(args, "paper", False):
        if not paper_applies(model.arm.joint_types):
            raise InputError(("paper",), "the paper's list (§4) is of the Stanford arm's "
                                         "functions: an RRPRRR arm")
        result["paper"] = paper_check(names)
    return result


def _print_zeros(result: dict[str, Any]) -> None:
    paper = result.get("paper")
    listed = set(paper["found"]) if paper else set()
    print(f"{len(result['zero'])} functions are identically zero:")
    for name in result["zero"]:
        mark = "  [paper §4]" if name in listed else ""
        print(f"  {name}: {result['reasons'][name]}{mark}")
    if paper:
        print(f"the paper's §4 lists {paper['listed']} zero functions of the Stanford arm: "
              f"{len(paper['found'])} found"
              + (f", not found: {', '.join(paper['missing'])}" if paper["missing"] else ""))


@command("evaluate")
def cmd_evaluate(args: argparse.Namespace) -> dict[str, Any]:
    arm = arm_of(args)
    samples = read_json(args.samples, "samples")
    if not isinstance(samples, dict):
        raise InputError(("samples",), "expected an object with q, qd and qdd")
    for key in ("q", "qd", "qdd"):
        if key not in samples:
            raise InputError(("samples", key), "missing")
    unknown = set(samples) - {"q", "qd", "qdd"}
    if unknown:
        raise InputError(("samples", sorted(unknown)[0]), "unknown field")
    model = derive(arm, "numeric")
    return evaluate(model, samples["q"], samples["qd"], samples["qdd"]).as_lists()


def _trajectory(args: argparse.Namespace, arm, *, required: bool = False):
    """The motion (--motion M.json) or workspace samples (--workspace [W.json]) asked for."""
    from app.analysis.motion import parse_motion, sample_motion, workspace_samples

    if getattr(args, "motion", None):
        return sample_motion(arm, parse_motion(read_json(args.motion, "motion")))
    if getattr(args, "workspace", None) is not None:
        spec = read_json(args.workspace, "workspace") if args.workspace else None
        return workspace_samples(arm, spec)
    if required:
        raise InputError(("motion",), "give --motion M.json or --workspace")
    return None


def _workspace(args: argparse.Namespace, arm):
    from app.analysis.motion import workspace_samples

    spec = read_json(args.workspace, "workspace") if getattr(args, "workspace", None) else None
    return workspace_samples(arm, spec)


def _box(args: argparse.Namespace, arm):
    """The box an error is searched over: the workspace's (--workspace [W.json], the default),
    or None along a motion (--motion)."""
    from app.analysis.error_bound import workspace_box

    if getattr(args, "motion", None):
        return None
    spec = read_json(args.workspace, "workspace") if getattr(args, "workspace", None) else None
    return workspace_box(arm, spec)


def _locked_arm(args: argparse.Namespace):
    from app.analysis.lock import lock_joints, parse_lock_text

    arm = arm_of(args)
    if getattr(args, "lock", None):
        arm = lock_joints(arm, parse_lock_text(args.lock))
    return arm


@command("significance")
def cmd_significance(args: argparse.Namespace) -> dict[str, Any]:
    from app.analysis.report import significance_report

    arm = _locked_arm(args)
    trajectory = _trajectory(args, arm, required=True)
    model = derive(arm, "numeric")
    workspace = _workspace(args, arm) if args.threshold is not None else None
    # the box search only when asked for (--workspace): along the motion it is the samples'
    box = (_box(argparse.Namespace(workspace=args.workspace), arm)
           if workspace is not None and args.workspace is not None else None)
    return significance_report(model, trajectory, threshold=args.threshold, workspace=workspace,
                               box=box)


def _print_significance(result: dict[str, Any]) -> None:
    print("share of each kind, joints weighted by load (sum of RMS over joints / sum of all "
          "RMS; docs/significance.md):")
    absent = result.get("absent_kinds") or []
    for kind, share in result["totals"].items():
        if kind not in absent:  # 0 by construction: named apart below
            print(f"  {kind:18s} {share:6.1%}")
    if absent:
        print(f"  not in this arm (no term of the kind): {', '.join(absent)}")
    print("per joint: reference R_i, and RMS of each kind:")
    for force in result["forces"]:
        rms = ", ".join(f"{k} {v:.3g}" for k, v in force["kind_rms"].items())
        print(f"  F{force['joint']}: R = {force['reference']:.3g} {force['unit']} "
              f"({force['reference_kind']}); {rms}")
    print("most significant terms (share = peak |term| / R_i; of peak F = peak |term| / "
          "peak |F_i|, the threshold criterion):")
    for entry in result["ranking"][:15]:
        print(f"  F{entry['joint']}: {entry['label']:18s} {entry['kind']:18s} "
              f"{entry['share']:7.1%}  of peak F {entry['of_peak_F']:7.1%}")
    simplified = result.get("simplified")
    if simplified:
        print(f"threshold {result['threshold']}: kept {len(simplified['kept'])} terms, "
              f"dropped {len(simplified['dropped'])}; {_ops_words(simplified['ops'])}")
        for name, acc in simplified["accuracy"]["motion"].items():
            print(f"  {name}: max error {acc['max']:.2%} of peak, rms {acc['rms']:.2%}")
        print(f"  {_error_line(simplified['error'])}")
    for warning in result.get("warnings") or []:
        print(f"warning: {warning}")


def _bound_text(values: list[float]) -> str:
    return f"{values[0]:g}" if len(set(values)) == 1 else str(values)


def _error_line(error: dict[str, Any], name: str | None = None) -> str:
    """One line: the worst error, where, and over what (docs/significance.md)."""
    box = error["box"]
    if box.get("along") == "motion":
        where = f"along the motion ({box['samples']} samples)"
    else:
        where = (f"over the box q in limits, |qd| <= {_bound_text(box['velocity'])}, |qdd| <= "
                 f"{_bound_text(box['acceleration'])} (searched from {box['samples']} samples, "
                 f"{box['starts']} local searches per output)")
    what = f"max |{name}|" if name else f"max |F_{error['joint']}| (joint {error['joint']})"
    bound = (f"; proven bound {error['bound']:.2%} (monomial by monomial)"
             if error.get("bound") is not None else "")
    return f"worst error {error['worst']:.2%} of {what} {where}{bound}"


@command("simplify")
def cmd_simplify(args: argparse.Namespace) -> dict[str, Any]:
    from app.analysis.simplify import simplify_report

    arm = _locked_arm(args)
    samples = _trajectory(args, arm, required=True)
    return simplify_report(derive(arm, "numeric"), args.function, samples, args.accuracy,
                           box=_box(args, arm))


def _print_simplify(result: dict[str, Any]) -> None:
    entries = [result] if "function" in result else list(result["functions"].values())
    for entry in entries:
        acc = entry["accuracy"]
        print(f"{entry['function']}: {entry['monomials']['kept']} of "
              f"{entry['monomials']['exact']} monomials, accuracy "
              f"{acc['relative_to_peak']:.1%} (worst pointwise error "
              f"{acc['worst_pointwise_relative_error']:.1%}); ops {entry['ops']['exact']} -> "
              f"{entry['ops']['simplified']}")
        print(f"  = {entry['simplified']}")
    if "functions" in result:
        print(f"F: {_ops_words(result['ops'])}")
    print(_error_line(result["error"], result.get("function")))


@command("codegen")
def cmd_codegen(args: argparse.Namespace) -> dict[str, Any]:
    from app.analysis.choose import choose_by_error
    from app.analysis.codegen import generate
    from app.analysis.simplify import simplified_code

    arm = _locked_arm(args)
    if getattr(args, "regressor", False):  # the base regressor Y_B instead of F
        return cli_regressor.regressor_code_answer(arm, args)
    model = derive(arm, "numeric")
    description = f"locked {args.lock}" if getattr(args, "lock", None) else ""
    choice = None
    if args.error is not None:
        if args.threshold is not None or args.function:
            raise InputError(("error",), "--error chooses the threshold: give it without "
                                         "--threshold and --function")
        samples = _trajectory(args, arm) or _workspace(args, arm)
        choice = choose_by_error(model, samples, _box(args, arm), args.error)
        code = simplified_code(model, samples, choice.chosen.threshold, lang=args.lang,
                               description=description, reduced=choice.chosen.reduced,
                               error=choice.chosen.error)
    elif args.threshold is not None and not args.function:
        samples = _trajectory(args, arm) or _workspace(args, arm)
        code = simplified_code(model, samples, args.threshold, lang=args.lang,
                               description=description, box=_box(args, arm))
    else:
        code = generate(model, lang=args.lang, function=args.function, description=description)
    result = {"code": code.code, "ops": code.ops, "lang": code.language,
              "outputs": code.outputs, "form": code.form, "alternatives": code.alternatives,
              "error": code.error, "note": code.note}
    if choice is not None:
        result["choice"] = choice.as_dict()
    return result


def _print_codegen(result: dict[str, Any]) -> None:
    sys.stdout.write(result["code"])


PRINTERS = {"convert": _print_convert, "derive": _print_derive, "zeros": _print_zeros,
            "significance": _print_significance, "simplify": _print_simplify,
            "codegen": _print_codegen}
COMMANDS.update(control_commands.COMMANDS)  # forward, simulate
COMMANDS.update(cli_regressor.COMMANDS)  # regressor
PRINTERS.update(cli_regressor.PRINTERS)
PRINTERS.update(control_commands.PRINTERS)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="termscope", description=(
        "Robot-arm dynamics after Bejczy & Paul, 'Simplified Robot Arm Dynamics for Control'."))
    sub = parser.add_subparsers(dest="command", required=True)
    arm_help = ("an arm file (YAML, JSON or URDF) or the name of one in arms/, e.g. stanford")

    def add_arm(p: argparse.ArgumentParser) -> None:
        p.add_argument("arm", help=arm_help)
        p.add_argument("--base", help="URDF: the link the chain starts at (default the root)")
        p.add_argument("--tip", help="URDF: the link the chain ends at (needed where movable "
                                     "joints branch, e.g. a gripper's fingers)")

    p = sub.add_parser("convert", help="print the arm file (YAML) of an arm, e.g. of a URDF")
    add_arm(p)
    p.add_argument("--json", action="store_true", help="JSON instead of YAML")
    for name, text in (("derive", "every function with its expression, zero class and op counts"),
                       ("zeros", "the functions that are identically zero, with the reason")):
        p = sub.add_parser(name, help=text)
        add_arm(p)
        p.add_argument("--symbolic", action="store_true",
                       help="every nonzero parameter a symbol (default: the arm's numbers)")
        p.add_argument("--json", action="store_true", help="machine-readable output")
        if name == "zeros":
            p.add_argument("--paper", action="store_true",
                           help="mark the 35 zero functions the paper lists for the Stanford "
                                "arm (§4)")
    p = sub.add_parser("evaluate", help="D_ij, D_ijk, D_i and F along samples")
    add_arm(p)
    p.add_argument("--samples", required=True, help='JSON file {"q": [[...]], "qd": .., "qdd": ..}')
    p.add_argument("--json", action="store_true", help="machine-readable output (the default)")
    p = sub.add_parser("significance", help="rank every term of F along a motion")
    add_arm(p)
    p.add_argument("--motion", help="motion JSON file (docs/motions.md); without it, the "
                                    "ranking is over the workspace")
    p.add_argument("--threshold", type=float, default=None,
                   help="simplified model keeping terms of share >= this")
    p.add_argument("--workspace", nargs="?", const="", default=None,
                   help="workspace JSON for the accuracy over the workspace (default samples)")
    p.add_argument("--lock", help="lock joints, e.g. 4=0,5=0,6=0")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("simplify", help="drop insignificant monomials inside functions")
    add_arm(p)
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--motion", help="motion JSON file")
    group.add_argument("--workspace", nargs="?", const="", default=None,
                       help="random samples over the workspace (optional JSON spec)")
    p.add_argument("--function", help="one function, e.g. D11 (default: every one)")
    p.add_argument("--accuracy", type=float, default=0.95)
    p.add_argument("--lock", help="lock joints, e.g. 4=0,5=0,6=0")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("codegen", help="code for F or one function, fewest operations")
    add_arm(p)
    p.add_argument("--lock", help="lock joints, e.g. 4=0,5=0,6=0")
    p.add_argument("--lang", default="c", choices=["c", "python", "latex", "matlab"])
    p.add_argument("--threshold", type=float, default=None,
                   help="keep only terms of share >= this (over --motion or the workspace)")
    p.add_argument("--motion", help="motion JSON for --threshold (default: the workspace)")
    p.add_argument("--workspace", nargs="?", const="", default=None,
                   help="workspace JSON: the samples for --threshold and the box the error is "
                        "searched over (default: docs/motions.md's defaults)")
    p.add_argument("--function", help="one D function, e.g. D11")
    p.add_argument("--error", type=float, default=None,
                   help="the fewest-operation threshold model whose worst error over the box "
                        "(--workspace) is at most this, e.g. 0.01")
    p.add_argument("--ops", action="store_true",
                   help='print only {"mul", "add", "trig"} of the generated code')
    p.add_argument("--json", action="store_true",
                   help='print {"code", "lang", "ops", "outputs", "error"} (and "choice")')
    cli_regressor.add_codegen_options(p)
    control_commands.add_parsers(sub, add_arm)
    cli_regressor.add_parsers(sub, add_arm)
    p = sub.add_parser("serve", help="start the web app")
    p.add_argument("--host", default=None)
    p.add_argument("--port", type=int, default=None)
    p.add_argument("--processes", type=int, default=1, metavar="N",
                   help="N HTTP processes on the one port (gunicorn's); more than "
                        "one needs TERMSCOPE_REDIS_URL (the job board) and serves the 3D "
                        "view from `termscope view` (docs/deployment.md)")
    p = sub.add_parser("view", help="serve only the 3D view (/api/view/, /viser/), for a "
                                    "server run with TERMSCOPE_VIEW=0 behind a proxy; "
                                    "docs/deployment.md, section 3")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=8001)
    p = sub.add_parser("worker", help="derive on the RQ queue of TERMSCOPE_REDIS_URL (for "
                                      "servers with TERMSCOPE_JOB_QUEUE=rq)")
    p.add_argument("--burst", action="store_true", help="stop when the queue is empty")
    return parser




def _worker(args: argparse.Namespace) -> int:
    from app.web.worker import worker

    return worker(burst=args.burst)


def _serve(args: argparse.Namespace) -> int:
    from app.server import StartupError, serve

    try:
        serve(host=args.host, port=args.port, processes=args.processes)
    except StartupError as error:  # a bad data folder, database URL or setting: one line
        print(f"termscope serve: {error}", file=sys.stderr)
        return 2
    return 0


def _view(args: argparse.Namespace) -> int:
    from app.server import StartupError, view

    try:
        view(host=args.host, port=args.port)
    except StartupError as error:  # a bad setting (TERMSCOPE_NODE, TERMSCOPE_VIEW_*): one line
        print(f"termscope view: {error}", file=sys.stderr)
        return 2
    return 0


def _ops_words(ops: dict[str, Any]) -> str:
    """The generated code's counts (mul/add/trig) under the vocabulary's row names, as the page
    and the report show them: the exact F in its cheaper form, the exact closed form when that
    is Newton–Euler, the simplified model."""
    shown = ["exact", *(["exact_closed_form"] if ops.get("exact_form") == "rnea"
                        and ops.get("exact_closed_form") else []), "simplified"]
    words = [f"{count_row_label(which, ops.get('exact_form'))} {ops[which]['mul']}/"
             f"{ops[which]['add']}/{ops[which]['trig']}" for which in shown]
    return "generated code, mul/add/trig: " + "; ".join(words)


def internal_error(error: Exception) -> str:
    """One line for an internal error: its id, what it was, where its traceback went."""
    error_id = uuid.uuid4().hex[:12]
    first_line = (str(error).splitlines() or [""])[0]
    text = f"internal error {error_id}: {type(error).__name__}: {first_line}"
    log = Path(tempfile.gettempdir()) / f"termscope-{error_id}.log"
    try:
        log.write_text("".join(traceback.format_exception(error)), encoding="utf-8")
    except OSError:
        return text
    return f"{text} (traceback in {log})"


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "serve":
        return _serve(args)
    if args.command == "worker":
        return _worker(args)
    if args.command == "view":
        return _view(args)
    try:
        result = COMMANDS[args.command](args)
    except FieldError as error:  # ArmError, SampleError, MotionError, ...: bad input
        print(f"termscope: {error}", file=sys.stderr)
        return 2
    except Exception as error:  # a bug, not the input: say so, with an id to find it by
        print(f"termscope: {internal_error(error)}", file=sys.stderr)
        return 1
    try:
        _print_result(args, result)
    except BrokenPipeError:  # `termscope zeros ... | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return 0


def _plain(value: Any) -> Any:
    """A number array of a result (a significance report's series, t and q: numpy arrays,
    known by their methods so that the CLI starts without numpy) as JSON lists, to 10
    decimals."""
    if hasattr(value, "round") and hasattr(value, "tolist"):
        return value.round(10).tolist()
    raise TypeError(f"{type(value).__name__} is not JSON")


def _print_result(args: argparse.Namespace, result: Any) -> None:
    if args.command == "codegen" and args.ops:
        json.dump(result["ops"], sys.stdout)
        sys.stdout.write("\n")
    elif getattr(args, "json", False) or args.command not in PRINTERS:
        json.dump(result, sys.stdout, indent=None if args.command == "evaluate"
                  or args.command in control_commands.COMPACT else 1, default=_plain)
        sys.stdout.write("\n")
    else:
        PRINTERS[args.command](result)
    sys.stdout.flush()


if __name__ == "__main__":
    sys.exit(main())
