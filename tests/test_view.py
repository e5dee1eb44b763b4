"""The view's server without a browser: a page's websocket attached to a running mission changes
nothing in its trace; the token and the Origin check keep other people and other sites out; bad
recordings and a taken port are told apart clearly; the person here answers from a page."""

import asyncio
import io
import json
import socket
import threading

import aiohttp
import pytest

from app.cli import main
from app.run.mission import load_mission
from app.run.runner import Runner
from app.run.trace import Trace
from app.testing import tree_mission
from app.view.live import LiveFeed, Watched
from app.view.replay import read_recording
from app.view.server import ViewError, ViewServer, is_loopback, new_token
from hal.interfaces import Question
from hal.keyboard import Keyboard
from hal.net import free_port
from world.diagnostics import LoadError


class Page(threading.Thread):
    """A page's websocket on a thread of its own: keeps every message and says each frame is drawn;
    it also answers a question no one asked, which must change nothing."""

    def __init__(self, url: str, connect_for: float = 60.0, leave_after: int | None = None):
        super().__init__(daemon=True)
        self.url, self.connect_for, self.leave_after = url, connect_for, leave_after
        self.messages: list[dict] = []
        self.connected = threading.Event()

    def run(self) -> None:
        asyncio.run(self._talk())

    async def _talk(self) -> None:
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.connect_for
        async with aiohttp.ClientSession() as session:
            while True:  # the server comes up when the mission has loaded: wait until it answers
                try:
                    ws = await session.ws_connect(self.url)
                    break
                except aiohttp.ClientConnectionError:
                    if loop.time() > deadline:
                        raise
                    await asyncio.sleep(0.05)
            self.connected.set()
            await ws.send_json({"type": "answer", "number": 99, "text": "yes"})
            async for message in ws:
                if message.type != aiohttp.WSMsgType.TEXT:
                    break
                data = json.loads(message.data)
                self.messages.append(data)
                if len(self.messages) == self.leave_after:
                    await ws.close()  # the browser went away mid-run
                    break
                if data["type"] == "records":
                    await ws.send_json({"type": "drawn", "tick": data["records"][-1]["tick"]})

    def records(self) -> list[dict]:
        return [r for m in self.messages if m["type"] == "records" for r in m["records"]]


def test_the_trace_is_the_same_byte_for_byte_with_pages_watching_and_leaving(tmp_path, capsys):
    plain, viewed = tmp_path / "plain.jsonl", tmp_path / "viewed.jsonl"
    assert main(["run", "delivery", "--trace", str(plain), "--quiet"]) == 0
    port = free_port()
    page, gone = Page(f"ws://127.0.0.1:{port}/ws"), Page(f"ws://127.0.0.1:{port}/ws", leave_after=4)
    page.start()
    gone.start()
    assert main(["run", "delivery", "--trace", str(viewed), "--quiet", "--view", "--port", str(port)]) == 0
    page.join(timeout=30)
    gone.join(timeout=30)
    assert page.connected.is_set() and len(gone.messages) == 4
    assert viewed.read_bytes() == plain.read_bytes()
    trace = Trace.load(plain)
    hello = page.messages[0]
    assert hello["type"] == "hello" and hello["mode"] == "live"
    assert [n["path"] for n in hello["scene"]["tree"]] == trace.paths
    seen = page.records()
    assert seen == trace.records[trace.records.index(seen[0]):]  # in order, each once, to the last
    assert f"view: http://127.0.0.1:{port}/" in capsys.readouterr().err


def run_with_view(mission: str = "missions/delivery.yaml", token: str | None = None):
    runner = Runner(load_mission(mission), keep_trace=True)
    feed = LiveFeed(Watched.of(runner))
    server = ViewServer(feed, "127.0.0.1", 0, token)
    server.start()
    return runner, feed, server


async def status_of(url: str, **headers: str) -> int:
    async with aiohttp.ClientSession() as session:
        try:
            async with session.ws_connect(url, headers=headers) as ws:
                await ws.close()
                return 101
        except aiohttp.WSServerHandshakeError as exc:
            return exc.status


def test_with_a_token_nothing_is_served_without_it_and_other_sites_are_refused(repo):
    token = new_token("192.0.2.7")  # an address other than loopback gets one ...
    assert token and new_token("127.0.0.1") is None and is_loopback("::1") and not is_loopback("0.0.0.0")
    assert new_token("localhost", "0.0.0.0")  # a loopback name listening on every address needs one too
    with pytest.raises(ViewError, match="needs a token"):
        ViewServer(None, "0.0.0.0", 0, None)  # ... and cannot do without
    runner, feed, server = run_with_view(token=token)
    try:
        base = f"127.0.0.1:{server.port}"

        async def check() -> None:
            async with aiohttp.ClientSession(cookie_jar=aiohttp.CookieJar(unsafe=True)) as session:  # on an address
                paths = ("/", "/screen/bwibot", "/map/1.png")
                for path in paths:
                    async with session.get(f"http://{base}{path}") as response:
                        assert response.status == 403, path
                async with session.get(f"http://{base}/static/view.js") as response:
                    assert response.status == 200  # static files hold nothing secret
                for path in paths:
                    async with session.get(f"http://{base}{path}?token={token}") as response:
                        assert response.status == 200, path  # pages by way of the cookie the token set
                async with session.get(f"http://{base}/screen/nobody?token={token}") as response:
                    assert response.status == 404 and "robots: bwibot" in await response.text()
            assert await status_of(f"ws://{base}/ws") == 403
            assert await status_of(f"ws://{base}/ws?token=wrong") == 403
            assert await status_of(f"ws://{base}/ws?token={token}") == 101
            assert await status_of(f"ws://{base}/ws?token={token}", Origin="http://evil.example") == 403
            assert await status_of(f"ws://{base}/ws?token={token}", Origin=f"http://{base}") == 101

        asyncio.run(check())
        assert server.url().endswith(f"/?token={token}")
    finally:
        server.stop()
        runner.backend.close()


@pytest.fixture(scope="module")
def delivery_trace(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("trace") / "delivery.jsonl"
    assert main(["run", "delivery", "--trace", str(path), "--quiet"]) == 0
    return path.read_text()


def test_a_taken_port_is_named_with_the_option_that_changes_it(delivery_trace, write, capsys):
    trace = write("t.jsonl", delivery_trace)
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["view", "--replay", str(trace), "--port", str(port)]) == 2
        assert main(["run", "delivery", "--quiet", "--view", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert err.count(f"port {port} is in use on 127.0.0.1: choose another with --port") == 2


def test_a_view_for_a_name_prints_its_url_with_the_token_and_warns_without_tls(capsys):
    argv = ["run", "square", "--quiet", "--view", "--host", "robot.test", "--bind", "127.0.0.1", "--port", "0"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "view: http://robot.test:" in err and "/?token=" in err and "/screen/bwibot?token=" in err
    assert "warning: the view for robot.test is plain HTTP" in err


def test_a_certificate_that_cannot_be_read_is_named_and_exits_2(delivery_trace, write, capsys):
    trace = write("t.jsonl", delivery_trace)
    argv = ["view", "--replay", str(trace), "--port", "0", "--tls", str(trace), str(trace)]
    assert main(argv) == 2  # a trace is no certificate
    assert f"--tls: cannot use the certificate {trace} with the key {trace}" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["view"], "the following arguments are required: --replay"),
    (["view", "--replay", "t.jsonl", "--port", "70000"], "70000 is not a port"),
    (["run", "delivery", "--view", "--port", "http"], "'http' is not a port number"),
    (["view", "--replay", "t.jsonl", "--tls", "cert.pem"], "--tls: expected 2 arguments"),
])
def test_wrong_arguments_print_usage_and_exit_2(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: bwi") and message in err


def test_a_cut_short_trace_is_read_as_far_as_it_goes_and_says_where(delivery_trace, write, capsys):
    lines = delivery_trace.splitlines(keepends=True)
    cut = write("cut.jsonl", "".join(lines[:120]) + lines[120][:40])
    recording = read_recording(cut)
    assert len(recording.records) == 120 and recording.records[-1]["tick"] == 119
    (problem,) = recording.problems
    assert (problem.path, problem.line) == (str(cut), 121) and "cut short" in problem.message
    skipped = write("skipped.jsonl", "".join(lines[:50] + lines[51:]))
    assert "expected tick 50, found 51" in str(read_recording(skipped).problems[0])
    assert ":51:" in str(read_recording(skipped).problems[0])
    hello = recording.hello()  # the page shows what could be read, and says what was wrong
    assert hello["problems"] == [str(problem)] and hello["mode"] == "replay"


def test_files_that_are_not_ours_or_of_another_format_are_refused_with_where(delivery_trace, write, capsys):
    header = json.loads(delivery_trace.splitlines()[0])
    other = write("other.jsonl", json.dumps({**header, "format": "bwi-trace/9"}) + "\n")
    alien = write("alien.jsonl", '{"hello": "world"}\n')
    garbage = write("garbage.mcap", "not an mcap file at all\n")
    for path, why in [(other, "written in trace format 'bwi-trace/9'; this bwi reads 'bwi-trace/1'"),
                      (alien, "not a bwibots trace"), (garbage, "not an MCAP file we can read"),
                      (write("empty.jsonl", "\n"), "empty: no trace records")]:
        with pytest.raises(LoadError) as error:
            read_recording(path)
        assert str(error.value).startswith(f"{path}:1:1: ") and why in str(error.value)
        assert main(["view", "--replay", str(path), "--port", "0"]) == 2
        assert why in capsys.readouterr().err


def test_the_person_here_answers_from_the_page_when_the_terminal_has_ended():
    keyboard = Keyboard()
    keyboard.read_terminal(io.StringIO(""))  # standard input ends at once (a script, a test)
    keyboard.reader.join()
    told = []
    keyboard.observers.append(told.append)
    keyboard.open_page()
    asked = keyboard.ask("bwibot", "alice", Question("Take it?", "favour"), "ask_voice")
    assert asked.choices == ("yes", "no") and told == [asked]
    threading.Timer(0.01, keyboard.type, args=(" yes ",)).start()
    assert keyboard.wait() == "yes"  # the terminal's end did not end the person: the page answered
    keyboard.settle()
    assert told[-1] is None and keyboard.present
    alone = Keyboard()
    alone.read_terminal(io.StringIO(""))
    assert alone.wait() is None  # no page: nobody is left to answer


def test_a_page_answers_only_the_question_being_asked(repo, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO(""))
    mission = load_mission(repo / "missions" / "delivery.yaml")
    mission.world = {**mission.world, "interactive": True}
    runner = Runner(mission, keep_trace=True)
    try:
        feed = LiveFeed(Watched.of(runner))
        keyboard = runner.backend.keyboard
        assert feed.hello()["answerable"] and keyboard.present
        asked = keyboard.ask("bwibot", "alice", Question("Take it?", "favour"), "ask_voice")
        seen: dict = {}
        shown = [json.loads(m) for m in feed.since(seen) if '"asking"' in m]
        assert shown[0]["asking"]["number"] == asked.number and shown[0]["asking"]["choices"] == ["yes", "no"]
        assert feed.since(seen) == []  # nothing new: nothing sent again
        assert not feed.answer(asked.number + 1, "no")  # an old or made-up question: nothing typed
        assert feed.answer(asked.number, "yes") and keyboard.wait() == "yes"
    finally:
        runner.backend.close()



def test_a_picture_shown_on_the_screen_is_served_and_no_other_file(tmp_path, write):
    import cv2
    import numpy as np

    picture = tmp_path / "lab.png"
    cv2.imwrite(str(picture), np.full((8, 8, 3), 200, np.uint8))
    tree = f"root:\n  show: {{text: This is the lab, image: '{picture}'}}\n"
    runner = Runner(tree_mission(tree), keep_trace=True)
    feed = LiveFeed(Watched.of(runner))
    server = ViewServer(feed, "127.0.0.1", 0)
    server.start()
    try:
        runner.run()
        (shown,) = [e for _, e in runner.result().trace.events("hal") if e.get("command") == "show"]
        assert shown == {"kind": "hal", "robot": "bwibot", "command": "show", "text": "This is the lab",
                         "image": str(picture)}

        async def get(path: str) -> tuple[int, bytes]:
            async with aiohttp.ClientSession() as session:
                async with session.get(f"http://127.0.0.1:{server.port}/picture", params={"path": path}) as answer:
                    return answer.status, await answer.read()

        assert asyncio.run(get(str(picture))) == (200, picture.read_bytes())
        assert asyncio.run(get("/etc/passwd"))[0] == 404  # only what the run showed
    finally:
        server.stop()
    with pytest.raises(LoadError, match="no picture file 'nowhere.png'"):
        tree_mission("root:\n  show: {text: Hi, image: nowhere.png}\n")
