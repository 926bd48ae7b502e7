"""A saved report's control result: the trade-off of a sweep of ε (the Control tab's), drawn
by the page's own builders (``static/js/control-plots.js``, inlined with the other plot
modules) and listed in a table.

What the page saves (``results.control``): the sweep's ``rows`` (ε, mul, add, trig, max, rms,
clipped, no_feedback), ``t`` and the chosen model's ``error`` per joint, ``chosen`` (its row),
the ``controller`` (law, ω_n, ζ) and ``keep_inertia``. Every number is checked finite or
null; anything else in a stored value is left out, never an error (a report always opens).
"""

from __future__ import annotations

import math
from typing import Any

ROW_NUMBERS = ("threshold", "max", "rms")
ROW_COUNTS = ("mul", "add", "trig", "clipped", "no_feedback")


def _number(value: Any) -> float | None:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    return float(value) if ok else None


def _count(value: Any) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) else 0


def control_data(control: Any) -> dict[str, Any] | None:
    """The report's control data as control-plots.js reads it, or None when there is none."""
    if not isinstance(control, dict) or not isinstance(control.get("rows"), list):
        return None
    rows = [{**{k: _number(r.get(k)) for k in ROW_NUMBERS}, **{k: _count(r.get(k))
                                                                for k in ROW_COUNTS}}
            for r in control["rows"] if isinstance(r, dict)]
    if not rows:
        return None
    chosen = control.get("chosen")
    chosen = chosen if isinstance(chosen, int) and 0 <= chosen < len(rows) else 0
    t = [_number(x) for x in control.get("t") or [] if _number(x) is not None]
    error = [[_number(x) for x in row] for row in control.get("error") or []
             if isinstance(row, list)]
    law = control.get("controller") if isinstance(control.get("controller"), dict) else {}
    return {"rows": rows, "chosen": chosen, "t": t, "error": error[:len(t)],
            "controller": {"law": str(law.get("law", "")), "omega": _number(law.get("omega")),
                           "zeta": _number(law.get("zeta"))},
            "keep_inertia": control.get("keep_inertia")
            if control.get("keep_inertia") in ("diagonal", "all") else None}


def control_boxes(data: dict[str, Any]) -> list[dict[str, str]]:
    """The plot containers of the control data."""
    boxes = [{"id": "plot-control-tradeoff",
              "label": "tracking error against the controller model's operations"}]
    if data["t"] and data["error"]:
        boxes.append({"id": "plot-control-error", "label": "the chosen model's tracking error"})
    return boxes
