"""Saved reports: create (committed before the answer), list, read, delete.

Reports have owners: saving answers an ``owner_token`` that the saver keeps
(a new one, or the one the request presents: the page saves all its reports under one);
listing shows the reports of the token presented (``Authorization: Bearer <token>`` or
``X-Owner-Token``), every report for the admin token (``TERMSCOPE_ADMIN_TOKEN``); deleting
needs the report's owner token (or the admin's). Reading stays open to anyone with the id,
which is unguessable (a permalink).

Stored bytes are bounded (docs/security.md): one report (413, TERMSCOPE_MAX_REPORT_BYTES; its
equations are printed up to half of it, the others listed in ``computed.equations_omitted``
and named on the report page, so a large arm is saved with what fits), one client's reports (429,
TERMSCOPE_REPORT_BYTES_PER_CLIENT: delete some first) and everyone's (507,
TERMSCOPE_REPORT_BYTES_TOTAL); each refusal names its setting. Listing is paged: ``limit``
reports, and a ``Link: <...>; rel="next"`` header with the cursor of the next page.
"""

from __future__ import annotations

import hmac
import json
from typing import Annotated, Any

from fastapi import APIRouter, Header, HTTPException, Query, Request, Response
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError
from starlette.concurrency import run_in_threadpool

from app.dynamics.errors import FieldError
from app.reports.store import (
    ReportLimits,
    ReportStore,
    cursor_of,
    new_owner_token,
    parse_cursor,
    token_hash,
)
from app.web.clients import client_of
from app.web.deps import EngineDep, SettingsDep, StoreDep, resolve_arm
from app.web.schemas import BUSY, Message, Report, ReportCreated, ReportRequest, ReportSummary
from app.web.settings import Settings
from app.web.views import report_computed

router = APIRouter(prefix="/api/reports", tags=["reports"])
UNKNOWN = {404: {"model": Message, "description": "no such report"}}
STORAGE = {503: {"model": Message, "description": "the database cannot answer (disk full?)"}}


def _finite_json(document: dict) -> None:
    for field in ("motion", "thresholds", "results"):
        try:
            json.dumps(document[field], allow_nan=False)
        except ValueError:
            raise FieldError((field,), "numbers must be finite") from None


def presented_token(authorization: str | None, x_owner_token: str | None) -> str | None:
    """The owner token of a request: ``Authorization: Bearer <token>`` or ``X-Owner-Token``."""
    if authorization:
        scheme, _, token = authorization.partition(" ")
        if scheme.lower() == "bearer" and token.strip():
            return token.strip()
    return x_owner_token.strip() if x_owner_token and x_owner_token.strip() else None


def is_admin(token: str | None, settings: Settings) -> bool:
    admin = settings.admin_token
    return bool(token and admin and hmac.compare_digest(token.encode(), admin.encode()))


AuthorizationHeader = Annotated[str | None, Header(include_in_schema=False)]
OwnerHeader = Annotated[str | None, Header(description="the owner token saving answered")]


MIN_OWNER_TOKEN = 32
"""Characters of an owner token a client brings (ours have 43): no weak owners."""


QUOTAS = {413: {"model": Message, "description": "the report is larger than "
                                                 "TERMSCOPE_MAX_REPORT_BYTES"},
          429: {"model": Message, "description": "this client's reports would pass "
                                                 "TERMSCOPE_REPORT_BYTES_PER_CLIENT"},
          507: {"model": Message, "description": "all reports would pass "
                                                 "TERMSCOPE_REPORT_BYTES_TOTAL"}}
MAX_PAGE = 1000
"""Reports in one page of a listing, at most (and by default)."""


def report_limits(settings: Settings) -> ReportLimits:
    """The store's bounds of a save, from the settings (a quota of 0: none)."""
    max_bytes, setting = settings.report_bytes_limit
    return ReportLimits(max_bytes=max_bytes, max_bytes_setting=setting,
                        per_client_bytes=settings.report_bytes_per_client or None,
                        total_bytes=settings.report_bytes_total or None)


@router.post("", status_code=201, responses={
    **BUSY, **STORAGE, **QUOTAS,
    403: {"model": Message, "description": "an owner token too short"}})
async def create(body: ReportRequest, request: Request, engine: EngineDep, store: StoreDep,
                 settings: SettingsDep, authorization: AuthorizationHeader = None,
                 x_owner_token: OwnerHeader = None) -> ReportCreated:
    """Save a report: the arm, motion, thresholds and results, with the zero map and exact
    equations derived here. Answered only once the report is committed. Keep the answer's
    ``owner_token``: deleting the report and listing your reports need it; present it when
    saving again and the new report has the same owner. Refused 413, 429 or 507 (naming the
    setting) past the size of one report, this client's quota or the server's."""
    presented = presented_token(authorization, x_owner_token)
    if presented is not None and len(presented) < MIN_OWNER_TOKEN:
        raise HTTPException(403, f"an owner token has at least {MIN_OWNER_TOKEN} characters; "
                                 "save without one to be given one")
    arm = resolve_arm(body.arm)
    limits = report_limits(settings)
    models = await engine.models(arm, body.mode)
    # its equations as far as half of the report's limit: the others are listed, not stored
    computed = await report_computed(engine, models, body.mode,
                                     max_bytes=limits.max_bytes or settings.max_answer_bytes,
                                     setting=limits.max_bytes_setting)
    document = {"arm": arm.model_dump(mode="json"), "mode": body.mode, "motion": body.motion,
                "thresholds": body.thresholds,
                "results": body.results.model_dump(exclude_unset=True),
                "computed": computed}
    _finite_json(document)
    token = presented or new_owner_token()
    row = await run_in_threadpool(lambda: store.save(  # ReportRefusedError: app.web.errors
        body.title, document, token, client=client_of(request), limits=limits))
    return ReportCreated(id=row.id, url=f"/reports/{row.id}", owner_token=token)


@router.get("", responses=STORAGE)
async def list_reports(request: Request, store: StoreDep, settings: SettingsDep,
                       response: Response, authorization: AuthorizationHeader = None,
                       x_owner_token: OwnerHeader = None,
                       limit: Annotated[int, Query(ge=1, le=MAX_PAGE,
                                                   description="reports per page")] = MAX_PAGE,
                       after: Annotated[str | None, Query(
                           max_length=100, description="the cursor of the page before (its "
                                                       "Link header's rel=next)")] = None,
                       ) -> list[ReportSummary]:
    """The reports of the owner token presented (none without one); all for the admin. The
    newest first, ``limit`` at a time: when there are more, the answer's ``Link`` header
    names the next page (``rel="next"``, with ``after``)."""
    token = presented_token(authorization, x_owner_token)
    if token is None:
        return []
    try:
        start = parse_cursor(after) if after is not None else None
    except ValueError as error:
        raise RequestValidationError([{"loc": ("query", "after"), "msg": f"after: {error}",
                                       "type": "value_error"}]) from None
    owner = None if is_admin(token, settings) else token
    rows = await run_in_threadpool(lambda: store.list(limit + 1, owner_token=owner,
                                                      after=start))
    if len(rows) > limit:
        rows = rows[:limit]
        following = request.url.include_query_params(limit=limit, after=cursor_of(rows[-1]))
        response.headers["Link"] = f'<{following.path}?{following.query}>; rel="next"'
    return [ReportSummary(id=r.id, title=r.title, created=r.created) for r in rows]


async def load_document(store: ReportStore, report_id: str) -> dict[str, Any]:
    """The stored report as it is (id, title, created and the saved document); 404 if none."""
    found = await run_in_threadpool(store.get, report_id)
    if found is None:
        raise HTTPException(404, "no such report")
    row, document = found
    return {**document, "id": row.id, "title": row.title, "created": row.created}


async def load_report(store: ReportStore, report_id: str) -> Report:
    document = await load_document(store, report_id)
    try:
        return Report.model_validate(document)
    except ValidationError:  # a damaged row: the HTML page still shows what it can
        raise HTTPException(503, f"the stored report is damaged; /reports/{report_id} "
                                 "shows what can be read") from None


@router.get("/{report_id}", responses={**UNKNOWN, **STORAGE})
async def get_report(report_id: str, store: StoreDep) -> Report:
    return await load_report(store, report_id)


@router.delete("/{report_id}", status_code=204, responses={
    **UNKNOWN, **STORAGE, 403: {"model": Message, "description": "not the owner token"}})
async def delete_report(report_id: str, store: StoreDep, settings: SettingsDep,
                        authorization: AuthorizationHeader = None,
                        x_owner_token: OwnerHeader = None) -> Response:
    """Delete a report: its owner token (as saving answered it) or the admin token."""
    token = presented_token(authorization, x_owner_token)
    owner = await run_in_threadpool(store.owner_of, report_id)
    if owner is False:
        raise HTTPException(404, "no such report")
    if not is_admin(token, settings) and not (
            token and owner and hmac.compare_digest(token_hash(token), owner)):
        raise HTTPException(403, "deleting a report needs its owner token "
                                 "(Authorization: Bearer <token> or X-Owner-Token)")
    if not await run_in_threadpool(store.delete, report_id):
        raise HTTPException(404, "no such report")
    return Response(status_code=204)
