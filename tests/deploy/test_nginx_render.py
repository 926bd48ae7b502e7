"""deploy/: the nginx configuration deploy/render.py writes passes ``nginx -t`` and routes as
docs/deployment.md section 4 says; values that would add directives are refused; the
Procfile's and the systemd units' termscope commands are ones the command line takes."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from services import NginxServer

from app.cli import build_parser
from app.web.settings import Settings
from deploy.render import Node, render_site, write_standalone

ROOT = Path(__file__).resolve().parents[2]
APPS = [Node("a1", "127.0.0.1:8101"), Node("a2", "10.0.0.2:8000")]
VIEWS = [Node("v1", "127.0.0.1:8201"), Node("a2", "10.0.0.2:8001")]


def test_the_rendered_configuration_passes_nginx_t() -> None:
    folder, owner = NginxServer.folder_for()
    nginx = NginxServer(folder, 0, owner)
    try:
        write_standalone(folder, APPS, VIEWS, listen="127.0.0.1:18080", access_log=True)
        assert "test is successful" in nginx.check()
    finally:
        nginx.remove()


def test_each_id_routes_to_its_node_and_the_rest_to_the_least_busy() -> None:
    site = render_site(APPS, VIEWS, listen="8080")
    apps = re.search(r"upstream termscope_apps \{(.*?)\n\}", site, re.S)
    assert apps is not None
    assert re.search(r"^\s+least_conn;\s+server 127.0.0.1:8101 [^;]*;\s+server 10.0.0.2:8000 ",
                     re.sub(r"#[^\n]*\n", "", apps.group(1)), re.M)
    assert '"~^/api/derivations/a2\\."  termscope_app_a2;' in site
    assert '"~^/(api/view/sessions|viser/ws)/a2\\."  termscope_view_a2;' in site
    assert "upstream termscope_view_a2 {\n    server 10.0.0.2:8001;" in site
    assert f"client_max_body_size {Settings().max_body_bytes};" in site
    assert "proxy_set_header Host $http_host;" in site  # the port too: the Origin checks
    assert "proxy_next_upstream error timeout http_502;" in site
    events = site[site.index("location ~ ^/api/derivations/[^/]+/events$"):]
    assert "proxy_buffering off;" in events.split("}")[0]
    socket = site[site.index("location /viser/ws/"):]
    assert "proxy_set_header Upgrade $http_upgrade;" in socket.split("}")[0]
    assert f"limit_conn termscope_clients {Settings().max_connections_per_client};" in site


def test_every_location_that_sets_headers_keeps_the_servers() -> None:
    """A proxy_set_header in a location drops all of the server's: each such location sets
    Host (the apps' and the view's Host and Origin checks) and X-Forwarded-For (per-client
    limits) again. Without it the view's websocket reached the view process with the
    upstream's name as Host and was refused."""
    site = render_site(APPS, VIEWS, listen="8080")
    for block in re.findall(r"location [^{]*\{([^}]*)\}", site):
        if "proxy_set_header" in block:
            assert "proxy_set_header Host $http_host;" in block, block
            assert "proxy_set_header X-Forwarded-For $proxy_add_x_forwarded_for;" in block, block


def test_no_connection_bound_when_the_setting_is_0() -> None:
    site = render_site(APPS, VIEWS, listen="8080", connections_per_client=0)
    assert "limit_conn" not in site


@pytest.mark.parametrize(("apps", "options", "words"), [
    ([Node("a1", "127.0.0.1:1")], {"listen": "80; include /etc/passwd"}, "listen"),
    ([Node("a1", "127.0.0.1:1")], {"server_name": "x; return 200"}, "server_name"),
    ([Node("a1", "127.0.0.1:1")], {"read_timeout": "1s; x"}, "duration"),
    ([Node("a1", "127.0.0.1:1"), Node("a1", "127.0.0.1:2")], {}, "must differ"),
    ([], {}, "at least one app"),
])
def test_values_that_are_not_one_token_are_refused(apps, options, words) -> None:
    with pytest.raises(ValueError, match=words):
        render_site(apps, VIEWS, **options)


@pytest.mark.parametrize(("name", "address"), [("A1", "h:1"), ("a.1", "h:1"),
                                               ("a1", "h:1; x"), ("a1", "h")])
def test_node_names_and_addresses_are_checked(name, address) -> None:
    with pytest.raises(ValueError):
        Node(name, address)


def _termscope_commands() -> list[list[str]]:
    commands = []
    for line in (ROOT / "deploy" / "Procfile").read_text().splitlines():
        if line and not line.startswith("#"):
            words = shlex.split(line.split(":", 1)[1])
            while words and (words[0] == "env" or "=" in words[0]):
                words.pop(0)
            if words[0] == "termscope":
                commands.append(words[1:])
    for unit in sorted((ROOT / "deploy" / "systemd").glob("*.service")):
        start = re.search(r"^ExecStart=\S+/termscope (.*)$", unit.read_text(), re.M)
        assert start, unit.name
        commands.append(shlex.split(start.group(1).replace("${", "").replace("}", "")
                                    .replace("TERMSCOPE_PORT", "8000")))
    return commands


def test_the_process_definitions_run_commands_termscope_has() -> None:
    commands = _termscope_commands()
    assert {words[0] for words in commands} == {"serve", "view", "worker"}
    for words in commands:
        build_parser().parse_args(words)  # SystemExit on an unknown command or option
