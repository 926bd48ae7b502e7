"""Control: what a simplified model costs a controller (docs/simulation.md).

``POST /api/simulate`` tracks the motion once in closed loop on the arm's exact plant and
answers when done (under a second for a 2 s PUMA run, plus the model's simplification);
``POST /api/simulate/sweep`` starts the trade-off — the exact model and one simplified at each
ε, in lockstep — as a job and answers its id at once (a sweep of ten models takes 5–10 s):
``GET /api/simulate/jobs/{id}`` its status and, once done, its result, ``.../events`` its
progress as server-sent events, as a derivation's. Both run in the job pool (the task
``simulation`` of app/analysis/tasks.py, calling app.analysis.control): a time limit, a bounded
queue, and none of the NumPy and symengine work in the HTTP process. Sizes are bounded before
any work (app/web/limits.py ``check_simulation``).
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from app.analysis.control import motion_duration
from app.analysis.lock import lock_joints
from app.analysis.simulate import SimulationError
from app.analysis.tasks import SimulationTask
from app.dynamics.arm import Arm
from app.web.deps import EngineDep, SettingsDep, resolve_arm
from app.web.engine import ModelService, job_result
from app.web.jobs import Job
from app.web.limits import check_simulation, checked_motion
from app.web.routes.following import add_job_routes
from app.web.schemas import (
    BUSY,
    ControlOptions,
    SimulateAnswer,
    SimulateRequest,
    SweepCreated,
    SweepRequest,
    SweepStatus,
)
from app.web.settings import Settings

router = APIRouter(prefix="/api/simulate", tags=["control"])
TASK = "simulation"
_OPTIONS = ("omega", "zeta", "step", "keep_inertia", "points")


def _arm(body: ControlOptions) -> Arm:
    arm = resolve_arm(body.arm)
    return lock_joints(arm, body.lock) if body.lock else arm


async def _submit(body: ControlOptions, engine: ModelService, settings: Settings,
                  options: dict[str, Any], thresholds: list[float] | None) -> Job:
    """Check the sizes, then queue the task with the arm's numeric model (the cache's)."""
    arm = _arm(body)
    checked_motion(body.motion, settings)
    runs = 1 + len(thresholds) if thresholds is not None else 1
    check_simulation(motion_duration(arm, body.motion), body.step, runs, body.points, arm.n,
                     settings)
    models = await engine.models(arm, "numeric")
    options = {"law": body.controller, **{k: getattr(body, k) for k in _OPTIONS}, **options}
    return engine.pool.submit(TASK, SimulationTask(arm, models.numeric, body.motion, options,
                                                   thresholds))


@router.post("", responses=BUSY)
async def simulate(body: SimulateRequest, engine: EngineDep,
                   settings: SettingsDep) -> SimulateAnswer:
    """Track the motion on the exact plant with the law and the controller's model asked
    (exact; ``threshold`` ε; ``error``, the fewest-operation model within it; ``perturb``
    %): `termscope simulate --json`, its series at ``points`` instants."""
    given = [k for k in ("threshold", "error", "perturb") if getattr(body, k) is not None]
    if len(given) > 1:  # checked here, before a job is queued for it
        raise SimulationError((given[1],), f"give one of threshold, error and perturb (got "
                                           f"{given[0]} and {given[1]})")
    if body.keep_inertia is not None and body.threshold is None:
        raise SimulationError(("keep_inertia",), "keeps a threshold model's inertia terms: "
                                                 "give it with threshold")
    job = await _submit(body, engine, settings, {
        "threshold": body.threshold, "error": body.error, "perturb": body.perturb,
        "seed": body.seed}, None)
    await job_result(job)
    return SimulateAnswer(**job.result)


@router.post("/sweep", status_code=202, responses=BUSY)
async def sweep(body: SweepRequest, engine: EngineDep, settings: SettingsDep) -> SweepCreated:
    """Start the trade-off: tracking error against the model's operations, the exact model
    and one simplified at each ε of ``thresholds``; answers the job id at once. A job nobody
    follows (event stream, status poll) for TERMSCOPE_JOB_ABANDON_SECONDS is cancelled."""
    job = await _submit(body, engine, settings, {}, list(body.thresholds))
    return SweepCreated(id=job.id, status=job.status)


add_job_routes(router, "/jobs", task=TASK, what="simulation job", status_model=SweepStatus)
