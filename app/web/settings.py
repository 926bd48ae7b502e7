"""Settings from the environment (prefix TERMSCOPE_), read when the app is created."""

from __future__ import annotations

from pathlib import Path

from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Where the app keeps its data and how it serves."""

    model_config = SettingsConfigDict(env_prefix="TERMSCOPE_", extra="ignore")

    host: str = "127.0.0.1"
    port: int = 8000
    data_dir: Path = Path("data")
    database_url: str | None = None  # default: a SQLite file in data_dir

    @property
    def resolved_database_url(self) -> str:
        return self.database_url or f"sqlite:///{self.data_dir / 'termscope.sqlite'}"
