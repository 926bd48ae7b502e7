"""Numbers as the saved report prints them: the page's one format (``static/js/format.js``),
so that a report says what the page said. Results to 3 significant digits (``fmt``), U+2212
for minus, powers of ten written ``2.85 × 10⁻⁴`` outside [10⁻³, 10⁴), shares and relative
errors as percentages (``pct``: 0.95 → "95 %"); what the user typed (the arm's parameters) as
the editor shows it (``given``: up to 8 significant digits, plain decimals).

The page's rounding is JavaScript's ``toPrecision``, which rounds the exact binary value; so
does Python's ``%g``, except at an exact binary tie (0.3125 to 3 digits: "0.313" on the page,
"0.312" here), which tests/js/format.test.mjs leaves out of its comparison.
"""

from __future__ import annotations

import math
import re
from typing import Any

MINUS = "\u2212"
DIGITS = 3
"""Significant digits of a result (the page's default; its precision control is the page's)."""
GIVEN_DIGITS = 8
"""Significant digits of a value as typed (the editor's fields: editor.js ``plain``)."""

_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076"
                                            "\u2077\u2078\u2079")


def _number(value: Any) -> float | None:
    """``value`` as a float when it is a real number (not a bool), else None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        return float(value)
    except OverflowError:  # an int past the float range
        return math.inf if value > 0 else -math.inf


def _shortest(value: float) -> str:
    """A non-negative float as JavaScript's ``String`` writes one in [10⁻⁶, 10²¹): the shortest
    decimal, no trailing ".0"."""
    text = repr(value)
    if "e" not in text:
        return text.removesuffix(".0")
    # Python writes 1.5e-05 and 1e+16; JavaScript 0.000015 and 10000000000000000
    mantissa, exponent = text.split("e")
    figures = mantissa.replace(".", "")
    point = len(mantissa.split(".")[0]) + int(exponent)  # where the decimal point goes
    if point <= 0:
        return "0." + "0" * -point + figures
    if point >= len(figures):
        return figures + "0" * (point - len(figures))
    return f"{figures[:point]}.{figures[point:]}"


def minus(text: str) -> str:
    """A leading hyphen as U+2212 (a minus sign, not a hyphen)."""
    return MINUS + text[1:] if text.startswith("-") else text


def fmt(value: Any, digits: int = DIGITS) -> str:
    """A number to read, as format.js ``fmt``: integers whole (counts), other numbers to
    ``digits`` significant digits, trailing zeros dropped, U+2212 minus, ``2.85 × 10⁻⁴`` (and
    ``10⁻⁴`` for a mantissa of 1) outside [10⁻³, 10⁴); anything else as text (plain: the
    templates escape it)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return minus(str(value))
    number = _number(value)
    if number is None:
        return "–" if value is None else str(value)
    if math.isnan(number):
        return "–"
    if math.isinf(number):
        return "∞" if number > 0 else f"{MINUS}∞"
    if number == 0:
        return "0"
    sign = MINUS if number < 0 else ""
    size = abs(number)
    if size >= 1e4 or size < 1e-3:
        mantissa, exponent = f"{size:.{digits - 1}e}".split("e")
        m = _shortest(float(mantissa))
        power = f"10{str(int(exponent)).translate(_SUPERSCRIPT)}"
        return f"{sign}{power}" if m == "1" else f"{sign}{m} × {power}"
    return sign + _shortest(float(f"{size:.{digits}g}"))


def pct(value: Any, digits: int = DIGITS) -> str:
    """A share (or an error relative to a peak) as a percentage, as format.js ``pct``:
    0.1234 → "12.3 %", 0.95 → "95 %", 0.00004 → "0.004 %"; no value is a dash."""
    number = _number(value)
    if number is None:
        return "–" if value is None else str(value)
    if math.isnan(number):
        return "–"
    percent = 100 * number
    if percent == 0:
        return "0 %"
    if math.isinf(percent) or abs(percent) < 1e-3:
        return f"{fmt(percent, digits)} %"
    return f"{MINUS if percent < 0 else ''}{_shortest(float(f'{abs(percent):.{digits}g}'))} %"


def given(value: Any) -> str:
    """A value the user gave (the arm's parameters) as the editor's field shows it: up to 8
    significant digits in plain decimals (0.000409, 107.815), U+2212 minus."""
    number = _number(value)
    if number is None or not math.isfinite(number):
        return fmt(value)
    if number == 0:
        return "0"
    size = abs(number)
    text = _shortest(float(f"{size:.{GIVEN_DIGITS}g}"))
    if size < 1e-6 or size >= 1e21:  # where JavaScript's String, and so the editor, goes to e
        text = fmt(size, GIVEN_DIGITS)
    return (MINUS if number < 0 else "") + text


_SUBSCRIPT = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
_LABEL_RULES = (  # format.js termLabel's, in its order
    (re.compile(r"\bqdd(\d+)"), lambda m: "q\u0308" + m.group(1).translate(_SUBSCRIPT)),
    (re.compile(r"\bqd(\d+)\^2"), lambda m: "q\u0307" + m.group(1).translate(_SUBSCRIPT) + "²"),
    (re.compile(r"\bqd(\d+)"), lambda m: "q\u0307" + m.group(1).translate(_SUBSCRIPT)),
    (re.compile(r"\bD(\d+)\b"), lambda m: "D" + m.group(1).translate(_SUBSCRIPT)),
    (re.compile(r"\bJa(\d+)\b"), lambda m: "Jₐ," + m.group(1).translate(_SUBSCRIPT)),
    (re.compile(r"\bBv(\d+)\b"), lambda m: "b" + m.group(1).translate(_SUBSCRIPT)),
    (re.compile(r"\bFc(\d+)\b"), lambda m: "f" + m.group(1).translate(_SUBSCRIPT)),
)


def term_label(label: Any) -> str:
    """A term's label as the analysis writes it ("D122 qd2^2", "Ja2 qdd2") in the Glossary's
    symbols, as the page's ranking shows it (format.js ``termLabel``): "D₁₂₂ q̇₂²", "Jₐ,₂ q̈₂"."""
    text = "" if label is None else str(label)
    for pattern, write in _LABEL_RULES:
        text = pattern.sub(write, text)
    return text
