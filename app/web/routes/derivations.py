"""Derivation jobs: start one, follow its progress (also as server-sent events), cancel it."""

from __future__ import annotations

from fastapi import APIRouter

from app.web.deps import EngineDep, resolve_arm
from app.web.routes.following import add_job_routes
from app.web.schemas import BUSY, DerivationCreated, DerivationRequest, DerivationStatus

router = APIRouter(prefix="/api/derivations", tags=["derivations"])


@router.post("", status_code=202, responses=BUSY)
async def start(body: DerivationRequest, engine: EngineDep) -> DerivationCreated:
    """Start deriving D_ij, D_ijk, D_i (Eqs. 2–4); answers at once with the job id. A job
    nobody follows (event stream, status poll) for TERMSCOPE_JOB_ABANDON_SECONDS is
    cancelled."""
    arm = resolve_arm(body.arm)
    await engine.admit(arm)
    job = engine.submit(arm, body.mode, describe=True)
    return DerivationCreated(id=job.id, status=job.status, cached=job.cached)


# a derivation answered from the cache is a finished job of the task "cached"
add_job_routes(router, "", task="derivation", also=("cached",), what="derivation",
               status_model=DerivationStatus, cancel=True)
