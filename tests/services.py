"""Real servers for the tests: PostgreSQL, Redis and nginx from Debian's packages, started here.

Each runs on 127.0.0.1 and a free port, with its data in a temporary folder of its own (no
unix socket in /var/run, nothing of the machine's own clusters or services touched). The
test session starts each once (the session fixtures in tests/conftest.py); a test may kill one
(SIGKILL, as a crash) and start it again on the same port and data.

PostgreSQL refuses to run as root: under root (as CI runs), ``initdb`` and ``postgres`` run
as the ``postgres`` user that Debian's package creates, their folder owned by it. The
processes are started with ``subprocess.Popen(user=..., group=...)`` — the same switch as
``runuser -u postgres --`` but without a process in between, so the pid we hold is the
postmaster's own. ``make test`` installs the packages when they are missing.
"""

from __future__ import annotations

import contextlib
import glob
import os
import pwd
import secrets
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

START_TIMEOUT = 60.0


class ServiceError(RuntimeError):
    """A test service could not be started; the message says why (and what to install)."""


def free_port() -> int:
    """A TCP port free on 127.0.0.1 just now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _port_open(port: int) -> bool:
    with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.2):
        return True
    return False


def postgres_bin(name: str) -> Path:
    """A PostgreSQL program from Debian's package (/usr/lib/postgresql/<version>/bin, the
    newest version), else from PATH; ServiceError naming the package if there is none."""
    found = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"),
                   key=lambda p: int(Path(p).parts[-3]) if Path(p).parts[-3].isdigit() else 0)
    if found:
        return Path(found[-1])
    on_path = shutil.which(name)
    if on_path:
        return Path(on_path)
    raise ServiceError(f"PostgreSQL's {name} was not found (/usr/lib/postgresql/*/bin): "
                       "install Debian's postgresql package (make test does)")


def _service_user(name: str) -> tuple[int, int] | None:
    """(uid, gid) to run a server as when we are root, else None (run as ourselves)."""
    if os.geteuid() != 0:
        return None
    try:
        entry = pwd.getpwnam(name)
    except KeyError:
        raise ServiceError(f"running as root, and there is no {name!r} user to run the "
                           f"server as (Debian's package creates it)") from None
    return entry.pw_uid, entry.pw_gid


def _traversable(folder: Path) -> bool:
    """Whether every user may pass through ``folder`` and each folder above it."""
    return all(os.stat(part).st_mode & 0o001 for part in [folder, *folder.parents])


def _owned_tempdir(prefix: str, owner: tuple[int, int] | None) -> Path:
    """A new temporary folder (mode 0700) owned by ``owner`` (or by us); for another owner,
    in a temporary folder that user can reach (TMPDIR may be private to root: then /tmp)."""
    base = Path(tempfile.gettempdir())
    if owner is not None and not _traversable(base):
        base = Path("/tmp")
    folder = Path(tempfile.mkdtemp(prefix=prefix, dir=base))
    if owner is not None:
        os.chown(folder, *owner)
    return folder


def _as(owner: tuple[int, int] | None) -> dict:
    return {} if owner is None else {"user": owner[0], "group": owner[1], "extra_groups": []}


@dataclass
class PostgresServer:
    """One PostgreSQL cluster in a temporary folder, served on 127.0.0.1:``port``.

    Password authentication (scram-sha-256) over TCP for the ``postgres`` role; the unix
    socket lives in the cluster's folder. ``start_seconds`` is how long initdb and the first
    start took together."""

    folder: Path
    port: int
    password: str
    owner: tuple[int, int] | None
    process: subprocess.Popen | None = None
    start_seconds: float = 0.0
    log: Path = field(init=False)

    def __post_init__(self) -> None:
        self.log = self.folder / "postgres.log"

    @property
    def data(self) -> Path:
        return self.folder / "data"

    def url(self, database: str = "postgres") -> str:
        """The SQLAlchemy URL (psycopg 3) of ``database``."""
        return (f"postgresql+psycopg://postgres:{self.password}@127.0.0.1:{self.port}/"
                f"{database}")

    @classmethod
    def create(cls) -> PostgresServer:
        """initdb a new cluster and start it (ServiceError with the reason if it fails)."""
        begin = time.perf_counter()
        owner = _service_user("postgres")
        folder = _owned_tempdir("termscope-pg-", owner)
        server = cls(folder, free_port(), secrets.token_urlsafe(18), owner)
        pwfile = folder / "pwfile"
        pwfile.write_text(server.password + "\n")
        if owner is not None:
            os.chown(pwfile, *owner)
        done = subprocess.run(
            [str(postgres_bin("initdb")), "-D", str(server.data), "-U", "postgres",
             "--auth-local=peer", "--auth-host=scram-sha-256", f"--pwfile={pwfile}",
             "-E", "UTF8", "--locale=C", "--no-sync"],
            capture_output=True, text=True, timeout=120, cwd=folder, **_as(owner))
        pwfile.unlink()
        if done.returncode != 0:
            server.remove()
            raise ServiceError(f"initdb failed ({done.returncode}): {done.stderr.strip()}")
        server.start()
        server.start_seconds = time.perf_counter() - begin
        return server

    def start(self) -> None:
        """Start the postmaster on the cluster (again, after a kill: it recovers from its
        WAL) and wait until it accepts connections."""
        options = {"listen_addresses": "127.0.0.1", "port": str(self.port),
                   "unix_socket_directories": str(self.folder), "fsync": "on",
                   "synchronous_commit": "on", "max_connections": "60",
                   "shared_buffers": "32MB", "logging_collector": "off"}
        command = [str(postgres_bin("postgres")), "-D", str(self.data)]
        for name, value in options.items():
            command += ["-c", f"{name}={value}"]
        log = self.log.open("ab")
        self.process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                        cwd=self.folder, start_new_session=True,
                                        **_as(self.owner))
        log.close()
        self._wait_ready()

    def _wait_ready(self) -> None:
        import psycopg

        deadline = time.monotonic() + START_TIMEOUT
        last: Exception | None = None
        while time.monotonic() < deadline:
            if self.process is not None and self.process.poll() is not None:
                raise ServiceError(f"postgres exited ({self.process.returncode}):\n"
                                   f"{self.log_tail()}")
            try:
                with psycopg.connect(host="127.0.0.1", port=self.port, user="postgres",
                                     password=self.password, dbname="postgres",
                                     connect_timeout=2):
                    if self._ours():  # not another postmaster answering on the port
                        return
            except psycopg.OperationalError as error:
                last = error
                time.sleep(0.05)
        raise ServiceError(f"postgres did not accept connections in {START_TIMEOUT:g} s "
                           f"({last}):\n{self.log_tail()}")

    def _ours(self) -> bool:
        """Whether the cluster's postmaster.pid names our process (PostgreSQL writes it once
        it holds the data folder)."""
        with contextlib.suppress(OSError, ValueError, IndexError):
            pid = int((self.data / "postmaster.pid").read_text().split()[0])
            return self.process is not None and pid == self.process.pid
        return False

    def log_tail(self, lines: int = 20) -> str:
        with contextlib.suppress(OSError):
            return "\n".join(self.log.read_text(errors="replace").splitlines()[-lines:])
        return ""

    def kill(self) -> None:
        """SIGKILL the postmaster and its backends at once (a crash: no shutdown, no
        checkpoint)."""
        if self.process is not None and self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=30)
        deadline = time.monotonic() + 30  # backends gone, so the next start finds it free
        while _port_open(self.port) and time.monotonic() < deadline:
            time.sleep(0.05)

    def create_database(self, name: str | None = None) -> str:
        """A new empty database; its SQLAlchemy URL."""
        import psycopg

        name = name or f"t_{secrets.token_hex(6)}"
        with psycopg.connect(host="127.0.0.1", port=self.port, user="postgres",
                             password=self.password, dbname="postgres",
                             autocommit=True) as connection:
            connection.execute(f'CREATE DATABASE "{name}"')  # name: our own hex, not input
        return self.url(name)

    def drop_database(self, name: str) -> None:
        import psycopg

        with psycopg.connect(host="127.0.0.1", port=self.port, user="postgres",
                             password=self.password, dbname="postgres",
                             autocommit=True) as connection:
            connection.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')

    def stop(self) -> None:
        """Fast shutdown (SIGINT), SIGKILL if it takes too long."""
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.kill()

    def remove(self) -> None:
        self.stop()
        shutil.rmtree(self.folder, ignore_errors=True)


@dataclass
class RedisServer:
    """One redis-server on 127.0.0.1:``port``, no persistence, its folder temporary; bounded
    to ``maxmemory`` with allkeys-lru eviction (as docs/deployment.md configures it)."""

    folder: Path
    port: int
    process: subprocess.Popen | None = None
    start_seconds: float = 0.0
    maxmemory: str = "64mb"

    @property
    def url(self) -> str:
        return f"redis://127.0.0.1:{self.port}/0"

    @classmethod
    def create(cls) -> RedisServer:
        begin = time.perf_counter()
        server = cls(Path(tempfile.mkdtemp(prefix="termscope-redis-")), free_port())
        server.start()
        server.start_seconds = time.perf_counter() - begin
        return server

    def start(self) -> None:
        binary = shutil.which("redis-server") or "/usr/bin/redis-server"
        if not Path(binary).exists():
            raise ServiceError("redis-server was not found: install Debian's redis-server "
                               "package (make test does)")
        command = [binary, "--bind", "127.0.0.1", "--port", str(self.port),
                   "--dir", str(self.folder), "--save", "", "--appendonly", "no",
                   "--unixsocket", "", "--daemonize", "no", "--protected-mode", "yes",
                   "--maxmemory", self.maxmemory, "--maxmemory-policy", "allkeys-lru",
                   "--logfile", str(self.folder / "redis.log")]
        self.process = subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, cwd=self.folder,
                                        start_new_session=True)
        self._wait_ready()

    def _wait_ready(self) -> None:
        import redis

        client = redis.Redis(host="127.0.0.1", port=self.port, socket_timeout=1,
                             socket_connect_timeout=1)
        deadline = time.monotonic() + START_TIMEOUT
        try:
            while time.monotonic() < deadline:
                if self.process is not None and self.process.poll() is not None:
                    log = self.folder / "redis.log"
                    text = log.read_text(errors="replace") if log.exists() else ""
                    raise ServiceError(f"redis-server exited ({self.process.returncode}): "
                                       f"{self.process.stderr.read().decode()}{text[-2000:]}")
                with contextlib.suppress(redis.RedisError):
                    if client.ping():
                        return
                time.sleep(0.02)
        finally:
            client.close()
        raise ServiceError(f"redis-server did not answer in {START_TIMEOUT:g} s")

    def kill(self) -> None:
        """SIGKILL the server (Redis going away: its keys are gone with it)."""
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=30)

    def flush(self) -> None:
        import redis

        with redis.Redis(host="127.0.0.1", port=self.port) as client:
            client.flushall()

    def remove(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.kill()
        shutil.rmtree(self.folder, ignore_errors=True)


def nginx_bin() -> Path:
    """Debian's nginx (/usr/sbin is not on every user's PATH); ServiceError naming the
    package if there is none."""
    found = shutil.which("nginx") or ("/usr/sbin/nginx" if Path("/usr/sbin/nginx").exists()
                                      else None)
    if found is None:
        raise ServiceError("nginx was not found: install Debian's nginx package (make test "
                           "does)")
    return Path(found)


@dataclass
class NginxServer:
    """nginx without root, its configuration, pid, logs and temp files in one folder:
    ``nginx -p <folder> -c <folder>/nginx.conf -g 'daemon off;'`` (deploy/render.py writes
    the configuration). Under root it runs as Debian's ``www-data`` user, as PostgreSQL runs
    as ``postgres``; ``port`` is the one the configuration listens on."""

    folder: Path
    port: int
    owner: tuple[int, int] | None
    process: subprocess.Popen | None = None
    start_seconds: float = 0.0

    @classmethod
    def folder_for(cls) -> tuple[Path, tuple[int, int] | None]:
        """A new folder for nginx's prefix, owned by the user it will run as."""
        owner = _service_user("www-data")
        return _owned_tempdir("termscope-nginx-", owner), owner

    @property
    def config(self) -> Path:
        return self.folder / "nginx.conf"

    @property
    def error_log(self) -> Path:
        return self.folder / "error.log"

    def _command(self, *extra: str) -> list[str]:
        return [str(nginx_bin()), "-p", str(self.folder), "-e", str(self.error_log),
                "-c", str(self.config), *extra]

    def check(self) -> str:
        """``nginx -t`` on the configuration: its output (ServiceError if it fails)."""
        self._own()
        done = subprocess.run(self._command("-t"), capture_output=True, text=True,
                              timeout=30, cwd=self.folder, **_as(self.owner))
        if done.returncode != 0:
            raise ServiceError(f"nginx -t failed: {done.stderr.strip()}")
        return done.stderr

    def _own(self) -> None:
        if self.owner is not None:  # what deploy/render.py wrote as root
            for path in [self.folder, *self.folder.rglob("*")]:
                os.chown(path, *self.owner)

    def start(self) -> None:
        begin = time.perf_counter()
        self.check()
        self.process = subprocess.Popen(self._command("-g", "daemon off;"),
                                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                        cwd=self.folder, start_new_session=True,
                                        **_as(self.owner))
        deadline = time.monotonic() + START_TIMEOUT
        while not _port_open(self.port):
            if self.process.poll() is not None:
                raise ServiceError(f"nginx exited ({self.process.returncode}): "
                                   f"{self.process.stderr.read().decode()}")
            if time.monotonic() > deadline:
                raise ServiceError(f"nginx did not listen in {START_TIMEOUT:g} s")
            time.sleep(0.02)
        self.start_seconds = time.perf_counter() - begin

    def stop(self) -> None:
        """Fast shutdown (SIGTERM to the master), SIGKILL of its group if it lingers."""
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)

    def remove(self) -> None:
        self.stop()
        shutil.rmtree(self.folder, ignore_errors=True)


def main() -> None:
    """Print how long starting each server takes here (initdb + start, and a restart)."""
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    postgres = PostgresServer.create()
    try:
        postgres.kill()
        begin = time.perf_counter()
        postgres.start()
        restart = time.perf_counter() - begin
        print(f"PostgreSQL: initdb + start {postgres.start_seconds:.2f} s, "
              f"restart after kill -9 {restart:.2f} s")
    finally:
        postgres.remove()
    redis_server = RedisServer.create()
    redis_server.remove()
    print(f"Redis: start {redis_server.start_seconds:.2f} s")


if __name__ == "__main__":
    main()
