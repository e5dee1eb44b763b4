"""A fleet as a user runs it, each part its own process: a real Mosquitto on a free loopback port,
`bwi fleet serve`, three `bwi fleet robot`s on the default building, tasks given with `bwi fleet
submit`. Nine deliveries are all done, each once; a robot killed (SIGKILL) in the middle of a task
is marked offline by its last will and another robot does the task, once."""

import signal
import subprocess
import sys

import pytest

from app.fleet import contract as c
from app.fleet.board import Board
from app.fleet.broker import start_broker
from app.fleet.launch import start
from app.fleet.link import Link
from tests.conftest import REPO

pytestmark = pytest.mark.needs("mosquitto")
ROBOTS = ("r1", "r2", "r3")
PEOPLE = ("alice", "bob", "carol", "eve")
WAIT = 300.0  # seconds for the whole fleet to be done on a slow machine: a deadline, not a sleep


def output(fleet_processes) -> str:
    return "\n".join(f"--- {' '.join(p.process.args[3:5])}\n" + "".join(p.output[-20:]) for p in fleet_processes)


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fleet")
    broker = start_broker(folder / "broker", list(ROBOTS))
    credentials = str(broker.folder / "credentials.json")
    coordinator = start("serve", "--credentials", credentials)
    robots = {name: start("robot", "--name", name, "--credentials", credentials) for name in ROBOTS}
    watcher = Link(broker.address, "watch", broker.credentials()["users"]["watch"],
                   [c.topic("tasks"), f"{c.PREFIX}/+/connection"]).connect()
    yield broker, credentials, robots, watcher
    watcher.close()
    for started in [*robots.values(), coordinator]:
        started.stop()
    broker.stop()


def submit(credentials: str, task: str, person: str, item: str = "coffee") -> None:
    done = subprocess.run([sys.executable, "-m", "app", "fleet", "submit", "delivery", "--set", f"person={person}",
                           "--set", f"item={item}", "--task", task, "--credentials", credentials], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == task, done.stderr


def board_until(fleet, holds) -> dict[str, dict]:
    """The board's tasks by name, once `holds(tasks)`: each board message is taken as it comes."""
    broker, credentials, robots, watcher = fleet
    while True:
        message = watcher.take(WAIT)
        assert message is not None, f"the fleet stopped moving:\n{output(robots.values())}"
        if message.kind == "tasks":
            tasks = {t["task"]: t for t in message.body["tasks"]}
            if holds(tasks):
                return tasks


def test_three_robots_deliver_six_tasks_each_once(fleet):
    broker, credentials, robots, watcher = fleet
    names = [f"d{i}" for i in range(1, 7)]  # each item twice, each person at least once
    for i, task in enumerate(names):
        submit(credentials, task, PEOPLE[i % len(PEOPLE)], ("coffee", "tea", "soda")[i % 3])
    board = board_until(fleet, lambda tasks: all(tasks.get(t, {}).get("status") in ("done", "failed")
                                                   for t in names))
    assert {t: board[t]["status"] for t in names} == {t: "done" for t in names}, board
    assert {board[t]["robot"] for t in names} == set(ROBOTS)  # the auction spread them over the fleet
    journal = Board(broker.folder / "board.sqlite")
    for task in names:
        assert [s for s, _, _ in journal.history(task)].count("done") == 1
    journal.close()


def test_a_robot_killed_mid_task_loses_it_to_another_which_delivers_it_once(fleet):
    broker, credentials, robots, watcher = fleet
    # The kill must land while the task runs. The robots run unpaced, and on a loaded machine the board's
    # "running" may be read after the victim has delivered: then (its history says so: nothing was orphaned)
    # the next task is tried on a robot still alive, one of the two left doing it after the kill.
    for attempt, task in enumerate(("k1", "k2")):
        submit(credentials, task, "carol")  # upstairs: the longest delivery
        running = board_until(fleet, lambda tasks: tasks.get(task, {}).get("status") == "running")
        victim = running[task]["robot"]
        robots[victim].process.send_signal(signal.SIGKILL)
        robots[victim].process.wait()
        board = board_until(fleet, lambda tasks: tasks[task]["status"] in ("done", "failed"))
        journal = Board(broker.folder / "board.sqlite")
        history = journal.history(task)
        journal.close()
        if ("queued", None, f"{victim} went offline") in history or attempt == 1:
            break
        assert history[-1][:2] == ("done", victim), history  # it had delivered before the kill came
    assert board[task]["status"] == "done" and board[task]["robot"] not in (victim, None)
    assert ("queued", None, f"{victim} went offline") in history
    assert [s for s, _, _ in history].count("done") == 1 and [s for s, _, _ in history].count("running") == 2
