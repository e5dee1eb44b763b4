"""The simulated base follows commands within its speed and acceleration limits."""

import math

from hal.interfaces import Pose2D, Velocity
from hal.sim import SimRobot


def test_acceleration_and_speed_limits():
    events = []
    robot = SimRobot("r", Pose2D(), events.append)
    robot.base.set_velocity(Velocity(5.0, 0.0))
    assert events == [{"kind": "hal", "robot": "r", "command": "velocity", "linear": 0.75, "angular": 0.0}]
    robot.step(0.1)
    assert math.isclose(robot.base.odometry().velocity.linear, 0.1)  # 1 m/s^2
    for _ in range(20):
        robot.step(0.1)
    odom = robot.base.odometry()
    assert odom.velocity.linear == 0.75 and math.isclose(odom.stamp, 2.1)


def test_arc_is_integrated_exactly():
    robot = SimRobot("r", Pose2D(), lambda e: None)
    robot.base._velocity = Velocity(0.5, 0.5)  # start at speed to isolate the integration
    robot.base.set_velocity(Velocity(0.5, 0.5))
    for _ in range(int(2 * math.pi / 0.5 / 0.01)):
        robot.step(0.01)
    pose = robot.base.odometry().pose
    assert math.hypot(pose.x, pose.y) < 0.01  # a full circle of radius 1 m comes back


def test_stop_commands_zero_once():
    events = []
    robot = SimRobot("r", Pose2D(), events.append)
    robot.stop()
    assert events == []  # already stopped: nothing new to send
    robot.base.set_velocity(Velocity(0.2, 0.0))
    robot.stop()
    assert [e["linear"] for e in events] == [0.2, 0.0]
