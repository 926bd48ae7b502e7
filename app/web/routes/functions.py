"""The functions of a derived model: which are zero, their expressions, their values."""

from __future__ import annotations

import numpy as np
from fastapi import APIRouter
from starlette.concurrency import run_in_threadpool

from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate
from app.web.deps import EngineDep, SettingsDep, resolve_arm
from app.web.limits import check_count, check_predicted, evaluation_numbers
from app.web.schemas import (
    BUSY,
    EvaluateRequest,
    Evaluation,
    Expression,
    ExpressionsRequest,
    Zeros,
    ZerosRequest,
)
from app.web.views import expressions, zero_table

router = APIRouter(prefix="/api", tags=["functions"])


@router.post("/zeros", responses=BUSY)
async def zeros(body: ZerosRequest, engine: EngineDep) -> Zeros:
    """The functions that are identically zero and why (Eqs. 5, 6, geometry, symmetry)."""
    models = await engine.models(resolve_arm(body.arm), body.mode)
    info = await run_in_threadpool(engine.zeros, models, body.mode)
    return Zeros(**zero_table(info, models.arm.joint_types))


@router.post("/expressions", responses=BUSY, response_model_by_alias=True)
async def expressions_(body: ExpressionsRequest, engine: EngineDep, settings: SettingsDep
                       ) -> dict[str, Expression]:
    """Functions as text, LaTeX and MathML with zero class and operation counts. Printed in a
    worker process of the job pool, under TERMSCOPE_JOB_TIME_LIMIT, and refused (422 at
    ``functions``) once they pass TERMSCOPE_MAX_ANSWER_BYTES: all of a 7-joint arm's
    functions in symbolic mode are tens of MB."""
    arm = resolve_arm(body.arm)
    models = await engine.models(arm, body.mode)
    return await expressions(engine, models, body.mode, body.functions,
                             max_bytes=settings.max_answer_bytes)


@router.post("/evaluate", responses=BUSY)
async def evaluate_(body: EvaluateRequest, engine: EngineDep, settings: SettingsDep
                    ) -> Evaluation:
    """D_ij, D_ijk, D_i and F (Eq. 1) along the samples, as the CLI's ``evaluate``."""
    arm = resolve_arm(body.arm)
    samples = body.samples
    rows = len(samples.q) if samples.q and isinstance(samples.q[0], list) else 1
    check_count(rows, ("samples", "q"), settings)
    check_predicted(evaluation_numbers(rows, arm.n), ("samples", "q"), settings)
    models = await engine.models(arm, "symbolic")
    result = await run_in_threadpool(evaluate, models.symbolic, samples.q, samples.qd,
                                     samples.qdd)
    if not np.isfinite(result.F).all():
        raise FieldError(("samples",), "the forces overflow (values too large)")
    return Evaluation(**result.as_lists())
