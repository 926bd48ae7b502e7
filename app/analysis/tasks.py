"""The analysis tasks: plain functions of (payload, progress) → result, registered once in
:data:`TASKS`, which the web's job pool runs in its worker processes (app/web/jobs.py, pebble)
and its RQ workers alike (app/web/queue_tasks.py: the same functions on JSON payloads).

Models cross the process boundary as themselves: a :class:`~app.dynamics.model.DerivedModel`
pickles its arm and its D_ij (Eq. 2), D_ijk (Eq. 3) and D_i (Eq. 4) expressions, and the
receiver recomputes the cheap parameter table from the arm. A model of another arm of the
same structure is re-based with :func:`~app.dynamics.model.with_arm`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from app.analysis.choose import choose_by_error
from app.analysis.codegen import generate
from app.analysis.control import run_answer, sweep_answer
from app.analysis.printed import print_functions
from app.analysis.simplify import simplified_code
from app.dynamics.arm import Arm, arm_from_data
from app.dynamics.model import derive, numeric_model, with_arm
from app.dynamics.simulated import simulated_identification
from app.dynamics.summary import describe_model
from app.dynamics.worked import worked_derivation
from app.dynamics.zeros import classify_zeros, without_symmetries

Progress = Callable[[float, str], None]


def _scaled(progress: Progress, start: float, end: float) -> Progress:
    return lambda fraction, stage: progress(start + (end - start) * fraction, stage)


def has_symmetries(arm: Arm) -> bool:
    """Whether any link declares a parameter symmetry (then zeros need a second derivation)."""
    return any(joint.symmetry for joint in arm.joints)


def derivation(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Derive what ``payload`` asks for, reusing the symbolic models it carries.

    payload: ``arm`` (an Arm or arm data), ``mode``, ``describe`` (bool), and optionally
    ``symbolic`` and ``unsymmetric`` (this structure's symbolic models, of any arm of it, with
    and without the declared symmetries) and ``numeric`` (make the numeric model in symbolic
    mode too). Answers the symbolic, unsymmetric and (numeric mode, or ``numeric``) numeric
    models of the arm, and ``description`` = describe_model of the ``mode`` one when asked.
    """
    arm = payload["arm"] if isinstance(payload["arm"], Arm) else arm_from_data(payload["arm"])
    mode = payload["mode"]
    derived_any = False
    if payload.get("symbolic"):
        symbolic = with_arm(payload["symbolic"], arm)
    else:
        derived_any = True
        symbolic = derive(arm, "symbolic", progress=_scaled(progress, 0.0, 0.6))
    unsymmetric = None
    if has_symmetries(arm):
        plain = without_symmetries(arm)
        if payload.get("unsymmetric"):
            unsymmetric = with_arm(payload["unsymmetric"], plain)
        else:
            derived_any = True
            unsymmetric = derive(plain, "symbolic", progress=_scaled(progress, 0.6, 0.75))
    result: dict[str, Any] = {"symbolic": symbolic, "unsymmetric": unsymmetric,
                              "numeric": None, "derived": derived_any}
    model = symbolic
    if mode == "numeric" or payload.get("numeric"):
        progress(0.75, "numeric values substituted")
        result["numeric"] = numeric_model(symbolic, arm)
        if mode == "numeric":
            model = result["numeric"]
    if payload.get("describe"):
        progress(0.8, "zeros and operation counts")
        zeros = classify_zeros(model, symbolic=symbolic, unsymmetric=unsymmetric)
        result["description"] = describe_model(model, zeros=zeros)
    progress(1.0, "done")
    return result


def codegen(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Generated code for the numeric model in ``payload``: F exact, F at ``threshold`` along
    ``samples`` (terms, then sub-terms: ``simplify.simplified_code``, as the CLI) with its
    worst error over ``box`` (None: along the samples), the fewest-operation threshold model
    within a target ``error`` (``choose.choose_by_error``), or one function. Symbolic printing
    and Horner/CSE work hold the GIL for seconds: it runs here, not in the server."""
    model = payload["numeric"]
    box, samples = payload.get("box"), payload.get("samples")
    choice = None
    if payload.get("error") is not None:
        progress(0.1, "choosing the threshold by its error")
        choice = choose_by_error(model, samples, box, payload["error"])
        progress(0.8, "code generation")
        code = simplified_code(model, samples, choice.chosen.threshold, lang=payload["lang"],
                               reduced=choice.chosen.reduced, error=choice.chosen.error)
    elif samples is not None and not payload.get("function"):
        progress(0.3, "code generation and its error over the box")
        code = simplified_code(model, samples, payload["threshold"], lang=payload["lang"],
                               box=box)
    else:
        progress(0.3, "code generation")
        code = generate(model, lang=payload["lang"], function=payload.get("function"))
    return {"code": code.code, "ops": code.ops, "lang": code.language,
            "outputs": list(code.outputs), "form": code.form,
            "alternatives": code.alternatives, "error": code.error, "note": code.note,
            "choice": choice.as_dict() if choice is not None else None}


def expressions(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """The functions ``names`` of the model in ``payload`` printed (app/analysis/printed.py), at
    most ``max_bytes`` of them with the ``used`` bytes already printed (TooLargeError at
    ``loc`` past it, naming ``setting``). Printing a 7-joint arm's functions takes minutes of
    symengine and SymPy work holding the GIL: it runs here, under the job time limit."""
    printed = print_functions(payload["model"], list(payload["names"]),
                              max_bytes=payload["max_bytes"], loc=tuple(payload["loc"]),
                              setting=payload["setting"], used=payload.get("used", 0),
                              progress=progress, partial=payload.get("partial", False))
    progress(1.0, "printed")
    return printed


def worked(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """One function of the ``model`` worked out term by term (app/dynamics/worked.py): a few
    products of 4 × 4 matrices for a library arm, seconds for a dense 7-joint one (bounded
    by its budget), so here, under the job time limit, not in the server."""
    progress(0.1, f"the sum of {payload['name']} term by term")
    answer = worked_derivation(payload["model"], payload["name"])
    progress(1.0, "done")
    return answer


def identification(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """Simulated identification on the arm of the symbolic ``model`` (app/dynamics/simulated.py):
    the exciting trajectory's search (batched line searches in NumPy; Eq. 1 compiled for the
    torques, ~1 s for a 6-joint arm), the torques with noise, least squares; ``options`` as
    the request gives them."""
    return simulated_identification(payload["model"], progress=progress, **payload["options"])


def simulation(payload: dict[str, Any], progress: Progress) -> dict[str, Any]:
    """A closed-loop run of ``arm`` tracking ``motion`` on its exact plant (``options``: law,
    gains, step, the controller's model; ``numeric``: the arm's numeric model), or with
    ``thresholds`` the sweep of those ε beside the exact model (app.analysis.control). A
    sweep of ten PUMA models takes 5–8 s of NumPy and symengine work: a job, with progress."""
    arm, options = payload["arm"], dict(payload["options"])
    if payload.get("thresholds") is not None:
        return sweep_answer(arm, payload["motion"], payload["thresholds"],
                            model=payload["numeric"], progress=progress, **options)
    return run_answer(arm, payload["motion"], model=payload["numeric"], progress=progress,
                      **options)


TASKS: dict[str, Callable[[dict[str, Any], Progress], Any]] = {
    "identification": identification,
    "derivation": derivation, "codegen": codegen, "expressions": expressions,
    "simulation": simulation, "worked": worked}
