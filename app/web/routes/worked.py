"""POST /api/worked: one function of the paper worked out term by term (Eqs. 2–4) on the arm.

Thin: the arm's model from the engine's cache (derived in the pool when missing), the sum
built in a job of the pool (app/analysis/tasks.py ``worked``: symbolic products for seconds on a
dense arm, under the job time limit), memoised per structure (symbolic mode) or values
(numeric), and the function's zero class beside it.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from app.analysis.tasks import WorkedTask
from app.web.deps import EngineDep, resolve_arm
from app.web.engine import job_result, values_key
from app.web.schemas import BUSY, WorkedDerivation, WorkedRequest
from app.web.views import canonical, function_names

router = APIRouter(prefix="/api", tags=["functions"])


@router.post("/worked", responses=BUSY)
async def worked(body: WorkedRequest, engine: EngineDep) -> WorkedDerivation:
    """The sum of Eq. 2 (D_ij), 3 (D_ijk) or 4 (D_i) for ``function``, term by term: which p
    contribute, each Tr(U J Uᵀ) before and after C² → 1 − S², which vanish and why, and that
    the terms add up to the engine's function. Sizes bounded (a term past its budget is
    listed, not expanded; a printed form past its limit is counted, not typeset)."""
    arm = resolve_arm(body.arm)
    models = await engine.models(arm, body.mode)
    name = function_names(models, [body.function], "function")[0]
    key = ("worked", body.mode, engine.structure(arm),
           values_key(arm) if body.mode == "numeric" else "", name)
    answer: dict[str, Any] | None = engine.remembered(key)
    if answer is None:
        job = engine.pool.submit("worked", WorkedTask(models.model(body.mode), name), key=key)
        await job_result(job)
        answer = job.result
        engine.remember(key, answer)
    zeros = await run_in_threadpool(engine.zeros, models, body.mode)
    info = zeros[canonical(models, name)]
    return WorkedDerivation(**answer, zero=info.zero, **{"class": info.kind},
                            reason=info.reason)
