"""A real uvicorn server of the app on a free port, and Debian's chromium through Playwright."""

from __future__ import annotations

import contextlib
import shutil
import socket
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

HERE = Path(__file__).resolve().parent
ARTIFACTS = HERE.parents[1] / "artifacts" / "browser"
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Every module of this folder is one xdist group. Under ``--dist loadgroup`` a group is one
    work unit, sent whole to one worker and queued there in collection order: the module's
    tests run one after another, nothing of another module between them, and its Chromium
    (module scope) is closed before that worker runs anything else. That matters because
    Playwright's sync API keeps an asyncio loop running in the main thread while it is open,
    which breaks other modules' tests (asyncio.run, anyio portals) on the same worker."""
    for item in items:  # (this hook gets the whole session's items, not only this folder's)
        if item.path.is_relative_to(HERE):
            item.add_marker(pytest.mark.xdist_group(name=f"browser-{item.path.stem}"))


def launch_chromium(playwright: Any, webgl: bool = True) -> Any:
    """Debian's chromium, headless, with the suite's flags (the fixture's, the screenshot and
    measurement scripts'); without ``webgl`` on chromium's software compositor
    (``--disable-gpu``)."""
    return playwright.chromium.launch(
        executable_path=shutil.which("chromium"), headless=True,
        args=CHROMIUM_ARGS if webgl else [*CHROMIUM_ARGS, "--disable-gpu"])


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def serving(app: Any) -> Iterator[str]:
    """``app`` served by uvicorn in a thread of this process on a free loopback port, while
    inside; yields its base URL (the suite's live app, and the screenshot scripts')."""
    import uvicorn

    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port,
                                           log_level="warning", ws="websockets-sansio"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the app did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=15)


@pytest.fixture(scope="session")
def live_app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Any]]:
    """The app (app.server.create_app) served by uvicorn in a thread of this process; yields
    its base URL and the app object."""
    from app.server import create_app
    from app.web.settings import Settings

    data = tmp_path_factory.mktemp("termscope-data")
    settings = Settings(data_dir=data, database_url=f"sqlite:///{data / 'test.sqlite'}",
                        workers=2, view=True, warm_library=False,
                        view_release_seconds=10,  # a closed tab's session: gone in 10 s
                        # every test's browser is one client (127.0.0.1): the per-client caps
                        # are a class's, not one user's (their own tests: tests/web)
                        view_sessions_per_client=100, jobs_per_client=32)
    app = create_app(settings)
    with serving(app) as base:
        yield base, app


@pytest.fixture(scope="session")
def live_server(live_app: tuple[str, Any]) -> str:
    """The live app's base URL."""
    return live_app[0]


@pytest.fixture
def view_service(live_app: tuple[str, Any]) -> Any:
    """The live app's view service (app.view.service.ViewService), in this process: a test
    can read its sessions without a request (a GET of a session cancels its release) or
    shorten one of its timeouts (with monkeypatch)."""
    return live_app[1].state.view


@pytest.fixture(scope="module")
def chromiums() -> Iterator[Callable[[bool], Any]]:
    """Playwright and the module's Chromiums, each launched on first use: ``launch(webgl)``.

    One per module, not per test: a launch costs a second or more of the 2 cores. Safe to
    keep open across a module's tests because the module is an xdist group (see
    pytest_collection_modifyitems above). A module mixing ``webgl`` tests and others gets
    both kinds, at most two launches: the others keep ``--disable-gpu``, chromium's software
    compositor instead of SwiftShader's GL emulation, a third less of chromium's CPU."""
    import playwright.sync_api as playwright_api

    # `make test` installs it; a missing browser is a failure, not a skip
    if shutil.which("chromium") is None:
        pytest.fail("Debian's chromium is not installed (make browser installs it)")
    launched: dict[bool, Any] = {}
    with playwright_api.sync_playwright() as playwright:

        def launch(webgl: bool) -> Any:
            if webgl not in launched or not launched[webgl].is_connected():  # (or it crashed)
                launched[webgl] = launch_chromium(playwright, webgl)
            return launched[webgl]

        yield launch
        for instance in launched.values():
            if instance.is_connected():
                instance.close()


@pytest.fixture
def browser(request: pytest.FixtureRequest, chromiums: Callable[[bool], Any]) -> Iterator[Any]:
    """The module's Chromium for one test: with WebGL (SwiftShader) if the test is marked
    ``webgl`` (it draws the 3D view). Tests open their own contexts; every context still open
    when the test ends is closed then, so no cookie, storage or page outlives its test."""
    instance = chromiums(request.node.get_closest_marker("webgl") is not None)
    yield instance
    for context in list(instance.contexts):
        context.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
