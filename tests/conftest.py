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
