"""Settings from the environment (prefix TERMSCOPE_), read when the app is created, never at import.

``DATABASE_URL`` (no prefix, as hosting platforms set it) or ``TERMSCOPE_DATABASE_URL`` selects
PostgreSQL; the default is a SQLite file in the data folder.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import AliasChoices, Field
from pydantic_settings import BaseSettings, SettingsConfigDict

ROOT = Path(__file__).resolve().parents[2]


class Settings(BaseSettings):
    """Where the app keeps its data, how it serves, and its limits."""

    model_config = SettingsConfigDict(env_prefix="TERMSCOPE_", extra="ignore")

    host: str = "127.0.0.1"
    port: int = Field(default=8000, ge=0, le=65535)
    data_dir: Path = Path("data")
    database_url: str | None = Field(
        default=None, validation_alias=AliasChoices("DATABASE_URL", "TERMSCOPE_DATABASE_URL"))
    static_dir: Path = ROOT / "static"
    view: bool = True  # TERMSCOPE_VIEW=0 leaves the 3D view out (tests that don't need it)
    view_port: int = Field(default=0, ge=0, le=65535)  # viser's own port (0: any free one)
    warm_library: bool = True  # derive the library arms at start, in the background (warmup.py)

    max_body_bytes: int = Field(default=2_000_000, ge=1024)
    max_samples: int = Field(default=20_000, ge=2)  # per motion, workspace or evaluate
    max_answer_bytes: int = Field(default=16_000_000, ge=10_000)  # one JSON answer
    answer_cache_bytes: int = Field(default=64_000_000, ge=0)  # the answers kept, in all
    admin_token: str | None = Field(default=None, min_length=16)  # lists every report
    workers: int = Field(default=2, ge=1, le=32)  # derivation worker processes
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

    @property
    def resolved_database_url(self) -> str:
        """The SQLAlchemy URL; ``postgres://`` is accepted for PostgreSQL."""
        url = self.database_url or f"sqlite:///{self.data_dir / 'termscope.sqlite'}"
        if url.startswith("postgres://"):
            url = "postgresql://" + url[len("postgres://"):]
        return url
