"""``/docs``: Swagger UI served from the app, for an intranet without internet, over an OpenAPI
document whose generic results carry their own names.

FastAPI's own /docs loads Swagger UI from a CDN and its favicon from fastapi.tiangolo.com;
this one is FastAPI's page (``get_swagger_ui_html``) with the npm package swagger-ui-dist's
files vendored under static/vendor/swagger-ui/ (static/vendor/README.md: version, licence),
which the app's static files serve. ReDoc (/redoc), which only a CDN serves, is left out.
"""

from __future__ import annotations

import json
from typing import Any

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse

from app.analysis import results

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
    app.openapi = _named(app.openapi)  # type: ignore[method-assign]


GENERIC = tuple(name for name, value in vars(results).items()
                if isinstance(value, type) and getattr(value, "__parameters__", ()))
"""The results generic in their series (app/analysis/results.py): pydantic names each use of
one by its arguments ("ForceSignificance_Union_list_float___Packed__"); the web uses each
with one set of arguments only, so the document names it as the analysis does."""


def _named(openapi: Any) -> Any:
    made: list[dict[str, Any]] = []  # the document, made once (as FastAPI's own is)

    def document() -> dict[str, Any]:
        if made:
            return made[0]
        schema = openapi()
        text = json.dumps(schema)
        for name in list(schema.get("components", {}).get("schemas", {})):
            base = name.split("_", 1)[0]
            if base in GENERIC and name != base:
                text = text.replace(f'"{name}"', f'"{base}"').replace(
                    f"/schemas/{name}\"", f"/schemas/{base}\"")
        made.append(json.loads(text))
        return made[0]
    return document
