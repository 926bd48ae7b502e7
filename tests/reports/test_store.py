"""The report store (app/reports/store.py) on a SQLite file and on a real PostgreSQL server
(tests/services.py, started by the suite): round trip, unknown ids, listing, deletion,
unguessable ids, durability across reopening, a second store and a killed process; the bytes
stored bounded (one report, per client, in all, also for saves at once), listing by pages."""

from __future__ import annotations

import base64
import math
import os
import subprocess
import sys
import textwrap
import threading
from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest
from sqlalchemy import text

import app
from app.reports.store import (
    ClientQuotaError,
    ReportLimits,
    ReportStore,
    ReportTooLargeError,
    StorageQuotaError,
    client_hash,
    cursor_of,
    parse_cursor,
)

ROOT = Path(app.__file__).resolve().parents[1]
DOCUMENT = {
    "arm": {"name": "Stanford arm", "joints": [{"type": "R", "a": 0.0}, {"type": "P"}]},
    "results": {"significance": [0.1, 2.5e-17, -3.0, 1e300], "note": "θ₂ ≤ 90° — “quoted”"},
    "flags": [True, False, None],
    "nested": {"empty": {}, "list": [], "int": 2**53},
}


def sqlite_url(path: Path) -> str:
    return f"sqlite:///{path}"


@pytest.fixture
def sqlite_file_url(tmp_path: Path) -> str:
    return sqlite_url(tmp_path / "folder" / "that" / "does-not-exist" / "reports.sqlite")


@pytest.fixture(params=["sqlite", "postgresql"])
def url(request: pytest.FixtureRequest, sqlite_file_url: str) -> str:
    """Each store test on both databases: a SQLite file, and a new database on the session's
    PostgreSQL (a test fails, never skips, when PostgreSQL cannot be started)."""
    if request.param == "sqlite":
        return sqlite_file_url
    return request.getfixturevalue("postgres_url")


@pytest.fixture
def store(url: str):
    opened = ReportStore(url)
    yield opened
    opened.close()


def test_save_and_get_round_trip(store: ReportStore) -> None:
    before = datetime.now(UTC)
    saved = store.save("Stanford, ε = 5 %", DOCUMENT)
    after = datetime.now(UTC)
    found = store.get(saved.id)
    assert found is not None
    row, document = found
    assert document == DOCUMENT
    assert row.id == saved.id and row.title == "Stanford, ε = 5 %"
    assert row.created.tzinfo is not None
    assert before - timedelta(seconds=1) <= row.created <= after + timedelta(seconds=1)


def test_the_sqlite_folder_is_created_and_the_file_is_in_wal_mode(sqlite_file_url: str) -> None:
    store = ReportStore(sqlite_file_url)
    try:
        assert Path(sqlite_file_url.removeprefix("sqlite:///")).is_file()
        with store.engine.connect() as connection:
            assert connection.execute(text("PRAGMA journal_mode")).scalar() == "wal"
            assert connection.execute(text("PRAGMA synchronous")).scalar() == 2  # FULL
    finally:
        store.close()


def test_the_postgresql_store_is_really_postgresql(postgres_url: str) -> None:
    """The PostgreSQL arm of these tests runs on a PostgreSQL server, through psycopg 3,
    committing synchronously with fsync on (what an answered save rests on)."""
    store = ReportStore(postgres_url)
    try:
        assert store.engine.dialect.name == "postgresql"
        assert store.engine.dialect.driver == "psycopg"
        with store.engine.connect() as connection:
            assert connection.execute(text("SELECT version()")).scalar().startswith(
                "PostgreSQL ")
            assert connection.execute(text("SHOW fsync")).scalar() == "on"
            assert connection.execute(text("SHOW synchronous_commit")).scalar() == "on"
            assert "reports" in connection.execute(text(
                "SELECT tablename FROM pg_tables WHERE schemaname = 'public'")).scalars().all()
    finally:
        store.close()


def test_unknown_ids(store: ReportStore) -> None:
    saved = store.save("one", {"x": 1})
    assert store.get("no-such-report") is None
    assert store.get("") is None
    assert store.get(saved.id[:-1]) is None  # a prefix of a real id is not that id
    if saved.id.swapcase() != saved.id:
        assert store.get(saved.id.swapcase()) is None  # ids are case-sensitive
    assert store.delete("no-such-report") is False


def test_a_document_that_is_not_json_is_refused_and_nothing_is_stored(store: ReportStore) -> None:
    with pytest.raises(ValueError):
        store.save("nan", {"x": math.nan})
    with pytest.raises(TypeError):
        store.save("object", {"x": object()})
    assert store.list() == []


def test_listing_is_newest_first_without_documents(store: ReportStore) -> None:
    ids = [store.save(f"report {k}", {"k": k}).id for k in range(5)]
    listed = store.list()
    assert [r.id for r in listed] == ids[::-1]
    assert [r.title for r in listed] == [f"report {k}" for k in range(4, -1, -1)]
    assert all(r.document == "" and r.created.tzinfo is not None for r in listed)
    assert [r.created for r in listed] == sorted((r.created for r in listed), reverse=True)
    assert [r.id for r in store.list(limit=2)] == ids[:2:-1]


def test_delete(store: ReportStore) -> None:
    keep, gone = store.save("keep", {"a": 1}), store.save("gone", {"b": 2})
    assert store.delete(gone.id) is True
    assert store.get(gone.id) is None
    assert store.delete(gone.id) is False  # only once
    assert [r.id for r in store.list()] == [keep.id]
    assert store.get(keep.id)[1] == {"a": 1}


def test_ids_are_unguessable(store: ReportStore) -> None:
    """token_urlsafe(16): 22 URL-safe characters carrying 128 random bits, no order."""
    ids = [store.save("r", {}).id for _ in range(200)]
    assert len(set(ids)) == len(ids)
    alphabet = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")
    assert all(len(i) == 22 and set(i) <= alphabet for i in ids)
    raw = [base64.urlsafe_b64decode(i + "==") for i in ids]
    assert all(len(r) == 16 for r in raw)  # 128 bits each
    # the bits look random: each of the 128 bit positions set about half the time over 200 ids
    # (a counter, a timestamp or a hash of the title would leave positions fixed)
    for position in range(128):
        ones = sum((r[position // 8] >> (position % 8)) & 1 for r in raw)
        assert 55 <= ones <= 145, position  # ±6.4 standard deviations
    # and saving order is not id order
    assert ids != sorted(ids) and ids != sorted(ids, reverse=True)


def test_data_survives_closing_and_reopening_the_file(url: str) -> None:
    first = ReportStore(url)
    saved = first.save("durable", DOCUMENT)
    first.close()
    reopened = ReportStore(url)
    try:
        assert reopened.get(saved.id)[1] == DOCUMENT
        assert [r.id for r in reopened.list()] == [saved.id]
    finally:
        reopened.close()


def test_a_second_store_on_the_same_file_sees_saves_and_deletes(url: str) -> None:
    one, two = ReportStore(url), ReportStore(url)
    try:
        a = one.save("from one", {"by": 1})
        b = two.save("from two", {"by": 2})
        assert two.get(a.id)[1] == {"by": 1} and one.get(b.id)[1] == {"by": 2}
        assert [r.id for r in one.list()] == [r.id for r in two.list()] == [b.id, a.id]
        assert two.delete(a.id) and one.get(a.id) is None
    finally:
        one.close()
        two.close()


def test_an_answered_save_survives_a_killed_process(url: str) -> None:
    """The save commits before it returns: a process killed (SIGKILL) right after loses
    nothing, with no close or cleanup."""
    script = textwrap.dedent(f"""
        import os, signal, sys
        from app.reports.store import ReportStore
        store = ReportStore({url!r})
        row = store.save("before the kill", {{"pid": os.getpid()}})
        sys.stdout.write(row.id + "\\n")
        sys.stdout.flush()
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=60)
    assert done.returncode == -9, done.stderr
    report_id = done.stdout.strip()
    store = ReportStore(url)
    try:
        found = store.get(report_id)
        assert found is not None and found[0].title == "before the kill"
    finally:
        store.close()


def test_stores_opened_at_once_on_a_new_database_all_open(url: str) -> None:
    """Several app processes started together on a new database (the deployment): each makes
    the tables; on PostgreSQL the losers of that race used to fail to start."""

    start = threading.Barrier(4)
    opened: list[ReportStore] = []
    failures: list[BaseException] = []

    def open_store() -> None:
        start.wait()
        try:
            opened.append(ReportStore(url))
        except BaseException as error:  # the test reports any failure
            failures.append(error)

    threads = [threading.Thread(target=open_store) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert not failures and len(opened) == 4
    for store in opened:
        store.close()


# -- bytes stored: one report, one client's, everyone's ----------------------------------------
LIMITS = ReportLimits(max_bytes=5_000, per_client_bytes=10_000, total_bytes=14_000)


def _note(size: int) -> dict:
    return {"note": "x" * size}


def test_one_report_over_its_limit_is_refused_and_nothing_stored(store: ReportStore) -> None:
    with pytest.raises(ReportTooLargeError, match="TERMSCOPE_MAX_REPORT_BYTES") as raised:
        store.save("big", _note(6_000), client="203.0.113.9", limits=LIMITS)
    assert raised.value.limit == 5_000 and raised.value.size > 6_000
    assert store.list() == [] and store.usage() == 0
    row = store.save("fits", _note(4_000), client="203.0.113.9", limits=LIMITS)
    assert row.size == store.usage() == store.usage("203.0.113.9") > 4_000


def test_quotas_per_client_and_in_all(store: ReportStore) -> None:
    for _ in range(2):  # ~4.5 kB each
        store.save("r", _note(4_500), client="203.0.113.9", limits=LIMITS)
    with pytest.raises(ClientQuotaError, match="TERMSCOPE_REPORT_BYTES_PER_CLIENT") as raised:
        store.save("r", _note(4_500), client="203.0.113.9", limits=LIMITS)
    assert raised.value.used == store.usage("203.0.113.9") > 9_000
    store.save("r", _note(4_500), client="198.51.100.2", limits=LIMITS)  # another client
    with pytest.raises(StorageQuotaError, match="TERMSCOPE_REPORT_BYTES_TOTAL") as raised:
        store.save("r", _note(4_500), client="198.51.100.2", limits=LIMITS)
    assert raised.value.used == store.usage() <= 14_000 and len(store.list()) == 3
    oldest = store.list()[-1]
    assert store.delete(oldest.id)
    store.save("r", _note(4_500), client="198.51.100.2", limits=LIMITS)  # room again
    store.save("unbounded", _note(30_000))  # without limits (tests, tools): as before


def test_the_quota_holds_for_saves_at_once(url: str) -> None:
    """Eight threads on two stores (as two processes) save at once: the sum is read and the
    row written under the database's write lock, so exactly as many as fit are stored."""
    stores = [ReportStore(url), ReportStore(url)]
    limits = ReportLimits(per_client_bytes=3 * 4_100)
    start = threading.Barrier(8)
    outcomes: list[str] = []

    def save(index: int) -> None:
        start.wait()
        try:
            stores[index % 2].save("r", _note(4_000), client="203.0.113.9", limits=limits)
            outcomes.append("saved")
        except ClientQuotaError:
            outcomes.append("refused")

    threads = [threading.Thread(target=save, args=(index,)) for index in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    try:
        assert sorted(outcomes) == ["refused"] * 5 + ["saved"] * 3
        assert stores[0].usage("203.0.113.9") <= 3 * 4_100
    finally:
        for opened in stores:
            opened.close()


def test_the_client_is_kept_as_a_hash(store: ReportStore) -> None:
    row = store.save("r", {}, client="203.0.113.9", limits=LIMITS)
    with store.engine.connect() as connection:
        client = connection.execute(text("SELECT client FROM reports WHERE id = :id"),
                                    {"id": row.id}).scalar_one()
    assert client == client_hash("203.0.113.9") and "203.0.113" not in client


def test_a_database_without_sizes_is_migrated(url: str) -> None:
    """Rows of a database made before the quotas get their size when it is opened (and no
    client: they count in the total only)."""
    first = ReportStore(url)
    with first.engine.begin() as connection:
        connection.execute(text("DROP TABLE reports"))
        connection.execute(text("CREATE TABLE reports (id VARCHAR(64) PRIMARY KEY, title "
                                "VARCHAR(200), created TIMESTAMP, document TEXT)"))
        connection.execute(text("INSERT INTO reports VALUES ('old', 'old one', "
                                "'2025-01-01 00:00:00', :document)"),
                           {"document": '{"x":"' + "y" * 1000 + '"}'})
    first.close()
    reopened = ReportStore(url)
    try:
        assert reopened.usage() == len('{"x":"' + "y" * 1000 + '"}') + len("old one")
        with pytest.raises(StorageQuotaError):
            reopened.save("new", {}, client="203.0.113.9",
                          limits=ReportLimits(total_bytes=1_000))
        assert [r.id for r in reopened.list()] == ["old"]
    finally:
        reopened.close()


# -- listing, paged ---------------------------------------------------------------------------
def test_listing_pages_by_cursor_each_report_once(store: ReportStore) -> None:
    ids = [store.save(f"r{k}", {"k": k}).id for k in range(7)]
    with store.engine.begin() as connection:  # three saved at the same microsecond
        connection.execute(text("UPDATE reports SET created = (SELECT created FROM reports "
                                "WHERE id = :id) WHERE id IN (:a, :b)"),
                           {"id": ids[3], "a": ids[2], "b": ids[4]})
    everything = [row.id for row in store.list()]
    assert set(everything) == set(ids) and everything[0] == ids[6]
    seen, after = [], None
    while True:
        page = store.list(2, after=after)
        if not page:
            break
        seen += [row.id for row in page]
        after = parse_cursor(cursor_of(page[-1]))
    assert seen == everything  # in order, none twice, none left out
    for cursor in ("", "x", "12", "12.", ".abc", "1e5.abc", "-1.abc", "1" * 21 + ".a"):
        with pytest.raises(ValueError):
            parse_cursor(cursor)
