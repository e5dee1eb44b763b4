"""Two robots in one simulated world (as `bwi fleet sim` has them) sent head-on through a corridor
one robot wide (tests/buildings/narrow.yaml), each running its plan with the traffic schedule over
the real Mosquitto, tick by tick on the simulated clock: the robot that asked second waits outside
until the first has come out, then goes; both arrive, and never are both in the corridor."""

import pytest

from app.fleet.agent import Agent
from app.fleet.board import Board
from app.fleet.broker import start_broker
from app.fleet.coordinator import Coordinator
from app.fleet.gate import Gate
from app.fleet.link import Link
from app.fleet.passage import Passage
from app.fleet.serve import LISTENS, send
from app.run.runner import Runner
from app.testing import tree_mission
from hal.interfaces import Pose2D
from hal.nav.floor_maps import FLEET_NAVIGATION
from hal.sim import SimBackend, SimConfig
from hal.sim.robot import OneRobot
from tests.conftest import REPO
from world.loader import load_building

pytestmark = pytest.mark.needs("mosquitto")
NARROW = str(REPO / "tests/buildings/narrow.yaml")
WAIT = 20.0  # seconds for a message to arrive (a slow machine); a queue wait, never a sleep
DT = 0.1
TICKS = 1200  # two minutes of simulated time
TREE = """
params:
  goal: {type: goal}
root:
  execute_plan: {goal: "${goal}"}
"""


class Counted:
    """A robot's link's publish, counted: the test relays exactly what was sent, every tick."""

    def __init__(self, link: Link):
        self.link, self.sent = link, 0

    def __call__(self, topic: str, payload: bytes) -> int:
        self.sent += 1
        return self.link.publish(topic, payload)


def test_two_robots_head_on_through_a_one_robot_corridor_both_arrive(tmp_path):
    building = load_building(NARROW)
    starts = {"r1": Pose2D(3.0, 6.4, 0.0, "1"), "r2": Pose2D(12.0, 6.4, 3.1416, "1")}
    goals = {"r1": "loc(east)", "r2": "loc(west)"}
    parking = {"r1": Pose2D(13.5, 2.0, 0.0, "1"), "r2": Pose2D(1.5, 2.0, 0.0, "1")}  # as `bwi fleet sim` parks
    broker = start_broker(tmp_path / "broker", list(starts))
    users = broker.credentials()["users"]
    backend = SimBackend(building, list(starts.items()), 0, lambda event: None,
                         SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    runners, links, counts, passages = {}, {}, {}, {}
    hub = Link(broker.address, "coordinator", users["coordinator"], LISTENS).connect()
    now = [0.0]  # the coordinator's clock: the world's simulated time
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), lambda: now[0])
    try:
        for name in starts:
            links[name] = Link(broker.address, name, users[name], Agent.listens(name), Agent.will(name)).connect()
            counts[name] = Counted(links[name])
            mission = tree_mission(TREE, {"goal": goals[name]}, building=NARROW, start=starts[name])
            runners[name] = Runner(mission, trace=False, backend=OneRobot(backend, name))
            passages[name] = Passage(name, counts[name], runners[name].clock.now)
            runners[name].context.traffic = Gate(building, passages[name])
        both_in, arrived = 0, {}
        for tick in range(TICKS):
            backend.step(DT)
            now[0] = round(now[0] + DT, 6)
            for name, runner in runners.items():
                if name not in arrived:
                    runner.tick()
                    if runner.lifecycle.finished:
                        arrived[name] = (tick, runner.result().outcome)
                        backend.robots[list(starts).index(name)].navigator.go_to(parking[name])  # out of the way
            relay(hub, coordinator, links, passages, counts)
            in_lane = [n for n, pose in backend.world.robot_poses.items()
                       if building.location_at(pose.x, pose.y, pose.floor) == "lane"]
            both_in += len(in_lane) == 2
            if len(arrived) == 2:
                break
        poses = backend.world.robot_poses
        assert {n: outcome for n, (_, outcome) in arrived.items()} == {"r1": "succeeded", "r2": "succeeded"}
        assert building.location_at(poses["r1"].x, poses["r1"].y, "1") == "east"
        assert building.location_at(poses["r2"].x, poses["r2"].y, "1") == "west"
        assert both_in == 0
        journal = coordinator.board.reservation_history("lane")
        assert journal[:2] == [("lane", "r1", "granted"), ("lane", "r2", "wait")]  # r2 asked second
        assert ("lane", "r2", "go") in journal  # brought forward once r1 was out
        assert arrived["r1"][0] < arrived["r2"][0]
    finally:
        for link in [hub, *links.values()]:
            link.close(linger=1.0)
        coordinator.board.close()
        backend.close()
        broker.stop()


def relay(hub, coordinator, links, passages, counts) -> None:
    """What the robots sent this tick to the coordinator, its answers (and its tick's) back to them."""
    expected = dict.fromkeys(links, 0)

    def out(outs):
        send(hub, outs)
        for o in outs:
            robot = o.topic.split("/")[2]
            if robot in expected:
                expected[robot] += 1

    for name, count in counts.items():
        for _ in range(count.sent):
            message = hub.take(WAIT)
            assert message is not None, "a robot's message never came"
            out(coordinator.heard(message))
        count.sent = 0
    out(coordinator.tick())
    for name, number in expected.items():
        for _ in range(number):
            message = links[name].take(WAIT)
            assert message is not None, f"an answer to {name} never came"
            passages[name].heard(message)
