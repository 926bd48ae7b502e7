"""Render the nginx configuration of a termscope deployment (docs/deployment.md, "Run it").

Two Jinja2 templates in deploy/nginx/: ``termscope.conf.j2``, the site (upstreams, the maps
routing a job or view session id to its node, the server), and ``nginx.conf.j2``, a whole
nginx.conf around it for nginx run without root under a prefix folder (the Procfile, the
test). Every value put into the text is checked first against what nginx reads as one token,
so no value can add a directive.

    python -m deploy.render --app a1=127.0.0.1:8101 --app a2=127.0.0.1:8102 \\
        --view v1=127.0.0.1:8201 --listen 80 > /etc/nginx/sites-available/termscope
    python -m deploy.render ... --prefix /srv/termscope/nginx   # writes nginx.conf there
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import jinja2

TEMPLATES = Path(__file__).resolve().parent / "nginx"
NODE = re.compile(r"[a-z0-9]{1,16}")  # TERMSCOPE_NODE's form
ADDRESS = re.compile(r"(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.-]+):[0-9]{1,5}|unix:/[A-Za-z0-9_./-]+")
LISTEN = re.compile(r"(?:(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.-]+):)?[0-9]{1,5}")
SERVER_NAME = re.compile(r"[A-Za-z0-9_.*~-]+( [A-Za-z0-9_.*~-]+)*")
DURATION = re.compile(r"[0-9]+(ms|s|m|h)")
PATH = re.compile(r"/[A-Za-z0-9_./+-]*")
LOG_LEVELS = {"debug", "info", "notice", "warn", "error", "crit"}
TEMP_FOLDERS = ("body", "proxy", "fastcgi", "uwsgi", "scgi")


@dataclass(frozen=True)
class Node:
    """One process behind nginx: its node name (TERMSCOPE_NODE) and ``host:port``."""

    name: str
    address: str

    def __post_init__(self) -> None:
        if not NODE.fullmatch(self.name):
            raise ValueError(f"node name {self.name!r}: 1 to 16 of a-z and 0-9 "
                             "(TERMSCOPE_NODE)")
        if not ADDRESS.fullmatch(self.address):
            raise ValueError(f"node {self.name}: address {self.address!r} is not host:port")

    @classmethod
    def parse(cls, text: str) -> Node:
        """``a1=127.0.0.1:8101`` (the command line's form)."""
        name, sep, address = text.partition("=")
        if not sep:
            raise ValueError(f"{text!r}: expected NODE=HOST:PORT")
        return cls(name, address)


def _checked(value: str, pattern: re.Pattern[str], what: str) -> str:
    if not pattern.fullmatch(value):
        raise ValueError(f"{what} {value!r} is not accepted here")
    return value


def _environment() -> jinja2.Environment:
    # not HTML: no autoescape; StrictUndefined so a missing value is an error, not ""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=False,
                              undefined=jinja2.StrictUndefined, trim_blocks=True,
                              lstrip_blocks=True, keep_trailing_newline=True)


def default_max_body_bytes() -> int:
    """TERMSCOPE_MAX_BODY_BYTES as the apps read it (environment, else the default)."""
    from app.web.settings import Settings

    return Settings().max_body_bytes


def default_connections_per_client() -> int:
    """TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT as the apps read it: behind nginx the apps see one
    peer, so nginx bounds each client's connections (``limit_conn``) with the same number."""
    from app.web.settings import Settings

    return Settings().max_connections_per_client


def render_site(apps: Sequence[Node], views: Sequence[Node], *, listen: str = "80",
                server_name: str = "_", max_body_bytes: int | None = None,
                connections_per_client: int | None = None, retry_after: int = 5,
                connect_timeout: str = "2s", read_timeout: str = "120s",
                stream_timeout: str = "1h", fail_timeout: str = "5s") -> str:
    """The site file (http context): upstreams per node and for all, the id maps, the
    server on ``listen``. ``max_body_bytes`` default: TERMSCOPE_MAX_BODY_BYTES;
    ``connections_per_client`` default: TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT (0: no bound)."""
    if not apps:
        raise ValueError("at least one app process")
    if not views:
        raise ValueError("at least one view process")
    for kind, nodes in (("app", apps), ("view", views)):  # an app and a view may share one
        names = [node.name for node in nodes]
        if len(set(names)) != len(names):
            raise ValueError(f"{kind} node names must differ: {names}")
    body = default_max_body_bytes() if max_body_bytes is None else int(max_body_bytes)
    if body < 1:
        raise ValueError("max_body_bytes must be positive")
    per_client = (default_connections_per_client() if connections_per_client is None
                  else int(connections_per_client))
    if per_client < 0:
        raise ValueError("connections_per_client must be 0 or more")
    for value in (connect_timeout, read_timeout, stream_timeout, fail_timeout):
        _checked(value, DURATION, "duration")
    return _environment().get_template("termscope.conf.j2").render(
        apps=list(apps), views=list(views), listen=_checked(listen, LISTEN, "listen"),
        server_name=_checked(server_name, SERVER_NAME, "server_name"),
        max_body_bytes=body, connections_per_client=per_client, retry_after=int(retry_after),
        connect_timeout=connect_timeout, read_timeout=read_timeout, stream_timeout=stream_timeout,
        fail_timeout=fail_timeout)


def render_standalone(prefix: Path | str, site: str, *, worker_processes: int = 1,
                      log_level: str = "warn", access_log: bool = False) -> str:
    """A whole nginx.conf with ``site`` in its http block, every path under ``prefix``."""
    prefix = _checked(str(Path(prefix).resolve()), PATH, "prefix")
    if log_level not in LOG_LEVELS:
        raise ValueError(f"log level {log_level!r}: one of {sorted(LOG_LEVELS)}")
    return _environment().get_template("nginx.conf.j2").render(
        prefix=prefix, site=site.rstrip("\n"), worker_processes=int(worker_processes),
        log_level=log_level, access_log=f"{prefix}/access.log" if access_log else "off")


def write_standalone(prefix: Path | str, apps: Sequence[Node], views: Sequence[Node],
                     **options: object) -> Path:
    """Write ``prefix``/nginx.conf (and make its temp folders); its path. ``options``: those
    of :func:`render_site`, and ``access_log``, ``log_level``, ``worker_processes``."""
    folder = Path(prefix).resolve()
    standalone = {key: options.pop(key) for key in ("access_log", "log_level",
                                                    "worker_processes") if key in options}
    text = render_standalone(folder, render_site(apps, views, **options), **standalone)
    for name in TEMP_FOLDERS:
        (folder / "temp" / name).mkdir(parents=True, exist_ok=True)
    path = folder / "nginx.conf"
    path.write_text(text)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m deploy.render", description=__doc__.split(
        "\n\n")[0])
    parser.add_argument("--app", action="append", required=True, metavar="NODE=HOST:PORT",
                        help="an app process (termscope serve), once per process")
    parser.add_argument("--view", action="append", required=True, metavar="NODE=HOST:PORT",
                        help="a view process (termscope view), once per process")
    parser.add_argument("--listen", default="80", help="nginx's listen: PORT or HOST:PORT")
    parser.add_argument("--server-name", default="_")
    parser.add_argument("--max-body-bytes", type=int, default=None,
                        help="default: TERMSCOPE_MAX_BODY_BYTES (the apps' limit)")
    parser.add_argument("--connections-per-client", type=int, default=None,
                        help="nginx's limit_conn per client address; default: "
                             "TERMSCOPE_MAX_CONNECTIONS_PER_CLIENT (0: none)")
    parser.add_argument("--prefix", default=None,
                        help="write a whole nginx.conf there (nginx without root) instead "
                             "of printing the site file")
    args = parser.parse_args(argv)
    try:
        apps = [Node.parse(text) for text in args.app]
        views = [Node.parse(text) for text in args.view]
        options = {"listen": args.listen, "server_name": args.server_name,
                   "max_body_bytes": args.max_body_bytes,
                   "connections_per_client": args.connections_per_client}
        if args.prefix:
            print(write_standalone(args.prefix, apps, views, access_log=True, **options))
        else:
            sys.stdout.write(render_site(apps, views, **options))
    except ValueError as error:
        print(f"deploy/render.py: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
