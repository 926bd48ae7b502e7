"""The analysis tasks: plain functions of (task, progress) → result, each task a dataclass
of typed fields, registered once in :data:`TASKS`, which the web's job pool runs in its worker
processes (app/web/jobs.py, pebble) and its RQ workers alike (app/web/queue_tasks.py: the
same functions, the task and its result written as JSON by their fields' types).

Models cross the process boundary as themselves: a :class:`~app.dynamics.model.DerivedModel`
pickles its arm and its D_ij (Eq. 2), D_ijk (Eq. 3) and D_i (Eq. 4) expressions, and the
receiver recomputes the cheap parameter table from the arm. A model of another arm of the
same structure is re-based with :func:`~app.dynamics.model.with_arm`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, get_type_hints

from app.analysis.choose import choose_by_error
from app.analysis.codegen import generate
from app.analysis.control import run_answer, sweep_answer
from app.analysis.error_bound import Box
from app.analysis.motion.sampling import Trajectory
from app.analysis.printed import print_functions
from app.analysis.simplify import simplified_code
from app.dynamics.arm import Arm
from app.dynamics.model import DerivedModel, derive, numeric_model, with_arm
from app.dynamics.simulated import simulated_identification
from app.dynamics.summary import describe_model
from app.dynamics.vocabulary import Mode
from app.dynamics.worked import worked_derivation
from app.dynamics.zeros import classify_zeros, without_symmetries

Progress = Callable[[float, str], None]


def _scaled(progress: Progress, start: float, end: float) -> Progress:
    return lambda fraction, stage: progress(start + (end - start) * fraction, stage)


def has_symmetries(arm: Arm) -> bool:
    """Whether any link declares a parameter symmetry (then zeros need a second derivation)."""
    return any(joint.symmetry for joint in arm.joints)


@dataclass
class DerivationTask:
    """Derive ``arm``'s models: ``symbolic`` and ``unsymmetric`` when given are this
    structure's symbolic models (of any arm of it, with and without the declared symmetries)
    and are reused; ``numeric``: make the numeric model in symbolic mode too; ``describe``:
    describe_model of the ``mode`` one."""

    arm: Arm
    mode: Mode
    describe: bool = False
    numeric: bool = False
    symbolic: DerivedModel | None = None
    unsymmetric: DerivedModel | None = None


@dataclass
class Derived:
    """What :func:`derivation` answers: the symbolic, unsymmetric (arms with symmetries) and
    numeric (numeric mode, or asked) models, whether any was derived anew, the description."""

    symbolic: DerivedModel
    unsymmetric: DerivedModel | None
    numeric: DerivedModel | None
    derived: bool
    description: dict[str, Any] | None = None


def derivation(task: DerivationTask, progress: Progress) -> Derived:
    """Derive what ``task`` asks for (Eqs. 2–4), reusing the symbolic models it carries."""
    arm = task.arm
    derived_any = False
    if task.symbolic is not None:
        symbolic = with_arm(task.symbolic, arm)
    else:
        derived_any = True
        symbolic = derive(arm, "symbolic", progress=_scaled(progress, 0.0, 0.6))
    unsymmetric = None
    if has_symmetries(arm):
        plain = without_symmetries(arm)
        if task.unsymmetric is not None:
            unsymmetric = with_arm(task.unsymmetric, plain)
        else:
            derived_any = True
            unsymmetric = derive(plain, "symbolic", progress=_scaled(progress, 0.6, 0.75))
    result = Derived(symbolic, unsymmetric, None, derived_any)
    model = symbolic
    if task.mode == "numeric" or task.numeric:
        progress(0.75, "numeric values substituted")
        result.numeric = numeric_model(symbolic, arm)
        if task.mode == "numeric":
            model = result.numeric
    if task.describe:
        progress(0.8, "zeros and operation counts")
        zeros = classify_zeros(model, symbolic=symbolic, unsymmetric=unsymmetric)
        result.description = describe_model(model, zeros=zeros)
    progress(1.0, "done")
    return result


@dataclass
class CodegenTask:
    """Code for the ``numeric`` model in ``lang``: F exact, F at ``threshold`` along
    ``samples`` with its worst error over ``box`` (None: along the samples), the
    fewest-operation threshold model within ``error``, or the one ``function``."""

    numeric: DerivedModel
    lang: str
    samples: Trajectory | None = None
    box: Box | None = None
    error: float | None = None
    threshold: float | None = None
    function: str | None = None


def codegen(task: CodegenTask, progress: Progress) -> dict[str, Any]:
    """Generated code for ``task`` (terms, then sub-terms: ``simplify.simplified_code``, as
    the CLI; ``choose.choose_by_error`` for a target error). Symbolic printing and
    Horner/CSE work hold the GIL for seconds: it runs here, not in the server."""
    model, box, samples = task.numeric, task.box, task.samples
    choice = None
    if task.error is not None:
        progress(0.1, "choosing the threshold by its error")
        choice = choose_by_error(model, samples, box, task.error)
        progress(0.8, "code generation")
        code = simplified_code(model, samples, choice.chosen.threshold, lang=task.lang,
                               reduced=choice.chosen.reduced, error=choice.chosen.error)
    elif samples is not None and not task.function:
        progress(0.3, "code generation and its error over the box")
        code = simplified_code(model, samples, task.threshold, lang=task.lang, box=box)
    else:
        progress(0.3, "code generation")
        code = generate(model, lang=task.lang, function=task.function)
    return {"code": code.code, "ops": code.ops, "lang": code.language,
            "outputs": list(code.outputs), "form": code.form,
            "alternatives": code.alternatives, "error": code.error, "note": code.note,
            "choice": choice.as_dict() if choice is not None else None}


@dataclass
class ExpressionsTask:
    """Print the functions ``names`` of ``model``, at most ``max_bytes`` of them with the
    ``used`` bytes already printed (TooLargeError at ``loc`` past it, naming ``setting``;
    with ``partial``, those that fit)."""

    model: DerivedModel
    names: list[str]
    max_bytes: int
    loc: tuple[str | int, ...]
    setting: str
    used: int = 0
    partial: bool = False


def expressions(task: ExpressionsTask, progress: Progress) -> dict[str, Any]:
    """The functions of ``task`` printed (app/analysis/printed.py). Printing a 7-joint arm's
    functions takes minutes of symengine and SymPy work holding the GIL: it runs here, under
    the job time limit."""
    printed = print_functions(task.model, list(task.names), max_bytes=task.max_bytes,
                              loc=tuple(task.loc), setting=task.setting, used=task.used,
                              progress=progress, partial=task.partial)
    progress(1.0, "printed")
    return printed


@dataclass
class WorkedTask:
    """The function ``name`` of ``model`` worked out term by term."""

    model: DerivedModel
    name: str


def worked(task: WorkedTask, progress: Progress) -> dict[str, Any]:
    """The sum of Eq. 2, 3 or 4 for ``task.name`` term by term (app/dynamics/worked.py): a
    few products of 4 × 4 matrices for a library arm, seconds for a dense 7-joint one
    (bounded by its budget), so here, under the job time limit, not in the server."""
    progress(0.1, f"the sum of {task.name} term by term")
    answer = worked_derivation(task.model, task.name)
    progress(1.0, "done")
    return answer


@dataclass
class IdentificationTask:
    """A simulated identification on the arm of the symbolic ``model``, with ``options`` as
    the request gives them (app/dynamics/simulated.py's keywords)."""

    model: DerivedModel
    options: dict[str, Any]


def identification(task: IdentificationTask, progress: Progress) -> dict[str, Any]:
    """Simulated identification (app/dynamics/simulated.py): the exciting trajectory's search
    (batched line searches in NumPy; Eq. 1 compiled for the torques, ~1 s for a 6-joint
    arm), the torques with noise, least squares."""
    return simulated_identification(task.model, progress=progress, **task.options)


@dataclass
class SimulationTask:
    """A closed-loop run of ``arm`` tracking ``motion`` (a motion document) on its exact
    plant (``options``: law, gains, step, the controller's model; ``numeric``: the arm's
    numeric model), or with ``thresholds`` the sweep of those ε beside the exact model."""

    arm: Arm
    numeric: DerivedModel
    motion: dict[str, Any]
    options: dict[str, Any]
    thresholds: list[float] | None = None


def simulation(task: SimulationTask, progress: Progress) -> dict[str, Any]:
    """The run or the sweep of ``task`` (app.analysis.control). A sweep of ten PUMA models
    takes 5–8 s of NumPy and symengine work: a job, with progress."""
    options = dict(task.options)
    if task.thresholds is not None:
        return sweep_answer(task.arm, task.motion, task.thresholds, model=task.numeric,
                            progress=progress, **options)
    return run_answer(task.arm, task.motion, model=task.numeric, progress=progress, **options)


TASKS: dict[str, Callable[[Any, Progress], Any]] = {
    "derivation": derivation, "codegen": codegen, "expressions": expressions,
    "simulation": simulation, "worked": worked, "identification": identification}
"""The tasks by name (what a job names; an RQ worker runs no other)."""

TASK_TYPES: dict[str, type] = {name: get_type_hints(function)["task"]
                               for name, function in TASKS.items()}
"""Each task's dataclass, as its function declares it (what the RQ payload is read back as,
field by field)."""
