"""The analyses' answers conform to their response models (app/web/schemas.py: the typed
results of app.analysis.results with the web's series): every variant the page and the CLI ask
for — motion or workspace, with and without a threshold, lists or packed series, one function
or all — validated, and a damaged answer refused, a key missing or one too many (the check can
fail). schemathesis checks the same models on random requests (test_schemathesis.py)."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient
from pydantic import TypeAdapter, ValidationError

from app.web.schemas import SignificanceAnswer, SimplifyAnswer, SpeedsAnswer

MOTION = {"type": "quintic", "from": "zero", "to": "qr", "duration": 2, "samples": 30}
SINE = {"type": "sinusoid", "centre": 0, "amplitude": 0.5, "frequency": 0.5, "duration": 2,
        "samples": 30}
WORKSPACE = {"samples": 30}

VARIANTS = [
    ("/api/significance", SignificanceAnswer, {"motion": MOTION}),
    ("/api/significance", SignificanceAnswer, {"motion": MOTION, "threshold": 0.01}),
    ("/api/significance", SignificanceAnswer, {"motion": MOTION, "series": "base64"}),
    ("/api/significance", SignificanceAnswer,
     {"motion": MOTION, "threshold": 0.01, "series": "base64"}),  # F̂ packed too
    ("/api/significance", SignificanceAnswer, {"workspace": WORKSPACE, "threshold": 0.02}),
    ("/api/significance", SignificanceAnswer,
     {"motion": MOTION, "threshold": 0.01, "workspace": WORKSPACE}),
    ("/api/significance/speeds", SpeedsAnswer, {"motion": MOTION, "speeds": [0.25, 1, 4]}),
    # every function simplified: on a small arm (the PUMA's take ~10 s)
    ("/api/simplify", SimplifyAnswer, {"arm": "planar_2r", "motion": SINE, "accuracy": 0.01}),
    ("/api/simplify", SimplifyAnswer,
     {"arm": "planar_2r", "workspace": WORKSPACE, "accuracy": 0.05}),
    ("/api/simplify", SimplifyAnswer, {"motion": MOTION, "accuracy": 0.01, "function": "D11"}),
]


@pytest.mark.parametrize("path, model, body", VARIANTS,
                         ids=[f"{p}-{'-'.join(b)}" for p, _, b in VARIANTS])
def test_each_answer_conforms_to_its_model(client: TestClient, path, model, body) -> None:
    response = client.post(path, json={"arm": "puma560", **body})
    assert response.status_code == 200, response.text
    answer = response.json()
    adapter = TypeAdapter(model)
    adapter.validate_python(answer)
    for damaged in (_without(answer, "samples" if "samples" in answer else "n"
                             if "n" in answer else "speeds"), {**answer, "unasked": 1}):
        with pytest.raises(ValidationError):
            adapter.validate_python(damaged)


def _without(answer: dict[str, Any], key: str) -> dict[str, Any]:
    assert key in answer
    return {k: v for k, v in answer.items() if k != key}


def test_the_openapi_document_names_the_answer_models(client: TestClient) -> None:
    document = client.get("/openapi.json").json()
    components = document["components"]["schemas"]
    assert {"ForceSignificance", "ThresholdModel"} <= set(components)  # as the analysis names
    assert [name for name in components if "_" in name] == []  # them, not by their series
    paths = document["paths"]
    for path, model, _ in VARIANTS:
        schema = paths[path]["post"]["responses"]["200"]["content"]["application/json"]["schema"]
        assert schema == {"$ref": f"#/components/schemas/{model.__name__}"}
