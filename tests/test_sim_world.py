"""The simulated world: several robots with their own HAL, people on their routes, determinism."""

import math

import numpy as np

from hal.interfaces import Pose2D, Question, Velocity
from hal.sim import SimBackend, SimConfig
from hal.sim.people import PeopleConfig
from perception.doors import see_doors
from world.loader import load_building


def backend(robots, seed=0, events=None):
    return SimBackend(load_building("default"), robots, seed, (events if events is not None else []).append)


def step(b, seconds):
    for _ in range(int(round(seconds / 0.1))):
        b.step(0.1)


def test_robots_see_and_block_each_other():
    b = backend([("a", Pose2D(5.0, 7.5, 0.0, "1")), ("b", Pose2D(8.0, 7.5, math.pi, "1"))])
    a, other = b.robots
    ahead = int(np.argmin(np.abs(a.lidar.scan().angles)))
    assert abs(a.lidar.scan().ranges[ahead] - 2.7) < 0.1  # b's near side: 3 m minus its radius
    a.base.set_velocity(Velocity(0.5, 0.0))
    step(b, 8.0)
    assert a.base.bumped
    gap = b.world.robot_poses["b"].x - b.world.robot_poses["a"].x
    assert 0.6 <= gap < 0.7  # they touch, they do not overlap
    assert other.base.odometry().pose == Pose2D(0.0, 0.0, 0.0, "1")  # b felt nothing: it was not driving
    b.close()


def test_each_robot_has_its_own_devices():
    b = backend([("a", Pose2D(3.0, 7.5, 0.0, "1")), ("b", Pose2D(30.0, 7.5, 0.0, "1"))])
    a, other = b.robots
    for robot in b.robots:
        see_doors(robot, b.world.building)
    assert a.doors.state("d1_101") == "open" and other.doors.state("d1_101") == "unknown"
    assert other.doors.state("d1_104") == "open"
    a.base.set_velocity(Velocity(0.3, 0.0))
    step(b, 1.0)
    assert a.base.odometry().velocity.linear > 0 and other.base.odometry().velocity.linear == 0
    b.close()


def test_people_walk_their_routes_through_doors():
    b = backend([])
    dan = b.world.people["dan"]
    seen = set()
    for _ in range(600):
        b.step(0.1)
        seen.add(b.world.person_location("dan"))
    assert {"l2_cor", "l2_lab", "l2_210"} <= seen and dan.floor == "2"
    b.close()


def test_people_answer_where_their_office_neighbour_usually_is():
    events = []
    config = SimConfig(people=PeopleConfig(error_rate=0.0))
    b = SimBackend(load_building("default"), [("r", Pose2D(3.0, 11.0, 0.0, "1"))], 0, events.append, config)
    request = b.robots[0].screen.ask(Question("Where is bob?", "where_is", "bob"), 10.0)
    step(b, 3.0)
    assert request.result == "l1_110"
    said = [e for e in events if e["kind"] == "person"]
    assert said == [{"kind": "person", "person": "alice", "robot": "r", "says": "l1_110"}]
    b.close()


def test_same_seed_same_world():
    def run(seed):
        events = []
        b = backend([("a", Pose2D(5.0, 7.5, 0.0, "1"))], seed, events)
        b.robots[0].base.set_velocity(Velocity(0.5, 0.2))
        step(b, 5.0)
        scan, odom = b.robots[0].lidar.scan().ranges.copy(), b.robots[0].base.odometry()
        b.close()
        return scan, odom

    s1, o1 = run(1)
    s2, o2 = run(1)
    s3, o3 = run(2)
    assert np.array_equal(s1, s2) and o1 == o2
    assert not np.array_equal(s1, s3) and o1 != o3
