"""The test services themselves (tests/services.py): a server that cannot start says why."""

from __future__ import annotations

import pytest
from services import PostgresServer, ServiceError, postgres_bin


def test_a_missing_postgresql_program_names_the_package() -> None:
    with pytest.raises(ServiceError, match="install Debian's postgresql package"):
        postgres_bin("no-such-postgresql-program")


def test_a_postgres_that_cannot_start_fails_with_its_log(postgres_server: PostgresServer,
                                                         tmp_path) -> None:
    """A second postmaster on the same data folder is refused by PostgreSQL: the error
    carries PostgreSQL's own reason (its log), and the first server keeps serving."""
    twin = PostgresServer(postgres_server.folder, postgres_server.port,
                          postgres_server.password, postgres_server.owner)
    twin.log = tmp_path / "twin.log"
    with pytest.raises(ServiceError, match="postgres exited") as raised:
        twin.start()
    assert "lock file" in str(raised.value) or "already running" in str(raised.value)
    postgres_server._wait_ready()
