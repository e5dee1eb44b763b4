"""Robots in one simulated world making room for each other by the local give-way rules
(app.fleet.making_room), tick by tick: an idle robot standing in a corridor one robot wide
(tests/buildings/lane.yaml) steps aside, from what it heard of the other, for the busy robot whose
way it blocks, and the busy one gets through; and the coordinator's answer to a robot blocked before
its turn began (app.fleet.schedule) does not count it as in the resource."""

import math

from app.fleet import contract
from app.fleet.making_room import MakingRoom
from app.fleet.passage import Passage
from app.fleet.peers import Peers
from app.fleet.schedule import Schedule
from hal.interfaces import Pose2D
from hal.nav.floor_maps import FLEET_NAVIGATION
from hal.sim import SimBackend, SimConfig
from tests.conftest import REPO
from world.loader import load_building

LANE = REPO / "tests/buildings/lane.yaml"
DT = 0.1


def test_an_idle_robot_in_a_one_robot_corridor_steps_aside_for_a_busy_one_which_gets_through():
    building = load_building(LANE)
    backend = SimBackend(building, [("r1", Pose2D(5.0, 6.4, 0.0, "1")), ("r2", Pose2D(7.0, 6.4, 0.0, "1"))], 0,
                         lambda event: None, SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    try:
        navigators = {robot.name: robot.navigator for robot in backend.robots}
        peers = {name: Peers(name) for name in navigators}
        room = MakingRoom(building)
        busy = {"r1": True, "r2": False}
        request = navigators["r1"].go_to(Pose2D(12.0, 6.4, 0.0, "1"))
        closest, stepped_at = math.inf, None
        for tick in range(1200):
            backend.step(DT)
            now = (tick + 1) * DT
            for name, navigator in navigators.items():  # each robot's state, heard by the other every tick
                pose = navigator.pose()
                body = contract.read(contract.topic("state", name), contract.write(
                    "state", robot=name, time=now, busy=busy[name], blocked=navigator.blocked,
                    pose={"x": pose.x, "y": pose.y, "theta": pose.theta, "floor": pose.floor})).body
                for other in peers:
                    if other != name:
                        peers[other].heard(body, now)
            moved = room.tick(navigators, busy, peers, now)
            if moved and stepped_at is None:
                stepped_at = tick
                assert [(m.robot, m.to, m.by) for m in moved] == [("r2", "r1", "local")]
            a, b = backend.world.robot_poses["r1"], backend.world.robot_poses["r2"]
            closest = min(closest, math.hypot(a.x - b.x, a.y - b.y))
            if not request.pending:
                break
        assert stepped_at is not None and room.log[0].robot == "r2"  # the idle one made room, the busy one did not
        assert not request.pending and request.result is not None  # r1 got through to the east room
        here = backend.world.robot_poses["r1"]
        assert building.location_at(here.x, here.y, here.floor) == "east"
        assert closest >= 0.6  # never touching
    finally:
        backend.close()


def test_a_robot_blocked_before_its_turn_is_not_in_the_resource_and_hears_the_coordinators_answer(tmp_path):
    from app.fleet.board import Board

    now = [0.0]
    schedule = Schedule(Board(tmp_path / "board.sqlite"), lambda: now[0],
                        lambda topic, payload, retain=False: (topic, payload))
    sent: list[tuple[str, bytes]] = []
    passages = {name: Passage(name, lambda topic, payload: sent.append((topic, payload)), lambda: now[0])
                for name in ("r1", "r2")}

    def relay() -> None:
        """What the robots sent to the coordinator, its answers back to them (through the contract)."""
        for topic, payload in sent:
            for out_topic, out_payload in schedule.heard(contract.read(topic, payload)):
                robot = out_topic.split("/")[2]
                if robot in passages:
                    passages[robot].heard(contract.read(out_topic, out_payload))
        sent.clear()

    passages["r1"].ask("lane", 0.0, 10.0)
    relay()
    passages["r2"].ask("lane", 0.0, 10.0)
    relay()
    assert passages["r1"].turns["lane"].status == "granted" and passages["r2"].turns["lane"].status == "wait"
    passages["r1"].enter("lane", via="west")
    passages["r2"].enter("lane", via="east", blocked=True)  # blocked at the lane's east end, its turn to come
    relay()
    assert [r.inside for r in schedule.table.of("r2", "lane")] == [False]  # not in it by right
    assert passages["r2"].backing_off("lane")  # head-on with r1, which is in it: r2 backs off
    assert passages["r1"].turns["lane"].status == "granted"


def test_a_robot_blocked_by_a_person_at_a_doorway_steps_aside_for_them_and_then_gets_through():
    """dan walks out of the lab as a robot drives in (default building, floor 2). He yields to robots:
    he waits for it, turns back, and comes again, so a robot that only waits for the way to clear gives
    up. One that steps aside, off the line through him and itself (MakingRoom.for_people, from its lidar's
    tracks), lets him out and then drives in."""
    building = load_building("default")

    def drive(making_room: bool):
        events = []
        backend = SimBackend(building, [("r1", Pose2D(25.0, 6.5, math.pi / 2, "2"))], 0, events.append,
                             SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
        try:
            navigator, room, request = backend.robots[0].navigator, MakingRoom(building), None
            for tick in range(1200):
                dan = backend.people()["dan"]
                if request is None and dan[2] == "2" and dan[1] > 11.0:  # he is in the lab: in the robot goes
                    request = navigator.go_to(Pose2D(25.0, 10.8, math.pi / 2, "2"))
                backend.step(DT)
                if making_room:
                    room.tick({"r1": navigator}, {"r1": True}, {"r1": Peers("r1")}, (tick + 1) * DT)
                if request is not None and not request.pending:
                    break
            assert request is not None and not request.pending
            return request, room.log, [e for e in events if e.get("kind") == "nav"]
        finally:
            backend.close()

    request, _, nav = drive(making_room=False)
    assert request.result is None and "something in the way" in nav[-1]["reason"]  # it waited, then gave up
    request, log, nav = drive(making_room=True)
    assert request.result is not None  # it got into the lab
    (step,) = log
    assert (step.robot, step.to, step.by) == ("r1", "a person", "person")
    assert math.hypot(step.spot.x - 25.0, step.spot.y - 10.8) > 3.0  # out of the doorway, not nearer his way
    assert [e["event"] for e in nav].index("giving way") < len(nav) - 1
