"""POST /api/arms/import refuses the hostile URDFs of tests/hostile_urdf.py: 422 at
``["body", "urdf"]`` naming the link or joint at fault.

The app and its TestClient run in a process of their own, under a timeout and an address-space
limit: a cycle once made the import loop forever in a thread of the app, which no guard in
this process could stop, so a regression fails here rather than hangs the test session.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hostile_urdf import CASES

from .helpers import ROOT

SECONDS = 180.0
"""The app process: its start and a dozen refusals take seconds; a loop never ends."""
MEMORY = 2 << 30
"""The app process's address space (bytes)."""

SCRIPT = f"""
import json, resource, sys, tempfile
resource.setrlimit(resource.RLIMIT_AS, ({MEMORY}, {MEMORY}))
from pathlib import Path
from fastapi.testclient import TestClient
from app.server import create_app
from web.helpers import make_settings

cases = json.loads(Path(sys.argv[1]).read_text(encoding="utf-8"))
answers = {{}}
with tempfile.TemporaryDirectory() as data:
    with TestClient(create_app(make_settings(Path(data)))) as client:
        for name, text in cases.items():
            response = client.post("/api/arms/import", json={{"urdf": text}})
            answers[name] = [response.status_code, response.json()]
Path(sys.argv[2]).write_text(json.dumps(answers), encoding="utf-8")
"""


@pytest.fixture(scope="module")
def answers(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list]:
    """Each case's [status, body] from POST /api/arms/import, in one app process."""
    folder = tmp_path_factory.mktemp("urdf_hostile")
    cases, out = folder / "cases.json", folder / "answers.json"
    cases.write_text(json.dumps({name: text for name, (text, _) in CASES.items()}),
                     encoding="utf-8")
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(cases), str(out)], cwd=ROOT,
                          env=environment, capture_output=True, text=True, timeout=SECONDS)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(Path(out).read_text(encoding="utf-8"))


@pytest.mark.parametrize("case", list(CASES))
def test_import_refuses_hostile_urdf_naming_the_fault(case: str, answers: dict) -> None:
    status, body = answers[case]
    assert status == 422, body
    detail = body["detail"][0]
    assert detail["loc"] == ["body", "urdf"]
    assert CASES[case][1] in detail["msg"]
