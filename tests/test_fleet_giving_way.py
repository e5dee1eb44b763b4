"""Giving way in a shared building from what robots publish (app.fleet.peers, app.fleet.giving_way),
tick by tick: a robot makes room for another by the pose that one's last state says, checked as the
contract checks it on receipt, not by where it really is; a silent robot's last pose spreads at the
fleet's top speed until it is near enough to be given way to, and is forgotten after FORGET s."""

import pytest

from app.fleet import contract as c
from app.fleet.giving_way import NEAR, Me, to_make_room_for
from app.fleet.peers import FORGET, FRESH, SPEED, Peers
from hal.interfaces import Pose2D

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
    peers.heard(state("r2", 11.0, floor="2"), now=2.0)
    assert to_make_room_for(r1_at(10.0), peers, 2.5) == []  # on the other floor
    r3 = Peers("r3")
    r3.heard(state("r2", 11.0), now=0.0)
    standoff = Me("r3", Pose2D(10.0, 7.5, 0.0, "1"), True, True, away=False)
    assert [s.robot for s in to_make_room_for(standoff, r3, 0.5)] == ["r2"]  # r3 > r2: r3 steps aside
    r3.heard(state("r3", 0.0), now=0.0)
    assert "r3" not in r3.seen  # its own state is not another robot's
