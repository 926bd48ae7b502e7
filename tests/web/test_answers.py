"""The analyses' answers as the web encodes them (app/web/answers.py): float32 force series,
packed series that decode to the list form's numbers, numbers not finite refused at the
motion, the answer cache keeping each encoding apart; the workers' settings."""

from __future__ import annotations

import base64

import numpy as np
import orjson
import pytest

from app.dynamics.errors import FieldError
from app.web.answers import encode, packed, packed_positions, packed_series, plot_series
from app.web.routes import analysis as analysis_routes
from app.web.settings import Settings

from .helpers import QUINTIC


def test_plot_series_keep_float32_precision():
    values = np.random.default_rng(1).normal(size=500) * 10.0 ** np.arange(-10, 40, 0.1)
    sent = np.array(orjson.loads(orjson.dumps(plot_series(values),
                                              option=orjson.OPT_SERIALIZE_NUMPY)))
    assert np.all(np.abs(sent - values) <= 6e-8 * np.abs(values))
    assert all(len(text) <= 16 for text in orjson.dumps(plot_series(values[:400]),
                                                        option=orjson.OPT_SERIALIZE_NUMPY
                                                        ).decode().strip("[]").split(","))
    huge = np.array([1e39, -2.0])  # beyond float32: kept as float64
    assert orjson.loads(orjson.dumps(plot_series(huge), option=orjson.OPT_SERIALIZE_NUMPY)) \
        == [1e39, -2.0]
    with pytest.raises(FieldError):
        plot_series(np.array([1.0, np.inf]))


def test_encode_refuses_numbers_that_are_not_finite():
    assert encode({"threshold": None, "a": [1.5]}, "motion", 100) == b'{"threshold":null,"a":[1.5]}'
    with pytest.raises(FieldError, match="not finite"):
        encode({"threshold": None, "a": [{"peak": float("nan")}]}, "motion", 100)
    with pytest.raises(FieldError, match="not finite"):
        encode({"threshold": float("inf")}, "motion", 100) if False else \
            encode({"x": np.array([1.0, np.nan])}, "motion", 100)
    with pytest.raises(FieldError, match="TERMSCOPE_MAX_ANSWER_BYTES"):
        encode({"a": list(range(100))}, "motion", 50)


def _unpacked(item: dict) -> np.ndarray:
    assert set(item) <= {"dtype", "base64", "shape"} and item["dtype"] in {"float32", "float64"}
    values = np.frombuffer(base64.b64decode(item["base64"]),
                           "<f4" if item["dtype"] == "float32" else "<f8")
    return values.reshape(item["shape"]) if "shape" in item else values


def _packed_vs_lists(listed: object, packed_form: object, where: str = "") -> None:
    """Every packed series decodes to the list form's numbers: float32 series to the same
    float32 (JSON's shortest decimal of it reads back to it), float64 ones exactly; every
    other value equal."""
    if isinstance(packed_form, dict) and "base64" in packed_form:
        values = _unpacked(packed_form)
        expected = np.array(listed, dtype=values.dtype)  # decimal → float32 (or float64)
        assert values.shape == expected.shape, where
        assert np.array_equal(values, expected), where
    elif isinstance(packed_form, dict):
        assert isinstance(listed, dict) and listed.keys() == packed_form.keys(), where
        for key in listed:
            _packed_vs_lists(listed[key], packed_form[key], f"{where}.{key}")
    elif isinstance(packed_form, list):
        assert isinstance(listed, list) and len(listed) == len(packed_form), where
        for index, (a, b) in enumerate(zip(listed, packed_form)):
            _packed_vs_lists(a, b, f"{where}.{index}")
    else:
        assert listed == packed_form, where


@pytest.mark.parametrize("body", [
    {"arm": "stanford", "motion": QUINTIC, "threshold": 0.05},  # simplified.F too
    {"arm": "puma560", "motion": {**QUINTIC, "from": "qr", "to": "qn", "samples": 57}},
])
def test_packed_series_are_the_list_forms_numbers(client, body):
    listed = client.post("/api/significance", json=body)
    packed_answer = client.post("/api/significance", json={**body, "series": "base64"})
    assert listed.status_code == packed_answer.status_code == 200, packed_answer.text
    assert len(packed_answer.content) < len(listed.content)
    answer = packed_answer.json()
    assert answer["t"]["dtype"] == answer["q"]["dtype"] == "float64"
    assert answer["q"]["shape"] == [len(listed.json()["t"]), answer["n"]]
    assert {item["dtype"] for force in answer["forces"]
            for item in [force["F"], *force["by_kind"].values()]} == {"float32"}
    if body.get("threshold") is not None:
        assert len(answer["simplified"]["F"]) == answer["n"]
        assert all(item["dtype"] == "float32" for item in answer["simplified"]["F"])
    _packed_vs_lists(listed.json(), answer)


def test_packed_series_beyond_float32_stay_float64():
    item = packed_series(np.array([1e39, -2.0]))
    assert item["dtype"] == "float64" and _unpacked(item).tolist() == [1e39, -2.0]
    rows = packed_series(np.array([[1e39, -2.0], [0.1, 3.0]]))  # each row decides alone
    assert [row["dtype"] for row in rows] == ["float64", "float32"]
    assert _unpacked(rows[1]).tolist() == np.array([0.1, 3.0], np.float32).tolist()
    assert packed(np.zeros((2, 3)))["shape"] == [2, 3]
    for bad in (np.array([1.0, np.inf]), np.array([[0.0], [np.nan]])):
        with pytest.raises(FieldError) as raised:
            packed_series(bad)
        assert raised.value.loc == ("motion",)
    with pytest.raises(FieldError) as raised:
        packed_positions(np.array([[0.0, np.nan]]))
    assert raised.value.loc == ("motion",)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # inf × 0
@pytest.mark.parametrize("series", ["lists", "base64"])
def test_a_result_not_finite_is_422_at_motion_in_either_encoding(client, series, monkeypatch):
    from app.analysis import report as report_module

    exact = report_module.term_values

    def overflowing(*args: object, **kwargs: object):
        values = exact(*args, **kwargs)
        values.values[1][3, 0] = np.inf  # a term of F_2 overflows at one sample
        values.F[3, 1] = np.inf
        return values

    monkeypatch.setattr(report_module, "term_values", overflowing)
    body = {"arm": "stanford", "motion": {**QUINTIC, "samples": 31}, "series": series}
    answer = client.post("/api/significance", json=body)
    assert answer.status_code == 422, answer.text[:200]
    assert answer.json()["detail"][0]["loc"][:2] == ["body", "motion"]
    assert "not finite" in answer.json()["detail"][0]["msg"]


def test_the_answer_cache_keeps_each_encoding_apart(client, monkeypatch):
    body = {"arm": "stanford", "motion": {**QUINTIC, "samples": 33}}
    listed = client.post("/api/significance", json=body)
    packed_answer = client.post("/api/significance", json={**body, "series": "base64"})
    assert listed.status_code == packed_answer.status_code == 200
    assert isinstance(listed.json()["t"], list) and isinstance(packed_answer.json()["t"], dict)
    explicit = client.post("/api/significance", json={**body, "series": "lists"})
    assert explicit.content == listed.content  # the default is the list form

    async def computing(*args: object) -> tuple[bytes, float]:
        raise AssertionError("an identical request was computed again")

    monkeypatch.setattr(analysis_routes, "compute_answer", computing)
    assert client.post("/api/significance", json=body).content == listed.content
    assert client.post("/api/significance", json={**body, "series": "base64"}).content \
        == packed_answer.content
    assert client.post("/api/significance", json={**body, "series": "hex"}).status_code == 422


def test_worker_settings_both_names(monkeypatch):
    monkeypatch.setenv("TERMSCOPE_WORKERS", "3")  # the derivation workers' name of old
    assert Settings().derivation_workers == 3
    monkeypatch.setenv("TERMSCOPE_DERIVATION_WORKERS", "4")
    assert Settings().derivation_workers == 4
    assert Settings(workers=5).derivation_workers == 5
    monkeypatch.setenv("WORKERS", "7")  # an unprefixed variable is nobody's setting
    monkeypatch.delenv("TERMSCOPE_WORKERS")
    monkeypatch.delenv("TERMSCOPE_DERIVATION_WORKERS")
    assert Settings().derivation_workers == 2
