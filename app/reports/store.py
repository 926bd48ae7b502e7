"""Saved reports, through SQLAlchemy 2: a SQLite file by default (WAL), or PostgreSQL.

Each save commits before it returns, so an answered save survives a restart or a killed
server (SQLite: WAL with synchronous=FULL). Ids come from ``secrets.token_urlsafe``: not
guessable, not enumerable.
"""

from __future__ import annotations

import json
import secrets
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sqlalchemy import DateTime, String, Text, create_engine, delete, event, select
from sqlalchemy.engine import Engine, make_url
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, sessionmaker


class Base(DeclarativeBase):
    pass


class ReportRow(Base):
    """One report: its title, when it was saved, and the whole document as JSON."""

    __tablename__ = "reports"

    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    title: Mapped[str] = mapped_column(String(200))
    created: Mapped[datetime] = mapped_column(DateTime(timezone=True), index=True)
    document: Mapped[str] = mapped_column(Text)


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
        Base.metadata.create_all(self.engine)
        self._session = sessionmaker(self.engine, expire_on_commit=False)

    def save(self, title: str, document: dict[str, Any]) -> ReportRow:
        """Store a report and commit; the row (with its new id) once it is durable."""
        row = ReportRow(id=secrets.token_urlsafe(16), title=title,
                        created=datetime.now(UTC),
                        document=json.dumps(document, allow_nan=False, separators=(",", ":")))
        with self._session() as session, session.begin():
            session.add(row)
        return row

    def list(self, limit: int = 1000) -> list[ReportRow]:
        """The newest reports first (without their documents)."""
        with self._session() as session:
            rows = session.execute(
                select(ReportRow.id, ReportRow.title, ReportRow.created)
                .order_by(ReportRow.created.desc()).limit(limit)).all()
        return [ReportRow(id=r.id, title=r.title, created=_aware(r.created), document="")
                for r in rows]

    def get(self, report_id: str) -> tuple[ReportRow, dict[str, Any]] | None:
        with self._session() as session:
            row = session.get(ReportRow, report_id)
            if row is None:
                return None
            row.created = _aware(row.created)
            return row, json.loads(row.document)

    def delete(self, report_id: str) -> bool:
        with self._session() as session, session.begin():
            result = session.execute(delete(ReportRow).where(ReportRow.id == report_id))
        return result.rowcount > 0

    def close(self) -> None:
        self.engine.dispose()


def _aware(moment: datetime) -> datetime:
    """SQLite gives naive datetimes back: they were saved in UTC."""
    return moment if moment.tzinfo is not None else moment.replace(tzinfo=UTC)
