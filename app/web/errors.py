"""Bad input as 422 with the field path, too-large bodies as 413, a full queue as 503.

The core raises ArmError, SampleError and MotionError whose message starts with the field path
("joints[3].mass: mass must be > 0", "samples.q: ..."): :func:`core_error` turns that prefix
into the ``loc`` of the answer. Pydantic's own errors keep their ``loc``.
"""

from __future__ import annotations

import math
import re
from typing import Any

from fastapi import FastAPI, HTTPException, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from pydantic_core import to_json
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.analysis.codegen import CodegenError
from app.analysis.lock import LockError
from app.analysis.motion import MotionError
from app.analysis.simplify import SimplifyError
from app.dynamics.arm import ArmError
from app.dynamics.evaluate import SampleError
from app.web.engine import DerivationError
from app.web.jobs import QueueFullError
from app.web.schemas import ARM_TAGS

_PATH = re.compile(r"^([A-Za-z_][\w=]*(?:\[\d+\])*(?:\.[\w=]+(?:\[\d+\])*)*):\s")
_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


class InputError(ValueError):
    """Bad input found by the web layer: ``loc`` (from ``body``) and a readable ``msg``."""

    def __init__(self, loc: list[str | int], msg: str, kind: str = "value_error") -> None:
        super().__init__(msg)
        self.loc, self.msg, self.kind = loc, msg, kind


ROOTS = frozenset({"arm", "samples", "motion", "workspace", "lock", "function", "functions",
                   "lang", "threshold", "speeds", "accuracy"})
"""Request fields a core message's path may start with."""


def core_error(error: Exception, root: str) -> InputError:
    """An InputError from a core error whose message starts with its field path."""
    text = str(error)
    loc: list[str | int] = ["body"]
    match = _PATH.match(text)
    if match:
        parts = [name or int(index) for name, index in _PART.findall(match.group(1))]
        if parts[0] not in ROOTS and root != "body":
            parts.insert(0, root)
        loc += parts
    elif root != "body":
        loc.append(root)
    return InputError(loc, text)


def _clean_loc(loc: tuple[Any, ...]) -> list[str | int]:
    return [item if isinstance(item, int) else str(item) for item in loc
            if item not in ARM_TAGS]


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


async def _input(request: Request, error: InputError) -> JSONResponse:
    return unprocessable([_item(error.loc, error.msg, error.kind)])


async def _arm(request: Request, error: ArmError) -> JSONResponse:
    return await _input(request, core_error(error, "arm"))


async def _samples(request: Request, error: SampleError) -> JSONResponse:
    return await _input(request, core_error(error, "samples"))


def _core(root: str):
    async def handler(request: Request, error: Exception) -> JSONResponse:
        return await _input(request, core_error(error, root))
    return handler


def finite(result: Any, root: str) -> Any:
    """``result`` if every number in it is finite, else InputError (values too large)."""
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
    """``result`` as JSON bytes; InputError if a number in it is not finite (one C pass and
    a scan of the bytes, much faster than walking the result in Python)."""
    content = to_json(result, inf_nan_mode="constants")
    if (b"NaN" in content or b"Infinity" in content) and _NON_FINITE.search(content):
        raise _not_finite(root)
    return content


def _not_finite(root: str) -> InputError:
    return InputError(["body", root], f"{root}: the results are not finite (values too large?)")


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
    what = "the derivation" if job.task == "derivation" else f"the {job.task} job"
    return unprocessable([_item(["body", "arm"], f"arm: {what} failed: {job.error}",
                                "derivation_failed")])


async def _http(request: Request, error: StarletteHTTPException) -> Response:
    if error.status_code == 400:  # FastAPI could not read the body (not UTF-8 JSON)
        return unprocessable([_item(["body"], f"body: {error.detail}; send JSON in UTF-8",
                                    "json_invalid")])
    return await http_exception_handler(request, error)


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers that turn bad input into 422, a full queue into 503."""
    app.add_exception_handler(StarletteHTTPException, _http)
    app.add_exception_handler(RequestValidationError, _validation)
    app.add_exception_handler(InputError, _input)
    app.add_exception_handler(ArmError, _arm)
    app.add_exception_handler(SampleError, _samples)
    app.add_exception_handler(MotionError, _core("motion"))
    app.add_exception_handler(LockError, _core("lock"))
    app.add_exception_handler(CodegenError, _core("function"))
    app.add_exception_handler(SimplifyError, _core("function"))
    app.add_exception_handler(ValueError, _core("body"))  # the core's convention, as the CLI's
    app.add_exception_handler(QueueFullError, _queue_full)
    app.add_exception_handler(DerivationError, _derivation)


class BodyTooLargeError(HTTPException):
    def __init__(self, limit: int) -> None:
        super().__init__(413, f"request body larger than {limit} bytes")


class BodyLimit:
    """ASGI middleware: 413 when Content-Length, or the bytes actually streamed, exceed
    ``limit``. Raised as an HTTPException so FastAPI's body reader passes it on."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    too_large = int(value) > self.limit
                except ValueError:
                    too_large = False
                if too_large:
                    await self._reject(scope, send)
                    return
        received = 0
        started = False

        async def counted() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.limit:
                    raise BodyTooLargeError(self.limit)
            return message

        async def tracked(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counted, tracked)
        except BodyTooLargeError:
            if not started:
                await self._reject(scope, send)

    async def _reject(self, scope: Scope, send: Send) -> None:
        response = JSONResponse({"detail": f"request body larger than {self.limit} bytes"},
                                status_code=413)
        await response(scope, _no_receive, send)


async def _no_receive() -> Message:
    return {"type": "http.disconnect"}
