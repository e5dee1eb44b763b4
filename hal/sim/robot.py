"""A simulated differential-drive robot (the paper's low-fidelity model).

The base follows velocity commands within speed and acceleration limits and integrates its
pose exactly (unicycle model). Every change of command is reported as a `hal` event so the
trace shows what the tree asked of the robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from hal.interfaces import Odometry, Pose2D, Velocity, wrap_angle

Emit = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class DriveLimits:
    """Speed and acceleration limits of the base (BWIBot defaults)."""

    max_linear: float = 0.75
    max_angular: float = 1.0
    linear_accel: float = 1.0
    angular_accel: float = 2.0


def _approach(current: float, target: float, max_step: float) -> float:
    return current + max(-max_step, min(max_step, target - current))


class SimBase:
    """Velocity control and odometry of the simulated base."""

    def __init__(self, robot: str, start: Pose2D, limits: DriveLimits, emit: Emit):
        self._robot = robot
        self._pose = start
        self._velocity = Velocity()
        self._command = Velocity()
        self._limits = limits
        self._emit = emit
        self._stamp = 0.0

    def set_velocity(self, command: Velocity) -> None:
        lim = self._limits
        clipped = Velocity(
            max(-lim.max_linear, min(lim.max_linear, command.linear)),
            max(-lim.max_angular, min(lim.max_angular, command.angular)),
        )
        if clipped != self._command:
            self._emit({"kind": "hal", "robot": self._robot, "command": "velocity",
                        "linear": round(clipped.linear, 6), "angular": round(clipped.angular, 6)})
        self._command = clipped

    def stop(self) -> None:
        self.set_velocity(Velocity())

    def odometry(self) -> Odometry:
        return Odometry(self._pose, self._velocity, self._stamp)

    def step(self, dt: float) -> None:
        lim = self._limits
        v = _approach(self._velocity.linear, self._command.linear, lim.linear_accel * dt)
        w = _approach(self._velocity.angular, self._command.angular, lim.angular_accel * dt)
        p = self._pose
        if abs(w) < 1e-9:
            x = p.x + v * dt * math.cos(p.theta)
            y = p.y + v * dt * math.sin(p.theta)
        else:  # exact arc of the unicycle model
            x = p.x + v / w * (math.sin(p.theta + w * dt) - math.sin(p.theta))
            y = p.y - v / w * (math.cos(p.theta + w * dt) - math.cos(p.theta))
        self._pose = Pose2D(x, y, wrap_angle(p.theta + w * dt), p.floor)
        self._velocity = Velocity(v, w)
        self._stamp += dt


class SimRobot:
    """One simulated robot. The runner calls `step(dt)` once per tick before the tree ticks."""

    def __init__(self, name: str, start: Pose2D, emit: Emit, limits: DriveLimits | None = None):
        self.name = name
        self.base = SimBase(name, start, limits or DriveLimits(), emit)
        self._emit = emit

    def step(self, dt: float) -> None:
        self.base.step(dt)

    def stop(self) -> None:
        self.base.stop()

    def close(self) -> None:
        return None
