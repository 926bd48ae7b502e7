"""A saved report as one HTML page: arm table, motion in words, zero map, significance tables,
plots, exact and simplified equations (MathML), op counts; with print CSS. It says what the page
says: the mode by its menu label, the distinct-function zero count, the zero map's cells named
as the page names them (D12 in both triangles), angles in degrees, numbers in the page's one
format (:mod:`app.reports.numbers`: 3 significant digits, U+2212 minus, 2.85 × 10⁻⁴, shares and
errors as percentages; the arm's parameters as the editor shows them).

The page is rendered from Jinja2 templates (``app/reports/templates``) with autoescape: every
piece of user text (title, arm name and source, labels, motion) is escaped by the template.
Only the server's own markup is marked safe (``Markup``): MathML from its printers
(``computed``) or built here from escaped labels, the CSS, the plot script (whose hash the CSP
lists) and the plot data as JSON with ``<``, ``>``, ``&`` escaped. The plots are drawn by the
page's own plot code (``static/js/plots.js``, inlined: :func:`plot_script`), so titles, the
vocabulary's colours, units, dashed dropped kinds and the F vs F̂ overlays are the page's; the
names they show are the vocabulary's and the code's, none from the stored body. Plots need
plotly: referenced at ``/vendor/plotly.min.js`` (served by the app from the plotly wheel) or,
with ``plotly_js`` given, inlined so the saved page works on its own.

Kinds of term (paper, §2) and zero classes (Eqs. 5, 6) carry the labels and colours of
:mod:`app.dynamics.vocabulary`, the same as on the page.
"""

from __future__ import annotations

import base64
import hashlib
import json
import logging
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from functools import lru_cache
from html import escape
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape
from markupsafe import Markup

from app.dynamics.vocabulary import (
    KIND_WORDS,
    KINDS,
    MODE_WORDS,
    ZERO_CLASS_WORDS,
    count_row_label,
    ink,
    vocabulary,
)
from app.reports.control import control_boxes, control_data
from app.reports.numbers import fmt, given, pct, term_label

BASE_CSS = """
body{font:14px/1.45 system-ui,sans-serif;margin:2em auto;max-width:70em;padding:0 1em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0 1em} td,th{border:1px solid #ccc;padding:2px 6px}
th{background:#f3f3f3;text-align:left} td.num{text-align:right;font-variant-numeric:tabular-nums}
.meta{color:#666} .zmap td{min-width:3em;height:1.6em;text-align:center;font-size:11px}
.zmap th{background:none;border:0;color:#666;font-weight:normal;font-size:11px;text-align:center}
.legend span{display:inline-block;padding:1px 6px;margin-right:6px;border:1px solid #ccc}
.swatch{display:inline-block;width:.8em;height:.8em;margin-right:.4em;vertical-align:-.05em}
.plot{height:320px;margin:1em 0} .eq{margin:.4em 0;overflow-x:auto} .eq math{font-size:1.05em}
.grid{display:flex;flex-wrap:wrap;gap:1em} pre{white-space:pre-wrap;background:#f7f7f7;padding:.5em}
.eq.wrapped{overflow-x:visible;display:flex;flex-wrap:wrap;column-gap:.5em;padding-left:2em}
.eq .term{margin:.1em 0} .eq.wrapped .term:first-child{margin-left:-2em}
.eq.collected{display:flex;flex-wrap:wrap;align-items:baseline;column-gap:.5em;row-gap:.25em;
 padding-left:2.4em;overflow-x:visible} .eq.collected .lhs{margin-left:-2.4em}
.eq .group{display:inline-flex;flex-wrap:wrap;align-items:baseline;column-gap:.3em;max-width:100%}
.eq .group.wrapped{padding-left:1.6em;box-sizing:border-box}
.eq .group.wrapped>math:first-child{margin-left:-1.6em}
@media print{body{margin:0;max-width:none;font-size:10pt} a{color:inherit;text-decoration:none}
 h2{break-after:avoid} table,.plot,.eq,.zblock{break-inside:avoid} .noprint{display:none}
 .zmap td{-webkit-print-color-adjust:exact;print-color-adjust:exact}
 .eq{overflow:visible} .eq .term{break-inside:avoid} .eq.wrapped,.eq.collected{break-inside:auto}}
"""


def _vocabulary_css() -> str:
    """A fill per zero class (``c-eq5`` ...) and per kind of term (``k-gravity`` ...)."""
    classes = "".join(f".c-{w.id}{{background:{w.colour};color:{ink(w.colour)}}}"
                      for w in ZERO_CLASS_WORDS.values())
    kinds = "".join(f".k-{w.id}{{background:{w.colour}}}" for w in KIND_WORDS.values())
    return f"{classes}\n{kinds}\n"


CSS = BASE_CSS + _vocabulary_css()


def _number(value: Any, digits: int = 3) -> str:
    """The threshold ε as the page prints it (format.js ``epsilon``): integers whole, other
    numbers to ``digits`` significant digits (0.000300000000000002 → 0.0003), plain decimals
    from 10⁻⁴ up, ``%.3g``'s 1e-05 below; anything else as text (plain: the templates escape).
    Every other number of the report is :func:`app.reports.numbers.fmt`'s or ``pct``'s."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    if value == 0:
        return "0"
    if 1e-4 <= abs(value) < 1e6:
        places = digits - 1 - math.floor(math.log10(abs(value)))
        text = f"{round(value, places):.{max(places, 0)}f}"
        text = text.rstrip("0").rstrip(".") if "." in text else text
        return "0" if text in ("-0", "0") else text
    return f"{value:.{digits}g}"


@dataclass(frozen=True)
class Cell:
    """A table cell for ``macros.html``: text, a number (right-aligned) or a kind of term."""

    text: str = ""
    num: bool = False
    kind: Any = None


def _td(value: Any, numeric: bool = False) -> Cell:
    return Cell(fmt(value), True) if numeric else Cell(str(value))


def _pct_td(value: Any) -> Cell:
    """A share or a relative error, as the page prints it: a percentage (95 %)."""
    return Cell(pct(value), True)


def _kind_td(kind: Any) -> Cell:
    """A kind of term by its vocabulary label, after a swatch of its plot colour."""
    word = KIND_WORDS.get(str(kind))
    return Cell(str(kind)) if word is None else Cell(word.label, kind=word)


def degrees(value: Any, show: Callable[[Any], str] = given) -> str:
    """An angle stored in radians, shown in degrees: a given angle as the editor shows it
    (``given``), a computed one to the results' digits (``show=fmt``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return fmt(value)
    return show(math.degrees(value)) + "°"


def _revolute(joint: dict[str, Any]) -> bool:
    return str(joint.get("type", "R")).upper().startswith("R")


def _limits(joint: dict[str, Any]) -> str:
    limits = joint.get("limits") or []
    if _revolute(joint):
        return " … ".join(degrees(v) for v in limits)
    return " … ".join(given(v) + " m" for v in limits)


def _arm_section(arm: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    rows = []
    for i, joint in enumerate(arm.get("joints", []), start=1):
        inertia = joint.get("inertia", {})
        rows.append([_td(i), _td(joint.get("type", "")),
                     Cell(degrees(joint.get("theta", 0.0)), True),
                     *(Cell(given(joint.get(k, 0.0)), True) for k in ("d", "a")),
                     Cell(degrees(joint.get("alpha", 0.0)), True),
                     Cell(given(joint.get("mass", 0.0)), True),
                     _td(", ".join(given(c) for c in joint.get("com", []))),
                     _td(", ".join(f"{k} {given(inertia.get(k, 0.0))}"
                                   for k in ("xx", "yy", "zz", "xy", "xz", "yz")
                                   if inertia.get(k))),
                     _td(", ".join(joint.get("symmetry", []) or [])),
                     Cell(_limits(joint))])
    head = ["i", "type", "θ (°)", "d (m)", "a (m)", "α (°)", "mass (kg)", "centre of mass (m)",
            "inertia (kg m²)", "symmetry", "limits (° revolute, m prismatic)"]
    joints = arm.get("joints", [])
    if any(isinstance(j, dict) and (j.get("rotor") or j.get("friction")) for j in joints):
        head.append("drive (J_a = G² J_m; friction b, f at the joint)")  # a joint's drive
        for row, joint in zip(rows, joints):
            row.append(Cell(_drive_text(joint)))
    return "arm.html", {"name": str(arm.get("name", "")), "source": arm.get("source"),
                        "gravity": ", ".join(given(g) for g in arm.get("gravity", [])),
                        "convention": _convention_text(arm), "head": head, "rows": rows}


def _drive_text(joint: dict[str, Any]) -> str:
    """A joint's drive in words: "J_a 4.75 (J_m 0.000409, G 107.815); b 9.497, f 10.62" (J_a
    computed, to the results' digits; the rest as given)."""
    parts = []
    rotor, friction = joint.get("rotor"), joint.get("friction")
    if isinstance(rotor, dict):
        inertia, ratio = rotor.get("inertia", 0.0), rotor.get("gear_ratio", 1.0)
        if isinstance(inertia, (int, float)) and isinstance(ratio, (int, float)):
            parts.append(f"J_a {fmt(ratio ** 2 * inertia)} (J_m {given(inertia)}, "
                         f"G {given(ratio)})")
    if isinstance(friction, dict):
        parts.append(f"b {given(friction.get('viscous', 0.0))}, "
                     f"f {given(friction.get('coulomb', 0.0))}")
    return "; ".join(parts)


def _convention_text(arm: dict[str, Any]) -> str:
    """How the table's rows are read (docs/arm-files.md, "Conventions and joint forms")."""
    text = ("Denavit–Hartenberg parameters (Craig's modified convention)"
            if arm.get("convention") == "modified"
            else "Denavit–Hartenberg parameters (Paul's convention)")
    forms = [i for i, j in enumerate(arm.get("joints", []), 1) if j.get("origin") or j.get("axis")]
    if forms:
        text += (f"; joints {', '.join(map(str, forms))} are given by a fixed origin and an axis "
                 "(URDF form), their DH cells 0")
    if arm.get("base"):
        text += f"; base placement {arm['base']}, gravity in world axes"
    if arm.get("tool"):
        text += f"; a tool of {given(arm['tool'].get('mass', 0))} kg on the last link"
    return text


def distinct_names(n: int) -> list[str]:
    """The distinct functions of an n-joint arm, as the page's zero map counts them: D_ij with
    i ≤ j (Eq. 2, D_ij = D_ji), D_ijk with j ≤ k (Eq. 3, D_ijk = D_ikj) and D_i."""
    r = range(1, n + 1)
    return ([f"D{i}{j}" for i in r for j in r if i <= j]
            + [f"D{i}{j}{k}" for i in r for j in r for k in r if j <= k] + [f"D{i}" for i in r])


def distinct_zero_count(classes: dict[str, str], n: int) -> tuple[int, int]:
    """(identically zero, all) over the distinct functions, e.g. (71, 153) for Stanford."""
    names = distinct_names(n)
    return sum(1 for x in names if classes.get(x, "nonzero") != "nonzero"), len(names)


def _function_name(i: int, j: int | None = None, k: int | None = None) -> str:
    """The function at grid position (i, j) or (i, j, k) by the name the page's zero map gives
    it (static/js/zeromap.js ``functionName``): each function once, D_ij with i ≤ j (D21 is
    D12) and D_ijk with j ≤ k (D132 is D123)."""
    if j is None:
        return f"D{i}"
    if k is None:
        return f"D{min(i, j)}{max(i, j)}"
    return f"D{i}{min(j, k)}{max(j, k)}"


def _own_reason(label: str, kind: str, reason: Any) -> str:
    """The server's reason without what the class's label already says, as the page's cell
    titles give it (zeromap.js ``ownReason``): "zero by the declared symmetries (…)" under "zero
    by symmetry" is "the declared symmetries (…)", "Eq. 6: joint 3 is prismatic …" under "zero
    by Eq. 6" is "joint 3 is prismatic …"; "nonzero" under "nonzero" is no reason."""
    text = str(reason or "").strip()
    if not text or text.lower() in (label.lower(), kind.lower()):
        return ""
    if re.match(r"zero\b", label, re.I):
        text = re.sub(r"^zero\s+(?:by|because|for)\s+", "", text, flags=re.I)
    equation = re.search(r"\bEq\. ?\d+\b", label)
    if equation and text.startswith(equation.group(0)):
        text = text[len(equation.group(0)):]
        text = re.sub(r"^\s*\(([^)]*)\):\s*", r"\1: ", text)
        text = re.sub(r"^\s*:\s*", "", text)
    return text


def _zero_map(computed: dict[str, Any]) -> tuple[str, dict[str, Any]] | None:
    """The zero map as the page draws it: each cell the function's name (the page's, D12 in
    both triangles) on its class's fill, rows and columns numbered, the page's captions, the
    class and the server's reason as the cell's title."""
    classes: dict[str, str] = computed.get("classes", {})
    n = int(computed.get("n", 0))
    if not classes or n <= 0:
        return None
    reasons = _dict(_dict(computed.get("zeros")).get("reasons"))

    def cell(name: str) -> dict[str, str]:
        kind = str(classes.get(name, "nonzero"))
        word = ZERO_CLASS_WORDS.get(kind)
        label = word.label if word else kind
        reason = _own_reason(label, kind, reasons.get(name))
        return {"kind": kind, "text": name,
                "title": f"{name}: {label}" + (f" — {reason}" if reason else "")}

    def grid(title: str, names: list[list[str]], heads: bool = True) -> dict[str, Any]:
        return {"title": title, "heads": heads, "columns": list(range(1, len(names[0]) + 1)),
                "rows": [[cell(x) for x in row] for row in names]}

    r = range(1, n + 1)
    blocks = [grid("D_ij (row i, column j; D_ij = D_ji)",
                   [[_function_name(i, j) for j in r] for i in r])]
    blocks += [grid(f"D_{i}jk (row j, column k; D_{i}jk = D_{i}kj)",
                    [[_function_name(i, j, k) for k in r] for j in r]) for i in r]
    blocks.append(grid("D_i (gravity loads)", [[_function_name(i) for i in r]], heads=False))
    zero, total = distinct_zero_count(classes, n)
    names = distinct_names(n)
    by_class = [(w.label, sum(1 for x in names if classes.get(x) == w.id))
                for w in ZERO_CLASS_WORDS.values() if w.id != "nonzero"]
    return "zero_map.html", {"zero": zero, "total": total, "blocks": blocks,
                             "by_class": [f"{label}: {count}" for label, count in by_class
                                          if count],
                             "legend": list(ZERO_CLASS_WORDS.values())}


def _significance_section(report: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    # a kind no F_i has a term of (an arm without drives: rotor, friction) is named apart,
    # not tabulated at 0.00 %
    absent = [str(k) for k in report.get("absent_kinds") or []]
    totals = [[_kind_td(k), _pct_td(v)] for k, v in (report.get("totals") or {}).items()
              if k not in absent]
    not_in_arm = [KIND_WORDS[k].label if k in KIND_WORDS else k for k in absent]
    forces = []
    for force in report.get("forces") or []:
        if not isinstance(force, dict):
            continue
        terms = [t for t in force.get("terms") or [] if isinstance(t, dict)][:25]
        rows = [[Cell(term_label(t.get("label", ""))), _kind_td(t.get("kind")),
                 _td(t.get("peak"), True), _td(t.get("rms"), True), _pct_td(t.get("share"))]
                for t in terms]
        unit = f" {force['unit']}" if isinstance(force.get("unit"), str) else ""
        reference = ""
        if force.get("reference") is not None:
            what = "torque limit" if force.get("reference_kind") == "torque_limit" else "peak load"
            reference = f"{what} {fmt(force.get('reference'))}{unit}"
        forces.append({"joint": str(force.get("joint", "")),
                       "peak": fmt(force.get("peak")) + unit,
                       "rms": fmt(force.get("rms")) + unit, "reference": reference,
                       "rows": rows})
    return "significance.html", {"totals": totals, "not_in_arm": not_in_arm, "forces": forces}


_LABEL = re.compile(r"^(?:(\d+) )?D(\d+)(?: (.*))?$")


def _rate_mathml(rate: str) -> str:
    parts = []
    for factor in rate.split():
        match = re.fullmatch(r"(qdd|qd)(\d)(\^2)?", factor)
        if not match:
            parts.append(f"<mi>{escape(factor)}</mi>")
            continue
        dots = "¨" if match.group(1) == "qdd" else "˙"
        base = f"<mover><mi>q</mi><mo>{dots}</mo></mover>"
        sub = f"<msub>{base}<mn>{match.group(2)}</mn></msub>"
        parts.append(f"<msup>{sub}<mn>2</mn></msup>" if match.group(3) else sub)
    return "".join(parts)


def label_mathml(label: str) -> str:
    """MathML for a term label such as ``2 D123 qd2 qd3`` (escaped; unknown text as <mi>)."""
    match = _LABEL.match(label)
    if not match:
        return f"<mi>{escape(label)}</mi>"
    factor, indices, rate = match.groups()
    out = f"<mn>{escape(factor)}</mn>" if factor else ""
    out += f"<msub><mi>D</mi><mn>{escape(indices)}</mn></msub>"
    return out + (_rate_mathml(rate) if rate else "")


def _simplified_section(report: dict[str, Any], n: int) -> tuple[str, dict[str, Any]] | None:
    simplified = report.get("simplified")
    if not isinstance(simplified, dict):
        return None
    kept = [str(label) for label in simplified.get("kept") or []]
    by_joint: dict[int, list[str]] = {i: [] for i in range(1, n + 1)}
    joint_of = {(str(e.get("label")), e.get("joint")) for e in report.get("ranking") or []
                if isinstance(e, dict)}
    for label in kept:
        for joint in [j for (lab, j) in joint_of if lab == label and isinstance(j, int)]:
            if joint in by_joint and label not in by_joint[joint]:
                by_joint[joint].append(label)
    equations = []
    for joint, labels in by_joint.items():
        rhs = "<mo>+</mo>".join(label_mathml(label) for label in labels) or "<mn>0</mn>"
        equations.append(Markup(f"{_MATH_OPEN}<msub><mi>F</mi><mn>{joint}</mn></msub>"
                                f"<mo>≈</mo>{rhs}</math>"))
    accuracy = []
    for where, per_force in (simplified.get("accuracy") or {}).items():
        if isinstance(per_force, dict):
            for force, errors in per_force.items():
                if isinstance(errors, dict):
                    accuracy.append([_td(where), _td(force), _pct_td(errors.get("max")),
                                     _pct_td(errors.get("rms"))])
    ops = simplified.get("ops")
    op_rows = None
    if isinstance(ops, dict):
        op_rows = [[_td(_ops_label(which, ops)), *(_td((counts or {}).get(k, ""), True)
                                                   for k in ("mul", "add", "trig"))]
                   for which, counts in ops.items() if isinstance(counts, dict)]
    # ε to 3 significant digits, as the page prints it (format.js epsilon)
    return "simplified.html", {"threshold": _number(report.get("threshold"), 3),
                               "equations": equations, "kept": len(kept),
                               "dropped": len(simplified.get("dropped") or []),
                               "accuracy": accuracy, "ops": op_rows}


def _ops_label(which: str, ops: dict) -> str:
    """The row's name, the vocabulary's (app.dynamics.vocabulary.count_row_label), as the page
    and the CLI name it."""
    return count_row_label(which, ops.get("exact_form"))


LONG_EQUATION = 140
"""Equations longer than this (as text) are typeset term by term, wrapped by CSS: MathML does
not break lines."""


_TAG = re.compile(r"<(/?)([A-Za-z]+)[^>]*?(/?)>")
_MATH_OPEN = '<math xmlns="http://www.w3.org/1998/Math/MathML">'


def mathml_terms(mathml: str) -> list[str] | None:
    """The top-level terms of a sum in the server's MathML (``<math><mrow>term <mo>+</mo>
    term ...</mrow></math>``), each with its sign, as MathML fragments; None when it is not
    such a sum. MathML does not break lines, so the report puts one term on each line."""
    head = _MATH_OPEN + "<mrow>"
    if not (mathml.startswith(head) and mathml.endswith("</mrow></math>")):
        return None
    inner = mathml[len(head):-len("</mrow></math>")]
    children, depth, start = [], 0, 0
    for match in _TAG.finditer(inner):
        closing, _, empty = match.groups()
        if empty:
            continue
        depth += -1 if closing else 1
        if depth < 0:
            return None
        if depth == 0:
            children.append(inner[start:match.end()])
            start = match.end()
    if depth != 0 or inner[start:].strip():
        return None
    terms: list[str] = []
    for child in children:
        if child in ("<mo>+</mo>", "<mo>-</mo>", "<mo>−</mo>") or not terms:
            terms.append(child)
        elif terms[-1] in ("<mo>+</mo>", "<mo>-</mo>", "<mo>−</mo>"):
            terms[-1] += child
        else:
            terms.append(child)
    return terms if len(terms) > 1 else None


def _collected_groups(collected: Any) -> list[list[Markup]] | None:
    """The collected form's MathML pieces, group by group (``computed``, the server's own
    printer's: app.dynamics.collect), marked safe; None when not such a list (a report saved
    before the collected form, or a damaged one)."""
    groups = collected.get("groups") if isinstance(collected, dict) else None
    if not isinstance(groups, list) or not groups:
        return None
    if not all(isinstance(g, list) and g and all(
            isinstance(p, str) and p.startswith(_MATH_OPEN) and p.endswith("</math>")
            for p in g) for g in groups):
        return None
    return [[Markup(p) for p in g] for g in groups]


def _equation(name: str, mathml: str, text: str, collected: Any = None) -> dict[str, Any]:
    """``name = …`` typeset: collected on the parameters as the page shows it by default
    (groups wrapped to the width of the page, a group's own continuation lines indented), or,
    for a report saved without that form, a short equation on one line and a long sum term by
    term. ``mathml`` and ``collected`` are the server's own (``computed``), so marked safe."""
    lhs = f"<msub><mi>D</mi><mn>{escape(name[1:])}</mn></msub><mo>=</mo>"
    groups = _collected_groups(collected)
    if groups is not None:
        return {"name": name, "math": None, "lines": None, "groups": groups,
                "lhs": Markup(f"{_MATH_OPEN}{lhs}</math>")}
    terms = mathml_terms(mathml) if len(text) > LONG_EQUATION else None
    if terms is None:
        math_ = (mathml.replace(_MATH_OPEN, _MATH_OPEN + lhs, 1) if mathml.startswith(_MATH_OPEN)
                 else f"<b>{escape(name)}</b> = {mathml}")
        return {"name": name, "math": Markup(math_), "lines": None, "groups": None}
    return {"name": name, "math": None, "groups": None,
            "lines": [Markup(f"{_MATH_OPEN}{lhs if k == 0 else ''}{term}</math>")
                      for k, term in enumerate(terms)]}


def _equations_section(computed: dict[str, Any]) -> tuple[str, dict[str, Any]] | None:
    equations = computed.get("equations") or {}
    omitted = computed.get("equations_omitted") or {}
    if not equations and not omitted:
        return None
    ops, blocks = [], []
    for name, entry in equations.items():
        counts = entry.get("ops", {}).get("cse", {})
        ops.append([_td(name), *(_td(counts.get(k, 0), True) for k in ("mul", "add", "trig"))])
        blocks.append(_equation(str(name), str(entry.get("mathml", "")),
                                str(entry.get("text", "")), entry.get("collected")))
    names = [str(name) for name in omitted.get("names", [])]
    shown = ", ".join(names[:12]) + (", …" if len(names) > 12 else "")
    limit, setting = omitted.get("limit", 0), omitted.get("setting", "")
    left_out = (f"{len(names)} more nonzero functions are not printed here ({shown}): their "
                f"equations would pass half of the report's limit of {limit} bytes ({setting}); "
                "the zero map and the results above are whole. The page prints each one (the "
                "Equations tab), or save the report in numeric mode.") if names else ""
    return "equations.html", {"equations": blocks, "ops": ops, "left_out": left_out}


def _numbers(values: Any) -> list[float]:
    """The finite numbers of a stored series (anything else left out)."""
    if not isinstance(values, list):
        return []
    return [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(v)]


def _finite(value: Any) -> float | None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    return float(value) if ok else None


def _plot_force(force: Any) -> dict[str, Any] | None:
    """One F_i of a stored significance report as plots.js reads it (forceTraces, keptAt)."""
    if not isinstance(force, dict) or not isinstance(force.get("joint"), int):
        return None
    by_kind = _dict(force.get("by_kind"))
    terms = [t for t in force.get("terms") or [] if isinstance(t, dict)]
    return {"joint": force["joint"], "F": _numbers(force.get("F")),
            "peak": _finite(force.get("peak")),
            "by_kind": {k: _numbers(by_kind[k]) for k in KINDS if k in by_kind},
            "terms": [{"kind": str(t.get("kind")), "peak": _finite(t.get("peak")) or 0.0,
                       "of_peak_F": _finite(t.get("of_peak_F")) or 0.0} for t in terms]}


def _plot_simplified(simplified: Any) -> dict[str, Any] | None:
    """F̂_i and the measured errors of a stored simplified model (the F vs F̂ titles)."""
    if not isinstance(simplified, dict):
        return None
    hat = simplified.get("F")
    motion = _dict(_dict(simplified.get("accuracy")).get("motion"))
    return {"F": [_numbers(f) for f in hat] if isinstance(hat, list) else None,
            "accuracy": {"motion": {str(k): {"max": _finite(_dict(v).get("max"))}
                                    for k, v in motion.items()}}}


def _plots(results: dict[str, Any], arm: dict[str, Any]) -> tuple[list[dict[str, str]], dict]:
    """The plot containers (id and caption) and the data the page's plot builders draw
    (``static/js/plots.js``, inlined: :func:`plot_script`): the significance report as saved,
    the vocabulary's term kinds (labels, colours: GET /api/vocabulary's) and the arm's joint
    types (N·m or N). Numbers are checked finite; the names drawn are the vocabulary's."""
    joints = arm.get("joints") if isinstance(arm.get("joints"), list) else []
    data: dict[str, Any] = {
        "kinds": vocabulary()["term_kinds"],
        "joint_types": "".join("P" if isinstance(j, dict) and not _revolute(j) else "R"
                               for j in joints)}
    boxes: list[dict[str, str]] = []
    significance = results.get("significance")
    if isinstance(significance, dict) and isinstance(significance.get("forces"), list):
        forces = [f for f in map(_plot_force, significance["forces"]) if f is not None]
        if forces:
            data["significance"] = {
                "t": _numbers(significance.get("t")),
                "threshold": _finite(significance.get("threshold")), "forces": forces,
                "simplified": _plot_simplified(significance.get("simplified"))}
            boxes += [{"id": f"plot-F{f['joint']}", "label": f"F{f['joint']} along the motion"}
                      for f in forces]
    speeds = results.get("speeds")
    if isinstance(speeds, dict) and _numbers(speeds.get("speeds")):
        data["speeds"] = {"speeds": _numbers(speeds.get("speeds")),
                          "kinds": {str(k): _numbers(v)
                                    for k, v in _dict(speeds.get("kinds")).items()},
                          "ratios": {str(k): _numbers(v)
                                     for k, v in _dict(speeds.get("ratios")).items()}}
        boxes += [{"id": "plot-speeds", "label": "shares of each kind against speed"},
                  {"id": "plot-speed-ratios",
                   "label": "velocity terms against gravity and against inertia"}]
    control = control_data(results.get("control"))
    if control is not None:
        data["control"] = control
        boxes += control_boxes(control)
    return boxes, data if boxes else {}


STATIC_JS = Path(__file__).resolve().parents[2] / "static" / "js"
PLOT_MODULES = ("format.js", "plots.js", "control-plots.js", "report-plots.js")
"""The page's modules the report's plot script is made of, in dependency order."""

_IMPORT = re.compile(r"^import\s[^;]*;[^\n]*\n", re.M)
_RE_EXPORT = re.compile(r"^export\s*\{[^}]*\}[^;]*;[^\n]*\n", re.M)
_EXPORT = re.compile(r"^export\s+(?=(?:async\s+)?function\b|const\b|let\b|class\b)", re.M)


@lru_cache(maxsize=1)
def plot_script() -> str:
    """The report's one inline script: the page's own plot modules (:data:`PLOT_MODULES`)
    joined in one function scope, their ``import`` lines and ``export`` keywords dropped (they
    import only each other), so that a saved page draws its plots, offline too, exactly as the
    page draws them; its hash goes in the CSP (:func:`report_csp`). Empty when the modules
    are not installed (the report then shows no plots)."""
    parts = []
    for name in PLOT_MODULES:
        try:
            source = (STATIC_JS / name).read_text(encoding="utf-8")
        except OSError:
            log.warning("report plots: %s is not installed", STATIC_JS / name)
            return ""
        source = _EXPORT.sub("", _RE_EXPORT.sub("", _IMPORT.sub("", source)))
        if re.search(r"^\s*(?:import|export)\b", source, re.M) or "</script" in source.lower():
            raise RuntimeError(f"{name}: an import, export or </script that the report's "
                               "inlining does not handle")
        parts.append(f"// {name}\n{source}")
    return '(function () {\n"use strict";\n' + "\n".join(parts) + "})();\n"


def script_hash(source: str) -> str:
    """The CSP source of an inline script: 'sha256-<base64 of its SHA-256>'."""
    digest = hashlib.sha256(source.encode("utf-8")).digest()
    return f"'sha256-{base64.b64encode(digest).decode()}'"


@lru_cache(maxsize=4)
def _cached_hash(source: str) -> str:
    return script_hash(source)  # plotly inlined: 3.5 MB hashed once


def report_csp(plotly_js: str | None = None) -> str:
    """The Content-Security-Policy of a report page: no inline script but the plot script
    (and plotly, inlined in a standalone page), by hash; styles inline (the page's own and
    plotly's, which it injects)."""
    scripts = ["'self'", _cached_hash(plot_script())]
    if plotly_js is not None:
        scripts.append(_cached_hash(plotly_js))
    return ("default-src 'self'; script-src " + " ".join(scripts) + "; style-src 'self' "
            "'unsafe-inline'; img-src 'self' data: blob:; object-src 'none'; base-uri 'none'; "
            "form-action 'none'; frame-ancestors 'self'")


def _json_for_script(data: Any) -> str:
    text = json.dumps(data, allow_nan=False, separators=(",", ":"))
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


log = logging.getLogger(__name__)

TEMPLATES = Environment(loader=PackageLoader("app.reports", "templates"),
                        autoescape=select_autoescape(), undefined=StrictUndefined,
                        trim_blocks=True, lstrip_blocks=True)
"""The report's templates; autoescape on (``.html``), a missing variable an error."""

UNREADABLE = "This section could not be shown (its stored data is not as expected)."

Section = tuple[str, dict[str, Any]] | None
"""A section as a template name and its variables; None when there is nothing to show."""


def _render(template: str, /, **variables: Any) -> Markup:
    return Markup(TEMPLATES.get_template(template).render(**variables))


def _safe(title: str, build: Callable[..., Section], *args: Any) -> Markup:
    """A section, or a note that it could not be shown: a stored body may be anything
    (reports saved before their results were checked), and one bad field must not keep the
    page from opening. Building its variables and rendering both count."""
    try:
        section = build(*args)
        return Markup("") if section is None else _render(section[0], **section[1])
    except Exception:  # any stored value of any type: shown as a note, logged
        log.warning("report section %s could not be shown", title, exc_info=True)
        return _render("unreadable.html", title=title)


def _dict(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _mode_text(mode: Any) -> str:
    """The mode as the page's mode menu words it, e.g. "symbolic (nonzero parameters as
    symbols)"."""
    word = MODE_WORDS.get(mode) if isinstance(mode, str) else None
    return word.label if word else str(mode)


def _plural(count: Any, word: str) -> str:
    return f"{fmt(count)} {word}{'' if count == 1 else 's'}"


def _pose_text(pose: Any, arm: dict[str, Any]) -> str:
    """A pose by its name, or its joint values (revolute in degrees, prismatic in metres)."""
    if isinstance(pose, str):
        return f"pose {pose}"
    if isinstance(pose, list):
        joints = arm.get("joints") if isinstance(arm.get("joints"), list) else []
        values = []
        for i, v in enumerate(pose):
            joint = joints[i] if i < len(joints) and isinstance(joints[i], dict) else {}
            values.append(degrees(v, fmt) if not joints or _revolute(joint) else f"{fmt(v)} m")
        return "(" + ", ".join(values) + ")"
    return fmt(pose)


def motion_text(motion: dict[str, Any], arm: dict[str, Any]) -> str:
    """The motion in words, as the page's motion form reads: "quintic from pose home to pose
    reach in 2 s, 300 samples, speed ×1"."""
    kind = str(motion.get("type", "motion"))
    parts = [kind]
    if kind == "quintic":
        parts.append(f"from {_pose_text(motion.get('from'), arm)} to "
                     f"{_pose_text(motion.get('to'), arm)}")
    elif kind == "sinusoid":
        parts.append(f"about {_pose_text(motion.get('centre'), arm)}, amplitude "
                     f"{_pose_text(motion.get('amplitude'), arm)}, frequency ("
                     + ", ".join(fmt(f) for f in motion.get("frequency") or []) + ") Hz")
    elif kind == "spline":
        parts.append(f"through {_plural(len(motion.get('via') or []), 'via point')}")
    elif kind == "samples":
        parts.append(f"of {_plural(len(motion.get('t') or []), 'given sample')}")
    text = " ".join(parts)
    duration, speed = _finite(motion.get("duration")), _finite(motion.get("speed", 1))
    if duration is not None and speed not in (None, 0, 1):
        # the time axis spans duration / speed: say that, not "2 s at speed ×3" over 0.667 s
        text += f" in {fmt(duration / speed)} s ({fmt(duration)} s at speed ×{fmt(speed)})"
    elif motion.get("duration") is not None:
        text += f" in {fmt(motion['duration'])} s"
    details = []
    if motion.get("samples") is not None:
        details.append(_plural(motion["samples"], "sample"))
    details.append(f"speed ×{fmt(motion.get('speed', 1))}")
    return text + ", " + ", ".join(details)


def _motion_section(motion: Any, arm: dict[str, Any]) -> Section:
    words = motion_text(motion, arm) if isinstance(motion, dict) else fmt(motion)
    return "motion.html", {"words": words, "stored": json.dumps(motion, indent=1)[:20000]}


def _thresholds_section(thresholds: Any) -> Section:
    if isinstance(thresholds, dict):
        words = "; ".join(f"{k} {_number(v)}" for k, v in thresholds.items())
    else:
        words = _number(thresholds)
    return "thresholds.html", {"words": words,
                               "stored": json.dumps(thresholds, indent=1)[:5000]}


def _when(created: Any) -> str:
    """The saving time to the minute, in UTC ("2026-12-15 18:12 UTC"); as stored if unreadable."""
    try:
        moment = datetime.fromisoformat(str(created))
    except ValueError:
        return str(created or "")
    if moment.tzinfo is not None:
        moment = moment.astimezone(UTC)
    return moment.strftime("%Y-%m-%d %H:%M UTC")


def _header(report: dict[str, Any]) -> Section:
    return "header.html", {"title": str(report.get("title", "Report")),
                           "id": str(report.get("id", "")),
                           "created": _when(report.get("created")),
                           "mode": _mode_text(report.get("mode"))}


def _joint_count(computed: dict[str, Any], arm: dict[str, Any]) -> int:
    joints = arm.get("joints")
    return int(computed.get("n") or (len(joints) if isinstance(joints, list) else 0))


def render_report(report: dict[str, Any], *, plotly_js: str | None = None) -> str:
    """The HTML page of a report (``report`` as GET /api/reports/<id> answers); whatever it
    holds, a page: a section whose data cannot be read says so."""
    report = _dict(report)
    arm = _dict(report.get("arm"))
    computed = _dict(report.get("computed"))
    results = _dict(report.get("results"))
    significance = results.get("significance")
    try:
        boxes, data = _plots(results, arm)
        if not plot_script():
            boxes, data = [], {}
        plots = _render("plots.html", boxes=boxes) if boxes else Markup("")
    except Exception:  # as _safe: any stored value
        log.warning("report plots could not be shown", exc_info=True)
        plots, data = _render("unreadable.html", title="Plots"), {}
    motion = report.get("motion")
    thresholds = report.get("thresholds")
    sections = [_safe("Report", _header, report), _safe("Arm", _arm_section, arm)]
    if motion is not None:
        sections.append(_safe("Motion", _motion_section, motion, arm))
    if thresholds is not None:
        sections.append(_safe("Thresholds", _thresholds_section, thresholds))
    sections.append(_safe("Zero map", _zero_map, computed))
    sections.append(plots)
    if isinstance(significance, dict):
        sections.append(_safe("Significance along the motion", _significance_section,
                              significance))
        sections.append(_safe("Simplified equations", lambda: _simplified_section(
            significance, _joint_count(computed, arm))))
    sections.append(_safe("Exact equations", _equations_section, computed))
    return TEMPLATES.get_template("report.html").render(
        title=str(report.get("title", "Report")), css=Markup(CSS), sections=sections,
        data_json=Markup(_json_for_script(data)), has_plots=bool(data),
        plotly_js=None if plotly_js is None else Markup(plotly_js),
        plot_script=Markup(plot_script()))
