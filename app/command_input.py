"""What every ``termscope`` command reads from its arguments: the arm (a URDF's chain from
--base to --tip when given) and JSON files, each failure an :class:`InputError` naming the
field, so the command line exits 2 with one line (app/cli.py)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from app.arm_files import load_arm
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError


class InputError(FieldError):
    """Bad command-line input at its field (``("samples", "qd")``, ...)."""


def read_json(path: str, what: str) -> Any:
    """A JSON document from a file, or InputError naming ``what``."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError((what,), f"no file {path!r}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise InputError((what,), f"{path} is not JSON: {error}") from None
    except OSError as error:  # a folder, no permission
        raise InputError((what,), f"cannot read {path}: {error}") from None


def arm_of(args: argparse.Namespace) -> Arm:
    """The arm of ``args.arm`` (a URDF's chain from --base to --tip when given)."""
    return load_arm(args.arm, base=getattr(args, "base", None), tip=getattr(args, "tip", None))
