"""The analyses' results, typed: what ``significance_report`` (paper §3–5), ``speed_sweep`` and
``simplify_report`` (§3's sub-terms) return, declared once.

TypedDicts rather than dataclasses: the results are trees of plain data that the CLI writes as
JSON, the reports store and the web sends, so a dict is what every consumer wants, and the
typed dict costs nothing at run time: the objects built are the dicts of before, which the web
encodes in one orjson call. The series are generic:
``S`` is one force series and ``M`` the matrix of joint positions, float64 arrays here; the web
writes them as float32 lists or packed base64 (app/web/answers.py), and its response models
are these same declarations with its series types (app/web/schemas.py), so the contract and
the analysis cannot drift apart. Every one refuses keys it does not declare (``forbid``):
``tests/analysis/test_results.py`` validates the analyses' own results against them, and the
web's tests and schemathesis its answers.
"""

from __future__ import annotations

from typing import Annotated, Generic, Literal, NotRequired, TypeVar

from pydantic import ConfigDict, Field, with_config
from typing_extensions import TypedDict

S = TypeVar("S")
"""One series along the samples (a float64 array in the analysis)."""
M = TypeVar("M")
"""Samples × joints (q; a float64 array in the analysis)."""

CLOSED = ConfigDict(extra="forbid")


@with_config(CLOSED)
class Ops(TypedDict):
    """Operations of generated code (docs/opcounts.md)."""

    mul: int
    add: int
    trig: int


@with_config(CLOSED)
class ErrorSize(TypedDict):
    """max and RMS of |F_i − F̂_i| relative to F_i's (``significance.accuracy``)."""

    max: float
    rms: float


@with_config(CLOSED)
class ForceOps(TypedDict):
    """The generated code's counts: the exact F (the cheaper of the closed form and
    Newton–Euler: ``exact_form``), the exact closed form's, the simplified model's."""

    exact: Ops
    exact_form: Literal["lagrange", "rnea"]
    exact_closed_form: Ops | None
    simplified: Ops


@with_config(CLOSED)
class ErrorPoint(TypedDict):
    q: list[float]
    qd: list[float]
    qdd: list[float]


@with_config(CLOSED)
class ErrorBox(TypedDict):
    """The states an error was searched over: q within limits, |q̇| ≤ velocity, |q̈| ≤
    acceleration (per joint), or ``along`` the motion's samples (velocity, acceleration null)."""

    q: NotRequired[list[list[float]]]
    velocity: list[float] | None
    acceleration: list[float] | None
    along: Literal["box", "motion"]
    samples: int
    starts: NotRequired[int]


@with_config(CLOSED)
class JointError(TypedDict):
    """Per joint: max |F_i − F̂_i|, max |F_i|, their ratio, and the points attaining them."""

    joint: int
    max_error: float
    peak: float
    relative: float
    error_at: ErrorPoint | None
    peak_at: ErrorPoint | None


@with_config(CLOSED)
class ModelError(TypedDict):
    """A simplified model's worst error (app.analysis.error_bound, docs/significance.md):
    worst = max |F_i − F̂_i| / max |F_i| over the box for the worst joint i, found by search;
    ``bound``: a proven upper bound (codegen's models, monomial by monomial), else null."""

    worst: float
    joint: int
    at: ErrorPoint | None
    box: ErrorBox
    bound: float | None
    per_joint: list[JointError]


# -- significance_report (paper §3–5) --------------------------------------------------------
@with_config(CLOSED)
class TermShare(TypedDict):
    """One term of Eq. 1 in F_i: its size along the samples and its share (docs/significance.md)."""

    label: str
    function: str
    kind: str
    peak: float
    rms: float
    share: Annotated[float, Field(description="rms of the term / the joint's reference")]
    of_peak_F: Annotated[float, Field(description="peak of the term / peak |F_i|")]


@with_config(CLOSED)
class RankedShare(TermShare):
    joint: int


@with_config(CLOSED)
class ForceSignificance(TypedDict, Generic[S]):
    """F_i along the samples, its size, each kind's share and series, and its terms."""

    joint: int
    F: S
    peak: float
    rms: float
    unit: str
    reference: float
    reference_kind: str
    kind_shares: dict[str, float]
    kind_rms: dict[str, float]
    kind_peak: dict[str, float]
    by_kind: dict[str, S]
    terms: list[TermShare]


@with_config(CLOSED)
class FunctionShare(TypedDict):
    share: float
    significant: bool


@with_config(CLOSED)
class SubtermModel(TypedDict):
    """The threshold model simplified further inside its functions (sub-terms, §3)."""

    basis: str
    monomials: dict[str, int]
    ops: Ops
    accuracy: dict[str, dict[str, ErrorSize]]
    error: ModelError


@with_config(CLOSED)
class ThresholdModel(TypedDict, Generic[S]):
    """The model keeping the terms of share ≥ threshold: what it keeps and drops, its
    accuracy along the motion (and over the workspace samples), F̂_i along the motion, its
    operation counts and its sub-terms simplified (with ``ops``, as the web always asks)."""

    kept: list[str]
    dropped: list[str]
    accuracy: dict[str, dict[str, ErrorSize]]
    F: list[S]
    ops_method: NotRequired[str]
    ops: NotRequired[ForceOps]
    subterms: NotRequired[SubtermModel]
    error: ModelError


@with_config(CLOSED)
class SignificanceReport(TypedDict, Generic[S, M]):
    """Every term's share of every F_i along the motion, ranked (paper §3–5)."""

    n: int
    t: S
    q: M
    forces: list[ForceSignificance[S]]
    totals: dict[str, float]
    absent_kinds: list[str]
    ranking: list[RankedShare]
    threshold: float | None
    significance_threshold: float
    function_significance: dict[str, FunctionShare]
    simplified: ThresholdModel[S] | None
    warnings: list[str]


# -- speed_sweep ------------------------------------------------------------------------------
@with_config(CLOSED)
class JointSpeeds(TypedDict):
    """One joint at each speed: each kind's RMS (N·m or N) and the velocity ratios (None where
    the joint bears no gravity or inertia)."""

    joint: int
    unit: str
    rms: dict[str, list[float]]
    velocity_to_gravity: list[float | None]
    velocity_to_inertia: list[float | None]


@with_config(CLOSED)
class SpeedSweep(TypedDict):
    """Kind shares of one path at each speed factor (gravity dominates slow motion)."""

    speeds: list[float]
    kinds: dict[str, list[float]]
    joints: list[JointSpeeds]
    ratios: dict[str, list[float | None]]


# -- simplify_report (§3's sub-terms) ----------------------------------------------------------
@with_config(CLOSED)
class FunctionAccuracy(TypedDict):
    relative_to_peak: float
    max_error: float
    worst_pointwise_relative_error: float | None


@with_config(CLOSED)
class SimplifiedFunction(TypedDict):
    """One function with its insignificant monomials dropped (§3's sub-terms)."""

    function: str
    exact: str
    simplified: str
    latex: dict[str, str]
    mathml: dict[str, str]
    representation: str
    monomials: dict[str, int]
    accuracy: FunctionAccuracy
    ops: dict[str, Ops]


@with_config(CLOSED)
class OneSimplified(SimplifiedFunction):
    """One function simplified to the target accuracy, its worst error over the box."""

    target_accuracy: float
    samples: int
    error: ModelError


@with_config(CLOSED)
class ForceAccuracy(TypedDict):
    accuracy: float


@with_config(CLOSED)
class AllSimplified(TypedDict):
    """Every nonzero function simplified, and F built from them: its accuracy and counts."""

    target_accuracy: float
    samples: int
    functions: dict[str, SimplifiedFunction]
    forces: dict[str, ForceAccuracy]
    ops: ForceOps
    error: ModelError


SimplifyReport = OneSimplified | AllSimplified
