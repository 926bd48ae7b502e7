"""Hostile URDFs (tests/hostile_urdf.py) are refused, naming the link or joint at fault, and
with bounded work: through ``app.urdf``'s public function and ``termscope convert``.

A cycle below the root once made the walks loop forever (CPU 100 %, memory growing), so each
call here runs under a guard that fails the test instead: an alarm for the calls in this
process, a timeout and an address-space limit for the CLI's process.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import yourdfpy  # imported now, so that no guard below times its import
from hostile_urdf import CASES

from app.dynamics.arm import ArmError
from app.urdf import MAX_URDF_CHARS, urdf_arm

ROOT = Path(__file__).resolve().parents[1]
GUARD_SECONDS = 5.0
"""Far beyond a refusal's milliseconds: only a loop reaches it."""
CLI_SECONDS = 120.0
"""The CLI's process: its imports take seconds on a loaded machine; a loop never ends."""
CLI_MEMORY = 2 << 30
"""The CLI process's address space (bytes): a convert needs well under 1 GiB."""


class Hung(BaseException):
    """The guarded call did not finish (a BaseException: no ``except Exception`` takes it)."""


@contextmanager
def finishing(seconds: float = GUARD_SECONDS) -> Iterator[None]:
    """Raise :class:`Hung` in the guarded block after ``seconds`` (SIGALRM, main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: object) -> None:
        raise Hung(f"the import did not finish in {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_the_cases_fit_the_apis_limit() -> None:
    assert all(len(text) <= MAX_URDF_CHARS for text, _ in CASES.values())


@pytest.mark.parametrize("case", list(CASES))
def test_hostile_urdf_is_refused_naming_the_fault(case: str) -> None:
    text, message = CASES[case]
    with finishing(), pytest.raises(ArmError) as caught:
        urdf_arm(text)
    assert message in str(caught.value)
    assert caught.value.loc == ("arm",)


def test_the_budget_is_checked_before_yourdfpy_parses(monkeypatch: pytest.MonkeyPatch) -> None:
    """The 9,000-joint chain is refused right after the XML is read: yourdfpy, whose parse
    of it cost seconds, is never called."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("yourdfpy parsed a URDF past the budget")

    monkeypatch.setattr(yourdfpy.URDF, "load", refuse)
    text, message = CASES["9,000-joint chain"]
    with finishing(), pytest.raises(ArmError, match=message):
        urdf_arm(text)


LIMITED_CLI = (f"import resource, runpy, sys; "
               f"resource.setrlimit(resource.RLIMIT_AS, ({CLI_MEMORY}, {CLI_MEMORY})); "
               "sys.argv = ['termscope', *sys.argv[1:]]; "
               "runpy.run_module('app.cli', run_name='__main__')")
"""``python -m app.cli`` within CLI_MEMORY of address space (set by the child itself, not by a
preexec_fn, which is unsafe in a process with threads)."""


@pytest.mark.parametrize("case", list(CASES))
def test_cli_convert_refuses_hostile_urdf(case: str, tmp_path: Path) -> None:
    text, message = CASES[case]
    path = tmp_path / "hostile.urdf"
    path.write_text(text, encoding="utf-8")
    done = subprocess.run([sys.executable, "-c", LIMITED_CLI, "convert", str(path)], cwd=ROOT,
                          capture_output=True, text=True, timeout=CLI_SECONDS)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("termscope: ") and message in done.stderr
    assert done.stdout == ""
