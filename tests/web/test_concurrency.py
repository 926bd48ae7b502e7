"""Under load: 50 concurrent analysis requests and 20 concurrent report saves, all answered;
every saved report is there after a restart (a new app on the same database file)."""

from __future__ import annotations

import asyncio

import httpx
import numpy as np

from app.server import create_app

from .helpers import QUINTIC, make_settings


def _requests() -> list[tuple[str, dict]]:
    rng = np.random.default_rng(0)
    samples = {key: rng.uniform(-1, 1, (50, 6)).tolist() for key in ("q", "qd", "qdd")}
    sinusoid = {"type": "sinusoid", "centre": 0, "amplitude": 0.4, "frequency": 0.5,
                "duration": 2.0, "samples": 200}
    out = []
    for index in range(50):
        arm = ("stanford", "puma560")[index % 2]
        motion = QUINTIC if arm == "stanford" else sinusoid
        motion = {**motion, "duration": 1.0 + index / 10}  # distinct: no cached answers
        out.append([
            ("/api/significance", {"arm": arm, "motion": motion}),
            ("/api/zeros", {"arm": arm, "mode": "symbolic"}),
            ("/api/evaluate", {"arm": arm, "samples": samples}),
            ("/api/significance/speeds", {"arm": arm, "motion": motion, "speeds": [0.5, 2]}),
            ("/api/expressions", {"arm": arm, "mode": "numeric", "functions": ["D11", "D2"]}),
        ][index % 5])
    return out


async def _load(app, reports: int) -> tuple[list[int], list[str]]:
    transport = httpx.ASGITransport(app=app)
    async with httpx.AsyncClient(transport=transport, base_url="http://test",
                                 timeout=120) as client:
        answers = await asyncio.gather(*(client.post(path, json=body)
                                         for path, body in _requests()))
        saves = await asyncio.gather(*(
            client.post("/api/reports", json={"title": f"report {i}", "arm": "stanford",
                                              "results": {"i": i}})
            for i in range(reports)))
    assert all(save.status_code == 201 for save in saves), [s.text for s in saves]
    return [answer.status_code for answer in answers], [save.json()["id"] for save in saves]


def test_fifty_analyses_and_twenty_saves(tmp_path):
    app = create_app(make_settings(tmp_path, workers=2))
    try:
        codes, ids = asyncio.run(_load(app, 20))
    finally:
        app.state.pool.stop()
        app.state.store.close()
    assert codes == [200] * 50
    assert len(set(ids)) == 20
    restarted = create_app(make_settings(tmp_path))
    try:
        async def read_all() -> list[httpx.Response]:
            transport = httpx.ASGITransport(app=restarted)
            async with httpx.AsyncClient(transport=transport, base_url="http://test") as client:
                return await asyncio.gather(*(client.get(f"/api/reports/{i}") for i in ids))

        reports = asyncio.run(read_all())
    finally:
        restarted.state.pool.stop()
        restarted.state.store.close()
    assert [r.status_code for r in reports] == [200] * 20
    assert sorted(r.json()["results"]["i"] for r in reports) == list(range(20))
