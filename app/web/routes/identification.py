"""Identification: the base parameters of an arm, and their estimates from data
(docs/identification.md).

``POST /api/regressor`` answers what ``termscope regressor ARM --json`` prints — the standard
parameters, the base parameters with their expressions (also typeset: LaTeX and MathML, for
the page beside the zero map) and values, the count, which standard parameters are
identifiable alone, only in combinations or not at all and why, the rank test's figures and
how many combinations Khalil's closed-form rules explain. The rank test takes a fraction of
a second (400 states, ≤ 104 columns): a thread off the event loop.

``POST /api/identify`` is ``termscope identify``: least squares on measured samples, a few
milliseconds for thousands of states, in a thread. ``POST /api/identify/simulate`` designs an
exciting trajectory, measures the model's torques along it with seeded noise and identifies
them: seconds of search, so a job of the pool (the task ``identification``: progress, time
limit, cancellation) answered 202 with its id at once and followed as the Control tab's sweep
is (routes/control.py): ``GET .../jobs/{id}`` and its server-sent ``.../events``.
"""

from __future__ import annotations

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from app.analysis.tasks import IdentificationTask
from app.dynamics.identifiability import typeset_summary
from app.dynamics.identification import identified_answer
from app.dynamics.simulated import check_simulated
from app.web.deps import EngineDep, SettingsDep, resolve_arm
from app.web.limits import check_count
from app.web.routes.following import add_job_routes
from app.web.schemas import (
    BUSY,
    IdentificationCreated,
    IdentificationStatus,
    IdentifyAnswer,
    IdentifyRequest,
    RegressorAnswer,
    RegressorRequest,
    SimulateIdentificationRequest,
)

router = APIRouter(prefix="/api", tags=["identification"])
TASK = "identification"


@router.post("/regressor")
async def regressor(body: RegressorRequest) -> RegressorAnswer:
    """The base parameters of the arm (F = Y_B β): expressions in the standard parameters
    (text, LaTeX, MathML), values for the arm, count, identifiability and why (Gautier's rank
    test; Khalil's rules)."""
    arm = resolve_arm(body.arm)
    return RegressorAnswer(**await run_in_threadpool(typeset_summary, arm, body.drives,
                                                     body.basis))


@router.post("/identify")
async def identify(body: IdentifyRequest, settings: SettingsDep) -> IdentifyAnswer:
    """β̂ by least squares from measured (q, q̇, q̈, τ): σ, %σ, cond(W_B), residual RMS."""
    arm = resolve_arm(body.arm)
    check_count(len(body.samples.q), ("samples", "q"), settings)
    return IdentifyAnswer(**await run_in_threadpool(
        identified_answer, arm, body.samples.model_dump(), body.drives, body.weighted,
        body.basis))


@router.post("/identify/simulate", status_code=202, responses=BUSY)
async def simulate(body: SimulateIdentificationRequest, engine: EngineDep
                   ) -> IdentificationCreated:
    """Start an identification on simulated measurements — an exciting trajectory, the
    model's torques along it with seeded Gaussian noise, least squares — and answer the job's
    id at once (the search takes seconds); ``GET /api/identify/simulate/jobs/{id}`` its
    status and result, ``.../events`` its progress. The request's own errors (noise, too few
    samples for the base parameters) are 422 here, before the job is queued. A job nobody
    follows for TERMSCOPE_JOB_ABANDON_SECONDS is cancelled."""
    arm = resolve_arm(body.arm)
    await run_in_threadpool(check_simulated, arm, noise=body.noise, samples=body.samples,
                            drives=body.drives)
    models = await engine.models(arm, "symbolic")
    options = body.model_dump(exclude={"arm"})
    options["period"] = options.pop("duration")
    job = engine.pool.submit(TASK, IdentificationTask(models.symbolic, options))
    return IdentificationCreated(id=job.id, status=job.status)


add_job_routes(router, "/identify/simulate/jobs", task=TASK, what="identification job",
               status_model=IdentificationStatus)
