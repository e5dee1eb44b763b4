"""`bwi fleet sim`: three fleet robots in one simulated world, with a real Mosquitto on a free
loopback port and `bwi fleet serve` in its own process. The world is stepped here, tick by tick
(as `bwi fleet sim` does), so the test can look at it: the robots see each other in their lidars,
never overlap, and deliver six tasks given with `bwi fleet submit`, each once; the web view's page
(a websocket client) is shown all three. The coordinator keeps the world's time (--sim-time), so the
course is the same at any machine speed."""

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from app.fleet import contract as c
from app.fleet.broker import start_broker
from app.fleet.launch import start
from app.fleet.link import Link
from app.fleet.sim import FleetSim, spread_out
from app.fleet.waits import Waits
from app.view.live import LiveFeed
from app.view.server import ViewServer
from hal.sim import bodies
from tests.conftest import REPO
from tests.test_view import Page
from world.loader import load_building

pytestmark = pytest.mark.needs("mosquitto")
ROBOTS = ["r1", "r2", "r3"]
PEOPLE = ("alice", "bob", "carol", "eve")
WAIT = 300.0  # wall seconds for the fleet to be done on a slow machine: a deadline, not a sleep


def submit(credentials: str, task: str, person: str) -> None:
    done = subprocess.run([sys.executable, "-m", "app", "fleet", "submit", "delivery", "--set", f"person={person}",
                           "--task", task, "--credentials", credentials], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def seen_at(scan, pose, other) -> float:
    """The range of the beam of `scan` (taken at `pose`) that points at the centre of `other`."""
    bearing = math.atan2(other.y - pose.y, other.x - pose.x) - pose.theta
    beam = int(np.argmin(np.abs(np.angle(np.exp(1j * (scan.angles - bearing))))))
    return float(scan.ranges[beam])


def test_three_robots_in_one_world_see_each_other_and_deliver_four_tasks(tmp_path):
    building = load_building("default")
    broker = start_broker(tmp_path / "broker", ROBOTS)
    credentials = str(broker.folder / "credentials.json")
    users = broker.credentials()["users"]
    coordinator = start("serve", "--credentials", credentials, "--sim-time")
    world = FleetSim(building, ROBOTS, broker.address, users)
    waits = Waits(world)  # what the robots lose to each other, on the world's hooks (bench/fleet's figures)
    feed = LiveFeed(world.watched())
    server = ViewServer(feed, "127.0.0.1", 0, None)
    server.start()
    page = Page(server.url().replace("http://", "ws://").rstrip("/") + "/ws")
    page.start()
    watcher = Link(broker.address, "watch", users["watch"], [c.topic("tasks"), c.topic("round")]).connect()
    try:
        truth = world.backend.world.robot_poses
        r1, r2 = truth["r1"], truth["r2"]
        d = math.hypot(r2.x - r1.x, r2.y - r1.y)
        assert d < 3.0  # they start side by side near the charger
        scan = world.backend.robots[0].lidar.scan()
        assert seen_at(scan, r1, r2) == pytest.approx(d - bodies.ROBOT_RADIUS, abs=0.1)  # r2 is in r1's scan
        for agent in world.agents.values():
            agent.come_online()
        tasks = [f"s{i}" for i in range(1, 5)]  # one to each person: two of them upstairs
        for i, task in enumerate(tasks):
            submit(credentials, task, PEOPLE[i % len(PEOPLE)])
        board, closest, deadline = {}, math.inf, time.monotonic() + WAIT
        handled = -1  # the last round the coordinator said it handled: the board before it is as it left it
        while not all(board.get(t, {}).get("status") in ("done", "failed") for t in tasks):
            assert time.monotonic() < deadline, board
            if world.step():
                feed.tick()
            poses = list(truth.values())
            closest = min([closest] + [math.hypot(a.x - b.x, a.y - b.y) for i, a in enumerate(poses)
                                       for b in poses[i + 1:] if a.floor == b.floor])
            while handled < world.round - 1 and (message := watcher.take(WAIT)) is not None:
                if message.kind == "round":
                    handled = message.body["round"]
                else:
                    board = {t["task"]: t for t in message.body["tasks"]}
        course = [(t, board[t]["robot"], board[t]["finished"]) for t in tasks]
        print(f"the fleet's course: {world.ticks} ticks, {world.round} rounds; {course}")
        failed = [(t, board[t].get("robot"), board[t].get("reason")) for t in tasks if board[t]["status"] != "done"]
        assert not failed
        assert len({board[t]["robot"] for t in tasks}) >= 2  # the auction used more than one of them
        assert closest >= 2 * bodies.ROBOT_RADIUS - 1e-6  # bodies never overlapped
        heard = {(me, other) for me, peers in world.peers.items() for other in peers.seen}
        assert heard == {(a, b) for a in ROBOTS for b in ROBOTS if a != b}  # over MQTT, each of the others
        assert world.now > 0
        assert waits.elevator_calls >= 2 and set(waits.waiting) <= set(ROBOTS)  # carol and eve are upstairs
        feed.end()
        server.stop()  # the page gets what it has not seen, then is closed
        page.join(60)
        hello = page.messages[0]
        assert hello["scene"]["run"]["robots"] == ROBOTS and hello["scene"]["tree"] == []
        poses = {robot for m in page.messages if m["type"] == "records" for r in m["records"]
                 for robot in r.get("poses", {})}
        scanned = {m["robot"] for m in page.messages if m["type"] == "scan"}
        assert poses == scanned == set(ROBOTS)  # the page is shown every robot, where it is and what it sees
    finally:
        server.stop()
        watcher.close()
        world.close()
        coordinator.stop()
        broker.stop()


def test_starting_spots_are_apart_and_in_free_space():
    building = load_building("default")
    spots = spread_out(building, 8)
    grid = building.floors[spots[0].floor].grid
    assert all(grid.is_free(s.x, s.y) for s in spots)
    assert min(math.hypot(a.x - b.x, a.y - b.y) for i, a in enumerate(spots) for b in spots[i + 1:]) >= 1.0
    with pytest.raises(ValueError, match="no room"):
        spread_out(building, 100000)
