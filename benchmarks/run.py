"""Run every benchmark module: ``python -m benchmarks.run [area ...]``.

Discovers ``benchmarks/bench_*.py`` and calls each module's ``main()`` in name order; naming
areas (``engine``, ``analysis``) runs only those. A module that raises is reported and the
others still run; the exit status is 1 if any module raised.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import pkgutil
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent


def bench_modules() -> list[str]:
    """Names of the benchmark areas, e.g. ["analysis", "engine"]."""
    return sorted(info.name.removeprefix("bench_") for info in pkgutil.iter_modules([str(PACKAGE)])
                  if info.name.startswith("bench_"))


def _summary(area: str) -> str:
    """The first sentence of ``bench_<area>.py``'s docstring (read, not imported: importing
    some of them starts nothing, but costs seconds)."""
    text = ast.get_docstring(ast.parse((PACKAGE / f"bench_{area}.py").read_text())) or ""
    words, depth = " ".join(text.split("\n\n")[0].split()), 0
    for at, char in enumerate(words):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if depth == 0 and words[at: at + 2] == ". ":
            return words[:at]
    return words.rstrip(".")


class _Areas(argparse.RawDescriptionHelpFormatter):
    """The help's list of areas, read only when the help is printed (a file that does not
    parse then spoils the help, not a run of the other areas)."""

    def add_text(self, text: str | None) -> None:
        if text == "areas:":
            text = "areas:\n" + "\n".join(f"  {area:10s} {_summary(area)}"
                                          for area in bench_modules())
        super().add_text(text)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.run", formatter_class=_Areas,
        description="Run the benchmarks of the areas named (all of them when none is): each "
                    "prints its figures, and PASS/FAIL against its goals.",
        epilog="areas:")
    parser.add_argument("areas", nargs="*", metavar="area", help="a benchmark area (below)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    areas = _parser().parse_args(argv).areas or bench_modules()
    unknown = [area for area in areas if area not in bench_modules()]
    if unknown:
        print(f"benchmarks: no module bench_{unknown[0]}.py (have: {', '.join(bench_modules())})",
              file=sys.stderr)
        return 2
    failed = []
    for area in areas:
        start = time.perf_counter()
        try:
            module = importlib.import_module(f"benchmarks.bench_{area}")
            module.main()
        except Exception:  # report and go on with the other modules
            traceback.print_exc()
            failed.append(area)
        print(f"-- bench_{area}: {time.perf_counter() - start:.1f} s\n", flush=True)
    if failed:
        print(f"benchmarks that raised: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
