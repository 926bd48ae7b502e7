"""The compute processes (app.web.compute): the same answers as the in-process
path, byte for byte; a killed process costs no request; ``serve --workers`` checked."""

from __future__ import annotations

import asyncio
import base64
import os
import signal
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import orjson
import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.cli import main as cli_main
from app.dynamics.errors import FieldError
from app.web import compute as compute_module
from app.web.compute import (
    ComputePool,
    ComputeTimeLimitError,
    encode,
    packed,
    packed_positions,
    packed_series,
    plot_series,
    significance_task,
)
from app.web.main import create_app
from app.web.serve import StartupError, build_app
from app.web.settings import Settings
from app.web.tasks import derivation

from .helpers import QUINTIC, make_settings

ARGS = {"motion": QUINTIC, "threshold": None, "workspace": None, "max_bytes": 16_000_000}


@pytest.fixture(scope="module")
def pooled(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """An app with one compute process (the module's ``client`` has none)."""
    app = create_app(make_settings(tmp_path_factory.mktemp("pooled"), compute_workers=1))
    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture(scope="module")
def stanford_model():
    arm = load_arm("stanford")
    return derivation({"arm": arm, "mode": "symbolic", "describe": False},
                      lambda fraction, stage: None)["symbolic"]


@pytest.fixture
def pool() -> Iterator[ComputePool]:
    compute = ComputePool(1, model_cache=4)
    compute.start()
    yield compute
    compute.stop()


@pytest.mark.parametrize("path, body", [
    ("/api/significance", {"arm": "stanford", "motion": QUINTIC}),
    ("/api/significance", {"arm": "stanford", "motion": QUINTIC, "threshold": 0.05}),
    ("/api/significance", {"arm": "puma560", "motion": {**QUINTIC, "from": "qr", "to": "qn",
                                                          "samples": 57}}),
    ("/api/significance", {"arm": "stanford", "lock": {"4": 0, "5": 0, "6": 0},
                           "motion": {"type": "sinusoid", "centre": [0, 0, 0.5], "amplitude": 0.2,
                                      "frequency": 0.5, "duration": 1, "samples": 40}}),
    ("/api/significance/speeds", {"arm": "stanford", "motion": QUINTIC,
                                  "speeds": [0.5, 1, 2]}),
    ("/api/simplify", {"arm": "stanford", "motion": QUINTIC, "function": "D11"}),
])
def test_a_compute_process_answers_as_the_server_process(client, pooled, path, body,
                                                         monkeypatch):
    assert pooled.app.state.compute.workers == 1 and client.app.state.compute.workers == 0
    here, there = client.post(path, json=body), pooled.post(path, json=body)
    assert here.status_code == there.status_code == 200, here.text
    assert here.content == there.content  # the same JSON, byte for byte

    async def computing(*args: object) -> bytes:
        raise AssertionError("an identical request was computed again")

    monkeypatch.setattr(pooled.app.state.compute, "run", computing)
    again = pooled.post(path, json=body)  # from the answer cache, without computing
    assert again.status_code == 200 and again.content == there.content


def test_bad_input_found_in_a_compute_process_names_its_field(client, pooled):
    body = {"arm": "stanford", "motion": {"type": "samples", "t": [0, 1, 1], "q": [[0] * 6] * 3}}
    here, there = client.post("/api/significance", json=body), pooled.post(
        "/api/significance", json=body)
    assert here.status_code == there.status_code == 422
    assert here.json() == there.json()
    assert there.json()["detail"][0]["loc"][:2] == ["body", "motion"]


def _source(model):
    async def source():
        return model
    return source


def _started_pool(processes: int, model) -> tuple[ComputePool, tuple[str, str], str, Any]:
    """A started pool of ``processes`` compute processes (4 models each), the Stanford model's
    key and arm JSON as the routes send them, and the source the pool takes the model from."""
    pool = ComputePool(processes, model_cache=4)
    pool.start()
    return pool, ("symbolic", "stanford"), model.arm.model_dump_json(), _source(model)


def test_a_killed_compute_process_costs_no_request(pool, stanford_model):
    key, arm_json = ("symbolic", "stanford"), stanford_model.arm.model_dump_json()
    model = _source(stanford_model)
    expected = asyncio.run(pool.run("significance", key, arm_json, ARGS, model))
    # the model's own expressions, not pickled: equal to the last bits of a float64
    assert _close(orjson.loads(expected), orjson.loads(significance_task(stanford_model, ARGS)))
    [pid] = pool.pids()
    os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and _alive(pid):
        time.sleep(0.01)
    # the next request finds the pool broken: a new one, the model sent again, the same answer
    assert asyncio.run(pool.run("significance", key, arm_json, ARGS, model)) == expected
    assert pool.restarts == 1 and pool.pids() != [pid]

    # killed while it computes: the request is run again on a new process
    big = {**ARGS, "motion": {**QUINTIC, "samples": 20_000}}
    expected_big = asyncio.run(pool.run("significance", key, arm_json, big, model))

    async def killed_midway() -> bytes:
        running = asyncio.ensure_future(pool.run("significance", key, arm_json, big, model))
        await asyncio.sleep(0.05)
        os.kill(pool.pids()[0], signal.SIGKILL)
        return await running

    assert asyncio.run(killed_midway()) == expected_big
    assert pool.restarts == 2


def test_a_field_error_crosses_back_whole(pool, stanford_model):
    bad = {**ARGS, "motion": {"type": "quintic", "from": "home", "to": "nowhere"}}
    with pytest.raises(FieldError) as raised:
        asyncio.run(pool.run("significance", ("symbolic", "stanford"),
                             stanford_model.arm.model_dump_json(), bad, _source(stanford_model)))
    assert raised.value.loc[0] == "motion"


def _close(a: object, b: object) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, (int, float)):
        return abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300) + 1e-300
    return a == b


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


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
def test_packed_series_are_the_list_forms_numbers(client, pooled, body):
    listed = client.post("/api/significance", json=body)
    packed_answer = pooled.post("/api/significance", json={**body, "series": "base64"})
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
    # the same answer from the in-process path (workers=0), byte for byte
    assert client.post("/api/significance", json={**body, "series": "base64"}).content \
        == packed_answer.content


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


def test_the_answer_cache_keeps_each_encoding_apart(pooled, monkeypatch):
    body = {"arm": "stanford", "motion": {**QUINTIC, "samples": 33}}
    listed = pooled.post("/api/significance", json=body)
    packed_answer = pooled.post("/api/significance", json={**body, "series": "base64"})
    assert listed.status_code == packed_answer.status_code == 200
    assert isinstance(listed.json()["t"], list) and isinstance(packed_answer.json()["t"], dict)
    explicit = pooled.post("/api/significance", json={**body, "series": "lists"})
    assert explicit.content == listed.content  # the default is the list form

    async def computing(*args: object) -> bytes:
        raise AssertionError("an identical request was computed again")

    monkeypatch.setattr(pooled.app.state.compute, "run", computing)
    assert pooled.post("/api/significance", json=body).content == listed.content
    assert pooled.post("/api/significance", json={**body, "series": "base64"}).content \
        == packed_answer.content
    assert pooled.post("/api/significance", json={**body, "series": "hex"}).status_code == 422


def test_serve_workers_is_checked(capsys, monkeypatch):
    for bad, said in (("-1", "must be from 0"), ("65", "must be from 0"),
                      ("two", "not a whole number")):
        with pytest.raises(SystemExit) as raised:
            cli_main(["serve", "--workers", bad])
        assert raised.value.code == 2
        assert "--workers: " in capsys.readouterr().err and said
    monkeypatch.setenv("TERMSCOPE_COMPUTE_WORKERS", "-3")
    with pytest.raises(StartupError, match="TERMSCOPE_COMPUTE_WORKERS"):
        build_app()


def test_worker_settings_old_and_new_names(monkeypatch):
    monkeypatch.delenv("TERMSCOPE_COMPUTE_WORKERS", raising=False)
    assert Settings().compute_processes == len(os.sched_getaffinity(0))  # one per core
    assert Settings(compute_workers=0).compute_processes == 0
    monkeypatch.setenv("TERMSCOPE_WORKERS", "3")  # the derivation workers' name of old
    assert Settings().derivation_workers == Settings().workers == 3
    monkeypatch.setenv("TERMSCOPE_DERIVATION_WORKERS", "4")
    assert Settings().derivation_workers == 4
    assert Settings(workers=5).derivation_workers == 5
    monkeypatch.setenv("WORKERS", "7")  # an unprefixed variable is nobody's setting
    monkeypatch.delenv("TERMSCOPE_WORKERS")
    monkeypatch.delenv("TERMSCOPE_DERIVATION_WORKERS")
    assert Settings().derivation_workers == 2


class _Dies:
    """Unpickled, it ends the process at once (a compute process killed mid-request)."""

    def __reduce__(self) -> tuple[object, ...]:
        return (os._exit, (9,))


def test_a_request_whose_processes_die_twice_is_answered_503(pooled):
    import pickle

    compute = pooled.app.state.compute
    body = {"arm": "planar_2r", "motion": {"type": "sinusoid", "centre": 0, "amplitude": 0.3,
                                           "frequency": 0.5, "duration": 1, "samples": 20}}
    compute._pickles[("symbolic", pooled.app.state.engine.structure(
        load_arm("planar_2r")))] = pickle.dumps(_Dies())  # what a process gets on a miss
    restarts = compute.restarts
    answer = pooled.post("/api/significance", json=body)
    assert answer.status_code == 503 and answer.headers["retry-after"] == "5"
    assert "failed twice" in answer.json()["detail"]
    assert compute.restarts == restarts + 2
    assert pooled.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC}
                       ).status_code == 200  # the next request works


def _slow(model: object, args: dict) -> bytes:
    """A task made slow (test-only: requests name only the three tasks of TASKS); pickled
    by name, it runs in the compute process."""
    time.sleep(float(args.get("sleep", 30)))
    return b'{"slept":true}'


def test_a_task_past_the_time_limit_is_stopped_and_its_process_replaced(
        stanford_model, monkeypatch):
    monkeypatch.setitem(compute_module.TASKS, "slow", _slow)
    pool = ComputePool(1, model_cache=4, time_limit=3)
    pool.start()
    quick = {**ARGS, "sleep": 0}
    try:
        key, arm_json = ("symbolic", "stanford"), stanford_model.arm.model_dump_json()
        model = _source(stanford_model)
        assert asyncio.run(pool.run("slow", key, arm_json, quick, model)) == b'{"slept":true}'
        [pid] = pool.pids()

        async def slow_and_queued() -> tuple[BaseException | None, bytes, float]:
            begin = time.monotonic()
            slow = asyncio.ensure_future(pool.run("slow", key, arm_json, ARGS, model))
            await asyncio.sleep(0.05)
            # waits behind the slow task for longer than the limit: its time does not count
            # until a process starts it; the kill breaks the pool, it runs again on the new one
            queued = asyncio.ensure_future(pool.run("slow", key, arm_json, quick, model))
            try:
                await slow
            except ComputeTimeLimitError as error:
                stopped = time.monotonic() - begin
                return error, await queued, stopped
            return None, await queued, time.monotonic() - begin

        error, queued, stopped = asyncio.run(slow_and_queued())
        assert isinstance(error, ComputeTimeLimitError) and error.loc == ("motion",)
        assert "time limit of 3 s (TERMSCOPE_COMPUTE_TIME_LIMIT)" in str(error)
        assert 3 <= stopped < 20  # stopped past the limit (+ at most 1 s), not slept out (30 s)
        assert not _alive(pid) and pool.restarts == 1 and pool.pids() != [pid]
        assert queued == b'{"slept":true}'  # the request waiting behind it: answered
        assert asyncio.run(pool.run("slow", key, arm_json, quick, model)) == b'{"slept":true}'
        assert pool.restarts == 1  # under the limit: untouched
    finally:
        pool.stop()


def test_a_request_past_the_compute_time_limit_is_answered_422(pooled, monkeypatch):
    compute = pooled.app.state.compute
    monkeypatch.setattr(compute, "time_limit", 0.5)
    monkeypatch.setitem(compute_module.TASKS, "significance", _slow)
    restarts = compute.restarts
    answer = pooled.post("/api/significance", json={
        "arm": "stanford", "motion": {**QUINTIC, "samples": 77}})  # not in the answer cache
    assert answer.status_code == 422, answer.text
    [item] = answer.json()["detail"]
    assert item["loc"] == ["body", "motion"] and item["type"] == "compute_failed"
    assert item["msg"] == ("motion: the significance computation failed: stopped: the time "
                           "limit of 0.5 s (TERMSCOPE_COMPUTE_TIME_LIMIT) was reached; ask "
                           "for fewer samples")
    assert compute.restarts == restarts + 1
    monkeypatch.undo()  # the real task again: the next request works
    assert pooled.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC}
                       ).status_code == 200


def test_compute_time_limit_setting(monkeypatch, capsys):
    monkeypatch.delenv("TERMSCOPE_COMPUTE_TIME_LIMIT", raising=False)
    assert Settings().compute_time_limit == 60
    for bad in ("0", "-1", "soon"):
        monkeypatch.setenv("TERMSCOPE_COMPUTE_TIME_LIMIT", bad)
        with pytest.raises(StartupError, match="setting TERMSCOPE_COMPUTE_TIME_LIMIT: "):
            build_app()
    assert cli_main(["serve"]) == 2  # the CLI: one line naming it, exit status 2
    assert "TERMSCOPE_COMPUTE_TIME_LIMIT" in capsys.readouterr().err


# -- the pool's own pipes (ComputePool: a process per pipe pair, read by the event loop) ------
def _sized(model: object, args: dict) -> bytes:
    """A task whose answer is ``args["bytes"]`` long (test-only, pickled by name); its bytes
    depend on its input, so an answer given to the wrong request is seen."""
    return (args["tag"] * args["bytes"])[:args["bytes"]].encode()


def _closes_its_pipes(model: object, args: dict) -> bytes:
    """The first time (no ``args["marker"]`` file yet): closes every pipe the process holds,
    then sleeps — a process alive whose result pipe has ended; after that, answers."""
    marker = args["marker"]
    if not os.path.exists(marker):
        open(marker, "w").close()
        os.closerange(3, 1024)
        time.sleep(30)
    return b'{"closed":false}'


def _answers_then_dies(model: object, args: dict) -> bytes:
    """Answers, and ends its process 0.2 s later (after the answer is written)."""
    import threading

    threading.Timer(0.2, os._exit, (9,)).start()
    return b'{"died":"after"}'


@pytest.fixture
def tasks(monkeypatch: pytest.MonkeyPatch) -> None:
    for name, task in (("sized", _sized), ("slow", _slow), ("closes", _closes_its_pipes),
                       ("then_dies", _answers_then_dies)):
        monkeypatch.setitem(compute_module.TASKS, name, task)


def test_answers_of_any_size_reach_their_own_requests(tasks, stanford_model):
    """Answers from none to 5 MB (five times the result pipe: several reads), 24 at once over
    2 processes, each to its request; a task larger than the task pipe (the model's pickle
    is): sent whole."""
    pool = ComputePool(2, model_cache=4)
    pool.per_process = 2  # a task waits in each pipe behind the one running: in order too
    pool.start()
    key, arm_json = ("symbolic", "stanford"), stanford_model.arm.model_dump_json()
    sizes = [0, 1, 8, 65_536, 65_537, 300_000, compute_module.RESULT_PIPE_BYTES,
             compute_module.RESULT_PIPE_BYTES + 1, 5_000_000] * 2 + [17] * 6
    try:
        async def many() -> list[bytes]:
            return await asyncio.gather(*(pool.run(
                "sized", key, arm_json, {"bytes": size, "tag": f"{index}:", "pad": "x" * size},
                _source(stanford_model)) for index, size in enumerate(sizes)))

        answers = asyncio.run(many())
        for index, (size, answer) in enumerate(zip(sizes, answers)):
            assert answer == (f"{index}:" * size)[:size].encode(), (index, size)
        assert pool.restarts == 0 and len(pool.pids()) == 2
    finally:
        pool.stop()
    assert pool.pids() == []


def test_a_process_killed_idle_is_replaced_and_the_other_keeps_its_task(tasks,
                                                                        stanford_model):
    pool, key, arm_json, model = _started_pool(2, stanford_model)
    quick = {"bytes": 5, "tag": "q"}
    try:
        async def one_killed_idle() -> tuple[bytes, int, int]:
            # one process runs a task for 1 s; the other, idle, is killed meanwhile
            slow = asyncio.ensure_future(pool.run("slow", key, arm_json, {"sleep": 1}, model))
            await asyncio.sleep(0.3)
            [busy] = [worker.process.pid for worker in pool._processes if worker.sent]
            [idle] = [pid for pid in pool.pids() if pid != busy]
            os.kill(idle, signal.SIGKILL)
            deadline = time.monotonic() + 10
            while idle in pool.pids() and time.monotonic() < deadline:
                await asyncio.sleep(0.01)  # the loop sees its sentinel: replaced at once
            assert pool.restarts == 1 and len(pool.pids()) == 2 and busy in pool.pids()
            return await slow, busy, idle

        answer, busy, idle = asyncio.run(one_killed_idle())
        assert answer == b'{"slept":true}' and pool.restarts == 1  # run once, not again
        assert not _alive(idle) and _alive(busy)
        assert asyncio.run(pool.run("sized", key, arm_json, quick, model)) == b"qqqqq"
    finally:
        pool.stop()
    assert not _alive(busy)


def test_a_process_whose_result_pipe_ends_is_killed_and_its_task_run_again(
        tasks, stanford_model, tmp_path):
    pool, key, arm_json, _ = _started_pool(1, stanford_model)
    [pid] = pool.pids()
    try:
        begin = time.monotonic()
        answer = asyncio.run(pool.run("closes", key, arm_json,
                                      {"marker": str(tmp_path / "closed")},
                                      _source(stanford_model)))
        assert answer == b'{"closed":false}'  # run once more, on a new process
        assert time.monotonic() - begin < 20  # not after the first one's 30 s sleep
        assert pool.restarts == 1 and pool.pids() != [pid]
        deadline = time.monotonic() + 10
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not _alive(pid)  # alive but out of step: killed
    finally:
        pool.stop()


def test_an_answer_written_whole_before_its_process_died_is_used(tasks, stanford_model):
    pool, key, arm_json, model = _started_pool(1, stanford_model)
    try:
        assert asyncio.run(pool.run("sized", key, arm_json, {"bytes": 2, "tag": "a"}, model)
                           ) == b"aa"  # the process has the model now

        async def died_after_answering() -> bytes:
            running = asyncio.ensure_future(pool.run("then_dies", key, arm_json, {}, model))
            await asyncio.sleep(0)  # sent
            [worker] = pool._processes
            assert len(worker.sent) == 1
            time.sleep(1)  # the loop blocked: the answer written, then the process gone
            assert not worker.process.is_alive()
            task = worker.sent[0]
            pool._ended(worker)  # its sentinel seen before its result pipe: the answer read
            assert task.future.done() and task.future.exception() is None  # not run again
            return await running

        assert asyncio.run(died_after_answering()) == b'{"died":"after"}'
        assert pool.restarts == 1 and len(pool.pids()) == 1
    finally:
        pool.stop()


def test_a_task_past_the_time_limit_leaves_the_other_process_alone(tasks, stanford_model):
    pool, key, arm_json, model = _started_pool(2, stanford_model)
    try:
        async def warm() -> list[bytes]:  # both processes get the model (it takes a while)
            return await asyncio.gather(*(pool.run("slow", key, arm_json, {"sleep": 0.2},
                                                   model) for _ in range(2)))

        assert asyncio.run(warm()) == [b'{"slept":true}'] * 2
        pool.time_limit = 1

        async def both() -> tuple[BaseException | bytes, bytes]:
            slow = asyncio.ensure_future(pool.run("slow", key, arm_json,
                                                  {"sleep": 30, "motion": QUINTIC}, model))
            other = asyncio.ensure_future(pool.run("slow", key, arm_json, {"sleep": 0.5},
                                                   model))
            results = await asyncio.gather(slow, other, return_exceptions=True)
            return results[0], results[1]

        pids = pool.pids()
        begin = time.monotonic()
        stopped, other = asyncio.run(both())
        assert isinstance(stopped, ComputeTimeLimitError) and stopped.loc == ("motion",)
        assert 1 <= time.monotonic() - begin < 10
        assert other == b'{"slept":true}' and pool.restarts == 1
        assert len(set(pids) & set(pool.pids())) == 1  # the other process kept
    finally:
        pool.stop()


def test_stop_cancels_what_waits_and_ends_every_process(tasks, stanford_model):
    pool, key, arm_json, model = _started_pool(1, stanford_model)

    async def stopped() -> list[BaseException | bytes]:
        running = [asyncio.ensure_future(pool.run("slow", key, arm_json, {"sleep": 30},
                                                  model)) for _ in range(2)]
        await asyncio.sleep(0.3)  # one runs, one waits
        pool.stop()
        return await asyncio.gather(*running, return_exceptions=True)

    [pid] = pool.pids()
    begin = time.monotonic()
    results = asyncio.run(stopped())
    assert all(isinstance(result, asyncio.CancelledError) for result in results)
    assert time.monotonic() - begin < 10 and not _alive(pid) and pool.pids() == []
    try:  # a later call starts new processes
        assert asyncio.run(pool.run("sized", key, arm_json, {"bytes": 3, "tag": "n"},
                                    model)) == b"nnn"
        assert len(pool.pids()) == 1 and pool.restarts == 0
    finally:
        pool.stop()


def test_a_model_crosses_to_each_process_once(tasks, stanford_model, monkeypatch):
    """One request at a time over 2 processes (both get tasks in turn): each process is sent
    the model once — to the process that answered "miss", not to whichever is free — and
    no request after the first two finds a process without it."""
    import pickle

    pool, key, arm_json, _ = _started_pool(2, stanford_model)
    sends: list[tuple[int, bool]] = []
    send = pool._send

    def recording(worker, task):
        sends.append((worker.process.pid, pickle.loads(task.payload)[3] is not None))
        send(worker, task)

    monkeypatch.setattr(pool, "_send", recording)
    try:
        for index in range(8):
            assert asyncio.run(pool.run("sized", key, arm_json, {"bytes": 4, "tag": "m"},
                                        _source(stanford_model))) == b"mmmm", index
        pids = pool.pids()
        assert {pid for pid, _ in sends} == set(pids)  # both worked
        with_model = [pid for pid, model in sends if model]
        assert sorted(with_model) == pids  # each sent the model once
        assert len(sends) == 8 + 2  # one miss per process, then its task with the model
    finally:
        pool.stop()
