"""/docs works without internet: Swagger UI's page names no other host and its assets answer
from the app."""

from __future__ import annotations

import re
from urllib.parse import urlsplit

from app.web.guard import DOCS_CSP

ASSET = re.compile(r"""(?:src|href)\s*=\s*["']([^"']+)["']|url\s*:\s*['"]([^'"]+)['"]""")


def test_docs_names_no_other_host_and_its_assets_answer(client):
    page = client.get("/docs")
    assert page.status_code == 200
    assert "swagger" in page.text.lower()
    urls = [a or b for a, b in ASSET.findall(page.text)]
    assert any(url.endswith("swagger-ui-bundle.js") for url in urls), urls
    assert any(url.endswith("swagger-ui.css") for url in urls), urls
    assert "/openapi.json" in urls
    for url in urls:
        parts = urlsplit(url)
        assert not parts.scheme and not parts.netloc, f"/docs loads {url} from another host"
        answer = client.get(url)
        assert answer.status_code == 200, url
        assert answer.content, url
    assert "http://" not in page.text and "https://" not in page.text
    assert "http" not in page.headers["content-security-policy"]  # no host allowed either
    assert page.headers["content-security-policy"] == DOCS_CSP


def test_the_swagger_assets_are_the_vendored_files(client):
    script = client.get("/vendor/swagger-ui/swagger-ui-bundle.js")
    assert script.headers["content-type"].startswith(("text/javascript",
                                                      "application/javascript"))
    assert b"SwaggerUIBundle" in script.content
    assert client.get("/vendor/swagger-ui/swagger-ui.css").headers[
        "content-type"].startswith("text/css")
    assert client.get("/redoc").status_code == 404  # ReDoc comes only from a CDN: left out
