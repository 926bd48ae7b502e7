"""Shared values for the web tests."""

from __future__ import annotations

from pathlib import Path

from app.web.settings import Settings

QUINTIC = {"type": "quintic", "from": "home", "to": "reach", "duration": 2.0, "samples": 200}


def make_settings(data_dir: Path, **overrides) -> Settings:
    """Settings for a test app: its own data folder, no 3D view, one worker process."""
    values = {"data_dir": data_dir, "view": False, "workers": 1, "database_url": None,
              **overrides}
    return Settings(**values)
