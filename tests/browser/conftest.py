"""A real uvicorn server of the app on a free port, and Debian's chromium through Playwright."""

from __future__ import annotations

import shutil
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts" / "browser"
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture(scope="session")
def live_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """The app (app.web.main.create_app) served by uvicorn; yields its base URL."""
    import uvicorn

    from app.web.main import create_app
    from app.web.settings import Settings

    data = tmp_path_factory.mktemp("termscope-data")
    settings = Settings(data_dir=data, database_url=f"sqlite:///{data / 'test.sqlite'}",
                        workers=2, view=True, warm_library=False,
                        view_release_seconds=10,  # a closed tab's session: gone in 10 s
                        # every test's browser is one client (127.0.0.1): the per-client caps
                        # are a class's, not one user's (their own tests: tests/web)
                        view_sessions_per_client=100, jobs_per_client=32)
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(create_app(settings), host="127.0.0.1", port=port,
                                           log_level="warning", ws="websockets-sansio"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the app did not start")
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=15)


@pytest.fixture
def browser(request: pytest.FixtureRequest) -> Iterator[object]:
    """Chromium for one test. Not shared across tests: Playwright's sync API keeps an asyncio
    loop running in the main thread while it is open, which breaks other modules' tests
    (asyncio.run, anyio portals) that pytest-xdist schedules on the same worker.

    WebGL (SwiftShader) only for tests marked ``webgl`` (they draw the 3D view); the others
    run with ``--disable-gpu``: chromium's software compositor instead of SwiftShader's GL
    emulation, a third less of chromium's CPU in the suite, where every test shares 2 cores."""
    import playwright.sync_api as playwright_api

    executable = shutil.which("chromium")
    if executable is None:  # `make test` installs it; a missing browser is a failure, not a skip
        pytest.fail("Debian's chromium is not installed (make browser installs it)")
    webgl = request.node.get_closest_marker("webgl") is not None
    with playwright_api.sync_playwright() as playwright:
        instance = playwright.chromium.launch(
            executable_path=executable, headless=True,
            args=CHROMIUM_ARGS if webgl else [*CHROMIUM_ARGS, "--disable-gpu"])
        yield instance
        instance.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
