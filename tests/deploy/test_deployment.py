"""The deployment of deploy/ on loopback ports, every request through nginx (docs/deployment.md
section 4): nginx (deploy/render.py's configuration, run without root) → two app processes
(``termscope serve``, TERMSCOPE_NODE a1 and a2, no 3D view) and one view process
(``termscope view``, v1) → Redis (caches and the RQ queue) → two ``termscope worker``s →
PostgreSQL (reports). PostgreSQL is the session's (tests/services.py); Redis is this module's
own, because it kills workers and another test's ``redis_url`` would flush its queue.

What is checked: one path end to end — the API through nginx (a derivation's id routes its
status and event stream back to the app node that holds the job, the queue's workers derive,
a report is saved to PostgreSQL) and the page (two browsers keep their own view session).
The failure variants are tested at their own layer: a worker killed mid-job in
tests/web/test_queue_workers.py, saves surviving kill -9 of the server and of PostgreSQL in
tests/web/test_postgres_durability.py, nginx's retry on the other node in the rendered
configuration (tests/deploy/test_nginx_render.py).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import httpx
import pytest
import redis
from browser.pagelog import close_webgl_notice
from rq import Worker
from services import NginxServer, PostgresServer, RedisServer, free_port

from deploy.render import Node, write_standalone

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts" / "deploy"
ADMIN = "admin-token-of-the-deployment-test"
TIME_LIMIT = 15
"""TERMSCOPE_JOB_TIME_LIMIT of the deployment (seconds): short, so that no test waits long."""
START_TIMEOUT = 240.0
"""Seconds for the processes to answer: five import at once (tens of seconds on a busy 2-core
machine), and at the suite's start beside the other xdist worker's first tests, on a cold
cache, more."""
QUINTIC = {"type": "quintic", "from": "stretched", "to": "up", "duration": 2.0, "samples": 100}
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("deployment")]


@dataclass
class Process:
    """One process of the deployment, in its own process group, its output in ``log``."""

    name: str
    command: list[str]
    env: dict[str, str]
    log: Path
    ready_url: str | None = None
    process: subprocess.Popen | None = None

    def start(self) -> None:
        with self.log.open("ab") as out:
            self.process = subprocess.Popen(self.command, cwd=ROOT, env=self.env, stdout=out,
                                            stderr=subprocess.STDOUT, start_new_session=True)

    def wait_ready(self, deadline: float) -> None:
        """Until ``ready_url`` answers 200 (AssertionError with the log's end if it never
        does or the process exits)."""
        while True:
            assert self.process is not None
            if self.process.poll() is not None:
                raise AssertionError(f"{self.name} exited ({self.process.returncode}):\n"
                                     f"{self.log_tail()}")
            if self.ready_url is None:
                return
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(self.ready_url, timeout=2).status_code == 200:
                    return
            if time.monotonic() > deadline:
                raise AssertionError(f"{self.name} did not answer {self.ready_url}:\n"
                                     f"{self.log_tail()}")
            time.sleep(0.1)

    def kill(self) -> None:
        """SIGKILL of its process group (an app's worker processes go with it): a crash."""
        if self.process is not None and self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=30)

    def restart(self) -> None:
        self.kill()
        self.start()
        self.wait_ready(time.monotonic() + START_TIMEOUT)

    def terminate(self) -> None:
        if self.process is not None and self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.process.pid, signal.SIGTERM)

    def stop(self, deadline: float) -> None:
        """After :meth:`terminate`: wait until ``deadline``, then SIGKILL."""
        if self.process is not None:
            try:
                self.process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.kill()

    def log_tail(self, lines: int = 30) -> str:
        with contextlib.suppress(OSError):
            return "\n".join(self.log.read_text(errors="replace").splitlines()[-lines:])
        return ""


@dataclass
class Deployment:
    base: str
    apps: dict[str, Process]
    view: Process
    workers: list[Process]
    nginx: NginxServer
    redis_url: str
    started_seconds: float
    processes: list[Process] = field(default_factory=list)

    def client(self, timeout: float = 60) -> httpx.Client:
        return httpx.Client(base_url=self.base, timeout=timeout)


def _python(*args: str) -> list[str]:
    return [sys.executable, "-m", "app.cli", *args]


def _environment(tmp: Path, database_url: str, redis_url: str) -> dict[str, str]:
    env = {**os.environ,
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           "TERMSCOPE_DATABASE_URL": database_url, "TERMSCOPE_REDIS_URL": redis_url,
           "TERMSCOPE_REDIS_PREFIX": f"deploy{secrets.token_hex(3)}",
           "TERMSCOPE_JOB_QUEUE": "rq",
           "TERMSCOPE_DERIVATION_WORKERS": "1", "TERMSCOPE_JOB_TIME_LIMIT": str(TIME_LIMIT),
           "TERMSCOPE_WARM_LIBRARY": "0", "TERMSCOPE_ADMIN_TOKEN": ADMIN,
           # every request of this test comes from 127.0.0.1: one client for the limits
           "TERMSCOPE_JOBS_PER_CLIENT": "32", "TERMSCOPE_VIEW_SESSIONS_PER_CLIENT": "50",
           "FORWARDED_ALLOW_IPS": "127.0.0.1"}
    env.pop("DATABASE_URL", None)
    return env


@pytest.fixture(scope="module")
def deployment(tmp_path_factory: pytest.TempPathFactory,
               postgres_server: PostgresServer) -> Iterator[Deployment]:
    begin = time.perf_counter()
    tmp = tmp_path_factory.mktemp("deployment")
    if postgres_server.process is None or postgres_server.process.poll() is not None:
        postgres_server.start()  # a test before this one killed it
    database = postgres_server.create_database()
    redis_server = RedisServer.create()
    env = _environment(tmp, database, redis_server.url)
    ports = {name: free_port() for name in ("a1", "a2", "v1")}
    apps = {node: Process(f"app {node}", _python("serve", "--host", "127.0.0.1", "--port",
                                                 str(ports[node])),
                          {**env, "TERMSCOPE_NODE": node, "TERMSCOPE_VIEW": "0",
                           "TERMSCOPE_DATA_DIR": str(tmp / f"data-{node}")},
                          tmp / f"app-{node}.log",
                          f"http://127.0.0.1:{ports[node]}/api/health")
            for node in ("a1", "a2")}
    view = Process("view v1", _python("view", "--host", "127.0.0.1", "--port", str(ports["v1"])),
                   {**env, "TERMSCOPE_NODE": "v1", "TERMSCOPE_DATA_DIR": str(tmp / "data-v1")},
                   tmp / "view-v1.log", f"http://127.0.0.1:{ports['v1']}/api/view/health")
    workers = [Process(f"worker {k}", _python("worker"), env, tmp / f"worker-{k}.log")
               for k in (1, 2)]
    folder, owner = NginxServer.folder_for()
    nginx = NginxServer(folder, free_port(), owner)
    write_standalone(folder, [Node(n, f"127.0.0.1:{ports[n]}") for n in apps],
                     [Node("v1", f"127.0.0.1:{ports['v1']}")],
                     listen=f"127.0.0.1:{nginx.port}", access_log=True)
    processes = [*apps.values(), view, *workers]
    try:
        nginx.start()
        for process in processes:  # all at once: their imports overlap
            process.start()
        deadline = time.monotonic() + START_TIMEOUT
        for process in processes:
            process.wait_ready(deadline)
        _wait_workers(redis_server.url, workers, deadline)
        yield Deployment(f"http://127.0.0.1:{nginx.port}", apps, view, workers, nginx,
                         redis_server.url, time.perf_counter() - begin, processes)
    finally:
        for process in processes:  # all at once, then a common grace period
            process.terminate()
        deadline = time.monotonic() + 10
        for process in processes:
            process.stop(deadline)
        nginx.remove()
        redis_server.remove()
        with contextlib.suppress(Exception):
            postgres_server.drop_database(database.rsplit("/", 1)[1])


def _workers(redis_url: str) -> list[Worker]:
    """The RQ workers registered (a worker killed -9 stays listed until its key expires)."""
    with redis.Redis.from_url(redis_url) as connection:
        return Worker.all(connection=connection)


def _wait_workers(redis_url: str, processes: list[Process], deadline: float) -> None:
    """Until every one of ``processes`` is registered with RQ (by its pid)."""
    wanted = {p.process.pid for p in processes if p.process is not None}
    while not wanted <= {w.pid for w in _workers(redis_url)}:
        assert time.monotonic() < deadline, "the termscope workers did not register with RQ"
        time.sleep(0.1)


def _save(client: httpx.Client, title: str, owner: str) -> httpx.Response:
    return client.post("/api/reports", json={"title": title, "arm": "planar_2r"},
                       headers={"X-Owner-Token": owner})



def _events(client: httpx.Client, job_id: str) -> list[dict]:
    import json

    with client.stream("GET", f"/api/derivations/{job_id}/events") as stream:
        assert stream.status_code == 200
        return [json.loads(line[6:]) for line in stream.iter_lines()
                if line.startswith("data: ")]


def test_the_api_through_nginx(deployment: Deployment) -> None:
    """Health, the arm library, the page, a significance answer, a derivation followed by its
    event stream to done (its id names its app node and routes back to it), a report saved,
    listed and fetched; the body limit and the Host header as the apps need them."""
    owner = secrets.token_urlsafe(32)
    print(f"deployment up in {deployment.started_seconds:.1f} s "
          f"(load average {os.getloadavg()[0]:.1f})")
    with deployment.client() as client:
        assert client.get("/api/health").json() == {"status": "ok", "database": "ok", "jobs": "ok"}
        names = [arm["name"] for arm in client.get("/api/arms").json()]
        assert {"stanford", "puma560", "iiwa7"} <= set(names)
        page = client.get("/")
        assert page.status_code == 200 and "text/html" in page.headers["content-type"]
        significance = client.post("/api/significance",
                                   json={"arm": "planar_2r", "motion": QUINTIC})
        assert significance.status_code == 200, significance.text
        assert len(significance.json()["t"]) == QUINTIC["samples"]
        job = client.post("/api/derivations", json={"arm": "stanford", "mode": "symbolic"})
        assert job.status_code == 202, job.text
        job_id = job.json()["id"]
        node, _, token = job_id.partition(".")
        assert node in deployment.apps and token and "." not in token
        events = _events(client, job_id)
        assert events[-1]["status"] == "done", events[-1]
        assert len(events) >= 3  # its stages, streamed through nginx as they came
        for _ in range(6):  # round robin would send half of these to the other node: 404
            status = client.get(f"/api/derivations/{job_id}")
            assert status.status_code == 200 and status.json()["status"] == "done"
        jobs = [client.post("/api/derivations", json={"arm": "puma560", "mode": "symbolic"})
                .json()["id"] for _ in range(4)]
        assert {job.split(".")[0] for job in jobs} == {"a1", "a2"}  # both app processes
        for other in jobs:  # each followed on its own node to its end
            assert _events(client, other)[-1]["status"] == "done"
        saved = _save(client, "through nginx", owner)
        assert saved.status_code == 201, saved.text
        report_id = saved.json()["id"]
        mine = client.get("/api/reports", headers={"X-Owner-Token": owner}).json()
        assert [row["id"] for row in mine] == [report_id]
        assert client.get(f"/api/reports/{report_id}").json()["title"] == "through nginx"
        assert client.get(f"/reports/{report_id}").status_code == 200
        # the Host header reaches the apps with its port: a browser's same-origin write passes
        browser_like = client.post("/api/reports", json={"title": "from the page",
                                                          "arm": "planar_2r"},
                                   headers={"Origin": deployment.base})
        assert browser_like.status_code == 201, browser_like.text
        foreign = client.post("/api/reports", json={"title": "x", "arm": "planar_2r"},
                              headers={"Origin": "http://elsewhere.example"})
        assert foreign.status_code == 403
        too_big = client.post("/api/arms/validate", content=b"{" + b" " * 2_000_001 + b"}",
                              headers={"Content-Type": "application/json"})
        assert too_big.status_code == 413  # client_max_body_size = TERMSCOPE_MAX_BODY_BYTES







def _view_session(client: httpx.Client, page, title: str, timeout: float = 90) -> dict:
    """The page's view session (through nginx) once it shows ``title`` with a viewer."""
    deadline = time.monotonic() + timeout
    state: dict = {}
    while time.monotonic() < deadline:
        session = page.get_attribute("#viser-frame", "data-session")
        if session:
            state = client.get(f"/api/view/sessions/{session}").json()
            if state.get("title") == title and state.get("clients") == 1:
                return state
        time.sleep(0.3)
    raise AssertionError(f"the view session did not show {title} with its viewer: {state}")


@pytest.mark.browser
def test_two_browsers_keep_their_own_view_session(deployment: Deployment) -> None:
    """Two browser contexts load the page from nginx and pick different library arms: each
    view session (on the view process, by its id) shows its own arm with its own viewer, and
    killing and restarting an app process ends neither (nor takes their viewers away)."""
    import playwright.sync_api as playwright_api

    executable = shutil.which("chromium")
    if executable is None:
        pytest.fail("Debian's chromium is not installed (make browser installs it)")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    arms = [("stanford", "Stanford arm"), ("puma560", "PUMA 560")]
    with playwright_api.sync_playwright() as playwright, deployment.client() as client:
        browser = playwright.chromium.launch(executable_path=executable, headless=True,
                                             args=CHROMIUM_ARGS)
        try:
            pages = [browser.new_context(viewport={"width": 1280, "height": 800}).new_page()
                     for _ in arms]
            begin = time.monotonic()
            for page in pages:  # both load at once
                page.goto(f"{deployment.base}/", wait_until="commit")
            for page, (name, _) in zip(pages, arms):
                page.wait_for_selector("body[data-ready='1']", timeout=90_000)
                page.select_option("#arm-select", name)
            states = [_view_session(client, page, title)
                      for page, (_, title) in zip(pages, arms)]
            print(f"both views connected {time.monotonic() - begin:.1f} s after loading")
            assert states[0]["id"] != states[1]["id"]
            assert all(state["id"].startswith("v1.") for state in states)

            def unchanged() -> None:
                for state, (_, title) in zip(states, arms):
                    again = client.get(f"/api/view/sessions/{state['id']}")
                    assert again.status_code == 200, again.text
                    assert again.json()["title"] == title and again.json()["clients"] == 1

            deployment.apps["a2"].wait_ready(time.monotonic() + START_TIMEOUT)
            deployment.apps["a1"].kill()
            unchanged()  # the view process holds the sessions and their websockets
            deployment.apps["a1"].start()
            deployment.apps["a1"].wait_ready(time.monotonic() + START_TIMEOUT)
            print(f"a1 back {time.monotonic() - begin:.1f} s after loading")
            unchanged()  # and once a1 serves again
            assert client.get("/api/health").status_code == 200
            # after the checks, each page's screenshot, then its context closed: the first
            # took 51-59 s for its frame on the loaded cores (chromium drawing two 3D views in
            # software, swiftshader), the second 4-7.5 s; hiding the other page's frame did
            # not shorten the first
            for index, page in enumerate(pages):
                shot = time.monotonic()
                close_webgl_notice(page)  # headless chromium's (a browser with a GPU shows none)
                page.screenshot(path=str(ARTIFACTS / f"two-browsers-{index}.png"),
                                timeout=120_000)
                print(f"screenshot {index}: {time.monotonic() - shot:.1f} s")
                page.context.close()
        finally:
            browser.close()
