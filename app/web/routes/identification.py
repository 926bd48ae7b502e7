"""Identification: the base parameters of an arm (docs/identification.md).

``POST /api/regressor`` answers what ``termscope regressor ARM --json`` prints: the standard
parameters, the base parameters with their expressions and values, the count, which standard
parameters are identifiable alone, only in combinations or not at all, the rank test's
figures and how many combinations Khalil's closed-form rules explain. The rank test takes a
fraction of a second (400 states, ≤ 104 columns), computed in a thread off the event loop.
"""

from __future__ import annotations

from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from app.dynamics.regrouping import regressor_summary
from app.web.deps import resolve_arm
from app.web.schemas import RegressorAnswer, RegressorRequest

router = APIRouter(prefix="/api", tags=["identification"])


@router.post("/regressor")
async def regressor(body: RegressorRequest) -> RegressorAnswer:
    """The base parameters of the arm (F = Y_B β): expressions in the standard parameters,
    values for the arm, count and identifiability (Gautier's rank test; Khalil's rules)."""
    arm = resolve_arm(body.arm)
    return RegressorAnswer(**await run_in_threadpool(regressor_summary, arm, body.drives,
                                                     body.basis))
