"""The library arms derived at server start (app/web/warmup.py): their order, that a warmed
arm is answered from the caches (as the page asks for it), and the lifespan's task."""

from __future__ import annotations

import time
from pathlib import Path

from fastapi.testclient import TestClient

from app.arm_files import library_arms, load_arm
from app.server import create_app
from app.web.engine import values_key
from app.web.warmup import warm_library, warm_order

from .helpers import make_settings


def test_warm_order_puts_the_papers_arm_and_the_default_first() -> None:
    order = warm_order()
    assert sorted(order) == library_arms()
    assert order[:2] == ["stanford", "puma560"]
    joints = [load_arm(name).n for name in order[2:]]
    assert joints == sorted(joints, reverse=True)  # the rest largest first
    assert warm_order(["scara", "iiwa7", "stanford"]) == ["stanford", "iiwa7", "scara"]


def test_a_warmed_arm_is_answered_from_the_caches(tmp_path: Path) -> None:
    app = create_app(make_settings(tmp_path, warm_library=False))
    with TestClient(app) as client:
        page_arm = client.get("/api/arms/planar_2r").json()  # as the page sends it
        engine = app.state.engine
        assert engine.description(load_arm("planar_2r"), "symbolic") is None
        seconds = client.portal.call(warm_library, engine, ["planar_2r", "no_such_arm"])
        assert list(seconds) == ["planar_2r"]  # the unknown one logged and skipped
        job = client.post("/api/derivations", json={"arm": page_arm, "mode": "symbolic"}).json()
        assert job["status"] == "done" and job["cached"] is True  # no job: the description
        zeros = client.post("/api/zeros", json={"arm": page_arm, "mode": "symbolic"})
        assert zeros.status_code == 200
        assert ("zeros", "symbolic", engine.structure(load_arm("planar_2r")), "") in \
            engine._memo  # classified at warm-up: the request only tabulated it


def test_the_lifespan_warms_in_the_background_and_stops_with_the_app(tmp_path: Path) -> None:
    app = create_app(make_settings(tmp_path, warm_library=True))
    with TestClient(app) as client:
        assert client.get("/api/health").status_code == 200  # serving while it warms
        task = app.state.warming
        assert not task.done()
    assert task.cancelled() or task.done()
    assert not hasattr(create_app(make_settings(tmp_path, warm_library=False)).state, "warming")


def test_a_pick_during_the_warm_up_joins_its_derivation(tmp_path: Path) -> None:
    """An arm picked while the warm-up derives it (iiwa7 ~3 s after a cold start): the page's
    POST /api/derivations answers with the warm-up's own job, still running, and its
    POST /api/zeros waits for that job; one derivation in all (engine.derivations)."""
    app = create_app(make_settings(tmp_path, warm_library=False))
    with TestClient(app) as client:
        engine = app.state.engine
        arm = load_arm("puma560")  # a derivation of seconds: the window to pick it in
        key = ("describe", engine.structure(arm), "symbolic", values_key(arm))
        warming = client.portal.start_task_soon(warm_library, engine, ["puma560"])
        deadline = time.monotonic() + 60
        while (job := engine.pool.live(key)) is None:
            assert time.monotonic() < deadline, "the warm-up never started puma560's job"
            time.sleep(0.005)
        page_arm = client.get("/api/arms/puma560").json()  # as the page sends it
        started = client.post("/api/derivations", json={"arm": page_arm, "mode": "symbolic"})
        assert started.status_code == 202, started.text
        assert started.json()["id"] == job.id and started.json()["status"] in ("queued",
                                                                               "running")
        zeros = client.post("/api/zeros", json={"arm": page_arm, "mode": "symbolic"})
        assert zeros.status_code == 200, zeros.text
        assert list(warming.result(timeout=120)) == ["puma560"]  # warmed, not failed
        assert engine.derivations == 1
        done = client.get(f"/api/derivations/{job.id}").json()
        assert done["status"] == "done" and done["result"]["arm"] == "PUMA 560"
