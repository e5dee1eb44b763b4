"""The attacks of issue 40 against the real Mosquitto, the real coordinator (`serve`) and a real robot
(`serve_robot`), each run in a thread of the test: every one of them worked on the fleet before it was
hardened (each test failed there), none works now.

1. Someone holding one member's password logs in with another member's client id: the broker used
   to close the victim's connection (and fire its last will: its task went to another robot).
2. A task submitted with the weakest role (`submit`) names a mission by a path, or a mission whose
   `modules:` run code: robots used to load it to bid (importing its code) and tell what they found
   (file paths) back in their bids and on the board.
6. Secrets on disk: the password file was written in plain text first, the credentials kept the mode
   of a file already there.
"""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Callable
from pathlib import Path

import pytest

from app.cli.sim import robot_at
from app.fleet import contract as c
from app.fleet.agent import serve_robot
from app.fleet.broker import write_config
from app.fleet.serve import serve
from hal.net import free_port
from tests.security.fleet_net import WAIT, Raw, raw, spied_broker, spy
from world.loader import load_building

pytestmark = pytest.mark.needs("mosquitto")


class Fleet:
    """A spied broker for r1 and r2, the coordinator and robot r1 (paced: `pace` x real time) running."""

    def __init__(self, folder: Path, pace: float = 0.0):
        self.broker, self.users = spied_broker(folder / "broker", ["r1", "r2"])
        self.spy = spy(self.broker, self.users)
        self.stop = threading.Event()
        self.errors: list[BaseException] = []
        start = robot_at("r1", load_building("default"), 1)[1]
        self.threads = [self._run(serve, self.broker.address, self.users["coordinator"], folder / "board.sqlite",
                                  self.stop),
                        self._run(serve_robot, "r1", self.broker.address, self.users["r1"], start, self.stop, pace)]
        self.until(lambda: self.last("bwi/v1/r1/connection", b"online"), "r1 never came online")
        # the coordinator's first board: it is subscribed, what is submitted from now on reaches it
        self.until(lambda: self.last(c.topic("tasks")), "the coordinator never published its board")

    def _run(self, target: Callable, *args) -> threading.Thread:
        def guarded() -> None:
            try:
                target(*args)
            except BaseException as exc:  # noqa: BLE001 - whatever stopped it is the test's finding
                self.errors.append(exc)

        thread = threading.Thread(target=guarded, daemon=True)
        thread.start()
        return thread

    def last(self, topic: str, contains: bytes = b"") -> bool:
        return any(m.topic == topic and contains in m.payload for m in self.spy.messages)

    def until(self, holds: Callable[[], bool], why: str) -> None:
        assert self.spy.wait(holds, WAIT * 3), why

    def submit(self, **body) -> None:
        """A task as anyone holding the submit password could send it: any JSON, no check on our side."""
        submitter = raw(self.broker, "submit", self.users["submit"])
        submitter.acked([submitter.publish(c.topic("submit"), json.dumps({"v": 1, **body}).encode())])
        submitter.close()

    def board(self) -> dict[str, dict]:
        boards = [m for m in self.spy.messages if m.topic == c.topic("tasks")]
        return {t["task"]: t for t in json.loads(boards[-1].payload)["tasks"]} if boards else {}

    def fleet_says(self) -> list[str]:
        """Every reason and mission name sent over the fleet: bids, reports, the board."""
        said = []
        for m in self.spy.messages:
            if m.topic.endswith(("/bid", "/report")):
                said.append(json.loads(m.payload).get("reason", ""))
            elif m.topic == c.topic("tasks"):
                said += [f"{t['mission']} {t.get('reason', '')}" for t in json.loads(m.payload)["tasks"]]
        return said

    def close(self) -> None:
        self.stop.set()
        for thread in self.threads:
            thread.join(WAIT)
        self.spy.close()
        self.broker.stop()


@pytest.fixture
def paced_fleet(tmp_path):
    fleet = Fleet(tmp_path, pace=1.0)  # its task runs at real time: still running when the attack comes
    yield fleet
    fleet.close()


@pytest.fixture
def fleet(tmp_path):
    fleet = Fleet(tmp_path)
    yield fleet
    fleet.close()


def test_no_password_takes_over_the_coordinator_or_a_robot_with_a_task(paced_fleet):
    fleet = paced_fleet
    fleet.submit(task="t1", mission="delivery", params={"person": "carol"})
    fleet.until(lambda: fleet.board().get("t1", {}).get("status") == "running", "t1 never ran")
    assert fleet.board()["t1"]["robot"] == "r1"
    attackers: list[Raw] = []
    for user, victim in (("submit", "coordinator"), ("r2", "coordinator"), ("submit", "r1"), ("r2", "r1")):
        attackers.append(raw(fleet.broker, user, fleet.users[user], client_id=victim))
        fleet.spy.settle()  # a will fired by this login would have come by now
    for attacker in attackers:
        attacker.close()
    fleet.spy.settle()
    log = (fleet.broker.folder / "mosquitto.log").read_text()
    thrown = [line for line in log.splitlines() if "already connected, closing old connection" in line
              and line.split()[2] in ("coordinator", "r1")]  # the broker's own word (attackers may throw each other)
    assert not thrown, log
    assert not fleet.last("bwi/v1/r1/connection", b"offline"), "r1's last will fired"
    assert fleet.board()["t1"]["status"] == "running" and fleet.board()["t1"]["robot"] == "r1"
    assert not fleet.errors


def test_a_task_never_makes_a_robot_import_code_or_tell_what_is_on_its_disk(fleet, tmp_path):
    marker = tmp_path / "imported"
    evil = tmp_path / "evil"
    evil.mkdir()
    (evil / "evil.py").write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    (evil / "evil.yaml").write_text("mission: evil\nmodules: [evil.py]\ntree: ../../trees/square.yaml\n")
    tasks = {"a1": str(evil / "evil.yaml"), "a2": os.path.relpath(evil / "evil.yaml"), "a3": "evil",
             "a4": "/etc/passwd", "a5": "../../../../../../etc/shadow.yaml"}
    for task, mission in tasks.items():
        fleet.submit(task=task, mission=mission)
    fleet.submit(task="a6", mission="delivery", params={"persn": "carol"})
    fleet.submit(task="last", mission="square")  # auctioned after the others: its bid means they were
    fleet.until(lambda: fleet.last("bwi/v1/r1/bid", b'"last"'), "r1 never bid for the last task")
    fleet.spy.settle()
    assert not marker.exists(), "a robot imported the code of a mission a task named"
    bids = {json.loads(m.payload)["task"]: json.loads(m.payload) for m in fleet.spy.messages
            if m.topic == "bwi/v1/r1/bid"}
    assert bids["a3"]["cost"] is None and bids["a3"]["reason"] == "no mission 'evil' in r1's catalogue"
    assert bids["a6"]["cost"] is None and "persn" in bids["a6"]["reason"]
    said = fleet.fleet_says()
    leaks = [s for s in said if "/" in s or ".yaml" in s or ".py" in s or "Traceback" in s or str(tmp_path) in s]
    assert not leaks, leaks
    assert not (set(tasks) - {"a3"}) & set(fleet.board()), "a task naming a path got on the board"
    assert not fleet.errors


def _mode(path: Path) -> int:
    return path.stat().st_mode & 0o777


def test_secrets_are_their_owner_s_only_from_the_first_byte(tmp_path):
    old = os.umask(0)  # whatever the umask of whoever runs bwi fleet up
    try:
        users = write_config(tmp_path / "fresh", ["r1"], free_port())
        assert _mode(tmp_path / "fresh") == 0o700
        for name in ("passwd", "credentials.json"):
            assert _mode(tmp_path / "fresh" / name) == 0o600, name
        folder = tmp_path / "again"  # a folder already there, its files world-readable, opened by someone
        folder.mkdir(mode=0o755)
        readers = {}
        for name in ("passwd", "credentials.json"):
            (folder / name).write_text("old\n")
            (folder / name).chmod(0o644)
            readers[name] = open(folder / name)
        users = write_config(folder, ["r1"], free_port())
        assert _mode(folder) == 0o700
        for name, reader in readers.items():
            assert _mode(folder / name) == 0o600, name
            reader.seek(0)
            assert reader.read() == "old\n", f"{name}: what was written reached a reader of the old file"
            reader.close()
        hashed = (folder / "passwd").read_text()
        assert not [user for user, password in users.items() if password in hashed]  # never in plain text
    finally:
        os.umask(old)
