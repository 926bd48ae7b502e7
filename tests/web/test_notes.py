"""GET /notes/NAME.md serves the docs the Paper tab links to (app/web/routes/notes.py), and
nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.parametrize("name", ["paper-reproduction", "operation-counts", "significance"])
def test_a_linked_note_is_served_as_utf8_text(client, name: str) -> None:
    response = client.get(f"/notes/{name}.md")
    assert response.status_code == 200
    assert response.headers["content-type"] == "text/plain; charset=utf-8"
    assert response.text == (DOCS / f"{name}.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("path", ["/notes/architecture.md", "/notes/..%2FREADME.md",
                                  "/notes/paper-reproduction.txt"])
def test_any_other_path_is_not_found(client, path: str) -> None:
    response = client.get(path)
    assert response.status_code == 404
    assert not response.text.startswith("#")  # no document, whichever path was tried
