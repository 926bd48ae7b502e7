"""The ``termscope`` command line: each command calls one core function and prints its result.

Bad input (an arm file, samples, a motion) exits with status 2 and one line naming the field.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from app.dynamics.arm import ArmError, load_arm
from app.dynamics.evaluate import SampleError, evaluate
from app.dynamics.model import derive
from app.dynamics.summary import describe_model
from app.dynamics.zeros import classify_zeros, zero_names

COMMANDS: dict[str, Callable[[argparse.Namespace], Any]] = {}


class InputError(ValueError):
    """Bad command-line input; the message names the field."""


def command(name: str):
    def register(function):
        COMMANDS[name] = function
        return function
    return register


def _mode(args: argparse.Namespace) -> str:
    return "symbolic" if args.symbolic else "numeric"


def read_json(path: str, what: str) -> Any:
    """A JSON document from a file, or InputError naming ``what``."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{what}: no file {path!r}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"{what}: {path} is not JSON: {error}") from None


@command("derive")
def cmd_derive(args: argparse.Namespace) -> dict[str, Any]:
    arm = load_arm(args.arm)
    start = time.perf_counter()
    model = derive(arm, _mode(args))
    summary = describe_model(model)
    summary["seconds_with_analysis"] = round(time.perf_counter() - start, 4)
    return summary


def _print_derive(result: dict[str, Any]) -> None:
    print(f"{result['arm']} ({result['joint_types']}, {result['mode']}): derived in "
          f"{result['seconds']} s")
    for name, entry in result["functions"].items():
        ops = entry["ops"]["cse"]
        if entry["zero"]:
            print(f"  {name} = 0   [{entry['class']}] {entry['reason']}")
        else:
            print(f"  {name} = {entry['expression']}   "
                  f"[{ops['mul']} mul, {ops['add']} add, {ops['trig']} trig after CSE]")
    total = result["F_ops"]["all"]
    print(f"F (all joints): expanded {total['expanded']}, after CSE {total['cse']}")


@command("zeros")
def cmd_zeros(args: argparse.Namespace) -> dict[str, Any]:
    model = derive(load_arm(args.arm), _mode(args))
    info = classify_zeros(model)
    names = zero_names(info)
    return {"zero": names, "reasons": {name: info[name].reason for name in names},
            "classes": {name: info[name].kind for name in names}}


def _print_zeros(result: dict[str, Any]) -> None:
    print(f"{len(result['zero'])} functions are identically zero:")
    for name in result["zero"]:
        print(f"  {name}: {result['reasons'][name]}")


@command("evaluate")
def cmd_evaluate(args: argparse.Namespace) -> dict[str, Any]:
    arm = load_arm(args.arm)
    samples = read_json(args.samples, "samples")
    if not isinstance(samples, dict):
        raise InputError("samples: expected an object with q, qd and qdd")
    for key in ("q", "qd", "qdd"):
        if key not in samples:
            raise InputError(f"samples.{key}: missing")
    unknown = set(samples) - {"q", "qd", "qdd"}
    if unknown:
        raise InputError(f"samples.{sorted(unknown)[0]}: unknown field")
    model = derive(arm, "numeric")
    return evaluate(model, samples["q"], samples["qd"], samples["qdd"]).as_lists()


PRINTERS = {"derive": _print_derive, "zeros": _print_zeros}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="termscope", description=(
        "Robot-arm dynamics after Bejczy & Paul, 'Simplified Robot Arm Dynamics for Control'."))
    sub = parser.add_subparsers(dest="command", required=True)
    arm_help = "an arm file (YAML or JSON) or the name of one in arms/, e.g. stanford"
    for name, text in (("derive", "every function with its expression, zero class and op counts"),
                       ("zeros", "the functions that are identically zero, with the reason")):
        p = sub.add_parser(name, help=text)
        p.add_argument("arm", help=arm_help)
        p.add_argument("--symbolic", action="store_true",
                       help="every nonzero parameter a symbol (default: the arm's numbers)")
        p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("evaluate", help="D_ij, D_ijk, D_i and F along samples")
    p.add_argument("arm", help=arm_help)
    p.add_argument("--samples", required=True, help='JSON file {"q": [[...]], "qd": .., "qdd": ..}')
    p.add_argument("--json", action="store_true", help="machine-readable output (the default)")
    p = sub.add_parser("serve", help="start the web app")
    p.add_argument("--host", default=None)
    p.add_argument("--port", type=int, default=None)
    return parser


def _serve(args: argparse.Namespace) -> int:
    from app.web.serve import serve

    serve(host=args.host, port=args.port)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "serve":
        return _serve(args)
    try:
        result = COMMANDS[args.command](args)
    except (ArmError, SampleError, InputError) as error:
        print(f"termscope: {error}", file=sys.stderr)
        return 2
    if getattr(args, "json", False) or args.command not in PRINTERS:
        json.dump(result, sys.stdout, indent=None if args.command == "evaluate" else 1)
        sys.stdout.write("\n")
    else:
        PRINTERS[args.command](result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
