"""The view's server as a fuzzing surface (tests/security/fuzzing.py): what an attacker can send it,
against the real aiohttp server of a live run (tests/security/view_support.py) with a robot ticking.

What is sent: websocket messages, text and binary, on connections opened afresh every CONNECTION
messages (JSON of every shape, wrong types, huge and non-finite numbers, answers with right and
wrong numbers, wrong types and huge text, "drawn" with negative or huge ticks, text that is no
JSON, one bigger than the server takes), and HTTP requests (the routes and others, query strings
such as /picture?path=../../etc/passwd, tokens, odd Host, Origin and Sec-Fetch-Site headers).

How it is counted:
- dropped: the server's log lines (logger bwi.view) saying what it refused or dropped and why.
  `unlogged` counts what was refused without one: an HTTP answer 4xx beyond the log's refusals,
  and websocket messages neither taken nor dropped in the log. `wrongly_taken`: answers taken
  beyond those sent with the number of the question being asked.
- crashes: an HTTP answer 5xx, an error logged by aiohttp or asyncio, the server not answering a
  last request or its thread gone, the robot's tick raising.
- ticks lost: the robot ticks once for each message sent, on a thread of its own while the server
  takes the message in; a tick it did not do (it raised, or was still blocked when the tally
  waited for it), or one whose trace record differs from the same run's without any view, is lost.
- taken in: the tally closes the websocket (the server answers the close once it has handled every
  message before it) and waits for the robot's ticks; no sleep.
"""

from __future__ import annotations

import asyncio
import json
import logging
import math
import threading
from dataclasses import dataclass
from typing import Any

import aiohttp
from hypothesis import strategies as st
from yarl import URL

from app.view.server import MESSAGE_BYTES
from hal.interfaces import Question
from tests.security.fuzzing import Records, Tally
from tests.security.view_support import ViewedRun, endless_square

CONNECTION = 40  # websocket messages sent on one connection before the next is opened
WAIT = 60.0  # seconds the tally waits for the server or the robot on a slow machine; never a sleep
CURRENT = "the number of the question being asked"


@dataclass(frozen=True)
class Socket:
    """One websocket message: text (JSON or not) or bytes."""

    data: str | bytes


@dataclass(frozen=True)
class Request:
    """One HTTP GET: its path and query, and the headers that stand for who is asking."""

    path: str
    query: tuple[tuple[str, str], ...]
    headers: tuple[tuple[str, str], ...]


class Robot(threading.Thread):
    """Ticks its run once for each tick it is given, and is the person's asker: an answer typed is
    taken and a new question asked (as hal/terminal.py does on a robot)."""

    def __init__(self, live: ViewedRun):
        super().__init__(daemon=True, name="fuzzed-robot")
        self.live, self.given, self.done, self.taken = live, 0, 0, 0
        self.failed: BaseException | None = None
        self.changed = threading.Condition()

    def give(self) -> None:
        with self.changed:
            self.given += 1
            self.changed.notify_all()

    def run(self) -> None:
        keyboard = self.live.keyboard
        while True:
            with self.changed:
                self.changed.wait_for(lambda: self.given > self.done)
            try:
                self.live.runner.tick()
                self.live.feed.tick()
                if keyboard.take() is not None:
                    self.taken += 1
                    keyboard.settle()
                    keyboard.ask("bwibot", "bwibot", Question("Take it?", "favour"), "screen")
            except BaseException as exc:  # noqa: BLE001 - counted, and this robot stops
                self.failed = exc
                return
            with self.changed:
                self.done += 1
                self.changed.notify_all()

    def caught_up(self) -> bool:
        with self.changed:
            self.changed.wait_for(lambda: self.done >= self.given or self.failed is not None, timeout=WAIT)
            return self.done >= self.given


def numbers() -> st.SearchStrategy[Any]:
    hostile = st.sampled_from([math.inf, -math.inf, math.nan, 1e300, -0.0, 2**64, -2**63, True])
    return st.one_of(st.just(CURRENT), hostile, st.integers(-3, 5), st.integers(), st.integers(-2**80, 2**80),
                     st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.none(), st.text(max_size=5),
                     st.just("9" * 5000))


def json_values() -> st.SearchStrategy[Any]:
    leaves = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20)
    return st.recursive(leaves, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.text(max_size=8), inner, max_size=4), max_leaves=10)


def socket_messages() -> st.SearchStrategy[Socket]:
    texts = st.one_of(st.sampled_from(["yes", "no", ""]), st.text(max_size=30), st.just("y" * 600), json_values())
    answers = st.fixed_dictionaries({"type": st.just("answer"), "number": numbers()}, optional={"text": texts})
    drawn = st.fixed_dictionaries({"type": st.just("drawn")}, optional={"tick": numbers(), "oldest": numbers()})
    other = st.dictionaries(st.sampled_from(["type", "number", "text", "tick"]), json_values(), max_size=4)
    typed = st.builds(lambda kind, rest: {**rest, "type": kind},
                      st.sampled_from(["hello", "records", "end", "Answer", ""]) | st.text(max_size=10), other)
    shaped = st.one_of(answers, answers, drawn, typed, json_values())
    return st.one_of(shaped.map(lambda m: Socket(json.dumps(m))),
                     st.text(max_size=200).map(Socket), st.binary(max_size=200).map(Socket),
                     st.just(Socket('{"type": "answer", "number": 1, "text": "' + "y" * MESSAGE_BYTES + '"}')))


ROUTES = ["/", "/screen/bwibot", "/screen/nobody", "/screen/", "/map/1.png", "/map/9.png", "/map/..%2f1.png",
          "/picture", "/static/view.js", "/static/screen.css", "/static/../server.py", "/static/view.html",
          "/static/nothing.js", "/ws", "/favicon.ico", "/nowhere", "//", "/.."]


def requests() -> st.SearchStrategy[Request]:
    safe = st.characters(min_codepoint=33, max_codepoint=126)  # what a header value may hold
    path = st.sampled_from(ROUTES) | st.text(max_size=30).map(lambda text: "/" + text)
    query = st.lists(st.tuples(st.sampled_from(["path", "token", "x"]) | st.text(max_size=5),
                               st.sampled_from(["../../etc/passwd", "/etc/passwd", "", "é", "x" * 300])
                               | st.text(max_size=20)), max_size=3)
    host = st.sampled_from(["{view}", "evil.example:{port}", "localhost:{port}", "[::1]:{port}", "127.0.0.1",
                            "127.0.0.1:1", "robot.test:{port}", "", "LOCALHOST:{port}"]) | st.text(safe, max_size=30)
    header = st.one_of(st.tuples(st.just("Host"), host),
                       st.tuples(st.just("Origin"), st.sampled_from(["http://{view}", "http://evil.example",
                                                                     "null", "https://{view}"])),
                       st.tuples(st.just("Sec-Fetch-Site"), st.sampled_from(["cross-site", "same-site", "none"])),
                       st.tuples(st.just("Sec-Fetch-Mode"), st.sampled_from(["navigate", "cors", "no-cors"])))
    return st.builds(lambda p, q, h: Request(p, tuple(q), tuple(dict(h).items())), path, query,
                     st.lists(header, max_size=3))


MESSAGES = st.one_of(socket_messages(), requests())  # built once: fuzz draws from it for every example


class ViewSurface:
    """The view's server of a live run on 127.0.0.1, a robot ticking behind it (see the module's doc)."""

    name = "view"

    def __init__(self) -> None:
        self.live: ViewedRun | None = None
        self.unlogged = 0
        self.wrongly_taken = 0

    # -- starting and stopping ---------------------------------------------------------------------

    def __enter__(self) -> ViewSurface:
        self.log = Records(logger="bwi.view")
        self._levels = {}
        for name in ("bwi.view", "aiohttp", "asyncio"):
            logger = logging.getLogger(name)
            self._levels[name] = logger.level
            logger.addHandler(self.log)
        logging.getLogger("bwi.view").setLevel(logging.DEBUG)
        self.live = ViewedRun()
        self.robot = Robot(self.live)
        self.robot.start()
        self.reference = endless_square()  # the same run, with no view: what each tick must record
        self.loop = asyncio.new_event_loop()
        self._client = threading.Thread(target=self.loop.run_forever, daemon=True, name="fuzz-client")
        self._client.start()
        self.session = self._call(self._session())
        self.ws: aiohttp.ClientWebSocketResponse | None = None
        self.on_socket = 0
        self.tried = self.socket_sent = self.right_sent = self.refused_seen = self.server_errors = 0
        return self

    async def _session(self) -> aiohttp.ClientSession:
        return aiohttp.ClientSession(timeout=aiohttp.ClientTimeout(total=WAIT))

    def __exit__(self, *exc: object) -> None:
        self._call(self._close_socket())
        self._call(self.session.close())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self._client.join(timeout=WAIT)
        self.live.stop()
        self.reference.backend.close()
        for name, level in self._levels.items():
            logging.getLogger(name).removeHandler(self.log)
            logging.getLogger(name).setLevel(level)

    def _call(self, coroutine: Any) -> Any:
        return asyncio.run_coroutine_threadsafe(coroutine, self.loop).result(timeout=WAIT * 2)

    # -- what is sent ----------------------------------------------------------------------------

    def messages(self) -> st.SearchStrategy[Socket | Request]:
        return MESSAGES

    def send(self, message: Socket | Request) -> None:
        self.tried += 1
        self.robot.give()  # the robot ticks while the server takes the message in
        try:
            self._call(self._send_socket(message) if isinstance(message, Socket) else self._request(message))
        except (aiohttp.ClientError, asyncio.TimeoutError, ConnectionError):
            self.server_errors += 1  # the server stopped answering: a crash

    async def _send_socket(self, message: Socket) -> None:
        data = message.data
        if isinstance(data, str) and CURRENT in data and self.live.keyboard.asking is not None:
            data = data.replace(json.dumps(CURRENT), str(self.live.keyboard.asking.number))
            self.right_sent += 1
        if self.ws is None or self.ws.closed or self.on_socket >= CONNECTION:
            await self._close_socket()
            self.ws = await self.session.ws_connect(f"ws://127.0.0.1:{self.live.port}/ws", max_msg_size=0)
            self._reader = asyncio.ensure_future(self._drain(self.ws))
        self.on_socket += 1
        self.socket_sent += 1
        await (self.ws.send_str(data) if isinstance(data, str) else self.ws.send_bytes(data))
        if len(data) > MESSAGE_BYTES:  # the server closes a websocket that sends more than it takes
            await self._close_socket()

    async def _drain(self, ws: aiohttp.ClientWebSocketResponse) -> None:
        async for _ in ws:  # what the server sends the page (records, scans): read, as a page does
            pass

    async def _close_socket(self) -> None:
        """Closed by the client, answered by the server once it has handled everything sent before."""
        if self.ws is not None:
            await self.ws.close()
            await self._reader
        self.ws, self.on_socket = None, 0

    async def _request(self, request: Request) -> None:
        view = f"127.0.0.1:{self.live.port}"
        headers = {k: v.replace("{view}", view).replace("{port}", str(self.live.port)) for k, v in request.headers}
        url = URL.build(scheme="http", host="127.0.0.1", port=self.live.port, path=request.path,
                        query=list(request.query))
        async with self.session.get(url, headers=headers, allow_redirects=False) as response:
            await response.read()
            if response.status >= 500:
                self.server_errors += 1
            elif response.status >= 400:
                self.refused_seen += 1

    # -- what became of it -------------------------------------------------------------------------

    def tally(self) -> Tally:
        self._call(self._close_socket())
        alive = self._call(self._answers())
        self.robot.caught_up()
        crashes = self.server_errors + (not alive) + (self.robot.failed is not None)
        crashes += sum(1 for r in list(self.log.records) if r.levelno >= logging.ERROR)
        refused, dropped = self.log.saying("refused "), self.log.saying("dropped ")
        taken = len(self.log.saying("took "))
        self.unlogged = max(0, self.refused_seen - len(refused)) + abs(self.socket_sent - taken - len(dropped))
        self.wrongly_taken = max(0, self.robot.taken - self.right_sent)
        return Tally(self.name, tried=self.tried, crashes=crashes, dropped=len(refused) + len(dropped),
                     ticks_lost=self._ticks_lost(), unexplained=self.unlogged + self.wrongly_taken)

    async def _answers(self) -> bool:
        """The server still answers, on its own thread."""
        try:
            async with self.session.get(f"http://127.0.0.1:{self.live.port}/static/view.js") as response:
                return response.status == 200 and self.live.server._thread.is_alive()
        except (aiohttp.ClientError, asyncio.TimeoutError):
            return False

    def _ticks_lost(self) -> int:
        """Ticks given and not done, and those whose record differs from the run without a view."""
        with self.robot.changed:
            given, done = self.robot.given, self.robot.done
        while self.reference.ticks < done:
            self.reference.tick()
        watched = self.live.runner.recorder.records[1:done + 1]
        alone = self.reference.recorder.records[1:done + 1]
        same = next((i for i, (a, b) in enumerate(zip(watched, alone)) if a != b), len(alone))
        return (given - done) + (done - same)
