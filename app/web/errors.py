"""Bad input as 422 with the field's ``loc``, too-large bodies as 413, a full queue as 503,
a database that cannot answer as 503 (SQLAlchemy's DBAPIError: OperationalError,
DatabaseError, ...), a report past its size or a quota as 413, 429 or 507, and anything else
as 500 with an error id.

The body-size limit itself is FastAPI's (``FastAPI(max_body_size=...)``, Starlette's
RequestBodyLimitMiddleware: Content-Length and the bytes actually streamed). When the bytes
stream past the limit its 413 reaches :func:`_http`, which words it as JSON; a Content-Length
above the limit Starlette answers itself, as text/plain "Content Too Large".

The core raises FieldErrors (ArmError, SampleError, MotionError, LockError, ...) whose ``loc``
starts at the request field they belong to (``("motion", "to", 2)``): the answer's ``loc`` is
``["body", *loc]`` and its ``msg`` the error's message, which starts with the field as text.
Pydantic's own errors keep their ``loc``. Any other exception is a bug, not bad input: it is
logged with an id and answered 500 ``{"detail": ..., "error_id": ...}``.
"""

from __future__ import annotations

import logging
import math
import re
import uuid
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from pydantic_core import to_json
from sqlalchemy.exc import DBAPIError
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.dynamics.errors import FieldError
from app.reports.store import ClientQuotaError, ReportRefusedError, ReportTooLargeError
from app.web.engine import DerivationError
from app.web.jobs import QueueFullError
from app.web.schemas import UNION_TAGS

log = logging.getLogger(__name__)


def _clean_loc(loc: tuple[Any, ...]) -> list[str | int]:
    return [item if isinstance(item, int) else str(item) for item in loc
            if item not in UNION_TAGS]


def _item(loc: list[str | int], msg: str, kind: str) -> dict[str, Any]:
    return {"loc": loc, "msg": msg, "type": kind}


def unprocessable(items: list[dict[str, Any]]) -> JSONResponse:
    return JSONResponse({"detail": items}, status_code=422)


async def _validation(request: Request, error: RequestValidationError) -> JSONResponse:
    items = []
    for entry in error.errors():
        msg = str(entry.get("msg", "invalid")).removeprefix("Value error, ")
        items.append(_item(_clean_loc(tuple(entry.get("loc", ()))), msg,
                           str(entry.get("type", "value_error"))))
    return unprocessable(items)


async def _field(request: Request, error: FieldError) -> JSONResponse:
    return unprocessable([_item(["body", *error.loc], str(error), "value_error")])


def finite(result: Any, root: str) -> Any:
    """``result`` if every number in it is finite, else FieldError (values too large)."""
    stack = [result]
    while stack:
        item = stack.pop()
        if isinstance(item, float):
            if not math.isfinite(item):
                raise _not_finite(root)
        elif isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
    return result


_NON_FINITE = re.compile(rb"(?<=[:,\[])(?:-?Infinity|NaN)(?=[,\]}])")


def finite_json(result: Any, root: str) -> bytes:
    """``result`` as JSON bytes; FieldError if a number in it is not finite (one C pass and
    a scan of the bytes, much faster than walking the result in Python)."""
    content = to_json(result, inf_nan_mode="constants")
    if (b"NaN" in content or b"Infinity" in content) and _NON_FINITE.search(content):
        raise _not_finite(root)
    return content


def _not_finite(root: str) -> FieldError:
    return FieldError((root,), "the results are not finite (values too large?)")


async def _queue_full(request: Request, error: QueueFullError) -> JSONResponse:
    retry = request.app.state.settings.retry_after
    return JSONResponse({"detail": f"{error}; retry in {retry} s"}, status_code=503,
                        headers={"Retry-After": str(retry)})


async def _derivation(request: Request, error: DerivationError) -> JSONResponse:
    job = error.job
    if job.status == "cancelled":
        retry = request.app.state.settings.retry_after
        return JSONResponse({"detail": f"the derivation was cancelled ({job.error})"},
                            status_code=503, headers={"Retry-After": str(retry)})
    if job.error_kind == "unavailable":  # the job queue could not run it (app.web.queue)
        retry = request.app.state.settings.retry_after
        return JSONResponse({"detail": f"{job.error}; retry in {retry} s"}, status_code=503,
                            headers={"Retry-After": str(retry)})
    what = "the derivation" if job.task == "derivation" else f"the {job.task} job"
    if job.error_kind == "internal":  # the worker raised: a bug, not the arm
        return internal_error(request, f"{what} failed: {job.error}")
    return unprocessable([_item(["body", "arm"], f"arm: {what} failed: {job.error}",
                                "derivation_failed")])


async def _http(request: Request, error: StarletteHTTPException) -> Response:
    if error.status_code == 400:  # FastAPI could not read the body (not UTF-8 JSON)
        return unprocessable([_item(["body"], f"body: {error.detail}; send JSON in UTF-8",
                                    "json_invalid")])
    if error.status_code == 413:  # FastAPI's max_body_size: say what the limit is
        limit = request.app.state.settings.max_body_bytes
        return JSONResponse({"detail": f"request body larger than {limit} bytes"},
                            status_code=413)
    return await http_exception_handler(request, error)


def internal_error(request: Request, what: str, error: BaseException | None = None
                    ) -> JSONResponse:
    error_id = uuid.uuid4().hex[:12]
    log.error("internal error %s on %s %s: %s", error_id, request.method, request.url.path,
              what, exc_info=error)
    return JSONResponse({"detail": f"internal error {error_id}; the server log has the details",
                         "error_id": error_id}, status_code=500)


async def _storage(request: Request, error: DBAPIError) -> JSONResponse:
    """The database failed (disk full, damaged file, server gone): 503 with what happened,
    logged with an id; nothing is wrong with the request."""
    error_id = uuid.uuid4().hex[:12]
    log.error("storage error %s on %s %s: %s", error_id, request.method, request.url.path,
              error, exc_info=error)
    retry = request.app.state.settings.retry_after
    return JSONResponse({"detail": f"the report database cannot answer ({storage_reason(error)}"
                                   f"); try again later (error {error_id})",
                         "error_id": error_id}, status_code=503,
                        headers={"Retry-After": str(retry)})


def storage_reason(error: BaseException) -> str:
    """A short reason from a database error: its driver's message, first line."""
    original = getattr(error, "orig", None) or error
    return (str(original).splitlines() or ["unknown"])[0][:200]


async def _report_refused(request: Request, error: ReportRefusedError) -> JSONResponse:
    """A report past a bound of app/reports/store.py, nothing stored: 413 one report too
    large, 429 this client's quota (delete some: no Retry-After), 507 the server's quota."""
    status = 413 if isinstance(error, ReportTooLargeError) else \
        429 if isinstance(error, ClientQuotaError) else 507
    return JSONResponse({"detail": str(error)}, status_code=status)


async def _internal(request: Request, error: Exception) -> JSONResponse:
    # Starlette's ServerErrorMiddleware calls this, then re-raises for the server to see.
    return internal_error(request, f"{type(error).__name__}: {error}", error)


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers: bad input 422, a full queue 503, anything else 500 with an id."""
    app.add_exception_handler(StarletteHTTPException, _http)
    app.add_exception_handler(RequestValidationError, _validation)
    app.add_exception_handler(FieldError, _field)
    app.add_exception_handler(QueueFullError, _queue_full)
    app.add_exception_handler(DerivationError, _derivation)
    app.add_exception_handler(DBAPIError, _storage)
    app.add_exception_handler(ReportRefusedError, _report_refused)
    app.add_exception_handler(Exception, _internal)
