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
whichever is lower. Security: the server binds 127.0.0.1 unless told otherwise; on any other
address it needs the token it was made with, on every request (`?token=`), and a websocket
opened from a page of another site is refused (its Origin is not this server). Nothing a page
sends changes the mission except an answer to the question being asked.
"""

from __future__ import annotations

import asyncio
import errno
import hmac
import ipaddress
import json
import secrets
import threading
from importlib import resources
from pathlib import Path
from typing import Any, Protocol
from urllib.parse import urlsplit

from aiohttp import WSMsgType, web

from app.view.live import FRAME
from hal.interfaces import PICTURES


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


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def new_token(host: str) -> str | None:
    """The token a server on `host` needs: none on loopback, a fresh random one elsewhere."""
    return None if is_loopback(host) else secrets.token_urlsafe(18)


STATIC = resources.files("app.view") / "static"


class ViewServer:
    """Serves one source. `start()` returns the page's URL once the server answers; `stop()` ends it."""

    def __init__(self, source: Source, host: str = "127.0.0.1", port: int = 8765, token: str | None = None):
        if not is_loopback(host) and not token:
            raise ViewError(f"a view on {host} (not this machine's loopback) needs a token")
        self.source, self.host, self.port, self.token = source, host, port, token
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
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}{page}" + (f"?token={self.token}" if self.token else "")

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
        app = web.Application(middlewares=[self._guard])
        app.add_routes([web.get("/", self._page("view.html")), web.get("/screen/{robot}", self._page("screen.html")),
                        web.get("/map/{floor}.png", self._map), web.get("/ws", self._websocket),
                        web.get("/picture", self._picture),
                        web.get("/static/{name}", self._static),
                        web.get("/favicon.ico", self._no_icon)])
        self._runner = web.AppRunner(app, access_log=None, handle_signals=False)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        try:
            await site.start()
        except OSError as exc:
            await self._runner.cleanup()
            if exc.errno == errno.EADDRINUSE:
                raise ViewError(f"port {self.port} is in use on {self.host}: choose another with --port") from None
            raise ViewError(f"cannot serve on {self.host}:{self.port}: {exc.strerror or exc}") from None
        sockets = site._server.sockets if site._server is not None else []  # the port picked for port 0
        if sockets:
            self.port = sockets[0].getsockname()[1]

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
    async def _guard(self, request: web.Request, handler: Any) -> web.StreamResponse:
        if self.token is not None and not hmac.compare_digest(request.query.get("token", ""), self.token):
            raise web.HTTPForbidden(text="this view needs its token: open the URL bwi printed\n")
        return await handler(request)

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
        origin = request.headers.get("Origin")
        if origin is not None and urlsplit(origin).netloc != request.host:
            raise web.HTTPForbidden(text="a page of another site cannot talk to this view\n")
        ws = web.WebSocketResponse(heartbeat=30)
        await ws.prepare(request)
        seen: dict[str, Any] = {}
        sender = asyncio.ensure_future(self._send(ws, seen))
        self._pages[ws] = (seen, sender)
        try:
            async for message in ws:
                if message.type == WSMsgType.TEXT:
                    self._heard(message.data)
        finally:
            sender.cancel()
            self._pages.pop(ws, None)
        return ws

    def _heard(self, text: str) -> None:
        try:
            message = json.loads(text)
            if message.get("type") == "drawn":
                self.source.was_drawn(int(message["tick"]), int(message.get("oldest", message["tick"])))
            elif message.get("type") == "answer":
                self.source.answer(int(message["number"]), str(message["text"])[:500])
        except (ValueError, KeyError, TypeError, AttributeError):
            return  # a page's mistake changes nothing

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
