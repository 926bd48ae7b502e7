"""Every request and response schema of the API (docs/api-contract.md), in one place.

An ``arm`` in a request is an arm object (the schema of ``arms/*.yaml``,
:class:`app.dynamics.arm.Arm`) or the name of a library arm.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Discriminator, Field, StringConstraints, Tag
from typing_extensions import TypeAliasType

from app.analysis.results import ModelError, SignificanceReport, SimplifyReport, SpeedSweep
from app.dynamics.arm import Arm
from app.dynamics.vocabulary import CountForm, CountRow, Mode, OverlayState, TermKind, ZeroClass
from app.urdf import MAX_URDF_CHARS

LibraryName = Annotated[str, StringConstraints(min_length=1, max_length=64)]
FiniteFloat = Annotated[float, Field(strict=True, allow_inf_nan=False)]
"""A JSON number: no numeric text ("1.5"), no booleans, no NaN or Infinity."""
StrictInt = Annotated[int, Field(strict=True)]
FunctionName = Annotated[str, StringConstraints(min_length=2, max_length=8)]

QUINTIC_EXAMPLE = {"type": "quintic", "from": "home", "to": "reach", "duration": 2.0,
                   "samples": 100}

ARM_TAGS = ("arm-object", "arm-name")
"""Tags of the two arm forms; they appear in pydantic's error locations and are removed."""
UNION_TAGS = (*ARM_TAGS, "thresholds-by-name", "thresholds-list", "thresholds-number")
"""Every tag of a form of a field (the arm's, a report's thresholds'): removed from the
error locations as the arm's are."""


def _arm_form(value: Any) -> str:
    return "arm-name" if isinstance(value, str) else "arm-object"


ArmRef = Annotated[
    Annotated[Arm, Tag("arm-object")] | Annotated[LibraryName, Tag("arm-name")],
    Discriminator(_arm_form),
    Field(description='an arm object, or the name of a library arm such as "stanford"'),
]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


# -- errors -------------------------------------------------------------------------------------
class ErrorItem(BaseModel):
    loc: list[str | int]
    msg: str
    type: str


class ValidationErrorResponse(BaseModel):
    """422: what is wrong, and where (``loc`` is the field path, starting at ``body``; list
    indices from 0, joints too)."""

    detail: list[ErrorItem]


class Message(BaseModel):
    """404, 413, 503: a sentence."""

    detail: str


class InternalError(BaseModel):
    """500: a bug, not the input; ``error_id`` finds it in the server log."""

    detail: str
    error_id: str


# -- arms ---------------------------------------------------------------------------------------
class Health(BaseModel):
    """The service, its report database (``SELECT 1`` and a read of the reports table) and
    its derivation jobs (the dispatchers; with the RQ queue, its Redis and workers)."""

    status: Literal["ok", "degraded", "unavailable"] = Field(description=(
        '"unavailable" (503) when the report database cannot answer; "degraded" (200) when '
        'only derivations cannot run (the rest serves: the page, cached models, reports)'))
    database: str = Field(examples=["ok"], description='"ok", or why it cannot answer')
    jobs: str = Field(default="ok", examples=["ok"],
                      description='"ok", or what keeps derivations from running')


class ArmSummary(BaseModel):
    name: str
    title: str
    n: int
    joint_types: str


class ArmRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford"}]})

    arm: ArmRef


class UrdfImport(Strict):
    """A URDF robot to turn into an arm object (docs/arm-files.md, "URDF")."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"urdf": "<robot name='r'>...</robot>", "tip": "wrist_3_link"}]})

    urdf: str = Field(min_length=1, max_length=MAX_URDF_CHARS, description="the URDF text")
    base: LibraryName | None = Field(default=None, description="the link the chain starts at")
    tip: LibraryName | None = Field(default=None, description="the link the chain ends at")


class Validity(BaseModel):
    valid: bool
    n: int
    joint_types: str
    structure_key: str


# -- vocabulary ---------------------------------------------------------------------------------
class ModeWord(BaseModel):
    id: Mode
    label: str


class TermKindWord(BaseModel):
    """A kind of term of Eq. 1 (paper, §2), coloured as on every plot and 3D bar."""

    id: TermKind
    label: str = Field(examples=["effective inertia"])
    formula: str = Field(examples=["D_ii q̈_i"])
    colour: str = Field(pattern=r"^#[0-9a-f]{6}$", examples=["#1f77b4"])
    unit: str = Field(examples=["kg·m²"], description="of the coefficient, at a revolute joint")
    description: str


class ZeroClassWord(BaseModel):
    """Why a function vanishes identically (paper, Eqs. 5, 6 and §3), or ``nonzero``."""

    id: ZeroClass
    label: str = Field(examples=["zero by Eq. 5"])
    colour: str = Field(pattern=r"^#[0-9a-f]{6}$")
    description: str


class OverlayWord(BaseModel):
    """A nonzero function on the zero map once a motion is analysed."""

    id: OverlayState
    label: str
    colour: str = Field(pattern=r"^#[0-9a-f]{6}$")


class CountFormWord(BaseModel):
    """A form operations are counted in (docs/operation-counts.md)."""

    id: CountForm
    label: str = Field(examples=["shared subexpressions"])
    explain: str


class CountRowWord(BaseModel):
    """The name of a row of the generated code's counts of F (``exact_rnea``: the exact F
    when its code is Newton–Euler's; ``simplified.ops``' other keys by their own id)."""

    id: CountRow
    label: str = Field(examples=["F exact, Newton–Euler"])


class Vocabulary(BaseModel):
    """app.dynamics.vocabulary: the names and colours the page, the 3D view and reports share."""

    modes: list[ModeWord]
    term_kinds: list[TermKindWord] = Field(description="in the significance report's order")
    zero_classes: list[ZeroClassWord]
    overlay: list[OverlayWord]
    count_forms: list[CountFormWord]
    count_rows: list[CountRowWord]


# -- derivations --------------------------------------------------------------------------------
JobStatus = Literal["queued", "running", "done", "failed", "cancelled"]


class DerivationRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "mode": "symbolic"}]})

    arm: ArmRef
    mode: Mode = "numeric"


class DerivationCreated(BaseModel):
    id: str
    status: JobStatus
    cached: bool = Field(description="the symbolic derivation of this structure was at hand")


class FollowedJob(BaseModel):
    """A job of the pool as its status route answers it (routes/following.py); each kind adds
    its ``result``."""

    id: str
    status: JobStatus
    progress: float = Field(ge=0, le=1)
    stage: str
    error: str | None = None


class DerivationStatus(FollowedJob):
    cached: bool = False
    result: dict[str, Any] | None = Field(
        default=None, description="app.dynamics.summary.describe_model, once done")


# -- functions ----------------------------------------------------------------------------------
class ZerosRequest(DerivationRequest):
    """An arm and a mode, as for a derivation."""


class PaperCheck(BaseModel):
    """The paper's §4 list of the Stanford arm's zero functions set against this arm's."""

    listed: int
    found: list[str]
    missing: list[str]


class Zeros(BaseModel):
    zero: list[str]
    reasons: dict[str, str]
    classes: dict[str, str]
    rests_on: dict[str, list[str]]
    paper: PaperCheck | None = Field(default=None, description=(
        "for an arm with the Stanford arm's joint types (RRPRRR): which of the 35 functions "
        "the paper's §4 lists as zero are found zero"))


class ExpressionsRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "mode": "numeric", "functions": ["D11", "D123"]}]})

    arm: ArmRef
    mode: Mode = "numeric"
    functions: list[FunctionName] | None = Field(default=None, max_length=1000)


class CollectedForm(BaseModel):
    """A function collected on its parametric symbols, as the paper groups it (§3;
    app.dynamics.collect): exactly the function, written differently."""

    text: str
    latex: str
    mathml: str = Field(description="the whole collected form in one <math>")
    groups: list[list[str]] = Field(description=(
        "presentation MathML group by group, each group as the pieces a line may break "
        "between, each a complete <math>: \"J_xx5 (2\", \"− S₂²\", …, \"+ S₂² S₅²)\""))
    terms: int = Field(description="top-level terms as written (one per group)")


class Expression(BaseModel):
    model_config = ConfigDict(populate_by_name=True)

    text: str
    latex: str
    mathml: str
    collected: CollectedForm = Field(description=(
        "the same function collected on the parameters (mass, first and second moments, "
        "lengths, gravity) with the joint variables' products grouped; in numeric mode, "
        "where the parameters are numbers, the expanded terms"))
    zero: bool
    class_: str = Field(alias="class", serialization_alias="class")
    reason: str
    ops: dict[str, dict[str, int]]


Rows = list[list[FiniteFloat]] | list[FiniteFloat]


class SampleSet(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"q": [[0, 0, 0.5, 0, 0, 0]], "qd": [[0.1] * 6], "qdd": [[0.2] * 6]}]})

    q: Rows
    qd: Rows
    qdd: Rows


class EvaluateRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "samples": {"q": [[0, 0, 0.5, 0, 0, 0]], "qd": [[0.1] * 6],
                                  "qdd": [[0.2] * 6]}}]})

    arm: ArmRef
    samples: SampleSet


class Evaluation(BaseModel):
    F: list[list[float]]
    D_ij: list[list[list[float]]]
    D_ijk: list[list[list[list[float]]]]
    D_i: list[list[float]]


# -- reports ------------------------------------------------------------------------------------
class Loose(BaseModel):
    """Extra fields are kept (the page saves whole answers); the fields read are typed."""

    model_config = ConfigDict(extra="allow")


class WorkedRequest(Strict):
    """One function worked out term by term (Eq. 2, 3 or 4; app/dynamics/worked.py)."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "mode": "symbolic", "function": "D12"}]})

    arm: ArmRef
    mode: Mode = "symbolic"
    function: FunctionName


class WorkedDerivation(Loose):
    """The paper's sum for one function on the arm: the p that enter (``first`` to ``n``) and
    those ``excluded``, per p the term before and after C² → 1 − S² (``before``, ``after``:
    text, LaTeX, MathML, monomials; ``typeset`` false past ``max_printed`` monomials, a
    ``too_large`` term not expanded past ``budget``), why a zero term vanishes (``why``:
    geometry, inertia, cancel; ``reason``), the ``total`` and whether it ``agrees`` with the
    engine's function; ``zero``/``class``/``reason`` the function's own zero class."""

    name: str
    canonical: str
    equation: int
    kind: str
    terms: list[dict[str, Any]]
    agrees: bool | None


Label = Annotated[str, StringConstraints(max_length=200)]
Series = list[FiniteFloat]


class ReportTerm(Loose):
    label: Label
    function: Label | None = None
    kind: Label | None = None
    peak: FiniteFloat | None = None
    rms: FiniteFloat | None = None
    share: FiniteFloat | None = None


class ReportForce(Loose):
    joint: Annotated[int, Field(strict=True, ge=1, le=64)]
    F: Series = []
    peak: FiniteFloat | None = None
    rms: FiniteFloat | None = None
    by_kind: dict[TermKind, Series] = {}
    terms: list[ReportTerm] = []


class RankedTerm(Loose):
    joint: Annotated[int, Field(strict=True, ge=1, le=64)]
    label: Label
    function: Label | None = None
    kind: Label | None = None
    share: FiniteFloat | None = None


class ErrorSize(Loose):
    max: FiniteFloat | None = None
    rms: FiniteFloat | None = None


class ReportOps(Loose):
    """The generated code's counts: the exact F (the cheaper of the closed form and Newton–
    Euler: ``exact_form``), the exact closed form's, the simplified model's."""

    exact: dict[Label, StrictInt] | None = None
    exact_form: Literal["lagrange", "rnea"] | None = None
    exact_closed_form: dict[Label, StrictInt] | None = None
    simplified: dict[Label, StrictInt] | None = None


class ReportSimplified(Loose):
    kept: list[Label] = []
    dropped: list[Label] = []
    accuracy: dict[Label, dict[Label, ErrorSize]] = {}
    ops: ReportOps | None = None


class ReportSignificance(Loose):
    """What the report page and the browser page read of a significance report."""

    t: Series = []
    forces: list[ReportForce] = []
    totals: dict[Label, FiniteFloat] = {}
    ranking: list[RankedTerm] = []
    threshold: FiniteFloat | None = None
    simplified: ReportSimplified | None = None


class ReportSpeeds(Loose):
    speeds: Series
    kinds: dict[Label, Series] = {}


class ReportResults(Loose):
    """A report's ``results``: each field the report renderer reads is checked at save, so a
    saved report always opens; other fields are stored as they are."""

    significance: ReportSignificance | None = None
    speeds: ReportSpeeds | None = None


def _thresholds_form(value: Any) -> str:
    if isinstance(value, dict):
        return "thresholds-by-name"
    return "thresholds-list" if isinstance(value, list) else "thresholds-number"


Thresholds = Annotated[
    Annotated[dict[Label, FiniteFloat | None], Field(max_length=100),
              Tag("thresholds-by-name")]
    | Annotated[list[FiniteFloat | None], Field(max_length=1000), Tag("thresholds-list")]
    | Annotated[FiniteFloat, Tag("thresholds-number")],
    Discriminator(_thresholds_form),
    Field(description="the thresholds the results were computed with: a number, a list of "
                      'numbers, or numbers by name ({"significance": 0.05}); numbers only '
                      "(no booleans, no numeric text), null for none")]
"""A report's thresholds, as the schema says them: strict, so ``false`` or ``"0.05"`` is
refused (a strict number), not read as 0 or 0.05."""


class ReportRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"title": "Stanford arm, quintic", "arm": "stanford", "motion": QUINTIC_EXAMPLE,
         "thresholds": {"epsilon": 0.05}, "results": {}}]})

    title: str = Field(default="Report", min_length=1, max_length=200)
    arm: ArmRef
    mode: Mode = "numeric"
    motion: dict[str, Any] | None = None
    thresholds: Thresholds | None = None
    results: ReportResults = Field(default_factory=ReportResults)


class ReportCreated(BaseModel):
    id: str
    url: str
    owner_token: str = Field(description="keep it: DELETE /api/reports/{id} and GET "
                                         "/api/reports need it (Authorization: Bearer ...)")


class ReportSummary(BaseModel):
    id: str
    title: str
    created: datetime


class Report(BaseModel):
    id: str
    title: str
    created: datetime
    arm: dict[str, Any]
    mode: Mode
    motion: dict[str, Any] | None
    thresholds: dict[str, Any] | list[Any] | float | None
    results: dict[str, Any]
    computed: dict[str, Any] = Field(description="what the server derived for the report: "
                                                 "zeros, exact equations (MathML), op counts")


# -- the 3D view ----------------------------------------------------------------------------------
class ViewForce(Loose):
    """One entry of a significance report's ``forces``, as the 3D view reads it."""

    joint: Annotated[int, Field(strict=True, ge=1, le=64)]
    by_kind: dict[TermKind, Series] = {}


# -- analysis -----------------------------------------------------------------------------------
Share = Annotated[float, Field(ge=0, le=1, strict=True, allow_inf_nan=False)]
LockMap = dict[str, FiniteFloat | str]
MotionDoc = Annotated[dict[str, Any], Field(
    description="a motion (docs/api-contract.md, Motions): quintic, sinusoid, spline, samples")]
WorkspaceDoc = Annotated[dict[str, Any], Field(
    description='workspace samples: {"samples", "velocity", "acceleration", "seed"}')]


class SignificanceRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "motion": QUINTIC_EXAMPLE, "threshold": 0.05}]})

    arm: ArmRef
    motion: MotionDoc | None = Field(None, description=(
        "the motion the terms are weighed along; without it, the workspace samples"))
    threshold: Share | None = None
    workspace: WorkspaceDoc | None = Field(None, description=(
        "with a motion: the box the simplified model's error is searched over; without one: "
        "also the samples the terms are weighed over (docs/motions.md, Workspace sampling)"))
    lock: LockMap | None = None
    series: Literal["lists", "base64"] = Field("lists", description=(
        "how the answer's series (t, q, forces[].F, forces[].by_kind, simplified.F) are "
        "written: JSON lists of numbers, or each as {dtype, base64[, shape]}, the base64 of "
        "its values little-endian (docs/api-contract.md, Encoding of the web answers)"))


class SpeedsRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "motion": QUINTIC_EXAMPLE, "speeds": [0.5, 1, 2]}]})

    arm: ArmRef
    motion: MotionDoc
    speeds: list[Annotated[float, Field(ge=1e-6, le=1000, strict=True,
                                        allow_inf_nan=False)]] = Field(
        default=[0.1, 1.0, 3.0], min_length=1, max_length=50)
    lock: LockMap | None = None


class SimplifyRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "motion": QUINTIC_EXAMPLE, "function": "D11", "accuracy": 0.95}]})

    arm: ArmRef
    motion: MotionDoc | None = None
    workspace: WorkspaceDoc | None = None
    function: FunctionName | None = None
    accuracy: Annotated[float, Field(gt=0, lt=1, strict=True, allow_inf_nan=False)] = 0.95
    lock: LockMap | None = None


class CodegenRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "lang": "c", "lock": {"4": 0, "5": 0, "6": 0}}]})

    arm: ArmRef
    lang: Literal["c", "python", "latex", "matlab"] = "c"
    function: FunctionName | None = None
    threshold: Share | None = None
    error: Annotated[float, Field(gt=0, lt=1, strict=True, allow_inf_nan=False, description=(
        "a target worst error (0.01: 1 %): the fewest-operation threshold model within it "
        "over the workspace box (app.analysis.choose)"))] | None = None
    motion: MotionDoc | None = None
    workspace: WorkspaceDoc | None = None
    lock: LockMap | None = None


class Code(BaseModel):
    code: str
    ops: dict[str, int]
    lang: str
    outputs: list[str]
    form: Literal["lagrange", "rnea"] = Field(default="lagrange", description=(
        "the form generated: the closed form (Eq. 1) or Newton-Euler, whichever is cheaper"))
    alternatives: dict[str, dict[str, int]] = Field(default_factory=dict, description=(
        "the operation counts of each form considered"))
    error: ModelError | None = None
    note: str = Field(default="", description=(
        "why the exact model was generated where a simplified one was asked for (a dense "
        "arm, or a simplified model no cheaper than the exact one); empty otherwise"))
    choice: dict[str, Any] | None = Field(default=None, description=(
        "with a target error: the threshold chosen and every threshold model tried"))


# -- the analyses' answers: app.analysis.results, with the series as the edge writes them -----
class Packed(BaseModel):
    """A series packed (``series: "base64"``): its values little-endian, base64."""

    dtype: Literal["float32", "float64"]
    base64: str
    shape: list[int] | None = Field(default=None, description="[rows, columns] of a 2-D array")


PlotSeries = list[float] | Packed
"""A series as app.web.answers writes it: float32 numbers (float64 beyond float32's range), or
packed."""

SignificanceAnswer = TypeAliasType(
    "SignificanceAnswer", SignificanceReport[PlotSeries, list[list[float]] | Packed])
SpeedsAnswer = TypeAliasType("SpeedsAnswer", SpeedSweep)
SimplifyAnswer = TypeAliasType("SimplifyAnswer", SimplifyReport)


class LockRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "lock": {"4": 0, "5": 0, "6": "90deg"}}]})

    arm: ArmRef
    lock: LockMap


BUSY = {503: {"model": Message, "description": "the derivation queue is full; see Retry-After"}}
"""The OpenAPI description of a 503 for the routes that may wait for a worker."""
BUSY[429] = {"model": Message, "description": "this client has its maximum of derivations "
                                              "under way (TERMSCOPE_JOBS_PER_CLIENT); see "
                                              "Retry-After"}


# -- identification (app/web/routes/identification.py) --------------------------------------
class RegressorRequest(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "puma560", "drives": "arm"}]})

    arm: ArmRef
    drives: Literal["arm", "all", "none"] = Field(
        "arm", description="the drive's columns: those of the arm's rotors and friction, "
                           "all joints', or none (links only)")
    basis: Literal["pseudo-inertia", "inertia"] = Field(
        "pseudo-inertia", description="standard parameters Jxx1 … m1 (the paper's "
                                      "pseudo-inertias) or Khalil's XX1 … M1")


class BaseParameterEntry(BaseModel):
    name: str
    expression: str
    value: float
    coefficients: dict[str, float]
    latex: str = Field(description="the expression typeset (app/dynamics/printing.py)")
    mathml: str = Field(description="the expression as presentation MathML")


class RegressorAnswer(BaseModel):
    arm: str
    standard: list[str]
    standard_values: dict[str, float]
    base: list[BaseParameterEntry]
    count: int
    identifiable: dict[str, list[str]]
    why: dict[str, str] = Field(description="why each standard parameter not identifiable "
                                            "alone is not: the rule, or its base parameters")
    rank_test: dict[str, int | float | str]
    drives: str
    regrouping_rules: dict[str, int]


DrivesOption = Literal["arm", "all", "none"]
StrictBool = Annotated[bool, Field(strict=True)]
MAX_STATES = 100_000
"""Rows a request may carry before the settings' limit (TERMSCOPE_MAX_SAMPLES) is checked."""
MeasuredRows = Annotated[list[Annotated[list[FiniteFloat], Field(max_length=64)]],
                         Field(min_length=1, max_length=MAX_STATES)]


class Measurements(Strict):
    """N measured states: q, q̇, q̈ and τ, each N rows of one value per joint."""

    q: MeasuredRows
    qd: MeasuredRows
    qdd: MeasuredRows
    tau: MeasuredRows


class IdentifyRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "planar_2r", "samples": {"q": [[0, 0]] * 8, "qd": [[1, 0.5]] * 8,
                                         "qdd": [[0.2, 1]] * 8, "tau": [[1, 2]] * 8}}]})

    arm: ArmRef
    samples: Measurements
    drives: DrivesOption = "arm"
    basis: Literal["pseudo-inertia", "inertia"] = "pseudo-inertia"
    weighted: StrictBool = Field(False, description="each joint's rows scaled by its "
                                                    "residual standard deviation")


class IdentifiedEntry(BaseModel):
    name: str
    expression: str
    estimate: float
    std: float
    relative_std_percent: float | None
    arm_value: float


class IdentifyAnswer(BaseModel):
    arm: str
    base: list[IdentifiedEntry]
    count: int
    states: int
    condition_number: float
    weighted: bool
    residual_rms: list[float]


class SimulateIdentificationRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "stanford", "noise": 0.05, "samples": 300, "seed": 0}]})

    arm: ArmRef
    noise: Annotated[float, Field(ge=0, le=1e4, strict=True, allow_inf_nan=False,
                                  description="standard deviation of the torque noise, "
                                              "N·m (N at a prismatic joint)")]
    samples: Annotated[int, Field(ge=2, le=5000, strict=True)] = 300
    seed: Annotated[int, Field(ge=0, le=2**32 - 1, strict=True)] = 0
    drives: DrivesOption = "arm"
    duration: Annotated[float, Field(gt=0, le=1e4, strict=True, allow_inf_nan=False)] = 10.0
    harmonics: Annotated[int, Field(ge=1, le=20, strict=True)] = 5
    velocity: Annotated[float, Field(gt=0, le=1e3, strict=True, allow_inf_nan=False)] = 1.0
    acceleration: Annotated[float, Field(gt=0, le=1e4, strict=True, allow_inf_nan=False)] = 1.0
    evaluations: Annotated[int, Field(ge=0, le=5000, strict=True, description=(
        "the trajectory search's budget after the best of 40 random starts: candidates its "
        "line searches evaluate, 10 a batch (0: that start)"))] = 1000
    weighted: StrictBool = False


class SimulatedEntry(IdentifiedEntry):
    true: float
    error: float


class SimulatedIdentification(BaseModel):
    arm: str
    base: list[SimulatedEntry]
    count: int
    states: int
    condition_number: float
    weighted: bool
    residual_rms: list[float]
    noise: float
    seed: int
    drives: str
    excitation: dict[str, float | int]
    tau_rms: list[float]
    max_error_relative: float
    within_one_std: int
    within_two_std: int


class IdentificationCreated(BaseModel):
    id: str
    status: JobStatus


class IdentificationStatus(FollowedJob):
    result: SimulatedIdentification | None = Field(default=None, description="once done")


# -- control: closed-loop simulation (app/web/routes/control.py) ------------------------------
ControlLaw = Literal["computed-torque", "pd-gravity", "pd"]
KeepInertia = Literal["diagonal", "all"]
SWEEP_THRESHOLDS = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2]
"""The default sweep: docs/paper-reproduction.md's tables."""
Positive = Annotated[float, Field(gt=0, strict=True, allow_inf_nan=False)]
Perturb = Annotated[float, Field(ge=0, le=90, strict=True, allow_inf_nan=False)]


class ControlOptions(Strict):
    """What every simulation request shares: the arm, the motion, the law, its gains and the
    integrator (app/analysis/simulate.py; defaults docs/simulation.md)."""

    arm: ArmRef
    motion: MotionDoc
    lock: LockMap | None = None
    controller: ControlLaw = "computed-torque"
    omega: Annotated[Positive, Field(le=1000, description="natural frequency ω_n of the "
                                                          "error dynamics, rad/s")] = 20.0
    zeta: Annotated[Positive, Field(le=100, description="damping ratio ζ")] = 1.0
    step: Annotated[Positive, Field(ge=1e-4, le=0.05, description="RK4 step, s")] = 1e-3
    keep_inertia: KeepInertia | None = Field(
        None, description="keep a simplified model's inertia terms whole: M's diagonal, or all "
                          "of M (the joints' loop gains)")
    points: Annotated[int, Field(strict=True, ge=2, le=2000, description=(
        "states per series in the answer (every k-th step, the last always)"))] = 300


class SimulateRequest(ControlOptions):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "puma560", "motion": {"type": "quintic", "from": "zero", "to": "qr",
                                      "duration": 2}, "threshold": 0.01}]})

    threshold: Share | None = None
    error: Annotated[float, Field(gt=0, lt=1, strict=True, allow_inf_nan=False)] | None = None
    perturb: Perturb | None = None
    seed: Annotated[int, Field(strict=True, ge=0, le=2**32 - 1)] = 0


class SweepRequest(ControlOptions):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "puma560", "motion": {"type": "quintic", "from": "zero", "to": "qr",
                                      "duration": 2}, "thresholds": [0.01, 0.1]}]})

    thresholds: list[Annotated[float, Field(ge=0, lt=1, strict=True, allow_inf_nan=False)]] = \
        Field(default_factory=lambda: list(SWEEP_THRESHOLDS), min_length=1, max_length=12,
              description="the ε of each simplified model (the exact model comes first)")


class TrackingError(BaseModel):
    max: list[float]
    rms: list[float]


class SimulateAnswer(Loose):
    """`termscope simulate --json`'s answer, series at ``points`` instants; ``error`` =
    q_desired − q."""

    t: list[float]
    q: list[list[float | None]]
    q_desired: list[list[float | None]]
    tau: list[list[float | None]]
    error: list[list[float | None]]
    tracking_error: TrackingError
    model: dict[str, Any]
    controller: dict[str, Any]
    integrator: dict[str, Any]
    torque_limit: dict[str, Any]
    warnings: list[str] = []


class SweepRow(Loose):
    threshold: float | None = Field(description="ε; null: the exact model")
    mul: int | None = None
    add: int | None = None
    trig: int | None = None
    form: str | None = None
    max: float | None = Field(description="the worst joint's max |q_d − q|; null: diverged")
    rms: float | None
    clipped: int
    no_feedback: int


class SweepRun(Loose):
    error: list[list[float | None]]
    q: list[list[float | None]]
    tracking_error: TrackingError | None
    warnings: list[str] = []


class SweepAnswer(Loose):
    rows: list[SweepRow]
    t: list[float]
    q_desired: list[list[float | None]]
    runs: list[SweepRun]
    controller: dict[str, Any]
    keep_inertia: KeepInertia | None = None
    integrator: dict[str, Any]


class SweepCreated(BaseModel):
    id: str
    status: JobStatus


class SweepStatus(FollowedJob):
    result: SweepAnswer | None = Field(default=None, description="once done")
