"""Identification: the base parameters of an arm (docs/identification.md).

``POST /api/regressor`` answers what ``termscope regressor ARM --json`` prints: the standard
parameters, the base parameters with their expressions and values, the count, which standard
parameters are identifiable alone, only in combinations or not at all, the rank test's
figures and how many combinations Khalil's closed-form rules explain. The rank test takes a
fraction of a second (400 states, ≤ 104 columns), computed in a thread off the event loop.
"""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool

from app.dynamics.regrouping import regressor_summary
from app.web.deps import resolve_arm
from app.web.schemas import ArmRef

router = APIRouter(prefix="/api", tags=["identification"])


class RegressorRequest(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"arm": "puma560", "drives": "arm"}]})

    arm: ArmRef
    drives: Literal["arm", "all", "none"] = Field(
        "arm", description="the drive's columns: those of the arm's rotors and friction, "
                           "all joints', or none (links only)")
    basis: Literal["pseudo-inertia", "inertia"] = Field(
        "pseudo-inertia", description="standard parameters Jxx1 … m1 (the paper's "
                                      "pseudo-inertias) or Khalil's XX1 … M1")


class BaseParameterEntry(BaseModel):
    name: str
    expression: str
    value: float
    coefficients: dict[str, float]


class RegressorAnswer(BaseModel):
    arm: str
    standard: list[str]
    standard_values: dict[str, float]
    base: list[BaseParameterEntry]
    count: int
    identifiable: dict[str, list[str]]
    rank_test: dict[str, int | float | str]
    drives: str
    regrouping_rules: dict[str, int]


@router.post("/regressor")
async def regressor(body: RegressorRequest) -> RegressorAnswer:
    """The base parameters of the arm (F = Y_B β): expressions in the standard parameters,
    values for the arm, count and identifiability (Gautier's rank test; Khalil's rules)."""
    arm = resolve_arm(body.arm)
    return RegressorAnswer(**await run_in_threadpool(regressor_summary, arm, body.drives,
                                                     body.basis))
