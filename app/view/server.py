"""The view's web server (aiohttp), on a thread and event loop of its own beside the tick loop.

Routes: `/` the mission page, `/screen/<robot>` the robot's touchscreen, `/map/<floor>.png`,
`/picture?path=` (a picture the run showed on a screen, and no other file), `/static/...`, and
`/ws`, the websocket every page talks over:

    server -> page  {"type": "hello", "mode": "live"|"replay", "scene": {...}, "problems": [...]}
                    {"type": "records", "records": [trace records...]}    (in order, each once)
                    {"type": "scan", "robot": r, "tick": n, "floor": f, "points": [[x, y], ...]}
                    {"type": "scans", "scans": {tick: {robot: {floor, points}}}}   (replay of MCAP)
                    {"type": "asking", "asking": {number, robot, person, text, kind, choices} | null}
                    {"type": "end", "outcome": ..., "reason": ...}
    page -> server  {"type": "drawn", "tick": n, "oldest": m}   (it drew records up to n)
                    {"type": "answer", "number": k, "text": "yes"}   (the touchscreen's answer)

A page gets what is new at most every FRAME seconds, so it is sent at the tick rate or 10 Hz,
whichever is lower. Security (app/view/guard.py says it whole): the server answers only to the
names it was started for (`host`: loopback names by default; Host and Origin are checked on
every request), listens on `bind` (derived from `host` unless given: a view for a name can
listen on 127.0.0.1), needs its token off loopback (once in the URL, then an HttpOnly,
SameSite=Strict cookie), serves HTTPS and WSS with `tls=(cert, key)`, and takes from a page
nothing but an answer to the question being asked, a few a second at most. Every request or
message refused is logged with its reason (logger `bwi.view`).

Remote mode: `host` is the name browsers use and the only one answered to (a test serves
`robot.test` from 127.0.0.1 and maps the name in Chromium). A websocket without Origin is not a
browser's (browsers always send it on websockets): it is let in, as it could forge any Origin it
liked, and meets the same Host and token checks.
"""

from __future__ import annotations

import asyncio
import errno
import json
import ssl
import threading
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

from aiohttp import WSMsgType, web

from app.view.guard import AnswerLimit, Gate, bind_address, is_loopback, log, needs_token, new_token, served_names
from app.view.live import FRAME
from hal.interfaces import PICTURES

__all__ = ["Source", "ViewError", "ViewServer", "is_loopback", "new_token"]
MESSAGE_BYTES = 64 * 1024  # a page's messages are a few dozen bytes: a bigger one closes its websocket
ANSWER_CHARS = 500
HEADERS = {"X-Frame-Options": "DENY", "Content-Security-Policy": "frame-ancestors 'none'",
           "Referrer-Policy": "no-referrer", "X-Content-Type-Options": "nosniff"}


def whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


class Source(Protocol):
    """What a page shows: a live run (app.view.live) or a recording (app.view.replay)."""

    scene: Any
    pictures: set[str]  # the picture files the run showed on a screen

    def hello(self) -> dict[str, Any]: ...

    def since(self, seen: dict[str, Any]) -> list[str]: ...

    def answer(self, number: int, text: str) -> bool: ...

    def was_drawn(self, tick: int, oldest: int) -> None: ...


class ViewError(Exception):
    """The server cannot start (the port is taken, the address is not this machine's)."""


def tls_context(tls: tuple[str, str]) -> ssl.SSLContext:
    """The server's side of TLS from a certificate file and its key (PEM)."""
    cert, key = tls
    context = ssl.create_default_context(ssl.Purpose.CLIENT_AUTH)
    try:
        context.load_cert_chain(cert, key)
    except (OSError, ssl.SSLError) as exc:
        raise ViewError(f"--tls: cannot use the certificate {cert} with the key {key}: "
                        f"{getattr(exc, 'strerror', None) or exc}") from None
    return context


STATIC = resources.files("app.view") / "static"


class ViewServer:
    """Serves one source. `start()` returns the page's URL once the server answers; `stop()` ends it."""

    def __init__(self, source: Source, host: str = "127.0.0.1", port: int = 8765, token: str | None = None,
                 bind: str | None = None, tls: tuple[str, str] | None = None):
        """`host`: the name (or address) browsers use; `bind`: where to listen (derived from `host`
        unless given); `tls`: (certificate, key) files to serve HTTPS and WSS."""
        self.bind = bind or bind_address(host)
        if needs_token(host, self.bind) and not token:
            raise ViewError(f"a view for {host} on {self.bind} (not this machine's loopback) needs a token")
        self.source, self.host, self.port, self.token = source, host, port, token
        self.ssl = tls_context(tls) if tls else None
        self.gate = Gate(served_names(host), port, self.ssl is not None, token)
        self.loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._serve, name="bwi-view", daemon=True)
        self._ready = threading.Event()
        self._failed: BaseException | None = None
        self._runner: web.AppRunner | None = None
        self._pages: dict[web.WebSocketResponse, tuple[dict[str, Any], asyncio.Task]] = {}  # -> (seen, sender)
        self._wakes: set[asyncio.Event] = set()  # one per page's sender
        self._poked = False
        if hasattr(source, "wake"):
            source.wake = self._poke

    # -- starting and stopping -----------------------------------------------------------------

    def start(self) -> str:
        self._thread.start()
        self._ready.wait()
        if self._failed is not None:
            raise self._failed
        return self.url()

    def url(self, page: str = "/") -> str:
        """The URL to open: the first load with the token sets the cookie and drops it from the URL."""
        return f"{self.gate.scheme}://{self.gate.names[0]}:{self.port}{page}" + (
            f"?token={self.token}" if self.token else "")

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
        self.loop.run_until_complete(self._close())
        self.loop.close()

    async def _open(self) -> None:
        app = web.Application(middlewares=[self._logged, self._guard])
        app.on_response_prepare.append(self._headers)
        app.add_routes([web.get("/", self._page("view.html")), web.get("/screen/{robot}", self._page("screen.html")),
                        web.get("/map/{floor}.png", self._map), web.get("/ws", self._websocket),
                        web.get("/picture", self._picture),
                        web.get("/static/{name}", self._static),
                        web.get("/favicon.ico", self._no_icon)])
        self._runner = web.AppRunner(app, access_log=None, handle_signals=False)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.bind, self.port, ssl_context=self.ssl)
        try:
            await site.start()
        except OSError as exc:
            await self._runner.cleanup()
            if exc.errno == errno.EADDRINUSE:
                raise ViewError(f"port {self.port} is in use on {self.bind}: choose another with --port") from None
            raise ViewError(f"cannot serve on {self.bind}:{self.port}: {exc.strerror or exc}") from None
        sockets = site._server.sockets if site._server is not None else []  # the port picked for port 0
        if sockets:
            self.port = self.gate.port = sockets[0].getsockname()[1]

    async def _close(self) -> None:
        """Each page gets what it has not seen yet (the run's last ticks, its end), then is closed."""
        for ws, (seen, sender) in list(self._pages.items()):
            sender.cancel()
            try:
                for message in self.source.since(seen):
                    await ws.send_str(message)
            except (ConnectionError, RuntimeError):
                pass
            await ws.close()
        if self._runner is not None:
            await self._runner.cleanup()

    def stop(self) -> None:
        if self._thread.is_alive():
            self.loop.call_soon_threadsafe(self.loop.stop)
            self._thread.join(timeout=10)

    def _poke(self) -> None:
        """Something new (called on the tick loop's thread): wake the senders, once per frame."""
        if not self._poked and self.loop.is_running():
            self._poked = True
            self.loop.call_soon_threadsafe(self._wake_all)

    def _wake_all(self) -> None:
        self._poked = False
        for wake in self._wakes:
            wake.set()

    # -- requests ------------------------------------------------------------------------------

    @web.middleware
    async def _logged(self, request: web.Request, handler: Any) -> web.StreamResponse:
        """Every refusal is logged with its reason (the path quoted and cut: it is the sender's text)."""
        try:
            return await handler(request)
        except web.HTTPException as exc:
            if exc.status >= 400:
                log.info("refused %s %r (%d): %s", request.method, request.path[:200], exc.status,
                         (exc.text or exc.reason).strip()[:200])
            raise

    @web.middleware
    async def _guard(self, request: web.Request, handler: Any) -> web.StreamResponse:
        """The name it was asked by, the site asking, and the token (app/view/guard.py)."""
        gate, path = self.gate, request.path
        if why := gate.host_refused(request.headers.get("Host")):
            raise web.HTTPMisdirectedRequest(text=why + "\n")
        if why := gate.origin_refused(request.headers.get("Origin")):
            raise web.HTTPForbidden(text=why + "\n")
        if request.headers.get("Sec-Fetch-Site", "same-origin") not in ("same-origin", "none") and \
                request.headers.get("Sec-Fetch-Mode") != "navigate":
            raise web.HTTPForbidden(text="a page of another site cannot read this view\n")
        given = request.query.get("token")
        if why := gate.token_refused(path, given, request.cookies.get(gate.cookie)):
            raise web.HTTPForbidden(text=why + "\n")
        if given is not None and gate.token is not None and gate.is_page(path):
            # the token goes into a cookie, and out of the URL (history, Referer)
            rest = request.rel_url.with_query({k: v for k, v in request.query.items() if k != "token"})
            response = web.Response(status=303, headers={"Location": str(rest), "Cache-Control": "no-store"})
            response.set_cookie(gate.cookie, gate.token, path="/", httponly=True, samesite="Strict",
                                secure=gate.tls)
            return response
        return await handler(request)

    async def _headers(self, request: web.Request, response: web.StreamResponse) -> None:
        """No page of this view is framed by another, nor sends a Referer."""
        response.headers.update(HEADERS)

    def _page(self, name: str) -> Any:
        async def page(request: web.Request) -> web.StreamResponse:
            if "robot" in request.match_info:
                robots = self.source.scene.run.get("robots") or []
                if request.match_info["robot"] not in robots:
                    raise web.HTTPNotFound(text=f"no robot '{request.match_info['robot']}' in this run "
                                                f"(robots: {', '.join(robots) or 'none'})\n")
            return web.Response(text=(STATIC / name).read_text(encoding="utf-8"), content_type="text/html",
                                headers={"Cache-Control": "no-store"})
        return page

    async def _no_icon(self, request: web.Request) -> web.StreamResponse:
        return web.Response(status=204)

    async def _static(self, request: web.Request) -> web.StreamResponse:
        name = request.match_info["name"]
        kinds = {".js": "text/javascript", ".css": "text/css"}
        kind = next((k for suffix, k in kinds.items() if name.endswith(suffix)), None)
        if kind is None or "/" in name or not (STATIC / name).is_file():
            raise web.HTTPNotFound()
        return web.Response(text=(STATIC / name).read_text(encoding="utf-8"), content_type=kind)

    async def _map(self, request: web.Request) -> web.StreamResponse:
        png = self.source.scene.maps.get(request.match_info["floor"])
        if png is None:
            raise web.HTTPNotFound(text="no such floor\n")
        return web.Response(body=png, content_type="image/png")

    async def _picture(self, request: web.Request) -> web.StreamResponse:
        """A picture the run showed on a screen (`?path=`): no other file of this computer is served."""
        path = request.query.get("path", "")
        kind = PICTURES.get(Path(path).suffix.lower())
        if path not in self.source.pictures or kind is None or not Path(path).is_file():
            raise web.HTTPNotFound(text="no such picture in this run\n")
        return web.Response(body=Path(path).read_bytes(), content_type=kind)

    async def _websocket(self, request: web.Request) -> web.StreamResponse:
        """The page's websocket (its Host, Origin and token were checked by `_guard`)."""
        ws = web.WebSocketResponse(heartbeat=30, max_msg_size=MESSAGE_BYTES)
        await ws.prepare(request)
        seen: dict[str, Any] = {}
        sender = asyncio.ensure_future(self._send(ws, seen))
        self._pages[ws] = (seen, sender)
        limit = AnswerLimit()
        try:
            async for message in ws:
                if message.type == WSMsgType.TEXT:
                    why = self._heard(message.data, limit)
                else:
                    why = f"a {message.type.name.lower()} message ({str(message.data)[:100]}): it takes JSON text"
                if why:
                    log.info("dropped a page's message: %s", why)
                else:
                    log.debug("took a page's message")
        finally:
            sender.cancel()
            self._pages.pop(ws, None)
        return ws

    def _heard(self, text: str, limit: AnswerLimit) -> str:
        """Take a page's message; why it was dropped ('' when it was taken). A page's mistake changes nothing."""
        try:
            message = json.loads(text)
        except ValueError as exc:
            return f"not JSON ({exc})"
        kind = message.get("type") if isinstance(message, dict) else None
        if kind == "drawn":
            tick, oldest = message.get("tick"), message.get("oldest", message.get("tick"))
            if not (whole(tick) and whole(oldest)):
                return "a drawn message without whole numbers for tick and oldest"
            self.source.was_drawn(tick, oldest)
            return ""
        if kind == "answer":
            if not limit.allows(self.loop.time()):
                return f"an answer beyond {limit.per_second:g} a second from one page"
            number, text = message.get("number"), message.get("text")
            if not whole(number) or not isinstance(text, str):
                return "an answer without a whole number and a text"
            if len(text) > ANSWER_CHARS:
                return f"an answer of {len(text)} characters (at most {ANSWER_CHARS})"
            if not self.source.answer(number, text):
                return f"an answer to question {number}, which is not the question being asked"
            return ""
        return f"a message of no type the view takes ({str(kind)[:40]!r})"

    async def _send(self, ws: web.WebSocketResponse, seen: dict[str, Any]) -> None:
        """This page's frames: what is new, at most every FRAME seconds; a slow page gets more at once."""
        wake = asyncio.Event()
        self._wakes.add(wake)
        try:
            await ws.send_str(json.dumps(self.source.hello(), separators=(",", ":")))
            while not ws.closed:
                started = self.loop.time()
                for message in self.source.since(seen):
                    await ws.send_str(message)
                await asyncio.sleep(max(0.0, FRAME - (self.loop.time() - started)))
                await wake.wait()
                wake.clear()
        except (ConnectionError, RuntimeError):
            return  # the page went away: nothing else changes
        finally:
            self._wakes.discard(wake)
