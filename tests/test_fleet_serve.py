"""`bwi fleet serve` as a process on a real Mosquitto, with `bwi fleet submit` and `bwi fleet status`
as a user runs them. The robots' side of the contract is played here by the test, message by
message (tests/test_fleet_missions.py runs the real agents): payloads off the contract are dropped
and the coordinator goes on; a task submitted is called for, the lower bid is assigned it, its
reports move the board, and a coordinator killed and started again on its journal shows the same
board."""

import signal
import subprocess
import sys

import pytest

from app.fleet import contract as c
from app.fleet.broker import start_broker
from app.fleet.launch import Started, start
from app.fleet.link import Link
from tests.conftest import REPO

pytestmark = pytest.mark.needs("mosquitto")
WAIT = 30.0


@pytest.fixture
def broker(tmp_path):
    started = start_broker(tmp_path / "fleet", ["r1", "r2"])
    yield started
    started.stop()


def bwi(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", "fleet", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=120)


def coordinator(broker) -> Started:
    started = start("serve", "--credentials", str(broker.folder / "credentials.json"))
    assert started.output[0].startswith(f"coordinating through {broker.address}")
    return started


def robot(broker, name: str, hears: tuple[str, ...] | list[str] = ()) -> Link:
    link = Link(broker.address, name, broker.credentials()["users"][name], [c.topic("task", name), *hears]).connect()
    link.publish(c.topic("connection", name), c.write("connection", robot=name, state="online"), retain=True)
    return link


def test_a_task_submitted_is_auctioned_reported_and_kept_across_a_restart(broker):
    credentials = str(broker.folder / "credentials.json")
    serving = coordinator(broker)
    r1, r2 = robot(broker, "r1"), robot(broker, "r2")
    try:
        # what a broken or hostile robot might send: the coordinator logs it and goes on
        for junk in (b"{not json", b"[" * 70_000, c.write("connection", robot="r1", state="online")[:-1],
                     b'{"v": 1, "robot": "r2", "state": "offline"}'):
            r1.publish(c.topic("connection", "r1"), junk)
        submitted = bwi("submit", "delivery", "--set", "person=carol", "--task", "carol1", "--credentials",
                        credentials)
        assert submitted.returncode == 0 and submitted.stdout.strip() == "carol1", submitted.stderr
        for link, cost in ((r1, 80.0), (r2, 35.5)):
            call = link.take(WAIT)
            assert (call.body["order"], call.body["task"], call.body["params"]) == ("call", "carol1",
                                                                                   {"person": "carol"})
            link.publish(c.topic("bid", link.user), c.write("bid", robot=link.user, task="carol1", cost=cost))
        assign = r2.take(WAIT)
        assert (assign.body["order"], assign.body["mission"]) == ("assign", "delivery")
        assert r1.take(1.0) is None  # the higher bid gets nothing
        watcher = Link(broker.address, "submit", broker.credentials()["users"]["submit"], [c.topic("tasks")],
                       client_id="test-board").connect()
        for status in ("running", "done"):
            r2.publish(c.topic("report", "r2"), c.write("report", robot="r2", task="carol1", status=status))
        r2.close()
        while True:  # the coordinator has taken the reports in (on a busy machine it may take a while)
            message = watcher.take(WAIT)
            assert message is not None, "the board never showed carol1 done"
            if any(t["task"] == "carol1" and t["status"] == "done" for t in message.body["tasks"]):
                break
        watcher.close()
        serving.process.send_signal(signal.SIGKILL)  # killed, whatever it was doing
        assert serving.process.wait(WAIT) == -signal.SIGKILL
        serving = coordinator(broker)  # on the same journal
        board = bwi("status", "--credentials", credentials)
        assert board.returncode == 0
        (line,) = [row for row in board.stdout.splitlines() if row.startswith("carol1")]
        robots = {row.split()[0]: row.split()[1] for row in board.stdout.splitlines() if row[:3] in ("r1 ", "r2 ")}
        assert robots == {"r1": "online", "r2": "online"}  # their retained connections
        assert line.split()[:4] == ["carol1", "done", "r2", "delivery"] and "person=carol" in line
        again = bwi("submit", "delivery", "--task", "carol1", "--credentials", credentials)  # a name taken
        assert again.returncode == 2 and again.stdout == ""
        assert again.stderr == "bwi fleet submit: task 'carol1' is already on the board (done): give another --task\n"
    finally:
        r1.close()
        assert serving.stop() == 0


def test_a_task_that_would_not_load_is_refused_before_it_is_sent(broker, capsys):
    credentials = str(broker.folder / "credentials.json")
    refused = bwi("submit", "delivery", "--set", "persn=carol", "--credentials", credentials)
    assert refused.returncode == 2 and "persn" in refused.stderr
    nothing = bwi("status", "--credentials", str(broker.folder / "nowhere.json"))
    assert nothing.returncode == 2 and "nowhere.json: no such file" in nothing.stderr


def test_on_a_simulated_worlds_clock_the_coordinator_answers_round_by_round(broker):
    """`serve --sim-time`: a task is called for once the world's round is complete (every robot's clock),
    the call before the round's answer; the bid window is simulated seconds, however fast they go."""
    credentials = str(broker.folder / "credentials.json")
    serving = start("serve", "--credentials", credentials, "--sim-time")
    assert "on a simulated world's clock" in serving.output[0]
    r1, r2 = robot(broker, "r1", [c.topic("round")]), robot(broker, "r2", [c.topic("round")])
    watcher = Link(broker.address, "watch", broker.credentials()["users"]["watch"], [c.topic("tasks")]).connect()

    def end_round(number: int, at: float, *links: Link) -> None:
        for link in links:
            link.publish(c.topic("clock", link.user), c.write("clock", robot=link.user, round=number, time=at,
                                                              world=["r1", "r2"]))

    def heard(link: Link) -> tuple:
        message = link.take(WAIT)
        assert message is not None
        return (message.kind, message.body.get("order"), message.body.get("round"))

    try:
        submitted = bwi("submit", "delivery", "--set", "person=carol", "--task", "w1", "--credentials", credentials)
        assert submitted.returncode == 0, submitted.stderr
        end_round(0, 5.0, r1)
        assert r1.take(1.0) is None  # held: r2's clock of the round has not come
        end_round(0, 5.0, r2)
        assert [heard(r1), heard(r1)] == [("task", "call", None), ("round", None, 0)]
        assert [heard(r2), heard(r2)] == [("task", "call", None), ("round", None, 0)]
        r1.publish(c.topic("bid", "r1"), c.write("bid", robot="r1", task="w1", cost=80.0))
        end_round(1, 6.9, r1, r2)  # r2 has not bid: 1.9 s of the window gone
        assert heard(r1) == ("round", None, 1) and heard(r2) == ("round", None, 1)
        end_round(2, 7.0, r1, r2)  # BID_WINDOW (2 s) after the call: it closes, whoever has bid wins
        assert [heard(r1), heard(r1)] == [("task", "assign", None), ("round", None, 2)]
        task: dict = {}
        while task.get("status") != "assigned":
            message = watcher.take(WAIT)
            assert message is not None, "the board never showed w1 assigned"
            task = next((t for t in message.body["tasks"] if t["task"] == "w1"), {})
        assert task["robot"] == "r1" and task["submitted"] == 5.0  # on the world's clock
    finally:
        watcher.close()
        r1.close()
        r2.close()
        assert serving.stop() == 0
