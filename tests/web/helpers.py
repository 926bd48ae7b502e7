"""Shared values for the web tests."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

from app.arm_files import load_arm
from app.web.settings import Settings

ROOT = Path(__file__).resolve().parents[2]

QUINTIC = {"type": "quintic", "from": "home", "to": "reach", "duration": 2.0, "samples": 200}


TEST_HOSTS = "testserver,test,localhost,127.0.0.1,[::1]"
"""The Host names of the test clients (Starlette's TestClient sends ``testserver``, httpx's
ASGI transport the base URL's) besides the loopback names: TERMSCOPE_ALLOWED_HOSTS of a test
app, as a deployment names its own."""


def make_settings(data_dir: Path, **overrides) -> Settings:
    """Settings for a test app: its own data folder, no 3D view, one worker process, no
    warm-up of the library arms (app/web/warmup.py), the test clients' Host names allowed."""
    values = {"data_dir": data_dir, "view": False, "workers": 1, "database_url": None,
              "warm_library": False, "allowed_hosts": TEST_HOSTS,
              **overrides}
    return Settings(**values)


def free_port() -> int:
    """A TCP port free on 127.0.0.1 just now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def start_server(data_dir: Path | str, port: int, *args: str,
                 **environment: str) -> subprocess.Popen:
    """``termscope serve`` (and ``args``) in its own process group on 127.0.0.1:``port``, no
    3D view, data in ``data_dir``; returns once /api/health answers (RuntimeError with its
    stderr if not)."""
    env = {**os.environ, "TERMSCOPE_DATA_DIR": str(data_dir), "TERMSCOPE_VIEW": "0",
           "TERMSCOPE_WARM_LIBRARY": "0", **environment}
    env.pop("DATABASE_URL", None)
    process = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1",
                                "--port", str(port), *args], cwd=ROOT, env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return process
        except httpx.HTTPError:
            time.sleep(0.1)
        if process.poll() is not None:
            raise RuntimeError(process.stderr.read().decode())
    os.killpg(process.pid, signal.SIGKILL)
    raise RuntimeError("the server did not start")


def start_rq_worker(redis_url: str, log: Path | None = None,
                    functions: list[str] | None = None) -> subprocess.Popen:
    """One ``termscope worker`` on ``redis_url`` in its own process group, returned once it is
    registered with RQ (RuntimeError with its stderr if it exits or does not register). With
    ``log`` its output goes there (a pipe nobody reads fills up and blocks a chatty worker);
    with ``functions`` it is ``app.web.queue.run_worker`` running those functions instead of
    the registered tasks (a test's slow job)."""
    import redis
    from rq import Worker

    env = {**os.environ, "TERMSCOPE_REDIS_URL": redis_url,
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    output = open(log, "wb") if log is not None else None  # noqa: SIM115 (the process's)
    command = [sys.executable, "-m", "app.cli", "worker"] if functions is None else [
        sys.executable, "-c", "import sys; from app.web.queue import run_worker; "
        f"run_worker(sys.argv[1], functions={functions!r})", redis_url]
    process = subprocess.Popen(command, cwd=ROOT, env=env,
                               stdout=output or subprocess.DEVNULL,
                               stderr=output or subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 60
    with redis.Redis.from_url(redis_url) as connection:
        while not any(worker.pid == process.pid for worker in
                      Worker.all(connection=connection)):
            if process.poll() is not None:
                said = log.read_text() if log is not None else process.stderr.read().decode()
                raise RuntimeError(f"termscope worker exited: {said}")
            if time.monotonic() > deadline:
                os.killpg(process.pid, signal.SIGKILL)
                raise RuntimeError("termscope worker did not register with RQ in 60 s")
            time.sleep(0.05)
    return process


def kill_rq_worker(process: subprocess.Popen) -> None:
    """kill -9 of a ``termscope worker`` and of its work horse (RQ forks it into a process
    group of its own: killing the worker's group would leave it running)."""
    horses = children(process.pid)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)  # first: a live worker would fail the job
    for horse in horses:
        with contextlib.suppress(ProcessLookupError):
            os.kill(horse, signal.SIGKILL)
    process.wait(timeout=30)


def children(pid: int) -> list[int]:
    """The child processes of ``pid`` (Linux /proc)."""
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(child) for child in text.split()]


def process_gone(pid: int, timeout: float = 10.0) -> bool:
    """Whether process ``pid`` is gone (or a zombie: killed, not yet reaped) within
    ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        if state in {"Z", "X"}:
            return True
        time.sleep(0.02)
    return False


def assert_a_full_queue_answers_503(client, *, retry_after: str) -> None:
    """Five derivations of distinct structures (no deduplication) into a queue of one: the
    first is taken (202), a later one answers 503 with the app's Retry-After; the taken ones
    are then cancelled."""
    answers = []
    for mass in (1.0, 2.0, 3.0, 4.0, 5.0):
        arm = load_arm("puma560").model_dump(mode="json")
        arm["joints"][5]["com"] = [0.0, 0.0, mass / 100]
        arm["joints"][4]["com"] = [mass / 100, 0.0, 0.0] if mass > 2 else [0, 0, 0]
        arm["gravity"] = [0.0, mass - 3.0, -9.81]
        answers.append(client.post("/api/derivations", json={"arm": arm, "mode": "symbolic"}))
    codes = [answer.status_code for answer in answers]
    assert 503 in codes and codes[0] == 202
    busy = next(answer for answer in answers if answer.status_code == 503)
    assert busy.headers["retry-after"] == retry_after
    for answer in answers:
        if answer.status_code == 202:
            client.delete(f"/api/derivations/{answer.json()['id']}")


def wait_for_job(client, job_id: str, timeout: float = 120) -> dict:
    """The derivation job's status once it has ended (done, failed or cancelled)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status = client.get(f"/api/derivations/{job_id}").json()
        if status["status"] in {"done", "failed", "cancelled"}:
            return status
        time.sleep(0.05)
    raise AssertionError("the derivation did not finish")
