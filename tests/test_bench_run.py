"""``python -m benchmarks.run``: --help lists every area with what it measures, without running
any; an unknown area is exit 2 with the areas there are."""

from __future__ import annotations

import pytest

from benchmarks import run


def test_help_lists_every_area_and_runs_none(capsys) -> None:
    with pytest.raises(SystemExit) as ended:
        run.main(["--help"])
    assert ended.value.code == 0
    printed = capsys.readouterr().out
    for area in run.bench_modules():
        line = next(line for line in printed.splitlines() if line.split()[:1] == [area])
        assert len(line.split()) > 2, f"no summary for {area}: {line!r}"
    assert "-- bench_" not in printed  # nothing ran


def test_an_unknown_area_is_exit_2_naming_the_areas(capsys) -> None:
    assert run.main(["nope"]) == 2
    assert "bench_nope.py" in capsys.readouterr().err
