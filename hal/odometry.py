"""Metres driven, counted from a robot's odometry the one way the run's summary and a patrol both count it."""

from __future__ import annotations

import math

from hal.interfaces import Pose2D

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
