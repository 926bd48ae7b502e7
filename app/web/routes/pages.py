"""HTML pages and files: the report page, plotly for offline plots, the browser page at /."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import plotly
from fastapi import APIRouter, HTTPException
from fastapi.responses import FileResponse, HTMLResponse, Response
from starlette.concurrency import run_in_threadpool

from app.reports.render import render_report, report_csp
from app.web.deps import SettingsDep, StoreDep
from app.web.routes.reports import load_document

router = APIRouter(tags=["pages"])
PLOTLY_JS = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"

FALLBACK = """<!doctype html><html lang="en"><head><meta charset="utf-8"><title>termscope</title>
</head><body><h1>termscope</h1><p>The browser page (static/index.html) is not installed.
The API is documented at <a href="/docs">/docs</a>.</p></body></html>"""


@lru_cache(maxsize=1)
def plotly_text() -> str:
    return PLOTLY_JS.read_text(encoding="utf-8")


JSON_ERROR = {"content": {"application/json": {"schema": {
    "$ref": "#/components/schemas/Message"}}}}  # Message: also used by the JSON routes


@router.get("/reports/{report_id}", response_class=HTMLResponse,
            responses={404: {**JSON_ERROR, "description": "no such report"},
                       422: {"content": {"application/json": {"schema": {
                           "$ref": "#/components/schemas/ValidationErrorResponse"}}},
                             "description": "bad input"}})
async def report_page(report_id: str, store: StoreDep, standalone: str | None = None
                      ) -> HTMLResponse:
    """The report as a self-contained HTML page that prints well. Plots use
    /vendor/plotly.min.js; ``standalone=1`` inlines plotly so a saved copy works offline."""
    report = await load_document(store, report_id)
    inline = (standalone or "").lower() in {"1", "true", "yes"}
    plotly_js = await run_in_threadpool(plotly_text) if inline else None
    html = await run_in_threadpool(render_report, report, plotly_js=plotly_js)
    csp = await run_in_threadpool(report_csp, plotly_js)
    return HTMLResponse(html, headers={"Content-Security-Policy": csp})


@router.get("/vendor/plotly.min.js", include_in_schema=False)
async def plotly_js() -> Response:
    if not PLOTLY_JS.exists():
        raise HTTPException(404, "plotly.min.js is not installed")
    return FileResponse(PLOTLY_JS, media_type="text/javascript",
                        headers={"Cache-Control": "public, max-age=86400"})


@router.api_route("/", methods=["GET", "HEAD"], include_in_schema=False)
async def index(settings: SettingsDep) -> Response:
    page = Path(settings.static_dir) / "index.html"
    if page.is_file():
        return FileResponse(page, media_type="text/html")
    return HTMLResponse(FALLBACK)
