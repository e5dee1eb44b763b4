"""The simulated base: velocity commands within limits, collisions with the world, drifting odometry.

The true pose is integrated exactly (unicycle model) and moved only where the robot's
cylinder does not collide; the odometry integrates the same motion with noise in the
odometry motion model's four parameters, so it drifts the way wheel odometry does.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hal.interfaces import DriveLimits, Odometry, Pose2D, Velocity, wrap_angle
from hal.odometry import motion_step

Emit = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class OdometryNoise:
    """Odometry motion model noise (Thrun et al., variance coefficients): rotation from rotation,
    rotation from translation, translation from translation, translation from rotation.
    The defaults drift about 2 degrees and 2 cm per 10 m driven at 10 Hz."""

    rot_rot: float = 0.01
    rot_trans: float = 0.002
    trans_trans: float = 0.005
    trans_rot: float = 0.002


def unicycle(p: Pose2D, v: float, w: float, dt: float) -> Pose2D:
    if abs(w) < 1e-9:
        return Pose2D(p.x + v * dt * math.cos(p.theta), p.y + v * dt * math.sin(p.theta), p.theta, p.floor)
    x = p.x + v / w * (math.sin(p.theta + w * dt) - math.sin(p.theta))
    y = p.y - v / w * (math.cos(p.theta + w * dt) - math.cos(p.theta))
    return Pose2D(x, y, wrap_angle(p.theta + w * dt), p.floor)


class SimBase:
    """Velocity control and odometry of one simulated robot.

    `true_pose()` reads the world's ground truth; `move(pose)` asks the world to put the robot
    there and says whether it could (False: something is in the way).
    """

    def __init__(self, robot: str, true_pose: Callable[[], Pose2D], move: Callable[[Pose2D], bool], emit: Emit,
                 rng: np.random.Generator, limits: DriveLimits | None = None, noise: OdometryNoise | None = None):
        self._robot = robot
        self.true_pose = true_pose
        self._move = move
        self._odom = Pose2D(0.0, 0.0, 0.0, true_pose().floor)  # odometry starts at its own origin
        self._velocity = Velocity()
        self._command = Velocity()
        self._limits = limits or DriveLimits()
        self._noise = noise or OdometryNoise()
        self._emit = emit
        self._rng = rng
        self._stamp = 0.0
        self.bumped = False
        self.slip = 0.0  # a fault (hal/sim/faults.py): this share of the motion the odometry counts does not happen

    def set_velocity(self, command: Velocity) -> None:
        clipped = self._limits.clip(command)
        if clipped != self._command:
            self._emit({"kind": "hal", "robot": self._robot, "command": "velocity",
                        "linear": round(clipped.linear, 6), "angular": round(clipped.angular, 6)})
        self._command = clipped

    def stop(self) -> None:
        self.set_velocity(Velocity())

    @property
    def noise(self) -> OdometryNoise:
        """The odometry motion model's noise its odometry drifts by."""
        return self._noise

    def odometry(self) -> Odometry:
        return Odometry(self._odom, self._velocity, self._stamp)

    def step(self, dt: float) -> None:
        ramped = self._limits.ramp(self._velocity, self._command, dt)
        v, w = ramped.linear, ramped.angular
        self._stamp += dt
        if v == 0.0 and w == 0.0:
            self._velocity = Velocity()
            return
        before = self.true_pose()
        counted = unicycle(before, v, w, dt)
        moved = unicycle(before, v * (1 - self.slip), w * (1 - self.slip), dt) if self.slip else counted
        if not self._move(moved):
            # Bumped: the robot stays where it was and stops, as a base does on its bumper.
            self.bumped = True
            self._velocity = Velocity()
            return
        self.bumped = False
        self._odometry_step(before, counted)
        self._velocity = Velocity(v, w)

    def _odometry_step(self, before: Pose2D, after: Pose2D) -> None:
        rot1, trans, rot2 = motion_step(before, after)
        n, r = self._noise, self._rng
        rot1 -= r.normal(0, math.sqrt(n.rot_rot * rot1 ** 2 + n.rot_trans * trans ** 2) + 1e-12)
        trans -= r.normal(0, math.sqrt(n.trans_trans * trans ** 2 + n.trans_rot * (rot1 ** 2 + rot2 ** 2)) + 1e-12)
        rot2 -= r.normal(0, math.sqrt(n.rot_rot * rot2 ** 2 + n.rot_trans * trans ** 2) + 1e-12)
        o = self._odom
        self._odom = Pose2D(o.x + trans * math.cos(o.theta + rot1), o.y + trans * math.sin(o.theta + rot1),
                            wrap_angle(o.theta + rot1 + rot2), o.floor)
