"""Session fixtures for the whole suite: real PostgreSQL and Redis servers (tests/services.py).

Each is started once per test process (with ``-n 2``, once per xdist worker) and only when a
test asks for it. A server that cannot be started fails the tests that need it, with the
reason: they are never skipped (``make test`` installs Debian's packages when missing).
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from services import PostgresServer, RedisServer, ServiceError


def _started(create, name: str):
    """A service of this session, or the test fails with why it could not start (never a skip:
    CI must not pass by leaving the database out)."""
    try:
        return create()
    except (ServiceError, OSError) as error:
        pytest.fail(f"{name} could not be started: {error}", pytrace=False)


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[PostgresServer]:
    """A PostgreSQL cluster of this test session on 127.0.0.1 (see tests/services.py)."""
    server = _started(PostgresServer.create, "PostgreSQL")
    yield server
    server.remove()


@pytest.fixture
def postgres_url(postgres_server: PostgresServer) -> Iterator[str]:
    """A new empty database on the session's PostgreSQL: its SQLAlchemy URL (psycopg)."""
    if postgres_server.process is None or postgres_server.process.poll() is not None:
        postgres_server.start()  # a test before this one killed it and failed to restart it
    url = postgres_server.create_database()
    yield url
    postgres_server.drop_database(url.rsplit("/", 1)[1])


@pytest.fixture(scope="session")
def redis_server() -> Iterator[RedisServer]:
    """A redis-server of this test session on 127.0.0.1 (see tests/services.py)."""
    server = _started(RedisServer.create, "Redis")
    yield server
    server.remove()


@pytest.fixture
def redis_url(redis_server: RedisServer) -> str:
    """The session's Redis, running and empty."""
    if redis_server.process is None or redis_server.process.poll() is not None:
        redis_server.start()  # a test before this one killed it
    redis_server.flush()
    return redis_server.url


# --- tiers ---------------------------------------------------------------------------------
# `make check` (the inner loop) runs every test not marked slow, browser, services or deploy;
# `make test` (CI) runs them all. Markers a folder or a module implies are set here, once, so a
# new test in such a module lands in the right tier without a decorator (CONTRIBUTING.md).

SERVICE_MODULES = {
    "tests/web/test_schemathesis.py": "the whole API contract, thousands of requests",
    "tests/web/test_jobs.py": "derivation worker processes, time limits",
    "tests/web/test_concurrency.py": "many clients against a real server",
    "tests/web/test_hostile_load.py": "load against a real server",
    "tests/web/test_queue_workers.py": "RQ workers on Redis",
    "tests/web/test_derivations.py": "derivation workers",
    "tests/web/test_pools_parity.py": "both pools, Redis",
    "tests/web/test_shared_cache.py": "Redis",
    "tests/web/test_server.py": "a uvicorn process",
    "tests/web/test_postgres_durability.py": "PostgreSQL, kill -9",
    "tests/view/test_view_process.py": "a view process",
    "tests/test_services.py": "PostgreSQL and Redis servers",
    "tests/web/test_docker.py": "hadolint",
}
SERVICE_FIXTURES = {"postgres_server", "postgres_url", "redis_server", "redis_url"}

ONE_WORKER_MODULES = {
    "tests/test_imports.py": "one interpreter imports every module (its module fixture, ~30 s)",
    "tests/web/test_server_bounds.py": "a real server (module fixture)",
    "tests/web/test_pools_parity.py": "both pools and their servers (module fixtures)",
    "tests/view/test_view_process.py": "a view process (module fixture)",
    "tests/web/test_urdf_hostile.py": "a real server (module fixture)",
}
"""Modules whose tests run on one xdist worker (one group of ``--dist loadgroup``): their
module-scoped fixture is costly, and tests of one module spread over both workers would build
it on each."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    root = config.rootpath
    for item in items:
        path = item.path.relative_to(root).as_posix()
        if path.startswith("tests/browser/"):
            item.add_marker(pytest.mark.browser)
        elif path.startswith("tests/deploy/test_deployment.py"):
            item.add_marker(pytest.mark.deploy)
        if path in SERVICE_MODULES or SERVICE_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.services)
        if path in ONE_WORKER_MODULES:
            item.add_marker(pytest.mark.xdist_group(name=path))
