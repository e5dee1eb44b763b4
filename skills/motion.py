"""Velocity-level motion skills: drive a distance, turn an angle, stop. Closed on odometry."""

from __future__ import annotations

import math

from py_trees.common import Status

from hal.interfaces import Pose2D, Velocity, wrap_angle
from skills.base import Skill
from skills.ports import PortInformation

PROGRESS = 0.01  # metres: less than this in `stalled` seconds is no progress


class Drive(Skill, tag="drive"):
    """Drive straight for `distance` metres (negative: backwards), measured by odometry; FAILURE when
    it makes no progress for `stalled` seconds (something in the way)."""

    INPUT_PORTS = {
        "distance": PortInformation(float, description="metres to travel"),
        "speed": PortInformation(float, default_value=0.5, description="cruise speed, m/s"),
        "tolerance": PortInformation(float, default_value=0.01, description="metres"),
        "stalled": PortInformation(float, default_value=3.0, description="seconds without progress before failing"),
    }
    OUTPUT_PORTS = {"travelled": PortInformation(float, default_value=0.0, description="metres so far")}

    def initialise(self) -> None:
        self._start: Pose2D = self.context.require_robot("drive").base.odometry().pose
        self._progress = (0.0, self.context.clock.now())  # (furthest so far, when it got there)

    def update(self) -> Status:
        base = self.context.require_robot("drive").base
        distance = self.get_input("distance")
        travelled = self._start.distance_to(base.odometry().pose)
        self._set_output("travelled", travelled)
        remaining = abs(distance) - travelled
        if remaining <= self.get_input("tolerance"):
            base.stop()
            return Status.SUCCESS
        now = self.context.clock.now()
        if travelled >= self._progress[0] + PROGRESS:
            self._progress = (travelled, now)
        elif now - self._progress[1] >= self.get_input("stalled"):
            base.stop()
            self.feedback_message = (f"no progress for {self.get_input('stalled'):g} s after {travelled:.2f} of "
                                     f"{abs(distance):g} m: something is in the way")
            self.emit("failed", reason=self.feedback_message)
            return Status.FAILURE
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
