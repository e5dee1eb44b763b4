"""Velocity-level motion skills: drive a distance, turn an angle, stop. Closed on odometry."""

from __future__ import annotations

import math

from py_trees.common import Status

from hal.interfaces import Pose2D, Velocity, wrap_angle
from skills.base import Skill
from skills.ports import PortInformation


class Drive(Skill, tag="drive"):
    """Drive straight for `distance` metres (negative: backwards), measured by odometry."""

    INPUT_PORTS = {
        "distance": PortInformation(float, description="metres to travel"),
        "speed": PortInformation(float, default_value=0.5, description="cruise speed, m/s"),
        "tolerance": PortInformation(float, default_value=0.01, description="metres"),
    }
    OUTPUT_PORTS = {"travelled": PortInformation(float, default_value=0.0, description="metres so far")}

    def initialise(self) -> None:
        self._start: Pose2D = self.context.require_robot("drive").base.odometry().pose

    def update(self) -> Status:
        base = self.context.require_robot("drive").base
        distance = self.get_input("distance")
        travelled = self._start.distance_to(base.odometry().pose)
        self._set_output("travelled", travelled)
        remaining = abs(distance) - travelled
        if remaining <= self.get_input("tolerance"):
            base.stop()
            return Status.SUCCESS
        # Slow down near the goal so the base's deceleration limit can stop it in time.
        speed = min(self.get_input("speed"), max(0.05, math.sqrt(2 * 0.8 * remaining)))
        base.set_velocity(Velocity(math.copysign(speed, distance), 0.0))
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.base.stop()


class Turn(Skill, tag="turn"):
    """Turn on the spot by `degrees` (positive: counter-clockwise), measured by odometry."""

    INPUT_PORTS = {
        "degrees": PortInformation(float, description="angle to turn"),
        "speed": PortInformation(float, default_value=0.8, description="cruise rate, rad/s"),
        "tolerance": PortInformation(float, default_value=1.0, description="degrees"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def initialise(self) -> None:
        self._turned = 0.0
        self._last = self.context.require_robot("turn").base.odometry().pose.theta

    def update(self) -> Status:
        base = self.context.require_robot("turn").base
        theta = base.odometry().pose.theta
        self._turned += wrap_angle(theta - self._last)
        self._last = theta
        remaining = math.radians(self.get_input("degrees")) - self._turned
        if abs(remaining) <= math.radians(self.get_input("tolerance")):
            base.stop()
            return Status.SUCCESS
        rate = min(self.get_input("speed"), max(0.05, math.sqrt(2 * 1.6 * abs(remaining))))
        base.set_velocity(Velocity(0.0, math.copysign(rate, remaining)))
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.context.robot is not None:
            self.context.robot.base.stop()


class Stop(Skill, tag="stop"):
    """Command zero velocity, then SUCCESS once the base reports standing still."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        base = self.context.require_robot("stop").base
        base.stop()
        v = base.odometry().velocity
        return Status.SUCCESS if abs(v.linear) < 1e-3 and abs(v.angular) < 1e-3 else Status.RUNNING
