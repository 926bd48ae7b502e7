"""Fixtures for the web tests: an app on a temporary data folder, without the 3D view."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.arm_files import load_arm
from app.server import create_app

from .helpers import make_settings


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("data")


@pytest.fixture(scope="module")
def client(data_dir: Path) -> Iterator[TestClient]:
    app = create_app(make_settings(data_dir))
    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture
def stanford() -> dict:
    """The Stanford arm as an arm object (JSON-ready)."""
    return copy.deepcopy(load_arm("stanford").model_dump(mode="json"))
