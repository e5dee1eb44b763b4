"""Odometry's steps, each one way for everyone: the metres driven (the run's summary and a patrol count
them), and the step as the odometry motion model splits it (the simulated base draws its noise on it,
the particle filter predicts with it, the served robot's covariance follows it)."""

from __future__ import annotations

import math

from hal.interfaces import Pose2D, wrap_angle

STILL = 0.002  # metres: odometry steps shorter than this are a standing robot's jitter, not driving


def driven_step(last: Pose2D | None, pose: Pose2D) -> tuple[float, Pose2D | None]:
    """The metres driven from `last` to `pose`, and the pose to count the next step from. A floor change
    is a ride, not a drive; a step under STILL counts nothing and keeps `last`, so that slow creeping still
    adds up while jitter about one spot does not."""
    if last is not None and last.floor == pose.floor:
        step = math.hypot(pose.x - last.x, pose.y - last.y)
        if step < STILL:
            return 0.0, last
        return step, pose
    return 0.0, pose


def motion_step(before: Pose2D, after: Pose2D, still: float = 1e-6) -> tuple[float, float, float]:
    """The step before -> after as the odometry motion model splits it: (rotation, translation,
    rotation). Backing up is a negative translation, so that a half turn is no rotation to be noisy
    about; a step shorter than `still` metres is a turn on the spot."""
    dx, dy = after.x - before.x, after.y - before.y
    trans = math.hypot(dx, dy)
    rot1 = wrap_angle(math.atan2(dy, dx) - before.theta) if trans > still else 0.0
    rot2 = wrap_angle(after.theta - before.theta - rot1)
    if abs(rot1) > math.pi / 2:
        rot1, trans = wrap_angle(rot1 + math.pi), -trans
        rot2 = wrap_angle(after.theta - before.theta - rot1)
    return rot1, trans, rot2
