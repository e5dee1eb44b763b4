"""Covariances a served robot publishes, from the models the simulation draws its noise from.

Odometry: the dead-reckoning covariance of the odometry's pose, propagated step by step through the
odometry motion model (Thrun et al., Probabilistic Robotics 5.4 and 7.4): each step is split into a
rotation, a translation and a rotation, as the simulated base splits it (hal.sim.base), whose variances
the base's OdometryNoise gives; it grows as the robot drives, as wheel odometry's error does. The
twist's covariance is the last step's, per second. Localization: the particle filter's own spread
(`ParticleFilter.covariance`).
Both are 3 x 3 over (x, y, yaw); hal.ros.messages lays them out as ROS's 6 x 6.
"""

from __future__ import annotations

import math

import numpy as np

from hal.interfaces import Pose2D
from hal.odometry import motion_step
from hal.sim.base import OdometryNoise


class OdometryCovariance:
    """The covariance of one robot's odometry, followed from its successive poses."""

    def __init__(self, noise: OdometryNoise):
        self.noise = noise
        self.pose = np.zeros((3, 3))
        self.twist = np.zeros((3, 3))  # over (v, 0, w): a base moves only along its heading and turns
        self._last: tuple[Pose2D, float] | None = None

    def update(self, odom: Pose2D, stamp: float) -> None:
        """Take the odometry's pose at `stamp` (seconds); the step from the last one adds its noise."""
        last, self._last = self._last, (odom, stamp)
        if last is None or stamp <= last[1]:
            return
        before, dt = last[0], stamp - last[1]
        rot1, trans, rot2 = motion_step(before, odom)
        if rot1 == trans == rot2 == 0.0:
            self.twist = np.zeros((3, 3))
            return
        n = self.noise
        step = np.diag([n.rot_rot * rot1 ** 2 + n.rot_trans * trans ** 2,
                        n.trans_trans * trans ** 2 + n.trans_rot * (rot1 ** 2 + rot2 ** 2),
                        n.rot_rot * rot2 ** 2 + n.rot_trans * trans ** 2])
        heading = before.theta + rot1
        c, s = math.cos(heading), math.sin(heading)
        g = np.array([[1.0, 0.0, -trans * s], [0.0, 1.0, trans * c], [0.0, 0.0, 1.0]])  # d pose' / d pose
        v = np.array([[-trans * s, c, 0.0], [trans * c, s, 0.0], [1.0, 0.0, 1.0]])  # d pose' / d (rot1, trans, rot2)
        self.pose = g @ self.pose @ g.T + v @ step @ v.T
        self.twist = np.diag([step[1, 1], 0.0, step[0, 0] + step[2, 2]]) / dt ** 2
