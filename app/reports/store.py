"""Saved reports, through SQLAlchemy 2: a SQLite file by default (WAL), or PostgreSQL.

Each save commits before it returns, so an answered save survives a restart or a killed
server (SQLite: WAL with synchronous=FULL). Ids come from ``secrets.token_urlsafe``: not
guessable. Each report has an owner: saving makes an owner token (``secrets.token_urlsafe``),
given to the saver once; the row keeps only its SHA-256 (``owner``), which listing and
deleting compare. Databases made before owners had no ``owner`` column: opening one adds it
(an additive migration; those reports have no owner, only the admin token lists them).

Stored reports are bounded in bytes (:class:`ReportLimits`, from the settings
TERMSCOPE_MAX_REPORT_BYTES, TERMSCOPE_REPORT_BYTES_PER_CLIENT, TERMSCOPE_REPORT_BYTES_TOTAL):
one report's size (its JSON and title, ``size``), the sum of one client's (``client``: the
SHA-256 of app/web/clients.py's client key, not the address itself) and the sum of all. The
sums are read and the row inserted in one transaction that first takes the database's write
lock (SQLite: a statement that writes nothing; PostgreSQL: an advisory lock), so saves at
once, from any process, cannot pass a quota together. Rows of older databases get ``size``
when opened; they have no client (they count in the total only).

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
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from sqlalchemy import (
    DateTime,
    Integer,
    String,
    Text,
    and_,
    create_engine,
    delete,
    event,
    func,
    inspect,
    or_,
    select,
    text,
)
from sqlalchemy.engine import Engine, make_url
from sqlalchemy.exc import IntegrityError, OperationalError, ProgrammingError
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, sessionmaker

RESERVE_BYTES = 1_000_000
"""Disk kept free for deleting on a full disk: a delete and the WAL checkpoint after it."""
EPOCH = datetime(1970, 1, 1, tzinfo=UTC)
PG_SAVE_LOCK = 7_362_051_733
"""The PostgreSQL advisory lock key every save takes (its transaction's): the quotas' sums."""


@dataclass(frozen=True)
class ReportLimits:
    """Bytes a save may store (None: no bound): one report, one client's, everyone's; each
    with the name of the setting that sets it, for the refusal's message."""

    max_bytes: int | None = None
    per_client_bytes: int | None = None
    total_bytes: int | None = None
    max_bytes_setting: str = "TERMSCOPE_MAX_REPORT_BYTES"
    per_client_setting: str = "TERMSCOPE_REPORT_BYTES_PER_CLIENT"
    total_setting: str = "TERMSCOPE_REPORT_BYTES_TOTAL"


class ReportRefusedError(RuntimeError):
    """A save refused by a :class:`ReportLimits` bound; nothing was stored. ``size``: the
    report's bytes, ``used``: what its quota holds already, ``limit``, ``setting``."""

    def __init__(self, message: str, *, size: int, used: int, limit: int, setting: str
                 ) -> None:
        super().__init__(message)
        self.size, self.used, self.limit, self.setting = size, used, limit, setting


class ReportTooLargeError(ReportRefusedError):
    """One report over ``max_bytes``."""


class ClientQuotaError(ReportRefusedError):
    """This client's reports would pass ``per_client_bytes``."""


class StorageQuotaError(ReportRefusedError):
    """All reports would pass ``total_bytes``."""


def client_hash(client: str) -> str:
    """What a row keeps of its saver's client key: its SHA-256, hex."""
    return hashlib.sha256(f"termscope-client:{client}".encode()).hexdigest()


def cursor_of(row: ReportRow) -> str:
    """Where a listing stops after ``row``: ``<microseconds since 1970>.<id>`` (ids have no
    dot), for :meth:`ReportStore.list`'s ``after``."""
    micros = (_aware(row.created) - EPOCH) // timedelta(microseconds=1)
    return f"{micros}.{row.id}"


def parse_cursor(cursor: str) -> tuple[datetime, str]:
    """The (created, id) of a :func:`cursor_of` text; ValueError if it is not one."""
    micros, dot, report_id = cursor.partition(".")
    if not dot or not micros.isascii() or not micros.isdigit() or len(micros) > 20 \
            or not report_id or len(report_id) > 64:
        raise ValueError("not a listing cursor (the `next` of a listing)")
    return EPOCH + timedelta(microseconds=int(micros)), report_id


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
    size: Mapped[int | None] = mapped_column(Integer, nullable=True)  # bytes: JSON and title
    client: Mapped[str | None] = mapped_column(String(64), index=True, nullable=True)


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
        """Add the columns a database made by an older version lacks (additive only), and
        the sizes of its rows. Several processes opening one database at once may race on
        an ALTER: the loser finds the column there."""
        columns = {column["name"] for column in inspect(self.engine).get_columns("reports")}
        added = [("owner", "VARCHAR(64)"), ("size", "INTEGER"), ("client", "VARCHAR(64)")]
        for name, kind in added:
            if name in columns:
                continue
            try:
                with self.engine.begin() as connection:
                    connection.execute(text(f"ALTER TABLE reports ADD COLUMN {name} {kind}"))
            except (OperationalError, ProgrammingError):
                if name not in {c["name"] for c in inspect(self.engine).get_columns("reports")}:
                    raise
        for name in ("owner", "client"):
            with self.engine.begin() as connection:
                connection.execute(text(f"CREATE INDEX IF NOT EXISTS ix_reports_{name} "
                                        f"ON reports ({name})"))
        if "size" not in columns:
            with self.engine.begin() as connection:
                connection.execute(text("UPDATE reports SET size = LENGTH(document) + "
                                        "LENGTH(title) WHERE size IS NULL"))

    def ping(self) -> None:
        """Raise if the database cannot answer a query (SQLAlchemy's error as it is)."""
        with self.engine.connect() as connection:
            connection.execute(text("SELECT 1")).scalar_one()
            if self.engine.dialect.name == "sqlite":  # a damaged file still answers SELECT 1
                connection.execute(select(ReportRow.id).limit(1)).all()

    def save(self, title: str, document: dict[str, Any], owner_token: str | None = None, *,
             client: str | None = None, limits: ReportLimits | None = None) -> ReportRow:
        """Store a report and commit; the row (with its new id) once it is durable. Of
        ``owner_token`` (see :func:`new_owner_token`) only the hash is kept, of ``client``
        (the saver's client key) too. ``limits``: ReportTooLargeError, ClientQuotaError or
        StorageQuotaError, nothing stored, when the report would pass one."""
        encoded = json.dumps(document, allow_nan=False, separators=(",", ":"))
        size = len(encoded.encode()) + len(title.encode())
        limits = limits or ReportLimits()
        if limits.max_bytes is not None and size > limits.max_bytes:
            raise ReportTooLargeError(
                f"the report is {size / 1e6:.3g} MB, over the limit of {limits.max_bytes} "
                f"bytes ({limits.max_bytes_setting})", size=size, used=0,
                limit=limits.max_bytes, setting=limits.max_bytes_setting)
        row = ReportRow(id=secrets.token_urlsafe(16), title=title,
                        created=datetime.now(UTC),
                        owner=token_hash(owner_token) if owner_token else None,
                        size=size, client=client_hash(client) if client else None,
                        document=encoded)
        with self._session() as session, session.begin():
            if limits.per_client_bytes is not None or limits.total_bytes is not None:
                self._lock_saves(session)
                self._check_quotas(session, row, limits)
            session.add(row)
        return row

    def _lock_saves(self, session: Any) -> None:
        """Take the database's write lock for the rest of the transaction: the quotas' sums
        stay true until the row is in (saves of other threads and processes wait)."""
        if self.engine.dialect.name == "postgresql":
            session.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": PG_SAVE_LOCK})
        else:  # SQLite: a write that changes nothing begins the write transaction
            session.execute(text("UPDATE reports SET size = size WHERE 0 = 1"))

    @staticmethod
    def _check_quotas(session: Any, row: ReportRow, limits: ReportLimits) -> None:
        size = row.size or 0
        if limits.per_client_bytes is not None and row.client is not None:
            used = session.execute(select(func.coalesce(func.sum(ReportRow.size), 0))
                                   .where(ReportRow.client == row.client)).scalar_one()
            if used + size > limits.per_client_bytes:
                raise ClientQuotaError(
                    f"this client's reports hold {used / 1e6:.3g} MB; this one "
                    f"({size / 1e6:.3g} MB) would pass the quota of {limits.per_client_bytes} "
                    f"bytes per client ({limits.per_client_setting}): delete some first",
                    size=size, used=used, limit=limits.per_client_bytes,
                    setting=limits.per_client_setting)
        if limits.total_bytes is not None:
            used = session.execute(select(func.coalesce(func.sum(ReportRow.size), 0))
                                   ).scalar_one()
            if used + size > limits.total_bytes:
                raise StorageQuotaError(
                    f"the reports stored hold {used / 1e6:.3g} MB; this one ({size / 1e6:.3g} "
                    f"MB) would pass the server's quota of {limits.total_bytes} bytes "
                    f"({limits.total_setting})", size=size, used=used,
                    limit=limits.total_bytes, setting=limits.total_setting)

    def usage(self, client: str | None = None) -> int:
        """Bytes stored: by the client key ``client``, or by everyone when None."""
        query = select(func.coalesce(func.sum(ReportRow.size), 0))
        if client is not None:
            query = query.where(ReportRow.client == client_hash(client))
        with self._session() as session:
            return int(session.execute(query).scalar_one())

    def list(self, limit: int = 1000, *, owner_token: str | None = None,
             after: tuple[datetime, str] | None = None) -> list[ReportRow]:
        """The newest reports first (without their documents), at most ``limit``, those
        after ``after`` (the created and id of the last one of the page before:
        :func:`parse_cursor` of its :func:`cursor_of`): those of the owner of
        ``owner_token``, or every report when it is None (the caller decides who may).
        Reports saved at the same microsecond are in the order of their ids."""
        query = select(ReportRow.id, ReportRow.title, ReportRow.created)
        if owner_token is not None:
            query = query.where(ReportRow.owner == token_hash(owner_token))
        if after is not None:
            created, report_id = after
            query = query.where(or_(ReportRow.created < created,
                                    and_(ReportRow.created == created,
                                         ReportRow.id < report_id)))
        query = query.order_by(ReportRow.created.desc(), ReportRow.id.desc()).limit(limit)
        with self._session() as session:
            rows = session.execute(query).all()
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
