"""The words termscope shows: parameter modes, term kinds, zero classes, and their colours.

Defined once here (pure data, no web); the analysis, the zero classifier, the 3D view, the
report renderer and the page (through ``GET /api/vocabulary``) all read them from this module,
so a kind or a class is named and coloured the same everywhere.

* Term kinds (paper, §2): the force on joint i (Eq. 1) is a sum of effective inertia
  D_ii q̈_i, coupling inertia D_ij q̈_j (j ≠ i), centripetal D_ijj q̇_j², Coriolis
  D_ijk q̇_j q̇_k (j ≠ k) and gravity loading D_i terms; a joint's drive adds three kinds of
  its own: actuator inertia J_a,i q̈_i (J_a,i = G_i² J_m,i), viscous friction
  b_i q̇_i and Coulomb friction f_i sign(q̇_i) (:mod:`app.dynamics.actuators`).
* Zero classes (paper, Eqs. 5, 6 and §3): why a function D_ij, D_ijk or D_i vanishes
  identically, the first reason that applies (see :mod:`app.dynamics.zeros`).
* Operation counts (docs/operation-counts.md): the forms they are counted in, and the names
  of the generated code's rows for F (the page, the report and the CLI say the same).

Function names (D12, D123, D6) and their canonical form (D21 → D12) live beside the model, in
:mod:`app.dynamics.model` (``function_name``, ``parse_function_name``,
``canonical_function_name``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal, cast

Mode = Literal["numeric", "symbolic"]
TermKind = Literal["effective_inertia", "coupling_inertia", "centripetal", "coriolis", "gravity",
                   "actuator_inertia", "viscous_friction", "coulomb_friction"]
ZeroClass = Literal["eq5", "eq6", "geometry", "inertial_zeros", "symmetry", "parameters",
                    "nonzero"]
OverlayState = Literal["insignificant", "significant"]
CountForm = Literal["expanded", "cse", "code"]
CountRow = Literal["exact", "exact_rnea", "exact_closed_form", "simplified"]


@dataclass(frozen=True)
class ModeWord:
    """A parameter mode of the derivation (:mod:`app.dynamics.parameters`)."""

    id: Mode
    label: str


@dataclass(frozen=True)
class KindWord:
    """A kind of term of F_i (Eq. 1, paper §2, and the drive's terms): its name, its general
    term, its plot colour, the unit of its coefficient at a revolute joint (a prismatic
    joint's: m² → m or 1, N·m → N, per rad → per m) and what it is."""

    id: TermKind
    label: str
    formula: str
    colour: str
    unit: str
    description: str

    @property
    def title(self) -> str:
        """Label and formula, e.g. "effective inertia D_ii q̈_i" (the 3D view's legend)."""
        return f"{self.label} {self.formula}"


@dataclass(frozen=True)
class ZeroClassWord:
    """Why a function is (or is not) identically zero, coloured as on the zero map."""

    id: ZeroClass
    label: str
    colour: str
    description: str


@dataclass(frozen=True)
class OverlayWord:
    """A nonzero function on the zero map once a motion is analysed: significant or not."""

    id: OverlayState
    label: str
    colour: str


MODE_WORDS: dict[Mode, ModeWord] = {w.id: w for w in (
    ModeWord("numeric", "numeric (the arm's values)"),
    ModeWord("symbolic", "symbolic (nonzero parameters as symbols)"),
)}
MODES: tuple[Mode, ...] = tuple(MODE_WORDS)

# Colours: plotly's default sequence (its 1st–6th, then its 10th), so the page's plots, the
# 3D bars and the report agree.
KIND_WORDS: dict[TermKind, KindWord] = {w.id: w for w in (
    KindWord("effective_inertia", "effective inertia", "D_ii q̈_i", "#1f77b4", "kg·m²",
             "The links' inertia joint i's own acceleration meets (Eq. 2, the paper's D_ii: "
             "without the motor's rotor)."),
    KindWord("coupling_inertia", "coupling inertia", "D_ij q̈_j", "#ff7f0e", "kg·m²",
             "Joint j's acceleration felt at joint i (Eq. 2, j ≠ i)."),
    KindWord("centripetal", "centripetal", "D_ijj q̇_j²", "#2ca02c", "kg·m²",
             "Joint j's rate squared, felt at joint i (Eq. 3)."),
    KindWord("coriolis", "Coriolis", "D_ijk q̇_j q̇_k", "#d62728", "kg·m²",
             "The product of two joints' rates, felt at joint i (Eq. 3, j ≠ k)."),
    KindWord("gravity", "gravity", "D_i", "#9467bd", "N·m",
             "The load gravity puts on joint i (Eq. 4)."),
    KindWord("actuator_inertia", "actuator inertia", "J_a,i q̈_i", "#8c564b", "kg·m²",
             "The motor's rotor seen through its gear: J_a,i = G² J_m times joint i's "
             "acceleration (Pinocchio's armature); not a link term, so not in D_ii."),
    KindWord("viscous_friction", "viscous friction", "b_i q̇_i", "#e377c2", "N·m·s/rad",
             "Friction growing with joint i's rate, b_i q̇_i."),
    KindWord("coulomb_friction", "Coulomb friction", "f_i sign(q̇_i)", "#17becf", "N·m",
             "Friction of constant size opposing joint i's motion, f_i sign(q̇_i), with "
             "sign(0) = 0: none at rest."),
)}
KINDS: tuple[TermKind, ...] = tuple(KIND_WORDS)
"""Term kinds of F_i in the order of the significance report's ``by_kind`` and ``totals``."""
ACTUATOR_KINDS: tuple[TermKind, ...] = ("actuator_inertia", "viscous_friction",
                                        "coulomb_friction")
"""The drive's kinds: terms of F_i beside Eq. 1's, one per joint with a rotor or friction."""

# Dark greys for the classes that hold for every arm (Eqs. 5, 6), four distinct light hues
# for "zero for this arm" (kinematic geometry, zero inertial parameters, declared symmetries,
# values), white for nonzero; none of them close to the overlay's yellow and green.
ZERO_CLASS_WORDS: dict[ZeroClass, ZeroClassWord] = {w.id: w for w in (
    ZeroClassWord("eq5", "zero by Eq. 5", "#3b3f46",
                  "Zero for every arm (paper, Eq. 5): the velocity terms D_ijk with "
                  "i = max(j, k), such as D_111 and D_221, do not exist physically."),
    ZeroClassWord("eq6", "zero by Eq. 6", "#6b7a8f",
                  "Zero for every arm whose joint min(j, k) is prismatic (paper, Eq. 6): a "
                  "sliding joint's velocity, squared or times a later joint's, adds no force."),
    ZeroClassWord("geometry", "zero by geometry", "#a9b7c6",
                  "Zero because of how the arm is built: its joint types, lengths, offsets and "
                  "twists and the direction of gravity. It stays zero whatever the masses, "
                  "centres of mass and inertias are."),
    ZeroClassWord("inertial_zeros", "zero by zero parameters", "#8fc9c0",
                  "Zero because some inertial parameters are written as 0 in the arm file, "
                  "such as a centre of mass exactly on an axis or a product of inertia of 0. "
                  "Move the centre of mass slightly off the axis and it is no longer zero; "
                  "the list of what it rests on names those parameters."),
    ZeroClassWord("symmetry", "zero by symmetry", "#b7a3d9",
                  "Zero only because of the symmetries declared in the arm file, such as a "
                  "centre of mass on the z axis or Ixx = Iyy."),
    ZeroClassWord("parameters", "zero for these values", "#d99a8b",
                  "Zero only for these particular numbers (numeric mode): the same structure "
                  "with other values would give a nonzero function."),
    ZeroClassWord("nonzero", "nonzero", "#ffffff",
                  "Not identically zero for this arm: it adds to the joint forces whenever its "
                  "acceleration or velocity factor is nonzero."),
)}
ZERO_CLASSES: tuple[ZeroClass, ...] = tuple(ZERO_CLASS_WORDS)
"""Zero classes in the order :func:`app.dynamics.zeros.classify` tries them."""

OVERLAY_WORDS: dict[OverlayState, OverlayWord] = {w.id: w for w in (
    OverlayWord("insignificant", "insignificant (below ε)", "#f1d68a"),
    OverlayWord("significant", "significant", "#5fb37c"),
)}
OVERLAY: tuple[OverlayState, ...] = tuple(OVERLAY_WORDS)


@dataclass(frozen=True)
class CountFormWord:
    """A form in which operations are counted (docs/operation-counts.md): the same formula
    costs different counts in each, which is not a contradiction."""

    id: CountForm
    label: str
    explain: str


@dataclass(frozen=True)
class CountRowWord:
    """A row of the generated code's counts of F (Eq. 1): the exact F is the cheaper of the
    closed form and recursive Newton–Euler; the simplified model is the closed form with
    terms dropped."""

    id: CountRow
    label: str


COUNT_FORM_WORDS: dict[CountForm, CountFormWord] = {w.id: w for w in (
    CountFormWord("expanded", "expanded", "the sum of monomials as derived, nothing shared"),
    CountFormWord("cse", "shared subexpressions", "each repeated product computed once (CSE)"),
    CountFormWord("code", "generated code", "Horner-factored and shared, this arm's numbers "
                  "folded in, sin/cos evaluations counted"),
)}

COUNT_ROW_WORDS: dict[CountRow, CountRowWord] = {w.id: w for w in (
    CountRowWord("exact", "F exact"),
    CountRowWord("exact_rnea", "F exact, Newton–Euler"),
    CountRowWord("exact_closed_form", "F exact, closed form"),
    CountRowWord("simplified", "F simplified (closed form)"),
)}


def count_row_label(which: str, exact_form: str | None) -> str:
    """The name of the counts ``which`` of a report's ops (``exact``, ``exact_closed_form``,
    ``simplified``), the exact F named by its form (``exact_form``: "rnea" or "lagrange")."""
    row = "exact_rnea" if which == "exact" and exact_form == "rnea" else which
    word = COUNT_ROW_WORDS.get(cast(CountRow, row))  # an unknown key: None
    return word.label if word is not None else which


def vocabulary() -> dict[str, list[dict[str, Any]]]:
    """Every word as plain data: ``{"modes", "term_kinds", "zero_classes", "overlay",
    "count_forms", "count_rows"}``, each a list in the order above (what
    ``GET /api/vocabulary`` answers)."""
    return {"modes": [asdict(w) for w in MODE_WORDS.values()],
            "term_kinds": [asdict(w) for w in KIND_WORDS.values()],
            "zero_classes": [asdict(w) for w in ZERO_CLASS_WORDS.values()],
            "overlay": [asdict(w) for w in OVERLAY_WORDS.values()],
            "count_forms": [asdict(w) for w in COUNT_FORM_WORDS.values()],
            "count_rows": [asdict(w) for w in COUNT_ROW_WORDS.values()]}


def hex_to_rgb(colour: str) -> tuple[int, int, int]:
    """(r, g, b) from "#rrggbb"."""
    value = colour.lstrip("#")
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16)


def ink(colour: str) -> str:
    """Black or white text on ``colour``, whichever has the higher WCAG contrast ratio (the
    page's rule, static/js/vocabulary.js: a mid-grey such as #6b7a8f reaches 4.5:1 only with
    black)."""
    def linear(c: int) -> float:
        x = c / 255
        return x / 12.92 if x <= 0.03928 else ((x + 0.055) / 1.055) ** 2.4
    r, g, b = (linear(c) for c in hex_to_rgb(colour))
    luminance = 0.2126 * r + 0.7152 * g + 0.0722 * b
    return "#000" if (luminance + 0.05) / 0.05 >= 1.05 / (luminance + 0.05) else "#fff"
