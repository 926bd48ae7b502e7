"""Settings from the environment (prefix TERMSCOPE_), read when the app is created, never at import.

``DATABASE_URL`` (no prefix, as hosting platforms set it) or ``TERMSCOPE_DATABASE_URL`` selects
PostgreSQL; the default is a SQLite file in the data folder. ``TERMSCOPE_REDIS_URL`` shares
the derived models and answers between processes (app/web/cache.py).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import AliasChoices, Field, field_validator, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from app.web.ids import NODE

ROOT = Path(__file__).resolve().parents[2]


MIN_ADMIN_TOKEN = 32
"""Characters of TERMSCOPE_ADMIN_TOKEN at least (the owner tokens have 43)."""
LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]")
"""Host names a server on this machine is reached by, allowed by default (an IPv6 literal in
brackets, as the Host header writes it)."""
REPORT_ANSWER_MARGIN = 4096
"""Bytes a report's answer (GET /api/reports/<id>) may have beyond its stored document: its
id, title and time."""


def split_hosts(value: str) -> list[str]:
    """``"a.example, *.b.example"`` as ``["a.example", "*.b.example"]`` (lower case)."""
    return [item.strip().lower() for item in value.split(",") if item.strip()]


class Settings(BaseSettings):
    """Where the app keeps its data, how it serves, and its limits."""

    model_config = SettingsConfigDict(env_prefix="TERMSCOPE_", extra="ignore",
                                      populate_by_name=True)

    host: str = "127.0.0.1"
    port: int = Field(default=8000, ge=0, le=65535)
    data_dir: Path = Path("data")
    database_url: str | None = Field(
        default=None, validation_alias=AliasChoices("DATABASE_URL", "TERMSCOPE_DATABASE_URL"))
    static_dir: Path = ROOT / "static"
    view: bool = True  # TERMSCOPE_VIEW=0 leaves the 3D view out (tests that don't need it)
    view_port: int = Field(default=0, ge=0, le=65535)  # viser's own port (0: any free one)
    # this process's node name: view session and job ids are "<node>.<token>", so a proxy
    # can route a request by its id to the process holding it (app/web/ids.py); "": no prefix
    node: str = ""
    warm_library: bool = True  # derive the library arms at start, in the background (warmup.py)

    max_body_bytes: int = Field(default=2_000_000, ge=1024)
    max_samples: int = Field(default=20_000, ge=2)  # per motion, workspace or evaluate
    max_answer_bytes: int = Field(default=16_000_000, ge=10_000)  # one JSON answer
    answer_cache_bytes: int = Field(default=64_000_000, ge=0)  # the answers kept, in all
    # reports (app/reports/store.py): one report's stored JSON, and the bytes of reports one
    # client (app/web/clients.py) and everyone may keep; 0: no quota
    max_report_bytes: int = Field(default=12_000_000, ge=1_000)
    report_bytes_per_client: int = Field(default=64_000_000, ge=0)
    report_bytes_total: int = Field(default=2_000_000_000, ge=0)
    # lists every report; 32 printable characters at least (no spaces: headers strip them)
    admin_token: str | None = None
    # the Host names this server answers to ("a.example,*.b.example"; "*": any): a page of a
    # DNS-rebinding site names its own host. Empty: the loopback names and TERMSCOPE_HOST
    allowed_hosts: str = ""
    # uvicorn, served directly (app/web/protocol.py): seconds an idle connection is kept, a
    # request head may take, its bytes, and the connections held at once (past it: 503)
    keep_alive_seconds: float = Field(default=5.0, gt=0, le=300)
    head_timeout_seconds: float = Field(default=10.0, gt=0, le=300)
    max_header_bytes: int = Field(default=32_768, ge=1024, le=1_048_576)
    max_connections: int = Field(default=512, ge=8, le=65_536)
    # of them one client's (an address, an IPv6 /64; a proxy in FORWARDED_ALLOW_IPS is not
    # counted: nginx's limit_conn bounds its clients); 0: no per-client bound
    max_connections_per_client: int = Field(default=64, ge=0, le=65_536)
    # the job pool's worker processes (derivations, code, printing: app/web/jobs.py);
    # TERMSCOPE_WORKERS names them too
    derivation_workers: int = Field(default=2, ge=1, le=32, validation_alias=AliasChoices(
        "TERMSCOPE_DERIVATION_WORKERS", "TERMSCOPE_WORKERS"))
    queue_size: int = Field(default=32, ge=1)  # derivations waiting for a worker
    job_time_limit: float = Field(default=60.0, gt=0)  # seconds per derivation (fits a page)
    jobs_per_client: int = Field(default=3, ge=1)  # live derivations one client may start
    job_abandon_seconds: float = Field(default=15.0, gt=0)  # unfollowed this long: cancelled
    retry_after: int = Field(default=5, ge=1)  # seconds, in a 503's Retry-After
    model_cache: int = Field(default=64, ge=1)  # derived models kept in memory
    job_history: int = Field(default=200, ge=1)  # finished jobs kept for GET
    view_sessions: int = Field(default=100, ge=1)  # 3D view sessions in all
    view_sessions_per_client: int = Field(default=6, ge=1)  # one per tab
    view_viewers_per_session: int = Field(default=4, ge=1)  # websockets on one session
    view_idle_minutes: float = Field(default=10.0, gt=0)  # untouched, no viewer: expired
    view_release_seconds: float = Field(default=30.0, ge=0)  # last viewer gone: released
    # shared caches (app/web/cache.py): derived models and answers in Redis, when set
    redis_url: str | None = Field(default=None, pattern=r"^(redis|rediss|unix)://")
    redis_prefix: str = Field(default="termscope", pattern=r"^[A-Za-z0-9_.:-]{1,64}$")
    redis_answer_ttl: int = Field(default=3600, ge=1)  # seconds an answer stays in Redis
    redis_model_ttl: int = Field(default=7 * 86400, ge=1)  # seconds a derived model stays
    redis_max_item_bytes: int = Field(default=16_000_000, ge=1024)  # larger: not shared
    # an answer computed faster is not shared: most are asked once, and writing each costs
    redis_answer_min_seconds: float = Field(default=0.05, ge=0)
    redis_timeout: float = Field(default=0.5, gt=0, le=30)  # seconds per Redis call
    job_queue: Literal["local", "rq"] = "local"  # rq: derivations on `termscope worker`s

    @field_validator("node")
    @classmethod
    def _node_name(cls, value: str) -> str:
        if value and not NODE.fullmatch(value):
            raise ValueError(f"{value[:40]!r}: a node name is 1 to 16 characters of a-z and 0-9")
        return value

    @field_validator("admin_token", mode="before")
    @classmethod
    def _strong_admin_token(cls, value: Any) -> Any:
        """None or "" (no admin); else 32 characters or more, visible ASCII only: a token of
        spaces could never be presented (headers are stripped) and would silently disable the
        admin, a short one can be guessed."""
        if value is None or value == "":
            return None
        if not isinstance(value, str):
            return value  # pydantic's own error (a string is expected)
        if not value.strip():
            raise ValueError("the admin token is only whitespace; set a random one of 32 "
                             "characters or more (or leave it unset: no admin)")
        if any(not 0x21 <= ord(char) <= 0x7E for char in value):
            raise ValueError("the admin token holds spaces or characters that are not visible "
                             "ASCII; a header cannot carry them as they are")
        if len(value) < MIN_ADMIN_TOKEN:
            raise ValueError(f"the admin token has {len(value)} characters; at least "
                             f"{MIN_ADMIN_TOKEN} (e.g. python -c 'import secrets; "
                             "print(secrets.token_urlsafe(32))')")
        return value

    @field_validator("allowed_hosts")
    @classmethod
    def _host_patterns(cls, value: str) -> str:
        for pattern in split_hosts(value):
            if pattern != "*" and ("*" in pattern[1:] or (pattern.startswith("*")
                                                          and not pattern.startswith("*."))):
                raise ValueError(f"{pattern[:80]!r}: a host, '*.domain' or '*'")
        return value

    @model_validator(mode="after")
    def _queue_needs_redis(self) -> Settings:
        if self.job_queue == "rq" and not self.redis_url:
            raise ValueError("job_queue rq needs TERMSCOPE_REDIS_URL (the queue's Redis)")
        return self

    @model_validator(mode="before")
    @classmethod
    def _workers_of_old(cls, data: Any) -> Any:
        """``Settings(workers=N)``, as before the rename: the derivation workers."""
        if isinstance(data, dict) and "workers" in data:  # given by name: over the environment
            data = {key: value for key, value in data.items() if str(key).lower() not in
                    {"termscope_derivation_workers", "termscope_workers"}}
            data["derivation_workers"] = data.pop("workers")
        return data

    @property
    def hosts(self) -> list[str]:
        """The Host names answered (Starlette's TrustedHostMiddleware patterns):
        ``allowed_hosts``, or by default the loopback names and ``host`` when it names one
        address (not 0.0.0.0 or ::, which name every address)."""
        given = split_hosts(self.allowed_hosts)
        if given:
            return given
        hosts = list(LOOPBACK_HOSTS)
        bound = self.host.strip("[]").lower()
        if ":" in bound:  # an IPv6 literal
            bound = f"[{bound}]"
        if bound and bound not in {"0.0.0.0", "[::]"} and bound not in hosts:
            hosts.append(bound)
        return hosts

    @property
    def report_bytes_limit(self) -> tuple[int, str]:
        """The bytes one stored report may have, and the setting that decides it: a report is
        read back as one answer, so it stays ``REPORT_ANSWER_MARGIN`` below the answer cap."""
        under_answer = self.max_answer_bytes - REPORT_ANSWER_MARGIN
        if under_answer < self.max_report_bytes:
            return under_answer, (f"TERMSCOPE_MAX_ANSWER_BYTES less {REPORT_ANSWER_MARGIN}: "
                                  "a report is read back as one answer")
        return self.max_report_bytes, "TERMSCOPE_MAX_REPORT_BYTES"

    @property
    def resolved_database_url(self) -> str:
        """The SQLAlchemy URL; ``postgres://`` is accepted for PostgreSQL, and a PostgreSQL URL
        without a driver uses psycopg 3 (the ``postgres`` extra; SQLAlchemy's default,
        psycopg2, is not installed)."""
        url = self.database_url or f"sqlite:///{self.data_dir / 'termscope.sqlite'}"
        for scheme in ("postgres://", "postgresql://"):
            if url.startswith(scheme):
                url = "postgresql+psycopg://" + url[len(scheme):]
        return url
