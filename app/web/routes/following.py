"""Following a job of the pool: ``GET <path>/{id}`` (status, progress, stage, error, the
result once done), ``GET <path>/{id}/events`` (the same as server-sent events, until it
ends) and, where asked, ``DELETE <path>/{id}`` (cancel it), for the jobs of one task — one way
for every long analysis the page starts with a 202 (derivations, the simulation sweep, the
simulated identification). The job is this process's, or with Redis another's, as the job
board has it (app/web/board.py): any HTTP process answers for any job."""

# no `from __future__ import annotations`: the routes' annotations name the local dependency,
# which FastAPI could not resolve from strings
import asyncio
import contextlib
from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException
from fastapi.sse import EventSourceResponse, ServerSentEvent
from pydantic import BaseModel

from app.web.board import BoardJob
from app.web.deps import PoolDep
from app.web.jobs import Job
from app.web.schemas import Message


def json_answer(description: str, schema: str) -> dict[str, Any]:
    """An answer documented by name: on an event stream's route a ``model`` would be
    documented as text/event-stream (the route's media type), but its errors answer JSON."""
    return {"description": description, "content": {
        "application/json": {"schema": {"$ref": f"#/components/schemas/{schema}"}}}}


def add_job_routes(router: APIRouter, path: str, *, task: str, what: str,
                   status_model: type[BaseModel], cancel: bool = False,
                   also: tuple[str, ...] = ()) -> None:
    """The routes that follow jobs of ``task`` (or of the tasks ``also``) under ``path``
    (relative to the router's prefix); a job of another task, or none, answers 404 "no such
    ``what``"."""
    tasks = {task, *also}

    # a dependency, not a check in the body: an event stream's body runs after its 200 has
    # started
    async def found(job_id: str, pool: PoolDep) -> Job | BoardJob:
        job = await pool.find(job_id)
        if job is None or job.task not in tasks:
            raise HTTPException(404, f"no such {what}")
        return job

    Found = Annotated[Any, Depends(found)]
    unknown = {404: {"model": Message, "description": f"no such {what}"}}
    stream_answers = {
        200: {"description": 'events `data: {"status", "progress", "stage"}` until done'},
        404: json_answer(f"no such {what}", "Message"),
        422: json_answer("bad input; loc names the field", "ValidationErrorResponse")}
    cached = "cached" in status_model.model_fields

    def answer(job: Job | BoardJob) -> Any:
        snapshot = job.snapshot()
        return status_model(id=job.id, status=snapshot["status"], progress=snapshot["progress"],
                            stage=snapshot["stage"], error=job.error,
                            result=job.result if job.status == "done" else None,
                            **({"cached": job.cached} if cached else {}))

    @router.get(f"{path}/{{job_id}}", responses=unknown, response_model=status_model,
                name=f"{task}_status")
    async def status(job: Found) -> Any:
        job.touch()  # a poller follows the job too
        return answer(job)

    @router.get(f"{path}/{{job_id}}/events", response_class=EventSourceResponse,
                responses=stream_answers, name=f"{task}_events")
    async def events(job: Found) -> AsyncIterator[ServerSentEvent]:
        """Progress as server-sent events `data: {"status", "progress", "stage"}` (and
        `"error"` when it failed), one per change from the job's start, sent when it happens,
        ending with the final status. FastAPI sends the keep-alive comments and ends the
        stream when the client goes away (the follower is cancelled and unsubscribed)."""
        async for snapshot in job.follow():
            yield ServerSentEvent(data=snapshot)

    if not cancel:
        return

    @router.delete(f"{path}/{{job_id}}", responses=unknown, response_model=status_model,
                   name=f"{task}_cancel")
    async def stop(job: Found, pool: PoolDep) -> Any:
        """Cancel: a queued job is dropped, a running one's worker process is stopped."""
        if isinstance(job, BoardJob):  # another process's: it is asked and the board read
            await job.cancel()
            return answer(job)
        pool.cancel(job.id)
        with contextlib.suppress(Exception):  # the dispatcher is woken, kills the process
            await asyncio.wait_for(asyncio.shield(asyncio.wrap_future(job.future)), 5)
        return answer(job)
