"""The project notes the page links to (docs/*.md), as plain text.

The Paper tab says where termscope and Bejczy & Paul's figures differ and links to
docs/paper-reproduction.md for the reason; only the notes named in ``NOTES`` are served.
"""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, HTTPException
from fastapi.responses import FileResponse

router = APIRouter(tags=["pages"])
DOCS = Path(__file__).resolve().parents[3] / "docs"
NOTES = frozenset({"paper-reproduction", "operation-counts", "significance"})


@router.get("/notes/{name}.md", include_in_schema=False)
async def note(name: str) -> FileResponse:
    """One of the project's notes (docs/NAME.md) as UTF-8 text; 404 for any other name."""
    path = DOCS / f"{name}.md"
    if name not in NOTES or not path.is_file():
        raise HTTPException(404, f"no such note: {name!r} (notes: {', '.join(sorted(NOTES))})")
    return FileResponse(path, media_type="text/plain; charset=utf-8")
