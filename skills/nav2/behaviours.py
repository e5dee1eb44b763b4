"""Nav2's behaviour server on the robot's base: Spin, BackUp, DriveOnHeading and Wait, closed on
odometry and timed on the mission clock; and its costmap clearing on the robot's navigation.

As Nav2's behaviours do, a motion fails with TIMEOUT after `time_allowance` seconds and with
COLLISION_AHEAD when its lidar sees something within the distance still to go in the way it drives
(unless `disable_collision_checks`). Our navigation keeps one costmap for planning and control, so
Nav2's local and global clearing services both clear it.
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from hal.interfaces import Pose2D, Velocity, wrap_angle
from skills.nav2 import codes
from skills.nav2.base import Nav2Node, error_ports, server_ports
from skills.ports import PortInformation

ROBOT_RADIUS = 0.3  # metres, the BWIBot's (hal/nav's costmap default)
CONE = math.radians(30)  # beams either side of the way it drives that the collision check looks along


def motion_ports(distance: str, default: float, speed: str, speed_default: float) -> dict[str, PortInformation]:
    return {
        distance: PortInformation(float, default_value=default, description="metres (radians for a spin)"),
        speed: PortInformation(float, default_value=speed_default, description="m/s"),
        "time_allowance": PortInformation(float, default_value=10.0, description="seconds before TIMEOUT"),
        "disable_collision_checks": PortInformation(bool, default_value=False, description="drive blind"),
        **server_ports(),
    }


class Motion(Nav2Node):
    """Drive the base until `done`, failing on time or on something in the way."""

    BASE = 0  # the behaviour's error codes start here

    def initialise(self) -> None:
        base = self.context.require_robot(self.TAG).base
        self._start: Pose2D = base.odometry().pose
        self._turned, self._last = 0.0, self._start.theta
        self._began = self.context.clock.now()

    def command(self, pose: Pose2D) -> Velocity | None:
        """The velocity to send now, or None when the motion is done."""
        raise NotImplementedError

    def update(self) -> Status:
        base = self.context.require_robot(self.TAG).base
        pose = base.odometry().pose
        self._turned += wrap_angle(pose.theta - self._last)
        self._last = pose.theta
        command = self.command(pose)
        if command is None:
            base.stop()
            self.written()
            return Status.SUCCESS
        if self.context.clock.now() - self._began > self.get_input("time_allowance") + 1e-9:
            base.stop()
            return self.failed(self.BASE + codes.TIMEOUT, f"{self.TAG} took more than its "
                               f"{self.get_input('time_allowance'):g} s")
        if command.linear and not self.get_input("disable_collision_checks") and self.blocked(command.linear):
            base.stop()
            return self.failed(self.BASE + codes.COLLISION_AHEAD, f"{self.TAG}: something is in the way")
        base.set_velocity(command)
        return Status.RUNNING

    def blocked(self, linear: float) -> bool:
        scan = self.context.require_robot(self.TAG).lidar.scan()
        ahead = 0.0 if linear > 0 else math.pi
        off = np.abs(wrap_angle(scan.angles - ahead))
        near = scan.ranges[(off <= CONE) & np.isfinite(scan.ranges)]
        return bool(np.any(near < ROBOT_RADIUS + 0.1 + self.remaining()))

    def remaining(self) -> float:
        return 0.0

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.base.stop()


class Spin(Motion, tag="spin"):
    """Turn in place by `spin_dist` radians (positive: counter-clockwise), Nav2's Spin."""

    BASE = codes.SPIN
    INPUT_PORTS = {
        "spin_dist": PortInformation(float, default_value=1.57, description="radians to turn"),
        "time_allowance": PortInformation(float, default_value=10.0, description="seconds before TIMEOUT"),
        "is_recovery": PortInformation(bool, default_value=True, description="(counted as a recovery by Nav2)"),
        "disable_collision_checks": PortInformation(bool, default_value=False, description="(a turn in place)"),
        **server_ports(),
    }
    OUTPUT_PORTS = error_ports()

    def command(self, pose: Pose2D) -> Velocity | None:
        remaining = self.get_input("spin_dist") - self._turned
        if abs(remaining) <= math.radians(1.0):
            return None
        # Nav2's Spin: as fast as it can still stop in time, between 0.4 and 1.0 rad/s.
        rate = min(1.0, max(0.4, math.sqrt(2 * 1.6 * abs(remaining))))
        return Velocity(0.0, math.copysign(rate, remaining))


class Drive(Motion):
    """A straight drive of `distance` metres along the heading it started on."""

    def distance(self) -> float:
        raise NotImplementedError

    def speed(self) -> float:
        raise NotImplementedError

    def remaining(self) -> float:
        return max(abs(self.distance()) - self._start.distance_to(self.context.require_robot(self.TAG)
                                                                  .base.odometry().pose), 0.0)

    def command(self, pose: Pose2D) -> Velocity | None:
        left = abs(self.distance()) - self._start.distance_to(pose)
        if left <= 0.01:
            return None
        speed = min(abs(self.speed()), max(0.05, math.sqrt(2 * 0.8 * left)))
        return Velocity(math.copysign(speed, self.distance()), 0.0)


class BackUp(Drive, tag="back_up"):
    """Drive backwards `backup_dist` metres at `backup_speed` (Nav2's BackUp)."""

    BASE = codes.BACKUP
    INPUT_PORTS = motion_ports("backup_dist", 0.15, "backup_speed", 0.025)
    OUTPUT_PORTS = error_ports()

    def distance(self) -> float:
        return -abs(self.get_input("backup_dist"))

    def speed(self) -> float:
        return self.get_input("backup_speed")


class DriveOnHeading(Drive, tag="drive_on_heading"):
    """Drive `dist_to_travel` metres straight on at `speed` (both negative: backwards; Nav2's DriveOnHeading)."""

    BASE = codes.DRIVE_ON_HEADING
    INPUT_PORTS = motion_ports("dist_to_travel", 0.15, "speed", 0.025)
    OUTPUT_PORTS = error_ports()

    def update(self) -> Status:
        distance, speed = self.get_input("dist_to_travel"), self.get_input("speed")
        if distance * speed < 0:
            return self.failed(self.BASE + 4, "dist_to_travel and speed must have the same sign")
        return super().update()

    def distance(self) -> float:
        return self.get_input("dist_to_travel")

    def speed(self) -> float:
        return self.get_input("speed")


class Wait(Nav2Node, tag="nav2_wait"):
    """Stand still for `wait_duration` seconds of mission time (Nav2's Wait; read from XML as `Wait`)."""

    INPUT_PORTS = {"wait_duration": PortInformation(float, default_value=1.0, description="seconds"),
                   **server_ports()}
    OUTPUT_PORTS = error_ports()

    def initialise(self) -> None:
        self._until = self.context.clock.now() + self.get_input("wait_duration")
        self.context.require_robot(self.TAG).base.stop()

    def update(self) -> Status:
        if self.context.clock.now() < self._until - 1e-9:
            return Status.RUNNING
        self.written()
        return Status.SUCCESS


def clear_ports() -> dict[str, PortInformation]:
    return {"service_name": PortInformation(str, default_value="", description="Nav2's clearing service"),
            "server_timeout": PortInformation(int, required=False, description="ms to wait for the service"),
            "plugins": PortInformation(list, default_value=[], description="costmap layers (ours has one)")}


class Clearing(Nav2Node):
    """Forget what the robot's sensors marked on its costmap; FAILURE where its navigation cannot."""

    def around(self) -> float | None:
        return None

    def update(self) -> Status:
        planner = self.planning()
        if planner is None:
            self.feedback_message = "this robot's navigation offers no costmap clearing"
            self.emit("failed", reason=self.feedback_message)
            return Status.FAILURE
        cells = planner.clear_costmap(self.around())
        self.emit("cleared", cells=cells, service=self.get_input("service_name"))
        return Status.SUCCESS


class ClearEntireCostmap(Clearing, tag="clear_entire_costmap"):
    """Forget every obstacle marked on the robot's costmap (Nav2's ClearEntireCostmap)."""

    INPUT_PORTS = clear_ports()
    OUTPUT_PORTS: dict[str, PortInformation] = {}


class ClearCostmapAroundRobot(Clearing, tag="clear_costmap_around_robot"):
    """Forget the obstacles marked in a square of side `reset_distance` around the robot."""

    INPUT_PORTS = {"reset_distance": PortInformation(float, default_value=1.0, description="metres, the side"),
                   **clear_ports()}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def around(self) -> float | None:
        return self.get_input("reset_distance") / 2


class CancelControl(Nav2Node, tag="cancel_control"):
    """Cancel what the robot's controller is doing: its navigation's goal, and stop (Nav2's CancelControl)."""

    INPUT_PORTS = server_ports()
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        self.navigator().cancel()
        self.context.require_robot(self.TAG).base.stop()
        self.emit("cancelled", what="control")
        return Status.SUCCESS
