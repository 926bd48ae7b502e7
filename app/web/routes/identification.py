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
them: seconds of search, so a job of the pool (progress, time limit, cancellation).
"""

from __future__ import annotations

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from app.dynamics.identifiability import typeset_summary
from app.dynamics.identification import identified_answer
from app.web.deps import EngineDep, SettingsDep, resolve_arm
from app.web.engine import job_result
from app.web.limits import check_count
from app.web.schemas import (
    BUSY,
    IdentifyAnswer,
    IdentifyRequest,
    RegressorAnswer,
    RegressorRequest,
    SimulatedIdentification,
    SimulateIdentificationRequest,
)

router = APIRouter(prefix="/api", tags=["identification"])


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


@router.post("/identify/simulate", responses=BUSY)
async def simulate(body: SimulateIdentificationRequest, engine: EngineDep
                   ) -> SimulatedIdentification:
    """Identification on simulated measurements: an exciting trajectory, the model's torques
    along it with seeded Gaussian noise, least squares; identified beside true β."""
    arm = resolve_arm(body.arm)
    models = await engine.models(arm, "symbolic")
    options = body.model_dump(exclude={"arm"})
    options["period"] = options.pop("duration")
    job = engine.pool.submit("identification", {"model": models.symbolic, "options": options})
    await job_result(job)
    return SimulatedIdentification(**job.result)
