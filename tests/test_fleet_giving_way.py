"""Giving way in a shared building from what robots publish (app.fleet.peers, app.fleet.giving_way),
tick by tick: a robot makes room for another by the pose that one's last state says, checked as the
contract checks it on receipt, not by where it really is; a silent robot's last pose spreads at the
fleet's top speed until it is near enough to be given way to, and is forgotten after FORGET s."""

import math

import pytest

from app.fleet import contract as c
from app.fleet.give_way_spot import away_from
from app.fleet.giving_way import HOLDER_NEAR, NEAR, Me, cabs, holders_to_make_room_for, to_make_room_for
from app.fleet.peers import FORGET, FRESH, SPEED, Peers
from hal.interfaces import Pose2D
from world.loader import load_building

DT = 0.1


def state(robot: str, x: float, busy: bool = True, blocked: bool = True, floor: str = "1") -> dict:
    """A state as another robot hears it: written and read back through the contract."""
    payload = c.write("state", robot=robot, time=0.0, pose={"x": x, "y": 7.5, "theta": 0.0, "floor": floor},
                      busy=busy, task="t1" if busy else None, node=None, blocked=blocked)
    return c.read(c.topic("state", robot), payload).body


def r1_at(x: float, busy: bool = False, blocked: bool = False) -> Me:
    return Me("r1", Pose2D(x, 7.5, 0.0, "1"), busy, blocked, away=False)


def test_a_silent_robot_is_given_way_from_its_last_published_pose_as_its_spread_grows():
    peers = Peers("r1")
    peers.heard(state("r2", 20.0), now=0.0)  # r2, busy and blocked, said it was at x=20, then nothing more
    me = r1_at(10.0)  # r2 has really come up behind r1 (x=10.5): nothing r1 heard says so
    first = None
    for tick in range(int(40 / DT)):
        now = round(tick * DT, 6)
        if to_make_room_for(me, peers, now) and first is None:
            first = now
        if now > FORGET:
            assert to_make_room_for(me, peers, now) == []  # silent that long: no longer waited on
    assert first == pytest.approx(FRESH + (10.0 - NEAR) / SPEED, abs=DT)  # 11.25 s: the disc reached r1
    assert peers.seen["r2"].pose.x == 20.0


def test_who_gives_way_is_decided_by_published_poses_and_flags():
    peers = Peers("r1")
    peers.heard(state("r2", 11.0, blocked=False), now=0.0)
    assert to_make_room_for(r1_at(10.0), peers, 0.5) == []  # near, but its way is clear
    peers.heard(state("r2", 11.0), now=1.0)
    assert [s.robot for s in to_make_room_for(r1_at(10.0), peers, 1.5)] == ["r2"]  # idle r1 makes room
    assert to_make_room_for(r1_at(10.0, busy=True), peers, 1.5) == []  # busy, its own way clear: it goes on
    assert to_make_room_for(r1_at(10.0, busy=True, blocked=True), peers, 1.5) == []  # r1 < r2: r2 steps aside
    assert to_make_room_for(Me("r1", Pose2D(10.0, 7.5, 0.0, "1"), False, False, away=True), peers, 1.5) == []
    # busy, but standing with nowhere to drive (waiting on a landing for the elevator): it makes room
    waiting = Me("r1", Pose2D(10.0, 7.5, 0.0, "1"), True, False, away=False, standing=True)
    assert [s.robot for s in to_make_room_for(waiting, peers, 1.5)] == ["r2"]
    peers.heard(state("r2", 11.0, busy=False), now=1.6)  # idle r2, its way out of a cab blocked
    assert [s.robot for s in to_make_room_for(r1_at(10.0), peers, 1.7)] == ["r2"]  # idle r1, way clear: it moves
    assert to_make_room_for(r1_at(10.0, blocked=True), peers, 1.7) == []  # both idle and blocked: r2 steps aside
    assert to_make_room_for(waiting, peers, 1.7) == []  # a busy robot does not make room for an idle one
    peers.heard(state("r2", 11.0, floor="2"), now=2.0)
    assert to_make_room_for(r1_at(10.0), peers, 2.5) == []  # on the other floor
    r3 = Peers("r3")
    r3.heard(state("r2", 11.0), now=0.0)
    standoff = Me("r3", Pose2D(10.0, 7.5, 0.0, "1"), True, True, away=False)
    assert [s.robot for s in to_make_room_for(standoff, r3, 0.5)] == ["r2"]  # r3 > r2: r3 steps aside
    r3.heard(state("r3", 0.0), now=0.0)
    assert "r3" not in r3.seen  # its own state is not another robot's


def test_a_robot_waiting_for_its_turn_makes_room_for_the_blocked_one_whose_turn_it_is_farther_off():
    # bench/traffic seed 2: r4 stood inside office 210's door for its turn at it, 2.7 m from r3, whose turn
    # it was and whose way out ended on the spot r4 stood on; r3 failed 3 times and gave up its errand
    peers = Peers("r4")
    peers.heard(state("r3", 12.7), now=0.0)
    peers.heard(state("r5", 12.0), now=0.0)
    waiting = Me("r4", Pose2D(10.0, 7.5, 0.0, "1"), True, False, away=False, standing=True)
    assert NEAR < 2.7 < HOLDER_NEAR  # r3 is out of the local rules' reach: r4 makes room only for r5 by them
    assert [s.robot for s in to_make_room_for(waiting, peers, 0.5)] == ["r5"]
    assert [s.robot for s in holders_to_make_room_for(waiting, peers, 0.5, {"r3"})] == ["r3"]
    assert holders_to_make_room_for(waiting, peers, 0.5, set()) == []  # waiting for nobody's turn
    away = Me("r4", Pose2D(10.0, 7.5, 0.0, "1"), True, False, away=True, standing=True)
    assert holders_to_make_room_for(away, peers, 0.5, {"r3"}) == []  # it is stepping aside already
    peers.heard(state("r3", 12.7, blocked=False), now=1.0)
    assert holders_to_make_room_for(waiting, peers, 1.5, {"r3"}) == []  # r3's way is clear
    peers.heard(state("r3", 10.0 + HOLDER_NEAR + 1.0), now=2.0)
    assert holders_to_make_room_for(waiting, peers, 2.0, {"r3"}) == []  # blocked, but far off


def test_those_in_an_elevator_cab_come_out_first_whatever_their_names():
    in_cab = cabs(load_building("default"))
    cab, landing = (22.5, 5.4), (22.55, 6.2)  # floor 2: the east cab, and just outside its door
    assert in_cab(Pose2D(*cab, 0.0, "2")) and not in_cab(Pose2D(*landing, 0.0, "2"))

    def heard(robot: str, where: tuple[float, float], busy: bool = True) -> Peers:
        peers = Peers("x")
        payload = c.write("state", robot=robot, time=0.0, pose={"x": where[0], "y": where[1], "theta": 0.0,
                                                                "floor": "2"},
                          busy=busy, task="t" if busy else None, node=None, blocked=True)
        peers.heard(c.read(c.topic("state", robot), payload).body, now=0.0)
        return peers

    boarding = Me("r2", Pose2D(*landing, 0.0, "2"), True, True, away=False)
    leaving = Me("r3", Pose2D(*cab, 0.0, "2"), True, True, away=False)
    # r2 boards, r3 comes out, both blocked: by name r3 would step aside, but it is in the cab: r2 does
    assert [s.robot for s in to_make_room_for(boarding, heard("r3", cab), 0.5, in_cab)] == ["r3"]
    assert to_make_room_for(leaving, heard("r2", landing), 0.5, in_cab) == []
    assert [s.robot for s in to_make_room_for(leaving, heard("r2", landing), 0.5)] == ["r2"]  # without cabs: names
    # in the cab, standing (riding) or idle, a robot does not step aside for one outside
    riding = Me("r1", Pose2D(*cab, 0.0, "2"), True, False, away=False, standing=True)
    idle = Me("r1", Pose2D(*cab, 0.0, "2"), False, False, away=False)
    assert to_make_room_for(riding, heard("r2", landing), 0.5, in_cab) == []
    assert to_make_room_for(idle, heard("r2", landing), 0.5, in_cab) == []


def test_a_robot_face_to_face_with_another_in_a_doorway_may_still_back_away_from_it():
    building = load_building("default")
    here, other = Pose2D(22.61, 6.13, -1.5, "2"), Pose2D(22.49, 5.53, 1.8, "2")  # in the lift's door, and its cab
    spot = away_from(building, here, other)
    assert spot is not None and spot.floor == "2"
    assert math.hypot(spot.x - other.x, spot.y - other.y) > math.hypot(here.x - other.x, here.y - other.y) + 1.0
    assert building.location_at(spot.x, spot.y, "2") == "l2_cor"  # out into the corridor, not into the cab


def test_an_idle_robot_waiting_in_a_doors_way_goes_off_it_and_one_elsewhere_stays():
    from app.fleet.give_way_spot import DOORWAY, off_doorway

    building = load_building("default")
    door = building.doors["d2_201"]
    at = door.approach["l2_cor"]
    spot = off_doorway(building, Pose2D(at.x, at.y + 0.2, 0.0, "2"))
    assert spot is not None and spot.floor == "2"
    assert all(math.hypot(spot.x - p.x, spot.y - p.y) > DOORWAY for p in door.approach.values())
    assert building.location_at(spot.x, spot.y, "2") is not None  # on the floor's map
    assert off_doorway(building, Pose2D(14.0, 7.5, 0.0, "2")) is None  # mid-corridor: in no door's way
