"""Analysis over motions: term significance, speed sweeps, simplification, code, locking.

Each route resolves the arm (locking joints if asked), takes the cached model and calls one
function of app.analysis: significance, speed sweeps and simplification in a thread of this
process (app.web.answers), code generation (seconds of symbolic work, with a time limit) in a
worker process of the job pool. Identical
significance and speed requests (same arm, same motion) are answered from a small cache of
answers. Numeric work uses the arm's symbolic model with
its values (one compiled evaluator per structure); simplification and code generation, which
work on the numbers inside the expressions, use the numeric model.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from app.analysis.error_bound import workspace_box
from app.analysis.lock import lock_joints
from app.analysis.motion import sample_motion, workspace_samples
from app.analysis.tasks import CodegenTask
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.vocabulary import Mode
from app.web.answers import compute_answer
from app.web.deps import EngineDep, SettingsDep, resolve_arm
from app.web.engine import ModelService, arm_key, job_result
from app.web.limits import (
    check_predicted,
    checked_motion,
    checked_workspace,
    significance_numbers,
)
from app.web.schemas import (
    BUSY,
    Code,
    CodegenRequest,
    LockRequest,
    SignificanceAnswer,
    SignificanceRequest,
    SimplifyAnswer,
    SimplifyRequest,
    SpeedsAnswer,
    SpeedsRequest,
)
from app.web.settings import Settings
from app.web.views import function_names

router = APIRouter(prefix="/api", tags=["analysis"])


def _arm(ref: Arm | str, lock: dict[str, Any] | None) -> Arm:
    arm = resolve_arm(ref)
    return lock_joints(arm, lock) if lock else arm


def _samples(arm: Arm, motion: dict | None, workspace: dict | None, settings: Settings):
    if motion is not None and workspace is not None:
        raise FieldError(("workspace",), "give motion or workspace, not both")
    if motion is not None:
        return sample_motion(arm, checked_motion(motion, settings)[0])
    return workspace_samples(arm, checked_workspace(workspace, settings)[0])


async def _computed(engine: ModelService, route: str, arm: Arm, request: str,
                    args: dict[str, Any], mode: Mode = "symbolic") -> Response:
    """The JSON of the task ``route`` over the arm's model in ``mode`` (derived in the job
    pool if need be), computed and encoded in a thread (app.web.answers), remembered for
    identical requests (``route``, the arm, the ``request``'s other fields): one answered
    before is sent again without computing. Refused (422 at motion) when larger than
    ``max_answer_bytes``."""
    key = (route, arm_key(arm), request)
    content = engine.responses.get(key)
    if content is None:
        model = (await engine.models(arm, mode)).model(mode)
        content, seconds = await compute_answer(route, model, args)
        engine.responses.put(key, content, seconds)
    return Response(content, media_type="application/json")


@router.post("/significance", responses=BUSY, response_model=SignificanceAnswer)
async def significance(body: SignificanceRequest, engine: EngineDep,
                       settings: SettingsDep) -> Response:
    """Each term's share of each F_i along the motion, or over the workspace samples when no
    motion is given (paper §3–5: "without making any assumption on the motion"); with a
    threshold ε the simplified model keeping terms of share ≥ ε, its accuracy and op counts
    (its error over the workspace box when a workspace is given)."""
    arm = _arm(body.arm, body.lock)
    if body.motion is None and body.workspace is None:
        raise FieldError(("motion",), "give a motion, or a workspace to sample instead")
    motion = None
    workspace, count = checked_workspace(body.workspace, settings)
    loc: tuple[str, ...] = ("workspace", "samples")
    if body.motion is not None:
        motion, count = checked_motion(body.motion, settings)
        loc = ("motion", "samples")
    check_predicted(significance_numbers(count, arm.n), loc, settings)
    return await _computed(engine, "significance", arm,
                           body.model_dump_json(exclude={"arm", "lock"}), {
        "motion": motion, "threshold": body.threshold, "workspace": workspace,
        "series": body.series, "max_bytes": settings.max_answer_bytes})


@router.post("/significance/speeds", responses=BUSY, response_model=SpeedsAnswer)
async def speeds(body: SpeedsRequest, engine: EngineDep,
                 settings: SettingsDep) -> Response:
    """Kind shares for the same path at several speed factors (gravity dominates slow motion)."""
    arm = _arm(body.arm, body.lock)
    motion, count = checked_motion(body.motion, settings)  # before speeds are applied
    if count * len(body.speeds) > settings.max_samples * 10:  # samples evaluated, in all
        raise FieldError(("speeds",), f"{len(body.speeds)} speeds of {count} samples: at most "
                                      f"{settings.max_samples * 10} samples in all")
    return await _computed(engine, "speeds", arm,
                           body.model_dump_json(exclude={"arm", "lock"}), {
        "motion": motion, "speeds": list(body.speeds),
        "max_bytes": settings.max_answer_bytes})


@router.post("/simplify", responses=BUSY, response_model=SimplifyAnswer)
async def simplify(body: SimplifyRequest, engine: EngineDep,
                   settings: SettingsDep) -> Response:
    """Drop insignificant monomials inside functions down to the asked accuracy."""
    arm = _arm(body.arm, body.lock)
    if body.motion is not None and body.workspace is not None:
        raise FieldError(("workspace",), "give motion or workspace, not both")
    motion = workspace = None
    if body.motion is not None:
        motion, _ = checked_motion(body.motion, settings)
    else:
        workspace, _ = checked_workspace(body.workspace, settings)
    if body.function is not None:
        function_names(await engine.models(arm, "numeric"), [body.function], "function")
    return await _computed(engine, "simplify", arm,
                           body.model_dump_json(exclude={"arm", "lock"}), {
        "motion": motion, "workspace": workspace, "function": body.function,
        "accuracy": body.accuracy, "max_bytes": settings.max_answer_bytes}, mode="numeric")


@router.post("/codegen", responses=BUSY)
async def codegen(body: CodegenRequest, engine: EngineDep, settings: SettingsDep) -> Code:
    """Code for F (exact, the terms of share ≥ threshold, or the fewest-operation threshold
    model within ``error``) or one D function; a simplified model's ``error`` is its worst
    error over the workspace box (or along the motion)."""
    arm = _arm(body.arm, body.lock)
    if body.error is not None and (body.threshold is not None or body.function is not None):
        raise FieldError(("error",), "error chooses the threshold: give it without threshold "
                                     "and function")
    simplified = body.threshold is not None or body.error is not None
    samples = _samples(arm, body.motion, body.workspace, settings) if simplified else None
    box = workspace_box(arm, body.workspace) if simplified and body.motion is None else None
    models = await engine.models(arm, "numeric")
    if body.function is not None:
        function_names(models, [body.function], "function")
    job = engine.pool.submit("codegen", CodegenTask(
        models.numeric, body.lang, samples=samples, box=box, error=body.error,
        threshold=body.threshold, function=body.function))
    await job_result(job)
    return Code(**job.result)


@router.post("/lock")
def lock(body: LockRequest) -> Arm:
    """The arm with the given joints held fixed (their links lumped into the moving ones)."""
    return _arm(body.arm, body.lock)
