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
The SDK's own port is on loopback and not guarded: anyone already on this machine could read it;
a browser page cannot find it through this front.
"""

from __future__ import annotations

import asyncio
import errno
import ssl
import threading
from urllib.parse import parse_qs, urlsplit

from app.view.guard import Gate, bind_address, log, needs_token, served_names
from app.view.server import ViewError, tls_context

FOXGLOVE_ORIGINS = ("https://app.foxglove.dev",)  # the Foxglove web app; the desktop app sends none of its own
HEAD_BYTES = 16 * 1024  # a websocket upgrade is a few hundred bytes
HEAD_SECONDS = 10.0  # to send it
CHUNK = 64 * 1024
REASONS = {401: "Unauthorized", 403: "Forbidden", 421: "Misdirected Request", 400: "Bad Request"}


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
    """Listens for viewers and hands the ones that pass to the SDK's server at 127.0.0.1:`inner_port`."""

    def __init__(self, inner_port: int, host: str = "127.0.0.1", port: int = 8766, bind: str | None = None,
                 tls: tuple[str, str] | None = None, token: str | None = None):
        self.inner_port = inner_port
        self.bind = bind or bind_address(host)
        if needs_token(host, self.bind) and not token:
            raise ViewError(f"a Foxglove server for {host} on {self.bind} (not this machine's loopback) needs a token")
        self.host, self.port, self.token = host, port, token
        self.ssl: ssl.SSLContext | None = tls_context(tls) if tls else None
        self.gate = Gate(served_names(host), port, self.ssl is not None, token)
        self.loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._serve, name="bwi-foxglove", daemon=True)
        self._ready = threading.Event()
        self._failed: BaseException | None = None
        self._server: asyncio.base_events.Server | None = None
        self.refused: list[tuple[int, str]] = []  # (status, reason) of every request turned away

    @property
    def scheme(self) -> str:
        return "wss" if self.ssl is not None else "ws"

    def url(self) -> str:
        return f"{self.scheme}://{self.gate.names[0]}:{self.port}/" + (f"?token={self.token}" if self.token else "")

    def start(self) -> str:
        self._thread.start()
        self._ready.wait()
        if self._failed is not None:
            raise self._failed
        return self.url()

    def stop(self) -> None:
        if self._thread.is_alive():
            self.loop.call_soon_threadsafe(self.loop.stop)
            self._thread.join(timeout=10)

    def _serve(self) -> None:
        asyncio.set_event_loop(self.loop)
        try:
            self.loop.run_until_complete(self._open())
        except BaseException as exc:  # noqa: BLE001 - handed to the starting thread
            self._failed = exc
            self._ready.set()
            return
        self._ready.set()
        self.loop.run_forever()
        if self._server is not None:
            self._server.close()
        for task in asyncio.all_tasks(self.loop):
            task.cancel()
        self.loop.run_until_complete(asyncio.sleep(0))
        self.loop.close()

    async def _open(self) -> None:
        try:
            self._server = await asyncio.start_server(self._viewer, self.bind, self.port, ssl=self.ssl,
                                                      limit=HEAD_BYTES)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ViewError(f"port {self.port} is in use on {self.bind}: choose another with --foxglove PORT") \
                    from None
            raise ViewError(f"cannot serve on {self.bind}:{self.port}: {exc.strerror or exc}") from None
        self.port = self.gate.port = self._server.sockets[0].getsockname()[1]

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
            inner_reader, inner_writer = await asyncio.open_connection("127.0.0.1", self.inner_port)
        except OSError:
            writer.close()
            return
        inner_writer.write(head)
        await asyncio.gather(self._pipe(reader, inner_writer), self._pipe(inner_reader, writer))

    async def _refuse(self, writer: asyncio.StreamWriter, status: int, why: str) -> None:
        self.refused.append((status, why))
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
