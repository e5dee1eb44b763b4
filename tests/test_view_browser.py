"""The view in a real browser: Playwright drives Debian's Chromium (scripts/install-debian.sh installs
it; nothing is downloaded), headless, against `bwi run --view` and `bwi view --replay` started as a
user starts them. The live page shows the delivery's whole tree, its colours change as the ticks
go and the robot moves on the map; the robot's question reaches its touchscreen page and the
answer clicked there is the one the mission goes on with; a replay shows, at tick N, the node
statuses the trace records for tick N.

Screenshots go to the test's folder, and also to $BWI_SCREENSHOTS when it is set (the README's).
"""

import io
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from app.cli import main
from app.run.trace import Trace
from tests.services import chromium_path, need

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = chromium_path()
WAIT_MS = 90_000  # for a server or a page to answer (a slow machine); never a sleep


@pytest.fixture(scope="module")
def browser():
    need("chromium")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True,
                                             args=["--no-sandbox"] if os.geteuid() == 0 else [])
        yield browser
        browser.close()


class Bwi:
    """`bwi ...` in a process of its own; `url()` is the first URL it prints; stopped by its pid."""

    def __init__(self, repo: Path, *args: str, env: dict[str, str] | None = None):
        self.process = subprocess.Popen([sys.executable, "-m", "app", *args], cwd=repo, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        self.lines: queue.Queue[str] = queue.Queue()
        self.output: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.output.append(line)
            self.lines.put(line)

    def url(self) -> str:
        while True:
            line = self.lines.get(timeout=WAIT_MS / 1000)
            if "http://127.0.0.1:" in line:
                return next(word for word in line.split() if word.startswith("http://"))

    def finish(self, interrupt: bool = False) -> int:
        if interrupt and self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
        return self.process.wait(timeout=WAIT_MS / 1000)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


def screenshot(page, tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    page.screenshot(path=str(path))
    if folder := os.environ.get("BWI_SCREENSHOTS"):
        Path(folder).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(folder) / name)
    return path


def watched(browser, url: str):
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(url)
    return page, errors


def test_live_page_and_touchscreen_of_a_delivery_answered_in_the_browser(browser, repo, tmp_path):
    trace_file = tmp_path / "live.jsonl"
    # --interactive: the person here answers for the people asked; --pace: slow enough to watch
    bwi = Bwi(repo, "run", "missions/delivery.yaml", "--interactive", "--view", "--port", "0", "--pace", "10",
              "--trace", str(trace_file))
    try:
        url = bwi.url()
        live, live_errors = watched(browser, url)
        screen, screen_errors = watched(browser, url.rstrip("/") + "/screen/bwibot")
        screen.wait_for_selector("#question:not([hidden])", timeout=WAIT_MS)  # the world waits for the answer
        assert "Hello alice, I have your coffee" in screen.inner_text("#asked")
        assert screen.locator("#choices button").all_inner_texts() == ["yes", "no"]
        live.wait_for_function("window.bwiView.state && window.bwiView.state.tick > 300", timeout=WAIT_MS)
        nodes = live.locator("#tree g.node")
        header = [n["path"] for n in live.evaluate("window.bwiView.scene.tree")]
        assert sorted(nodes.nth(i).get_attribute("data-path") for i in range(nodes.count())) == sorted(header)
        positions = {tuple(f["robots"]["bwibot"]) for f in live.evaluate("window.bwiView.frames")}
        assert len(positions) >= 3, "the robot did not move on the map"
        assert live.get_attribute('#tree g.node[data-path="deliver/parallel/sequence/execute_plan"]', "class") == \
            "node st-RUNNING active"
        live.click('#tree g.node[data-path="deliver/parallel/sequence/execute_plan"] rect')
        assert "served(alice,coffee)" in live.inner_text("#details")  # its goal port, on click
        live.click('#tree g.node[data-path="deliver/parallel/sequence"] circle.toggle')  # fold the sequence ...
        # left: the root, its parallel, the folded sequence, and mind_people's four nodes beside it
        assert live.locator("#tree g.node").count() == 7
        live.click('#tree g.node[data-path="deliver/parallel/sequence"] circle.toggle')  # ... and open it again
        assert live.locator("#tree g.node").count() == len(header)
        assert "approach(d1_lab)" in live.inner_text("#plan")
        screenshot(live, tmp_path, "view-live.png")
        screenshot(screen, tmp_path, "view-screen.png")
        screen.click("#choices button[data-choice=yes]")
        assert bwi.finish() == 0  # the mission went on with the answer and succeeded
        live.wait_for_function("window.bwiView.state.status.deliver === 'SUCCESS'", timeout=WAIT_MS)
        drawn = [(f["tick"], f["status"]) for f in live.evaluate("window.bwiView.frames")]
        assert [tick for tick, _ in drawn] == sorted(tick for tick, _ in drawn)
        colours = [status["deliver/parallel/sequence/say_2"] for _, status in drawn]
        assert colours[0] == "INVALID" and colours[-1] == "SUCCESS", "node colours did not change as ticks went"
        assert live.get_attribute('#tree g.node[data-path="deliver"]', "class") == "node st-SUCCESS"
        assert not live_errors and not screen_errors
    finally:
        bwi.stop()
    trace = Trace.load(trace_file)
    said = [e for _, e in trace.events("person")]
    assert [(e["person"], e["says"]) for e in said] == [("alice", "yes")] and trace.outcome == "succeeded"
    assert "mission delivery succeeded" in "".join(bwi.output)


def failed(record: dict) -> bool:
    """A tick where something failed: a node, an action of the plan, navigation, the mission."""
    return "FAILURE" in record.get("status", {}).values() or any(
        e.get("event") == "failed" and e["kind"] in ("action", "nav") or e.get("to") in ("failed", "aborted")
        for e in record.get("events", ()))


def test_a_replay_shows_at_tick_n_the_statuses_the_trace_records(browser, repo, tmp_path, monkeypatch, capsys):
    trace_file = tmp_path / "run.jsonl"
    # alice says no the first time: the hand-over fails, the robot replans and asks again
    monkeypatch.setattr("sys.stdin", io.StringIO("no\nyes\n"))
    assert main(["run", "delivery", "--interactive", "--trace", str(trace_file), "--quiet"]) == 0
    trace = Trace.load(trace_file)
    plans = [t for t, e in trace.events("planner") if e["call"] == "plan"]
    assert [t for t, _ in trace.events("replan")] == plans[1:]  # the executor's replans are those plans
    failures = [r["tick"] for r in trace.records if failed(r)]
    assert len(plans) >= 2 and failures
    bwi = Bwi(repo, "view", "--replay", str(trace_file), "--port", "0")
    try:
        page, errors = watched(browser, bwi.url())
        page.wait_for_function("window.bwiView.records.length > 0", timeout=WAIT_MS)
        assert page.get_attribute("#timeline", "max") == str(trace.last_tick)
        for tick in (0, 1, 57, 250, trace.last_tick):
            page.fill("#timeline", str(tick))
            shown = page.evaluate("Object.fromEntries([...document.querySelectorAll('#tree g.node')]"
                                  ".map(g => [g.dataset.path, g.dataset.status]))")
            assert shown == trace.statuses(tick), f"tick {tick}"
            assert page.inner_text("#tick") == str(tick)
            pose = trace.records[tick].get("poses", {}).get("bwibot")
            if pose is not None:
                assert page.evaluate("window.bwiView.state.poses.bwibot") == pose
        page.click("#next-tick")
        assert page.inner_text("#tick") == str(trace.last_tick)  # no tick after the last
        page.fill("#timeline", "0")
        page.click("#next-failure")
        assert page.inner_text("#tick") == str(failures[0])
        assert any(e["event"].get("event") == "failed" for e in page.evaluate("window.bwiView.state.events"))
        page.fill("#timeline", "0")
        page.click("#next-replan")
        assert page.inner_text("#tick") == str(plans[1])
        page.fill("#timeline", "0")
        page.click("#play")
        page.wait_for_function("window.bwiView.tick > 5", timeout=WAIT_MS)
        page.click("#play")  # pause
        assert page.inner_text("#play") == "play" and not errors
        screenshot(page, tmp_path, "view-replay.png")
    finally:
        assert bwi.finish(interrupt=True) == 0
        bwi.stop()


def test_the_touchscreen_is_the_screen_of_a_robot_over_ros(browser, repo, tmp_path):
    from tests.ros_support import ros_or_skip, serve, start_master, stop

    ros_or_skip()
    master = start_master(tmp_path)
    robot = serve(master, "delivery", "--rate", "4")
    mission = tmp_path / "screen_only.yaml"  # the robot side offers no dialog: this computer is its screen
    no_dialog = "building: default\nhal: {backend: ros, ros: {topics: {dialog_answer: no_dialog/answer}}}"
    mission.write_text((repo / "missions" / "delivery.yaml").read_text().replace("building: default", no_dialog)
                       .replace("../trees/deliver.yaml", str(repo / "trees" / "deliver.yaml")))
    trace_file = tmp_path / "ros.jsonl"
    bwi = Bwi(repo, "run", str(mission), "--view", "--port", "0", "--trace", str(trace_file), env=master.env)
    try:
        screen, errors = watched(browser, bwi.url().rstrip("/") + "/screen/bwibot")
        screen.wait_for_selector("#question:not([hidden])", timeout=WAIT_MS)
        assert screen.inner_text("#asked") == "Hello alice, I have your coffee. Please take it and say yes."
        assert screen.inner_text("#note") == ""  # a question for the person here, not the simulated people
        screen.fill("#typed", "yes")
        screen.press("#typed", "Enter")  # the keyboard, this time
        assert bwi.finish() == 0, "".join(bwi.output)
        assert not errors
    finally:
        bwi.stop()
        stop(robot)
        master.stop()
    trace = Trace.load(trace_file)
    assert [(e["person"], e["says"]) for _, e in trace.events("person")] == [("terminal", "yes")]
    assert trace.outcome == "succeeded" and trace.header["hal"] == "ros"


def test_the_touchscreen_shows_the_picture_the_robot_shows(browser, repo, tmp_path):
    import cv2
    import numpy as np

    from app.run.runner import Runner
    from app.testing import tree_mission

    picture, trace_file = tmp_path / "map.png", tmp_path / "shown.jsonl"
    cv2.imwrite(str(picture), np.full((30, 40, 3), (40, 160, 40), np.uint8))
    tree = f"root:\n  show: {{text: Here is the way to the lab, image: '{picture}'}}\n"
    with open(trace_file, "w") as stream:
        Runner(tree_mission(tree), trace_stream=stream).run()
    bwi = Bwi(repo, "view", "--replay", str(trace_file), "--port", "0")
    try:
        screen, errors = watched(browser, bwi.url().rstrip("/") + "/screen/bwibot")
        screen.wait_for_function("document.getElementById('picture').naturalWidth === 40", timeout=WAIT_MS)
        assert screen.inner_text("#said") == "Here is the way to the lab" and not errors
    finally:
        assert bwi.finish(interrupt=True) == 0
        bwi.stop()


def test_the_fleet_page_shows_every_robot_of_a_shared_world(browser, repo, tmp_path):
    """`bwi fleet sim --view` with a real broker and coordinator: three robots in one world, two of
    them delivering, all drawn on the one page as they move."""
    from app.fleet.broker import start_broker
    from app.fleet.launch import start as start_fleet

    robots = ["r1", "r2", "r3"]
    broker = start_broker(tmp_path / "fleet", robots)
    credentials = str(broker.folder / "credentials.json")
    coordinator = start_fleet("serve", "--credentials", credentials, "--sim-time")
    bwi = Bwi(repo, "fleet", "sim", "--robots", "3", "--view", "--port", "0", "--pace", "10",
              "--credentials", credentials)
    try:
        page, errors = watched(browser, bwi.url())
        for task, person in (("v1", "alice"), ("v2", "carol")):
            done = subprocess.run([sys.executable, "-m", "app", "fleet", "submit", "delivery", "--set",
                                   f"person={person}", "--task", task, "--credentials", credentials], cwd=repo,
                                  capture_output=True, text=True, timeout=120)
            assert done.returncode == 0, done.stderr
        # until two robots have moved on the page (the second task is auctioned after the first, in wall time)
        page.wait_for_function("""() => {
            const frames = (window.bwiView && window.bwiView.frames) || [], seen = {};
            for (const frame of frames)
                for (const [name, at] of Object.entries(frame.robots || {}))
                    (seen[name] = seen[name] || new Set()).add(at.join(","));
            return Object.values(seen).filter(places => places.size > 1).length >= 2;
        }""", timeout=WAIT_MS)
        frames = page.evaluate("window.bwiView.frames")
        assert set(robots) <= set(frames[-1]["robots"])  # every robot is drawn
        moved = {name for name in robots if len({tuple(f["robots"][name]) for f in frames if name in f["robots"]}) > 1}
        assert len(moved) >= 2  # the two delivering ones move on the page
        assert page.evaluate("window.bwiView.scene.tree") == [] and not errors  # the world's trace has no tree
        assert page.text_content("#doors-source") == "as they are"  # the world's doors, not a robot's beliefs
        # each delivering robot's tree under its name, coloured as its mission runs; its plan; events in words
        page.wait_for_function("""() => {
            const ran = new Set(window.bwiView.frames.flatMap(
                f => ['r1', 'r2', 'r3'].filter(r => f.status[r] === 'RUNNING')));
            return ran.size >= 2 && document.querySelectorAll('#plan li.robot').length >= 2;
        }""", timeout=WAIT_MS)
        trees = page.evaluate("window.bwiView.state.trees")
        assert len(trees) >= 2
        for robot, nodes in trees.items():
            drawn = page.eval_on_selector_all(f'#tree g.node[data-path^="{robot}/"]',
                                              "gs => gs.map(g => g.dataset.path)")
            assert sorted(drawn) == sorted(f"{robot}/{n['path']}" for n in nodes)
            assert page.get_attribute(f'#tree g.node[data-path="{robot}"]', "data-status") in ("RUNNING", "SUCCESS")
        page.click(f'#tree g.node[data-path="{robot}/deliver/parallel/sequence/execute_plan"] rect')
        assert "goal" in page.inner_text("#details")  # its ports, as a mission's page shows them
        plan = page.inner_text("#plan")
        assert all(f"{robot}: goal served(" in plan for robot in trees) and "approach(" in plan
        assert page.inner_text("#goal") == ""  # "no plan yet" no more
        events = page.eval_on_selector_all("#events li", "items => items.map(li => li.textContent)")
        assert any(": plan for served(" in line for line in events), events[-20:]
        assert not [line for line in events if "{" in line or '":' in line], "raw JSON in the events"
        screenshot(page, tmp_path, "view-fleet.png")
    finally:
        bwi.stop()
        coordinator.stop()
        broker.stop()
