"""The simulated base: speed and acceleration limits, exact arcs, bumping, drifting odometry."""

import math

import numpy as np

from hal.interfaces import Pose2D, Velocity
from hal.sim.base import OdometryNoise, SimBase


class OpenFloor:
    """The world as the base sees it: where the robot is, and whether it may move there."""

    def __init__(self, start: Pose2D, wall_x: float = math.inf):
        self.pose, self.wall_x = start, wall_x

    def move(self, pose: Pose2D) -> bool:
        if pose.x + 0.3 > self.wall_x:
            return False
        self.pose = pose
        return True


def make_base(world: OpenFloor, events=None, noise=None) -> SimBase:
    return SimBase("r", lambda: world.pose, world.move, (events if events is not None else []).append,
                   np.random.default_rng(0), noise=noise)


def test_acceleration_and_speed_limits():
    events = []
    base = make_base(OpenFloor(Pose2D(0, 0, 0, "1")), events)
    base.set_velocity(Velocity(5.0, 0.0))
    assert events == [{"kind": "hal", "robot": "r", "command": "velocity", "linear": 0.75, "angular": 0.0}]
    base.step(0.1)
    assert math.isclose(base.odometry().velocity.linear, 0.1)  # 1 m/s^2
    for _ in range(20):
        base.step(0.1)
    assert base.odometry().velocity.linear == 0.75 and math.isclose(base.odometry().stamp, 2.1)


def test_a_full_circle_comes_back_exactly():
    world = OpenFloor(Pose2D(0, 0, 0, "1"))
    base = make_base(world, noise=OdometryNoise(0, 0, 0, 0))
    base.set_velocity(Velocity(0.5, 0.5))
    for _ in range(40):  # reach speed, then time one full turn
        base.step(0.01)
    start = world.pose
    for _ in range(int(round(2 * math.pi / 0.5 / 0.01))):
        base.step(0.01)
    assert math.hypot(world.pose.x - start.x, world.pose.y - start.y) < 0.01


def test_bumping_into_a_wall_stops_the_robot_where_it_was():
    world = OpenFloor(Pose2D(0, 0, 0, "1"), wall_x=1.0)
    base = make_base(world)
    base.set_velocity(Velocity(0.5, 0.0))
    for _ in range(50):
        base.step(0.1)
    assert base.bumped and 0.6 < world.pose.x <= 0.7 + 1e-9 and base.odometry().velocity.linear == 0.0


def test_odometry_drifts_from_the_truth_but_only_a_little():
    world = OpenFloor(Pose2D(5, 5, 0, "1"))
    base = make_base(world)
    base.set_velocity(Velocity(0.5, 0.0))
    for _ in range(200):  # about 10 m
        base.step(0.1)
    odom, truth = base.odometry().pose, world.pose
    travelled = truth.x - 5
    error = math.hypot(odom.x - travelled, odom.y)
    assert 0.0 < error < 0.5 and odom.theta != 0.0


def test_stop_commands_zero_once():
    events = []
    base = make_base(OpenFloor(Pose2D(0, 0, 0, "1")), events)
    base.stop()
    assert events == []  # already stopped: nothing new to send
    base.set_velocity(Velocity(0.2, 0.0))
    base.stop()
    assert [e["linear"] for e in events] == [0.2, 0.0]
