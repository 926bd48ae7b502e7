"""``/docs``: Swagger UI served from the app, for an intranet without internet.

FastAPI's own /docs loads Swagger UI from a CDN and its favicon from fastapi.tiangolo.com;
this one is FastAPI's page (``get_swagger_ui_html``) with the npm package swagger-ui-dist's
files vendored under static/vendor/swagger-ui/ (static/vendor/README.md: version, licence),
which the app's static files serve. ReDoc (/redoc), which only a CDN serves, is left out.
"""

from __future__ import annotations

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse

ASSETS = "/vendor/swagger-ui"
SWAGGER_JS = f"{ASSETS}/swagger-ui-bundle.js"
SWAGGER_CSS = f"{ASSETS}/swagger-ui.css"
SWAGGER_ICON = f"{ASSETS}/favicon-32x32.png"


def install_docs(app: FastAPI, url: str = "/docs") -> None:
    """Swagger UI at ``url`` over the app's OpenAPI, every asset from this server. The app
    must be made with ``docs_url=None, redoc_url=None``."""

    async def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "").rstrip("/")
        return get_swagger_ui_html(openapi_url=f"{root}{app.openapi_url}",
                                   title=f"{app.title} - Swagger UI",
                                   swagger_js_url=f"{root}{SWAGGER_JS}",
                                   swagger_css_url=f"{root}{SWAGGER_CSS}",
                                   swagger_favicon_url=f"{root}{SWAGGER_ICON}")

    app.add_route(url, swagger_ui, include_in_schema=False)
