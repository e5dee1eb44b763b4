"""Robots in one simulated world (as `bwi fleet sim` has them), each running its plan with the
traffic schedule over the real Mosquitto, tick by tick on the simulated clock: two sent head-on
through a corridor one robot wide (tests/buildings/lane.yaml) both arrive, the second waiting
outside until the first has come out, never both in it; with a wide hall beside (narrow.yaml), the
second goes round by it instead; two that need the same elevator ride it in turn, by reservation,
never both in the cab, the second coming up to the landing while the first rides."""

from dataclasses import dataclass, field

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
LANE = str(REPO / "tests/buildings/lane.yaml")  # two rooms, a corridor one robot wide between
NARROW = str(REPO / "tests/buildings/narrow.yaml")  # the same, and a wide hall too
WAIT = 20.0  # seconds for a message to arrive (a slow machine); a queue wait, never a sleep
DT = 0.1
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


@dataclass
class Run:
    arrived: dict = field(default_factory=dict)  # robot -> (tick, outcome)
    together: int = 0  # ticks with both robots in the watched location
    journal: list = field(default_factory=list)  # the coordinator's journal of reservations
    floors: dict = field(default_factory=dict)  # robot -> its floor at the end
    places: dict = field(default_factory=dict)  # robot -> its location at the end
    replans: dict = field(default_factory=dict)  # robot -> the plans it made again, in order


def run_fleet(folder, building_source: str, starts: dict, goals: dict, parking: dict, watched, ticks: int) -> Run:
    """The robots to their goals (then to their parking spots, out of the way, as `bwi fleet sim`
    parks them); `watched(location)`: whether a location is the one no two robots may be in at once."""
    building = load_building(building_source)
    broker = start_broker(folder / "broker", list(starts))
    users = broker.credentials()["users"]
    backend = SimBackend(building, list(starts.items()), 0, lambda event: None,
                         SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    now = [0.0]  # the coordinator's clock: the world's simulated time
    coordinator = Coordinator(Board(folder / "board.sqlite"), lambda: now[0])
    hub = Link(broker.address, "coordinator", users["coordinator"], LISTENS).connect()
    runners, links, counts, passages, run = {}, {}, {}, {}, Run()
    try:
        for name in starts:
            links[name] = Link(broker.address, name, users[name], Agent.listens(name), Agent.will(name)).connect()
            counts[name] = Counted(links[name])
            mission = tree_mission(TREE, {"goal": goals[name]}, building=building_source, start=starts[name])
            runners[name] = Runner(mission, trace=False, backend=OneRobot(backend, name))
            passages[name] = Passage(name, counts[name], runners[name].clock.now)
            runners[name].context.traffic = Gate(building, passages[name])
            run.replans[name] = []
            runners[name].watch(lambda event, n=name: run.replans[n].append(event["plan"])
                                if event.get("kind") == "replan" else None)
        navigators = {robot.name: robot.navigator for robot in backend.robots}
        for tick in range(ticks):
            backend.step(DT)
            now[0] = round(now[0] + DT, 6)
            for name, runner in runners.items():
                if name not in run.arrived:
                    runner.tick()
                    if runner.lifecycle.finished:
                        run.arrived[name] = (tick, runner.result().outcome)
                        navigators[name].go_to(parking[name])
            relay(hub, coordinator, links, passages, counts)
            poses = backend.world.robot_poses.values()
            run.together += sum(bool(watched(building.location_at(p.x, p.y, p.floor))) for p in poses) == 2
            if len(run.arrived) == len(starts):
                break
        run.journal = coordinator.board.reservation_history()
        for name, pose in backend.world.robot_poses.items():
            run.floors[name], run.places[name] = pose.floor, building.location_at(pose.x, pose.y, pose.floor)
        return run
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

    for count in counts.values():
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


def test_two_robots_head_on_through_a_one_robot_corridor_both_arrive(tmp_path):
    run = run_fleet(tmp_path, LANE, {"r1": Pose2D(3.0, 6.4, 0.0, "1"), "r2": Pose2D(12.0, 6.4, 3.1416, "1")},
                    {"r1": "loc(east)", "r2": "loc(west)"},
                    {"r1": Pose2D(13.5, 2.0, 0.0, "1"), "r2": Pose2D(1.5, 2.0, 0.0, "1")},
                    lambda location: location == "lane", 1200)
    assert {name: outcome for name, (_, outcome) in run.arrived.items()} == {"r1": "succeeded", "r2": "succeeded"}
    assert run.places == {"r1": "east", "r2": "west"} and run.together == 0
    lane = [(robot, what) for resource, robot, what in run.journal if resource == "lane"]
    assert lane[:2] == [("r1", "granted"), ("r2", "wait")]  # r2 asked second: its turn is after r1's
    assert ("r2", "go") in lane  # brought forward once r1 was out
    assert run.arrived["r1"][0] < run.arrived["r2"][0]


def test_two_robots_that_need_the_same_elevator_ride_it_in_turn(tmp_path):
    run = run_fleet(tmp_path, "default", {"r1": Pose2D(19.5, 7.5, 0.0, "2"), "r2": Pose2D(26.0, 7.5, 3.1416, "2")},
                    {"r1": "loc(l1_cor)", "r2": "loc(l1_cor)"},
                    {"r1": Pose2D(12.0, 7.5, 0.0, "1"), "r2": Pose2D(32.0, 7.5, 0.0, "1")},
                    lambda location: location in ("l1_elev_east", "l2_elev_east"), 2400)
    assert {name: outcome for name, (_, outcome) in run.arrived.items()} == {"r1": "succeeded", "r2": "succeeded"}
    assert run.floors == {"r1": "1", "r2": "1"} and run.together == 0
    lift = [(robot, what) for resource, robot, what in run.journal if resource == "elev_east"]
    assert lift[:2] == [("r1", "granted"), ("r2", "wait")]
    assert lift.index(("r1", "released")) < lift.index(("r2", "go"))  # its turn came when r1 was out
    # the landing is a turn of its own: r2 comes up to it and calls once r1 has gone into the cab, while
    # the car still carries r1 (before, r2 set off for the landing only when r1 was out downstairs)
    moves = [move for move in run.journal if move[0] in ("elev_east", "d2_elev_east")]
    landing = [(robot, what) for resource, robot, what in moves if resource == "d2_elev_east"]
    assert landing[0] == ("r1", "granted") and ("r2", "wait") in landing
    assert landing.index(("r1", "released")) < landing.index(("r2", "enter"))  # one robot on it at a time
    assert moves.index(("elev_east", "r1", "enter")) < moves.index(("d2_elev_east", "r1", "released"))
    assert moves.index(("d2_elev_east", "r2", "enter")) < moves.index(("elev_east", "r1", "released"))


def test_a_robot_told_to_wait_for_the_corridor_goes_round_by_the_hall(tmp_path):
    run = run_fleet(tmp_path, NARROW, {"r1": Pose2D(3.0, 6.4, 0.0, "1"), "r2": Pose2D(12.0, 6.4, 3.1416, "1")},
                    {"r1": "loc(east)", "r2": "loc(west)"},
                    {"r1": Pose2D(13.5, 6.0, 0.0, "1"), "r2": Pose2D(1.5, 6.0, 0.0, "1")},
                    lambda location: location == "lane", 1200)
    assert {name: outcome for name, (_, outcome) in run.arrived.items()} == {"r1": "succeeded", "r2": "succeeded"}
    assert run.places == {"r1": "east", "r2": "west"} and run.together == 0
    assert [(robot, what) for resource, robot, what in run.journal if resource == "lane"][:2] == \
        [("r1", "granted"), ("r2", "wait")]
    hall = [(robot, what) for resource, robot, what in run.journal if resource == "d_hall_east"]
    assert hall == []  # 1.6 m wide: no turns needed; r2 went that way (its plan, below)
    assert run.replans["r2"] and any("d_hall_east" in " ".join(plan) for plan in run.replans["r2"])
