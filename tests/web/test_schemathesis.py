"""Schemathesis against the app's own OpenAPI schema: no input gives a 5xx, and every answer
matches its declared status codes, content type and schema."""

from __future__ import annotations

import os
import tempfile

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from app.server import create_app

from .helpers import make_settings

EXAMPLES = int(os.environ.get("TERMSCOPE_SCHEMATHESIS_EXAMPLES", "25"))  # per operation
CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance,
          response_schema_conformance]

app = create_app(make_settings(tempfile.mkdtemp(prefix="termscope-schemathesis-"),
                               job_time_limit=3, workers=2))
# A generated arm may be valid and slow to derive (8 joints, every parameter nonzero): the
# time limit stops such jobs; requests behind them wait at most that long per job ahead.
schema = schemathesis.openapi.from_asgi("/openapi.json", app)


@schema.parametrize()
@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
def test_api_conforms_to_its_schema(case):
    case.call_and_validate(checks=CHECKS, timeout=120)
