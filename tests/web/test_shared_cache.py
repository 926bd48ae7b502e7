"""Caches shared through a real Redis server (tests/services.py; app/web/cache.py): two app
instances on one Redis — the second answers what the first derived without deriving (its job
pool never even starts) and serves the first's cached answers without computing them; Redis
going away mid-run degrades each instance to its own caches with a log line, never a 500."""

from __future__ import annotations

import logging
import pickle
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import pytest
import redis
from fastapi.testclient import TestClient
from pydantic import ValidationError
from services import RedisServer

import app.web.answers as answers
from app.arm_files import load_arm
from app.dynamics.model import derive
from app.dynamics.parameters import structure_key
from app.dynamics.serialize import loads
from app.server import create_app
from app.web.cache import ANSWER, MODEL, RedisStore, digest
from app.web.settings import Settings

from .helpers import QUINTIC, make_settings

SIGNIFICANCE = {"arm": "stanford", "motion": QUINTIC}


@pytest.fixture
def two_apps(tmp_path: Path, redis_url: str) -> Iterator[tuple[TestClient, TestClient]]:
    """Two instances (their own data folders and job pools) sharing one Redis, and every
    answer, however fast."""
    with ExitStack() as stack:
        clients = [stack.enter_context(TestClient(create_app(make_settings(
            tmp_path / name, redis_url=redis_url, redis_answer_min_seconds=0))))
            for name in ("a", "b")]
        yield clients[0], clients[1]


def _shared(client: TestClient) -> RedisStore:
    store = client.app.state.engine.shared
    assert isinstance(store, RedisStore)
    return store


def _jobs(client: TestClient) -> list[str]:
    """The tasks of the jobs that did work in the instance's pool (its history; a "cached"
    one is recorded for a request whose models were all found)."""
    return [job.task for job in client.app.state.pool._jobs.values() if job.task != "cached"]


def _keys(url: str, kind: str) -> list[bytes]:
    with redis.Redis.from_url(url) as connection:
        return [k for k in connection.keys("*") if f":{kind}:".encode() in k]


def test_a_second_instance_answers_a_derivation_the_first_made_without_deriving(
        two_apps: tuple[TestClient, TestClient], redis_url: str) -> None:
    a, b = two_apps
    first = a.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"})
    assert first.status_code == 200
    assert a.app.state.engine.derivations == 1
    _shared(a).drain()
    # the Stanford arm declares a wrist symmetry: its model with and without it are shared
    assert len(_keys(redis_url, MODEL)) == 2
    assert _jobs(a) == ["derivation"] and _jobs(b) == []
    second = b.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"})
    assert second.status_code == 200 and second.json() == first.json()
    assert b.app.state.engine.derivations == 0
    assert _jobs(b) == []  # no job was ever submitted to b's pool: nothing derived there
    assert _shared(b).stats["model hits"] == 2
    # another arm of the same structure (other numbers): b re-bases the shared model too
    moved = load_arm("stanford").model_dump(mode="json")
    moved["joints"][1]["mass"] = 7.5
    assert b.post("/api/zeros", json={"arm": moved, "mode": "symbolic"}).status_code == 200
    assert b.app.state.engine.derivations == 0 and _jobs(b) == []


def test_an_answer_cached_by_one_instance_is_served_by_the_other(
        two_apps: tuple[TestClient, TestClient], redis_url: str,
        monkeypatch: pytest.MonkeyPatch) -> None:
    a, b = two_apps
    first = a.post("/api/significance", json=SIGNIFICANCE)
    assert first.status_code == 200
    _shared(a).drain()
    [key] = _keys(redis_url, ANSWER)
    with redis.Redis.from_url(redis_url) as connection:
        assert 0 < connection.ttl(key) <= a.app.state.settings.redis_answer_ttl
    # b must not compute it: the analysis is made to fail there
    def refuse(*args, **kwargs):
        raise AssertionError("b computed the significance itself")
    # (the analyses run in this process, in app.web.answers' thread)
    monkeypatch.setattr(answers, "significance_report", refuse)
    second = b.post("/api/significance", json=SIGNIFICANCE)
    assert second.status_code == 200 and second.content == first.content
    assert _shared(b).stats["answer hits"] == 1
    assert b.app.state.engine.derivations == 0 and _jobs(b) == []
    # now in b's own cache: asked again, Redis is not asked
    assert b.post("/api/significance", json=SIGNIFICANCE).content == first.content
    assert _shared(b).stats["answer hits"] == 1


def test_only_an_answer_slower_than_the_setting_is_shared(
        tmp_path: Path, redis_url: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A report of milliseconds stays in its process; one that took longer than the setting
    (0.05 s by default, 0.3 s here: a busy machine's milliseconds stay below it; the slow one
    made to take 0.4 s) is shared. (The first report of a model compiles its evaluator: it may
    take longer, and be shared.)"""
    assert make_settings(tmp_path, redis_url=redis_url).redis_answer_min_seconds == 0.05
    settings = make_settings(tmp_path, redis_url=redis_url, redis_answer_min_seconds=0.3)
    with TestClient(create_app(settings)) as client:
        assert client.post("/api/significance", json=SIGNIFICANCE).status_code == 200
        _shared(client).drain()
        shared = len(_keys(redis_url, ANSWER))
        faster = {**SIGNIFICANCE, "motion": {**QUINTIC, "duration": 3}}
        assert client.post("/api/significance", json=faster).status_code == 200
        _shared(client).drain()
        assert len(_keys(redis_url, ANSWER)) == shared
        report = answers.significance_report

        def slow(*args, **kwargs):
            time.sleep(0.4)
            return report(*args, **kwargs)

        monkeypatch.setattr(answers, "significance_report", slow)
        slower = {**SIGNIFICANCE, "threshold": 0.02}
        assert client.post("/api/significance", json=slower).status_code == 200
        _shared(client).drain()
        assert len(_keys(redis_url, ANSWER)) == shared + 1


def test_redis_going_away_mid_run_degrades_to_per_process_caches(
        tmp_path: Path, redis_server: RedisServer, redis_url: str,
        caplog: pytest.LogCaptureFixture) -> None:
    settings = make_settings(tmp_path, redis_url=redis_url)
    with TestClient(create_app(settings)) as client:
        shared = _shared(client)
        shared.outage.rest = 0.2  # Redis left alone 0.2 s after an error
        assert client.post("/api/zeros", json={"arm": "planar_2r"}).status_code == 200
        shared.drain()
        redis_server.kill()
        with caplog.at_level(logging.WARNING, logger="termscope.cache"):
            for body in ({"arm": "planar_3r"}, {"arm": "scara", "mode": "symbolic"}):
                assert client.post("/api/zeros", json=body).status_code == 200
            answers = [client.post("/api/significance", json=SIGNIFICANCE) for _ in range(2)]
            shared.drain()
        assert [r.status_code for r in answers] == [200, 200]
        assert answers[0].content == answers[1].content  # the second from its own cache
        warnings = [r.getMessage() for r in caplog.records if r.name == "termscope.cache"]
        assert len(warnings) >= 1 and "caching per process" in warnings[0]
        assert shared.stats["errors"] >= 1
        redis_server.start()  # back (empty): shared again after the pause
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="termscope.cache"):
            time.sleep(0.3)
            assert client.post("/api/zeros", json={"arm": "cylindrical"}).status_code == 200
            shared.drain()
        assert any("answers again" in r.getMessage() for r in caplog.records)
        with redis.Redis.from_url(redis_url) as connection:  # the cylindrical arm's, shared
            assert {loads(connection.get(k)).arm.name for k in _keys(redis_url, MODEL)} == \
                {load_arm("cylindrical").name}


def test_an_unreachable_redis_at_start_is_no_failure(tmp_path: Path) -> None:
    from services import free_port

    settings = make_settings(tmp_path, redis_url=f"redis://127.0.0.1:{free_port()}/0")
    with TestClient(create_app(settings)) as client:
        assert client.get("/api/health").status_code == 200
        assert client.post("/api/zeros", json={"arm": "planar_2r"}).status_code == 200
        assert client.post("/api/significance", json=SIGNIFICANCE).status_code == 200


def test_an_entry_that_is_not_a_model_is_a_miss_never_unpickled(
        tmp_path: Path, redis_url: str, caplog: pytest.LogCaptureFixture) -> None:
    """A pickle (or anything else) under a model key is not loaded: the instance logs it and
    derives the model itself."""
    arm = load_arm("planar_3r")
    settings = make_settings(tmp_path, redis_url=redis_url)
    with TestClient(create_app(settings)) as client:
        shared = _shared(client)
        name = shared._name(MODEL, digest(structure_key(arm)))
        with redis.Redis.from_url(redis_url) as connection:
            connection.set(name, pickle.dumps(derive(arm, "symbolic")))
        with caplog.at_level(logging.WARNING, logger="termscope.cache"):
            assert client.post("/api/zeros", json={"arm": "planar_3r"}).status_code == 200
        assert any("does not decode" in r.getMessage() for r in caplog.records)
        assert client.app.state.engine.derivations == 1


def test_answers_larger_than_the_cap_are_not_shared(redis_url: str) -> None:
    store = RedisStore(redis_url, max_item_bytes=1024)
    store.put(ANSWER, "small", b"x" * 1024)
    store.put(ANSWER, "large", b"x" * 1025)
    store.drain()
    assert store.get(ANSWER, "small") == b"x" * 1024
    assert store.get(ANSWER, "large") is None
    assert store.stats["answer too large"] == 1
    store.close()


def test_the_redis_settings_are_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TERMSCOPE_REDIS_URL", "http://127.0.0.1:6379")
    with pytest.raises(ValidationError, match="redis_url"):
        Settings()
    monkeypatch.setenv("TERMSCOPE_REDIS_URL", "redis://cache.internal:6379/2")
    monkeypatch.setenv("TERMSCOPE_REDIS_ANSWER_TTL", "60")
    settings = Settings()
    assert settings.redis_url == "redis://cache.internal:6379/2"
    assert settings.redis_answer_ttl == 60


class _RecordingStore:
    """A shared store that keeps what is put in it (the value's encoder is called, as the
    background writer of RedisStore does)."""

    def __init__(self) -> None:
        self.items: dict[tuple[str, str], bytes] = {}

    def get(self, kind: str, key: str) -> bytes | None:
        return self.items.get((kind, key))

    def put(self, kind: str, key: str, value: object) -> None:
        self.items[(kind, key)] = value() if callable(value) else value  # type: ignore[assignment]


def test_a_factored_model_stays_in_its_process_a_sparse_one_is_shared() -> None:
    from app.web.cache import SharedModels
    from app.web.engine import LRU

    arm = load_arm("planar_2r")
    store = _RecordingStore()
    models = SharedModels(LRU(4), store)  # type: ignore[arg-type]
    factored = derive(arm, "symbolic", representation="factored")
    assert factored.factored_graph is not None
    models.put("dense", factored)
    assert models.get("dense") is factored and store.items == {}
    sparse = derive(arm, "symbolic")
    models.put("sparse", sparse)
    assert list(store.items) == [(MODEL, digest("sparse"))]
    decoded = loads(store.items[(MODEL, digest("sparse"))])
    assert [str(e) for _, e in decoded.functions()] == [str(e) for _, e in sparse.functions()]
