"""The arm library and arm validation."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Response
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DBAPIError
from starlette.concurrency import run_in_threadpool

from app.arm_files import library_arms
from app.dynamics.arm import Arm, ArmError
from app.dynamics.errors import FieldError
from app.dynamics.parameters import structure_key
from app.urdf import BranchError, urdf_arm
from app.web.deps import PoolDep, StoreDep, library_arm, resolve_arm
from app.web.errors import storage_reason, unprocessable
from app.web.schemas import ArmRequest, ArmSummary, Health, Message, UrdfImport, Validity

router = APIRouter(tags=["arms"])


@router.get("/api/health", response_model=Health, responses={503: {"model": Health,
                                             "description": "the database cannot answer"}})
async def health(store: StoreDep, pool: PoolDep) -> Response:
    """ok; 503 naming what fails in the report database (a full disk, a damaged file); 200
    "degraded" naming what keeps derivations from running (a stopped dispatcher; the queue's
    Redis away, no worker registered) while everything else serves."""
    try:
        await run_in_threadpool(store.ping)
        database = "ok"
    except DBAPIError as error:
        database = storage_reason(error)
    jobs = await run_in_threadpool(pool.health)
    status = "unavailable" if database != "ok" else "degraded" if jobs != "ok" else "ok"
    return JSONResponse(Health(status=status, database=database, jobs=jobs).model_dump(),
                        status_code=503 if status == "unavailable" else 200)


@router.get("/api/arms")
def list_arms() -> list[ArmSummary]:
    """Every arm in arms/."""
    arms = [(name, library_arm(name)) for name in library_arms()]
    return [ArmSummary(name=name, title=arm.name, n=arm.n, joint_types=arm.joint_types)
            for name, arm in arms]


@router.get("/api/arms/{name}", responses={404: {"model": Message}})
def get_arm(name: str) -> Arm:
    """A library arm as an arm object (angles in radians)."""
    if name not in library_arms():
        raise HTTPException(404, f"no library arm {name[:64]!r}")
    return library_arm(name)


@router.post("/api/arms/validate")
def validate_arm(body: ArmRequest) -> Validity:
    """Whether the arm is valid (422 naming the field if not), with its structure key."""
    arm = resolve_arm(body.arm)
    try:
        key = structure_key(arm)
    except ValueError as error:  # the schema should have caught it; say where anyway
        raise FieldError(("arm",), str(error)) from None
    return Validity(valid=True, n=arm.n, joint_types=arm.joint_types, structure_key=key)


@router.post("/api/arms/import")
def import_arm(body: UrdfImport) -> Arm:
    """The arm object of a URDF robot: the chain from ``base`` (default the root link) to
    ``tip`` (default the single movable leaf), fixed joints merged (422 naming what is wrong;
    the URDF's own faults at ``["body", "urdf"]``, the converted arm's at
    ``["body", "urdf", "joints", i, ...]``). Where movable joints branch and no tip is given,
    the 422 item's ``ctx.tips`` lists the links the chain can end at, for a page to offer."""
    try:
        return urdf_arm(body.urdf, base=body.base, tip=body.tip)
    except BranchError as error:
        refused = FieldError(("urdf",), error.message)
        return unprocessable([{"loc": ["body", *refused.loc], "msg": str(refused),
                               "type": "value_error", "ctx": {"tips": error.tips}}])
    except ArmError as error:
        inner = error.loc[1:]
        if inner[:1] in (("base",), ("tip",)):
            raise FieldError(inner, error.message) from None
        raise FieldError(("urdf", *inner), error.message) from None
