"""Derivation jobs: start one, follow its progress (also as server-sent events), cancel it."""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections.abc import AsyncIterator

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import StreamingResponse

from app.web.deps import EngineDep, PoolDep, resolve_arm
from app.web.jobs import FINAL, Job, JobPool
from app.web.schemas import BUSY, DerivationCreated, DerivationRequest, DerivationStatus, Message

router = APIRouter(prefix="/api/derivations", tags=["derivations"])
UNKNOWN = {404: {"model": Message, "description": "no such derivation"}}


def _job(pool: JobPool, job_id: str) -> Job:
    job = pool.get(job_id)
    if job is None:
        raise HTTPException(404, "no such derivation")
    return job


def _status(job: Job) -> DerivationStatus:
    snapshot = job.snapshot()
    return DerivationStatus(id=job.id, status=snapshot["status"], progress=snapshot["progress"],
                            stage=snapshot["stage"], error=job.error, cached=job.cached,
                            result=job.result if job.status == "done" else None)


@router.post("", status_code=202, responses=BUSY)
async def start(body: DerivationRequest, engine: EngineDep) -> DerivationCreated:
    """Start deriving D_ij, D_ijk, D_i (Eqs. 2–4); answers at once with the job id."""
    job = engine.submit(resolve_arm(body.arm), body.mode, describe=True)
    return DerivationCreated(id=job.id, status=job.status, cached=job.cached)


@router.get("/{job_id}", responses=UNKNOWN)
async def status(job_id: str, pool: PoolDep) -> DerivationStatus:
    return _status(_job(pool, job_id))


@router.delete("/{job_id}", responses=UNKNOWN)
async def cancel(job_id: str, pool: PoolDep) -> DerivationStatus:
    """Cancel: a queued job is dropped, a running one's worker process is stopped."""
    job = _job(pool, job_id)
    pool.cancel(job.id)
    with contextlib.suppress(Exception):  # the process is killed within a poll interval
        await asyncio.wait_for(asyncio.shield(asyncio.wrap_future(job.future)), 5)
    return _status(job)


async def _events(request: Request, job: Job) -> AsyncIterator[str]:
    sent = 0
    quiet = 0.0
    while True:
        events = job.events[sent:]
        for event in events:
            yield f"data: {json.dumps(event)}\n\n"
        sent += len(events)
        if events:
            quiet = 0.0
            if events[-1]["status"] in FINAL:
                return
        elif quiet >= 15:
            quiet = 0.0
            yield ": keep-alive\n\n"
        if await request.is_disconnected():
            return
        await asyncio.sleep(0.05)
        quiet += 0.05


@router.get("/{job_id}/events", response_class=StreamingResponse, responses={
    **UNKNOWN, 200: {"content": {"text/event-stream": {}},
                     "description": 'events `data: {"status", "progress", "stage"}` until done'}})
async def events(job_id: str, request: Request, pool: PoolDep) -> StreamingResponse:
    """Progress as server-sent events, one per change, ending with the final status."""
    job = _job(pool, job_id)
    return StreamingResponse(_events(request, job), media_type="text/event-stream",
                             headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})
