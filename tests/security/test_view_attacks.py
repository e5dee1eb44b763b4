"""The attacks of issue 40 on the view, each against the real aiohttp server, and in Debian's
Chromium where a browser is the attacker: names that resolve to 127.0.0.1 through Chromium's
--host-resolver-rules stand for a robot's name and an attacker's, so nothing leaves 127.0.0.1.

(a) remote mode: the page and the touchscreen load by the name with the token, statics too, and
    the token leaves the URL for an HttpOnly SameSite=Strict cookie; over TLS as well;
(b) a page of another origin can neither read the view (websocket, fetch, image, frame) nor answer;
(c) DNS rebinding: Host and Origin evil.example are refused, in Chromium and from a raw client;
(d) a page flooding answers has the extra ones dropped, each with its reason logged.
"""

import asyncio
import logging
import os
import socket
import ssl
import threading
from concurrent.futures import ThreadPoolExecutor

import aiohttp
import pytest
from aiohttp import web

from app.view.server import new_token
from hal.net import free_port
from tests.security.view_support import NAMES, ViewedRun, self_signed
from tests.services import chromium_path

WAIT_MS = 60_000  # for a page to answer on a slow machine; never a sleep


@pytest.fixture(scope="module")
def browser():
    from playwright import sync_api  # where it is missing, needs("chromium") skipped the test (or failed it on CI)

    with sync_api.sync_playwright() as playwright:
        args = [f"--host-resolver-rules={NAMES}", "--ignore-certificate-errors"]
        browser = playwright.chromium.launch(executable_path=chromium_path(), headless=True,
                                             args=args + (["--no-sandbox"] if os.geteuid() == 0 else []))
        yield browser
        browser.close()


@pytest.fixture
def view(request):
    live = ViewedRun(*getattr(request, "param", ()))
    yield live
    live.stop()


def aside(coroutine):
    """Run a client's coroutine to its end on a thread of its own (Playwright's loop holds this one)."""
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coroutine).result()


def dropped(caplog, words: str) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == "bwi.view" and words in r.getMessage()]


def loaded(page) -> None:
    """The page's hello came over the websocket and its floor maps were drawn."""
    page.wait_for_function("window.bwiView && window.bwiView.scene && document.getElementById('connection')"
                           ".textContent === 'connected'", timeout=WAIT_MS)
    page.wait_for_function("Object.values(window.bwiView.map.images).every(i => i.complete && i.naturalWidth > 0)",
                           timeout=WAIT_MS)


@pytest.mark.needs("chromium")
@pytest.mark.parametrize("view", [("robot.test", new_token("robot.test"))], indirect=True)
def test_a_remote_view_loads_by_its_name_and_its_token_leaves_the_url(browser, view):
    context = browser.new_context()
    try:
        page, screen = context.new_page(), context.new_page()
        statuses: list[tuple[int, str]] = []
        for p in (page, screen):
            p.on("response", lambda response: statuses.append((response.status, response.url)))
        page.goto(view.server.url())
        loaded(page)
        assert page.url == f"http://robot.test:{view.port}/"  # out of the history and of any Referer
        (cookie,) = context.cookies()
        assert cookie["value"] == view.server.token and cookie["httpOnly"] and cookie["sameSite"] == "Strict"
        assert not cookie["secure"] and page.evaluate("document.cookie") == ""  # no script reads it
        screen.goto(view.server.url("/screen/bwibot"))
        screen.wait_for_selector("#question:not([hidden])", timeout=WAIT_MS)
        assert screen.url == f"http://robot.test:{view.port}/screen/bwibot"
        assert screen.inner_text("#asked") == "Take it?"
        screen.click("#choices button[data-choice=yes]")
        asked = [r for r in statuses if "/static/" in r[1]]
        assert len(asked) >= 6 and {s for s, _ in statuses} <= {200, 204, 303, 101}, statuses
    finally:
        context.close()
    assert view.answered() == "yes"  # the touchscreen's answer, by the cookie alone


@pytest.mark.needs("chromium")
def test_over_tls_the_page_and_websocket_are_https_and_wss_and_the_cookie_secure(browser, tmp_path, capsys):
    from app.cli.view import open_server

    cert, key = self_signed(tmp_path)
    live = ViewedRun("robot.test", new_token("robot.test"), (cert, key))
    try:
        assert live.server.url().startswith(f"https://robot.test:{live.port}/?token=")

        class Here(aiohttp.abc.AbstractResolver):  # robot.test is 127.0.0.1, for this client only
            async def resolve(self, host, port=0, family=socket.AF_INET):
                return [{"hostname": host, "host": "127.0.0.1", "port": port, "family": socket.AF_INET,
                         "proto": 0, "flags": 0}]

            async def close(self):
                pass

        async def fetch() -> tuple[str, dict]:
            trusted = ssl.create_default_context(cafile=cert)
            connector = aiohttp.TCPConnector(ssl=trusted, resolver=Here())
            async with aiohttp.ClientSession(connector=connector) as session:
                async with session.get(live.server.url(), allow_redirects=False) as first:
                    set_cookie = first.headers["Set-Cookie"]
                    assert first.status == 303 and first.headers["Location"] == "/"
                async with session.get(live.server.url()) as page:
                    assert page.status == 200 and str(page.url) == f"https://robot.test:{live.port}/"
                async with session.ws_connect(f"wss://robot.test:{live.port}/ws") as ws:
                    hello = await ws.receive_json()
            return set_cookie, hello

        set_cookie, hello = aside(fetch())
        assert all(word in set_cookie for word in ("HttpOnly", "SameSite=Strict", "Secure"))
        assert hello["type"] == "hello" and hello["answerable"]
        context = browser.new_context()
        page = context.new_page()
        page.goto(live.server.url())
        loaded(page)
        assert page.url == f"https://robot.test:{live.port}/" and context.cookies()[0]["secure"]
        context.close()
        plain = open_server(live.feed, "robot.test", 0, "127.0.0.1", None)
        plain.stop()
        safe = open_server(live.feed, "robot.test", 0, "127.0.0.1", [cert, key])
        safe.stop()
        assert capsys.readouterr().err.count("warning: the view for robot.test is plain HTTP") == 1
    finally:
        live.stop()


ATTACKER = """<!doctype html><html><body><script>
const view = "http://127.0.0.1:%(port)d", result = {ws: null, messages: 0, fetched: null, image: null};
window.result = result;
const ws = new WebSocket("ws://127.0.0.1:%(port)d/ws");
ws.onopen = () => { result.ws = "open";
  for (let n = 1; n < 5; n++) ws.send(JSON.stringify({type: "answer", number: n, text: "yes"})); };
ws.onmessage = () => { result.messages++; };
ws.onclose = () => { if (result.ws !== "open") result.ws = "refused"; else result.ws = "closed"; };
fetch(view + "/").then(r => r.text()).then(t => { result.fetched = t.length; }, () => { result.fetched = "refused"; });
const image = new Image();
image.onload = () => { result.image = image.naturalWidth; };
image.onerror = () => { result.image = "refused"; };
image.src = view + "/map/1.png";
</script><iframe id="frame" src="http://127.0.0.1:%(port)d/screen/bwibot"></iframe></body></html>"""


class Attacker:
    """A tiny site of its own on another loopback port, serving the attacker's page (on a thread)."""

    def __init__(self, html: str):
        self.port, self.loop = free_port(), asyncio.new_event_loop()
        threading.Thread(target=self.loop.run_forever, daemon=True).start()

        async def page(request: web.Request) -> web.Response:
            return web.Response(text=html, content_type="text/html")

        async def start() -> web.AppRunner:
            app = web.Application()
            app.router.add_get("/", page)
            runner = web.AppRunner(app)
            await runner.setup()
            await web.TCPSite(runner, "127.0.0.1", self.port).start()
            return runner

        self.runner = asyncio.run_coroutine_threadsafe(start(), self.loop).result(timeout=30)

    def close(self) -> None:
        asyncio.run_coroutine_threadsafe(self.runner.cleanup(), self.loop).result(timeout=30)
        self.loop.call_soon_threadsafe(self.loop.stop)


@pytest.mark.needs("chromium")
def test_a_page_of_another_origin_reads_nothing_and_its_answers_are_not_taken(browser, view, caplog):
    caplog.set_level(logging.INFO, logger="bwi.view")
    attacker = Attacker(ATTACKER % {"port": view.port})
    context = browser.new_context()
    try:
        page = context.new_page()
        page.goto(f"http://127.0.0.1:{attacker.port}/")
        page.wait_for_function("result.ws && result.fetched !== null && result.image !== null", timeout=WAIT_MS)
        result = page.evaluate("result")
        framed = page.frames[1]
        framed.wait_for_load_state(timeout=WAIT_MS)
        shown = framed.evaluate("document.getElementById('question') !== null")
    finally:
        context.close()
        attacker.close()
    assert result == {"ws": "refused", "messages": 0, "fetched": "refused", "image": "refused"}
    assert not shown, "another site framed the touchscreen (a decoy over it could be clicked)"
    assert view.answers() == [] and view.keyboard.asking == view.asked
    assert dropped(caplog, "another site")


REBOUND = """async () => {
  const got = {};
  got.page = await fetch("/").then(r => r.status, () => "refused");
  got.ws = await new Promise(done => { const ws = new WebSocket(`ws://${location.host}/ws`);
    ws.onopen = () => { ws.send(JSON.stringify({type: "answer", number: 1, text: "yes"})); done("open"); };
    ws.onerror = () => done("refused"); });
  return got;
}"""


@pytest.mark.needs("chromium")
def test_dns_rebinding_to_the_view_is_refused_in_the_browser(browser, view, caplog):
    caplog.set_level(logging.INFO, logger="bwi.view")
    context = browser.new_context()
    try:
        page = context.new_page()
        first = page.goto(f"http://evil.example:{view.port}/")  # evil.example now resolves to 127.0.0.1
        assert first.status == 421 and "does not answer to the name 'evil.example" in page.inner_text("body")
        assert page.evaluate(REBOUND) == {"page": 421, "ws": "refused"}
    finally:
        context.close()
    assert view.answers() == [] and len(dropped(caplog, "does not answer to the name 'evil.example")) >= 3


def test_dns_rebinding_to_the_view_is_refused_from_a_raw_client(view, caplog):
    caplog.set_level(logging.INFO, logger="bwi.view")
    evil = {"Host": f"evil.example:{view.port}", "Origin": f"http://evil.example:{view.port}"}

    async def attack() -> tuple[list[int], int]:
        async with aiohttp.ClientSession() as session:
            statuses = []
            for path in ("/", "/screen/bwibot", "/map/1.png", "/static/view.js"):
                async with session.get(f"http://127.0.0.1:{view.port}{path}", headers=evil) as response:
                    statuses.append(response.status)
            try:
                async with session.ws_connect(f"ws://127.0.0.1:{view.port}/ws", headers=evil) as ws:
                    await ws.send_json({"type": "answer", "number": view.asked.number, "text": "yes"})
                    await ws.close()
                    handshake = 101
            except aiohttp.WSServerHandshakeError as exc:
                handshake = exc.status
            return statuses, handshake

    assert aside(attack()) == ([421] * 4, 421)
    assert view.answers() == [] and len(dropped(caplog, "does not answer to the name 'evil.example")) == 5


def test_a_page_flooding_answers_has_the_extra_ones_dropped_and_logged(view, caplog):
    caplog.set_level(logging.INFO, logger="bwi.view")
    url, wrong, right = f"ws://127.0.0.1:{view.port}/ws", view.asked.number + 1, view.asked.number

    async def answer(numbers: list[int]) -> None:
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(url) as ws:
                for number in numbers:
                    await ws.send_json({"type": "answer", "number": number, "text": "yes"})
                await ws.close()  # answered by the server once it has read everything sent before

    aside(answer([wrong] * 100 + [right]))
    assert view.answers() == []  # the flood's last answer, the right one, was dropped too
    flooded = dropped(caplog, "an answer beyond 3 a second from one page")
    assert len(flooded) >= 90 and len(dropped(caplog, f"question {wrong}, which is not")) <= 10
    aside(answer([right]))  # another page, answering once, is heard
    assert view.answers() == ["yes"]
