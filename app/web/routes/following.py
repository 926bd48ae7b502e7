"""Following a job of the pool: ``GET <path>/{id}`` (status, progress, stage, error, the
result once done) and ``GET <path>/{id}/events`` (the same as server-sent events, until it
ends), for the jobs of one task — one way for every long analysis the page starts with a
202 (the simulation sweep, the simulated identification); derivations add their own cancel
and cached flag (routes/derivations.py)."""

# no `from __future__ import annotations`: the routes' annotations name the local dependency,
# which FastAPI could not resolve from strings
from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException
from fastapi.sse import EventSourceResponse, ServerSentEvent
from pydantic import BaseModel

from app.web.deps import PoolDep
from app.web.jobs import Job
from app.web.schemas import Message


def json_answer(description: str, schema: str) -> dict[str, Any]:
    """An answer documented by name: on an event stream's route a ``model`` would be
    documented as text/event-stream (the route's media type), but its errors answer JSON."""
    return {"description": description, "content": {
        "application/json": {"schema": {"$ref": f"#/components/schemas/{schema}"}}}}


def add_job_routes(router: APIRouter, path: str, *, task: str, what: str,
                   status_model: type[BaseModel]) -> None:
    """The two routes that follow jobs of ``task`` under ``path`` (relative to the router's
    prefix); a job of another task, or none, answers 404 "no such ``what``"."""

    async def found(job_id: str, pool: PoolDep) -> Job:
        job = pool.get(job_id)
        if job is None or job.task != task:
            raise HTTPException(404, f"no such {what}")
        return job

    Found = Annotated[Job, Depends(found)]
    unknown = {404: {"model": Message, "description": f"no such {what}"}}
    stream_answers = {
        200: {"description": 'events `data: {"status", "progress", "stage"}` until done'},
        404: json_answer(f"no such {what}", "Message"),
        422: json_answer("bad input; loc names the field", "ValidationErrorResponse")}

    @router.get(f"{path}/{{job_id}}", responses=unknown, response_model=status_model,
                name=f"{task}_status")
    async def status(job: Found) -> Any:
        job.touch()  # a poller follows the job too
        snapshot = job.snapshot()
        return status_model(id=job.id, status=snapshot["status"], progress=snapshot["progress"],
                            stage=snapshot["stage"], error=job.error,
                            result=job.result if job.status == "done" else None)

    # the job found by a dependency, not in the body: an event stream's body runs after
    # its 200 has started
    @router.get(f"{path}/{{job_id}}/events", response_class=EventSourceResponse,
                responses=stream_answers, name=f"{task}_events")
    async def events(job: Found) -> AsyncIterator[ServerSentEvent]:
        async for snapshot in job.follow():
            yield ServerSentEvent(data=snapshot)
