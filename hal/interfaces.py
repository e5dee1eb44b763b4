"""Robot interfaces (Protocols) and the plain dataclasses that cross them.

A backend (simulation or real robot) implements `Robot`. Skills only ever see these
types, never pybullet or ROS. Ground truth of a simulated world is not reachable from here:
`Base.odometry()` is what the robot's wheels report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True)
class Pose2D:
    """A pose on one floor: metres and radians in the floor's map frame."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    floor: str = ""

    def distance_to(self, other: "Pose2D") -> float:
        return math.hypot(other.x - self.x, other.y - self.y)


@dataclass(frozen=True)
class Velocity:
    """A velocity command or reading: linear (m/s, forward) and angular (rad/s, counter-clockwise)."""

    linear: float = 0.0
    angular: float = 0.0


@dataclass(frozen=True)
class Odometry:
    """What the wheels report: the integrated pose and the current velocity."""

    pose: Pose2D
    velocity: Velocity
    stamp: float


class Base(Protocol):
    """Velocity-level control of a differential-drive base."""

    def set_velocity(self, command: Velocity) -> None: ...

    def odometry(self) -> Odometry: ...

    def stop(self) -> None:
        """Command zero velocity now."""
        ...


class Robot(Protocol):
    """One robot as a backend provides it. `step` advances the backend by dt seconds."""

    name: str
    base: Base

    def step(self, dt: float) -> None: ...

    def stop(self) -> None:
        """Bring the robot to a safe stop: zero velocity and cancel anything in progress."""
        ...

    def close(self) -> None: ...


def wrap_angle(angle: float) -> float:
    """Map an angle to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi
