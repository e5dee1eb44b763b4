"""The door in front of foxglove-sdk's WebSocket server: the web view's rules (app/view/guard.py) for
a Foxglove viewer, since the SDK's server checks neither names, origins nor tokens.

The SDK's server listens on 127.0.0.1 on a port of its own; this front listens where the viewer
connects (`--host`, `--bind`, `--port`, `--tls`: as the web view), reads each connection's HTTP
request, and only when it passes hands the connection on to the SDK's server, byte for byte both
ways. A request refused gets its status and reason and is closed, the reason logged (`bwi.view`):
- a Host that is not one of the names the server was started for: 421 (DNS rebinding);
- an Origin that is neither one of those names nor the Foxglove app's (a browser sends one on
  every websocket; a client that is not a browser sends none): 403;
- off loopback, no `?token=` or a wrong one: 401 (Foxglove's app has no cookie of ours: the
  token goes in the URL the user opens, `ws://robot:8766/?token=...`).
The SDK's own port is on loopback and not guarded: anyone already on this machine could read it.
A page in a browser on this machine could reach it around the front (the SDK checks no Origin), were
it at a place a page can guess: so it listens on a loopback address of its own drawn at random
(`inner_address`: one of 127.0.0.0/8's 16 million, on a port the system picks), not on 127.0.0.1
where a page can try every port in minutes; where the system has no loopback but 127.0.0.1 (macOS,
unless told), it is 127.0.0.1.

The front runs in a process of its own (`FoxgloveGate` starts it: `python -m app.view.foxglove_gate`),
so that handing a viewer's bytes on never takes the tick loop's interpreter from it; the token
reaches it on its standard input (not its command line, which anyone here can read), and it ends
when that input closes, so it never outlives the run.
"""

from __future__ import annotations

import asyncio
import errno
import json
import os
import secrets
import ssl
import subprocess
import sys
import threading
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

from app.view.guard import Gate, bind_address, log, needs_token, served_names

FOXGLOVE_ORIGINS = ("https://app.foxglove.dev",)  # the Foxglove web app; the desktop app sends none of its own
HEAD_BYTES = 16 * 1024  # a websocket upgrade is a few hundred bytes
HEAD_SECONDS = 10.0  # to send it
START_SECONDS = 60.0  # for the front's process to be listening
CHUNK = 64 * 1024
REASONS = {401: "Unauthorized", 403: "Forbidden", 421: "Misdirected Request", 400: "Bad Request"}


def inner_address() -> str:
    """A loopback address for the SDK's server that a page cannot guess: 127.a.b.c at random (Linux
    routes all of 127.0.0.0/8 to the loopback; never 127.0.0.1 nor a .0 or .255)."""
    while (address := f"127.{secrets.randbelow(256)}.{secrets.randbelow(256)}.{1 + secrets.randbelow(254)}") \
            == "127.0.0.1":
        pass
    return address


class GateError(Exception):
    """The front cannot listen where it was told (the port is taken, no such address, a bad certificate)."""


def request_head(head: bytes) -> tuple[str, dict[str, str]]:
    """The request's target and headers (names in lower case; the first of each) from its head."""
    lines = head.decode("latin-1").split("\r\n")
    parts = lines[0].split(" ")
    if len(parts) != 3 or parts[0] != "GET":
        raise ValueError("not a GET request")
    headers: dict[str, str] = {}
    for line in lines[1:]:
        if ":" in line:
            name, value = line.split(":", 1)
            headers.setdefault(name.strip().lower(), value.strip())
    return parts[1], headers


class FoxgloveGate:
    """The front for the SDK's server at `inner_host`:`inner_port` (on loopback), started in its own process."""

    def __init__(self, inner_port: int, host: str = "127.0.0.1", port: int = 8766, bind: str | None = None,
                 tls: tuple[str, str] | None = None, token: str | None = None, inner_host: str = "127.0.0.1"):
        from app.view.server import ViewError

        self.bind = bind or bind_address(host)
        if needs_token(host, self.bind) and not token:
            raise ViewError(f"a Foxglove server for {host} on {self.bind} (not this machine's loopback) needs a token")
        self.settings = {"inner": inner_port, "inner_host": inner_host, "host": host, "port": port, "bind": self.bind,
                         "tls": list(tls) if tls else None}
        self.host, self.port, self.token, self.tls = host, port, token, tls is not None
        self.names = served_names(host)
        self.refused: list[tuple[int, str]] = []  # (status, reason) of every request turned away, as it said
        self._process: subprocess.Popen | None = None
        self._said = threading.Condition()
        self._reader: threading.Thread | None = None

    @property
    def scheme(self) -> str:
        return "wss" if self.tls else "ws"

    def url(self) -> str:
        return f"{self.scheme}://{self.names[0]}:{self.port}/" + (f"?token={self.token}" if self.token else "")

    def start(self) -> str:
        """The URL to open, once the front listens (ViewError when it cannot)."""
        from app.view.server import ViewError

        root = str(Path(__file__).resolve().parents[2])  # where `app` is, for the front's interpreter
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
        self._process = subprocess.Popen([sys.executable, "-m", "app.view.foxglove_gate", json.dumps(self.settings)],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, text=True)
        self._process.stdin.write((self.token or "") + "\n")
        self._process.stdin.flush()
        started: dict = {}
        self._reader = threading.Thread(target=self._listen, args=(started,), name="bwi-foxglove-front", daemon=True)
        self._reader.start()
        with self._said:
            self._said.wait_for(lambda: started, timeout=START_SECONDS)
        if "port" not in started:
            self.stop()
            raise ViewError(started.get("error", "the Foxglove front did not start"))
        self.port = started["port"]
        return self.url()

    def _listen(self, started: dict) -> None:
        """What the front says, a JSON line each: where it listens (or why not), then each refusal."""
        for line in self._process.stdout:
            said = json.loads(line)
            with self._said:
                if "refused" in said:
                    self.refused.append((said["refused"][0], said["refused"][1]))
                else:
                    started.update(said)
                self._said.notify_all()
        with self._said:
            started.setdefault("error", "the Foxglove front ended")
            self._said.notify_all()

    def refusals(self, at_least: int, timeout: float = START_SECONDS) -> list[tuple[int, str]]:
        """The refusals heard so far, once there are `at_least` of them (or `timeout` wall seconds passed): the front
        says each on its own pipe before it answers, so the answer can reach a viewer before the line reaches us."""
        with self._said:
            self._said.wait_for(lambda: len(self.refused) >= at_least, timeout=timeout)
            return list(self.refused)

    def stop(self) -> None:
        """Its input closed: the front ends (and is ended if it does not)."""
        if self._process is None:
            return
        try:
            self._process.stdin.close()
        except OSError:
            pass
        try:
            self._process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        if self._reader is not None:
            self._reader.join(timeout=10)


class Front:
    """The front itself (in its own process): listens, checks each request, pipes the ones that pass."""

    def __init__(self, settings: dict, token: str | None):
        self.inner, self.inner_host = settings["inner"], settings["inner_host"]
        self.bind, self.port = settings["bind"], settings["port"]
        self.ssl: ssl.SSLContext | None = None
        if settings["tls"]:
            cert, key = settings["tls"]
            self.ssl = ssl.create_default_context(ssl.Purpose.CLIENT_AUTH)
            try:
                self.ssl.load_cert_chain(cert, key)
            except (OSError, ssl.SSLError) as exc:
                raise GateError(f"--tls: cannot use the certificate {cert} with the key {key}: "
                                f"{getattr(exc, 'strerror', None) or exc}") from None
        self.token = token
        self.gate = Gate(served_names(settings["host"]), self.port, self.ssl is not None, token)

    async def open(self) -> asyncio.base_events.Server:
        try:
            server = await asyncio.start_server(self._viewer, self.bind, self.port, ssl=self.ssl, limit=HEAD_BYTES)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise GateError(f"port {self.port} is in use on {self.bind}: choose another with --foxglove PORT") \
                    from None
            raise GateError(f"cannot serve on {self.bind}:{self.port}: {exc.strerror or exc}") from None
        self.port = self.gate.port = server.sockets[0].getsockname()[1]
        return server

    def refusal(self, target: str, headers: dict[str, str]) -> tuple[int, str]:
        """(status, reason) for a request that may not pass; (0, '') for one that may."""
        if why := self.gate.host_refused(headers.get("host")):
            return 421, why
        origin = headers.get("origin")
        if origin is not None and origin.lower() not in FOXGLOVE_ORIGINS and (why := self.gate.origin_refused(origin)):
            return 403, why
        given = parse_qs(urlsplit(target).query).get("token", [None])[0]
        if why := self.gate.token_refused(urlsplit(target).path, given, None):
            return 401, why
        return 0, ""

    async def _viewer(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), HEAD_SECONDS)
            target, headers = request_head(head)
            status, why = self.refusal(target, headers)
        except (asyncio.IncompleteReadError, asyncio.LimitOverrunError, asyncio.TimeoutError, ValueError,
                ConnectionError) as exc:
            status, why, head = 400, f"no request read ({type(exc).__name__})", b""
        if status:
            await self._refuse(writer, status, why)
            return
        try:
            inner_reader, inner_writer = await asyncio.open_connection(self.inner_host, self.inner)
        except OSError:
            writer.close()
            return
        inner_writer.write(head)
        try:
            await asyncio.gather(self._pipe(reader, inner_writer), self._pipe(inner_reader, writer))
        except asyncio.CancelledError:  # the front is ending
            writer.close()
            inner_writer.close()

    async def _refuse(self, writer: asyncio.StreamWriter, status: int, why: str) -> None:
        say({"refused": [status, why]})
        log.warning("foxglove: refused (%d): %s", status, why)
        body = why.encode()
        writer.write(f"HTTP/1.1 {status} {REASONS[status]}\r\nContent-Type: text/plain; charset=utf-8\r\n"
                     f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n".encode() + body)
        try:
            await writer.drain()
        except ConnectionError:
            pass
        writer.close()

    @staticmethod
    async def _pipe(source: asyncio.StreamReader, sink: asyncio.StreamWriter) -> None:
        try:
            while data := await source.read(CHUNK):
                sink.write(data)
                await sink.drain()
        except (ConnectionError, asyncio.CancelledError):
            pass
        finally:
            sink.close()


def say(message: dict) -> None:
    """A line to the process that started the front."""
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


async def serve(settings: dict, token: str | None) -> None:
    """Listen until standard input closes (the run is over, or the process that started it is gone)."""
    loop = asyncio.get_running_loop()
    try:
        server = await Front(settings, token).open()
    except GateError as exc:
        say({"error": str(exc)})
        return
    say({"port": server.sockets[0].getsockname()[1]})
    await loop.run_in_executor(None, sys.stdin.read)
    server.close()


def main() -> None:
    settings = json.loads(sys.argv[1])
    token = sys.stdin.readline().strip() or None
    asyncio.run(serve(settings, token))


if __name__ == "__main__":
    main()
