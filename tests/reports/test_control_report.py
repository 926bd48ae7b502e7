"""A saved report's control result (app/reports/control.py): its plots are drawn by the page's
control-plots.js, inlined; what a stored value holds that is not a finite number is left out,
and the report still opens."""

from __future__ import annotations

from app.reports.control import control_data
from app.reports.render import plot_script, render_report

ROWS = [{"threshold": None, "mul": 315, "add": 238, "trig": 10, "max": 1e-11, "rms": 7e-12,
         "clipped": 0, "no_feedback": 0},
        {"threshold": 0.01, "mul": 45, "add": 29, "trig": 5, "max": 4e-4, "rms": 2e-4,
         "clipped": 0, "no_feedback": 4},
        {"threshold": 0.2, "mul": 17, "add": 8, "trig": 5, "max": None, "rms": None,
         "clipped": 3, "no_feedback": 6}]


def test_a_report_with_a_control_result_draws_both_plots() -> None:
    control = {"rows": ROWS, "chosen": 1, "t": [0, 1], "error": [[0, 0], [1e-4, -2e-4]],
               "controller": {"law": "pd", "omega": 20, "zeta": 1}}
    html = render_report({"title": "t", "arm": {"name": "x", "joints": [{"type": "R"}] * 2},
                          "results": {"control": control}})
    assert 'id="plot-control-tradeoff"' in html and 'id="plot-control-error"' in html
    assert "function tradeoffPlot" in plot_script()


def test_stored_values_that_are_not_numbers_are_left_out() -> None:
    data = control_data({"rows": [{**ROWS[1], "max": "1e-3", "mul": True}, "junk"],
                         "chosen": 7, "t": [0, "x", 1], "error": [[1, float("nan")], 5],
                         "keep_inertia": "<script>"})
    assert data["rows"][0]["max"] is None and data["rows"][0]["mul"] == 0
    assert data["chosen"] == 0 and data["t"] == [0.0, 1.0] and data["error"] == [[1.0, None]]
    assert data["keep_inertia"] is None
    assert control_data({"rows": "no"}) is None and control_data(None) is None
