"""Saved reports, through SQLAlchemy 2: a SQLite file by default (WAL), or PostgreSQL.

Each save commits before it returns, so an answered save survives a restart or a killed
server (SQLite: WAL with synchronous=FULL). Ids come from ``secrets.token_urlsafe``: not
guessable. Each report has an owner: saving makes an owner token (``secrets.token_urlsafe``),
given to the saver once; the row keeps only its SHA-256 (``owner``), which listing and
deleting compare. Databases made before owners had no ``owner`` column: opening one adds it
(an additive migration; those reports have no owner, only the admin token lists them).

A full disk must not lock reports in: in WAL mode even a DELETE writes (to the WAL), so on a
full disk nothing could be deleted and no space freed. A SQLite file therefore keeps a
reserve beside it (``<file>.reserve``, :data:`RESERVE_BYTES`): a delete that fails with
SQLITE_FULL releases it, deletes, checkpoints the WAL into the database (which truncates the
WAL, giving its space back) and makes the reserve again when there is room.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import secrets
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sqlalchemy import (
    DateTime,
    String,
    Text,
    create_engine,
    delete,
    event,
    inspect,
    select,
    text,
)
from sqlalchemy.engine import Engine, make_url
from sqlalchemy.exc import IntegrityError, OperationalError, ProgrammingError
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, sessionmaker

RESERVE_BYTES = 1_000_000
"""Disk kept free for deleting on a full disk: a delete and the WAL checkpoint after it."""


class Base(DeclarativeBase):
    pass


class ReportRow(Base):
    """One report: its title, when it was saved, and the whole document as JSON."""

    __tablename__ = "reports"

    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    title: Mapped[str] = mapped_column(String(200))
    created: Mapped[datetime] = mapped_column(DateTime(timezone=True), index=True)
    document: Mapped[str] = mapped_column(Text)
    owner: Mapped[str | None] = mapped_column(String(64), index=True, nullable=True)


def new_owner_token() -> str:
    """A report's owner token: 256 random bits, URL-safe."""
    return secrets.token_urlsafe(32)


def token_hash(token: str) -> str:
    """What the row keeps of an owner token: its SHA-256, hex (the token has 128 random bits,
    so a plain hash suffices: there is nothing to brute-force)."""
    return hashlib.sha256(token.encode()).hexdigest()


def _sqlite_pragmas(connection: Any, record: Any) -> None:
    cursor = connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute("PRAGMA synchronous=FULL")
    cursor.execute("PRAGMA busy_timeout=30000")
    cursor.close()


def make_engine(url: str) -> Engine:
    """An engine for ``url``; for SQLite, the folder is created and WAL switched on."""
    parsed = make_url(url)
    if parsed.get_backend_name() == "sqlite":
        if parsed.database and parsed.database != ":memory:":
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": 30})
        event.listen(engine, "connect", _sqlite_pragmas)
        return engine
    return create_engine(url, pool_pre_ping=True)


class ReportStore:
    """Create, list, read and delete reports."""

    def __init__(self, url: str) -> None:
        self.engine = make_engine(url)
        parsed = make_url(url)
        self.reserve: Path | None = None
        if (parsed.get_backend_name() == "sqlite" and parsed.database
                and parsed.database != ":memory:"):
            self.reserve = Path(f"{parsed.database}.reserve")
        self._create_tables()
        self._migrate()
        self._keep_reserve()
        self._session = sessionmaker(self.engine, expire_on_commit=False)

    def _create_tables(self) -> None:
        """The tables, if missing. Several processes starting at once on a new PostgreSQL
        database race on ``CREATE TABLE``: the loser's fails — on PostgreSQL's catalog
        (``pg_type_typname_nsp_index``), on SQLite "table already exists" — although the table
        is then there, so it looks again (a database that is away fails after the third)."""
        for attempt in range(3):
            try:
                Base.metadata.create_all(self.engine)
                return
            except (IntegrityError, OperationalError, ProgrammingError):
                if attempt == 2:
                    raise
                time.sleep(0.2 * (attempt + 1))

    def _migrate(self) -> None:
        """Add the columns a database made by an older version lacks (additive only)."""
        columns = {column["name"] for column in inspect(self.engine).get_columns("reports")}
        if "owner" not in columns:
            with self.engine.begin() as connection:
                connection.execute(text("ALTER TABLE reports ADD COLUMN owner VARCHAR(64)"))
                connection.execute(text("CREATE INDEX IF NOT EXISTS ix_reports_owner "
                                        "ON reports (owner)"))

    def ping(self) -> None:
        """Raise if the database cannot answer a query (SQLAlchemy's error as it is)."""
        with self.engine.connect() as connection:
            connection.execute(text("SELECT 1")).scalar_one()
            if self.engine.dialect.name == "sqlite":  # a damaged file still answers SELECT 1
                connection.execute(select(ReportRow.id).limit(1)).all()

    def save(self, title: str, document: dict[str, Any], owner_token: str | None = None
             ) -> ReportRow:
        """Store a report and commit; the row (with its new id) once it is durable. Of
        ``owner_token`` (see :func:`new_owner_token`) only the hash is kept."""
        row = ReportRow(id=secrets.token_urlsafe(16), title=title,
                        created=datetime.now(UTC),
                        owner=token_hash(owner_token) if owner_token else None,
                        document=json.dumps(document, allow_nan=False, separators=(",", ":")))
        with self._session() as session, session.begin():
            session.add(row)
        return row

    def list(self, limit: int = 1000, *, owner_token: str | None = None) -> list[ReportRow]:
        """The newest reports first (without their documents): those of the owner of
        ``owner_token``, or every report when it is None (the caller decides who may)."""
        query = select(ReportRow.id, ReportRow.title, ReportRow.created)
        if owner_token is not None:
            query = query.where(ReportRow.owner == token_hash(owner_token))
        with self._session() as session:
            rows = session.execute(query.order_by(ReportRow.created.desc()).limit(limit)).all()
        return [ReportRow(id=r.id, title=r.title, created=_aware(r.created), document="")
                for r in rows]

    def get(self, report_id: str) -> tuple[ReportRow, dict[str, Any]] | None:
        """The row and its document; a document that is not a JSON object reads as {} (the
        page then shows what it can)."""
        with self._session() as session:
            row = session.get(ReportRow, report_id)
            if row is None:
                return None
            row.created = _aware(row.created)
            try:
                document = json.loads(row.document)
            except ValueError:
                document = {}
            return row, document if isinstance(document, dict) else {}

    def owner_of(self, report_id: str) -> str | bool | None:
        """The owner hash of a report, None if it has no owner, False if there is no report."""
        with self._session() as session:
            found = session.execute(select(ReportRow.owner).where(ReportRow.id == report_id)
                                    ).first()
        return False if found is None else found.owner

    def delete(self, report_id: str) -> bool:
        try:
            return self._delete(report_id)
        except OperationalError as error:
            if self.reserve is None or "full" not in str(error.orig).lower():
                raise
        # SQLITE_FULL: use the reserve, then give the WAL's space back
        self.reserve.unlink(missing_ok=True)
        self.engine.dispose()  # a connection that hit SQLITE_FULL stays failed
        deleted = self._delete(report_id)
        with contextlib.suppress(OperationalError), self.engine.connect() as connection:
            connection.execute(text("PRAGMA wal_checkpoint(TRUNCATE)")).all()
        self._keep_reserve()
        return deleted

    def _delete(self, report_id: str) -> bool:
        with self._session() as session, session.begin():
            result = session.execute(delete(ReportRow).where(ReportRow.id == report_id))
        return result.rowcount > 0

    def _keep_reserve(self) -> None:
        """Make the reserve if it is missing and there is room (else later)."""
        if self.reserve is None or self.reserve.exists():
            return
        try:
            with self.reserve.open("xb") as file:
                file.write(bytes(RESERVE_BYTES))
                file.flush()
                os.fsync(file.fileno())
        except OSError:
            self.reserve.unlink(missing_ok=True)  # not all of it fitted: none of it

    def close(self) -> None:
        self.engine.dispose()


def _aware(moment: datetime) -> datetime:
    """SQLite gives naive datetimes back: they were saved in UTC."""
    return moment if moment.tzinfo is not None else moment.replace(tzinfo=UTC)
