"""Injected dependencies: settings, the model service, the job pool, the report store; arms.

Routes take what they need as ``Annotated`` parameters (``EngineDep`` ...), nothing global.
The getters are ``async``: FastAPI runs a plain ``def`` dependency in its thread pool, and
three thread hand-offs per request cost the HTTP process more CPU than the route itself
(docs/deployment.md, "CPU per answer").
"""

from __future__ import annotations

from functools import lru_cache
from typing import Annotated

from fastapi import Depends, Request

from app.arm_files import ARMS_DIR, library_arms, load_arm
from app.dynamics.arm import Arm, ArmError
from app.reports.store import ReportStore
from app.web.engine import ModelService
from app.web.jobs import JobPool
from app.web.settings import Settings


async def get_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_engine(request: Request) -> ModelService:
    return request.app.state.engine


async def get_pool(request: Request) -> JobPool:
    return request.app.state.pool


async def get_store(request: Request) -> ReportStore:
    return request.app.state.store


SettingsDep = Annotated[Settings, Depends(get_settings)]
EngineDep = Annotated[ModelService, Depends(get_engine)]
PoolDep = Annotated[JobPool, Depends(get_pool)]
StoreDep = Annotated[ReportStore, Depends(get_store)]


@lru_cache(maxsize=64)
def _library_arm(name: str, mtime: float) -> Arm:
    return load_arm(name)


@lru_cache(maxsize=4)
def _library_names(folder_mtime_ns: int) -> frozenset[str]:
    return frozenset(library_arms())


def library_arm(name: str) -> Arm:
    """A library arm by name; ArmError (→ 422) when there is none. Only names listed in arms/
    reach the file system: a request never chooses a path. The listing is read again when
    the folder's mtime changes (a file added, removed or renamed), not per request."""
    if name not in _library_names(ARMS_DIR.stat().st_mtime_ns):
        known = ", ".join(library_arms())
        raise ArmError(("arm",), f"no library arm {name[:64]!r} (library: {known})")
    return _library_arm(name, (ARMS_DIR / f"{name}.yaml").stat().st_mtime)


def resolve_arm(ref: Arm | str) -> Arm:
    """The arm a request names: an arm object as it is, a library name loaded."""
    return ref if isinstance(ref, Arm) else library_arm(ref)
