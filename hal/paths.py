"""What a navigator may offer beyond `Navigator.go_to`: a path planned without driving it, and its
costmap's obstacle marks forgotten (Nav2's planner server and its costmap clearing services).

Nav2's trees (skills/nav2) plan with `plan_path` and clear with `clear_costmap` where the robot's
navigation offers them (hal/nav does, and hal/ros over move_base's services); a navigator without
them plans only when it drives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from hal.interfaces import Pose2D


@dataclass(frozen=True)
class PlannedPath:
    """A way from a start to a goal on one floor, a point every half metre or so (map frame, metres), or
    why there is none (`points` empty)."""

    points: tuple[tuple[float, float], ...]
    reason: str = ""


@runtime_checkable
class PathPlanning(Protocol):
    def plan_path(self, start: Pose2D, goal: Pose2D) -> PlannedPath:
        """The way the robot's planner would take now from `start` to `goal` (what its lidar marked counts)."""
        ...

    def first_blocked(self, points: tuple[tuple[float, float], ...]) -> int:
        """The index of the first point where the robot's body would touch something on its costmap
        (walls, and what its sensors marked), or -1 when it fits at every one."""
        ...

    def clear_costmap(self, around: float | None = None) -> int:
        """Forget the obstacles the robot's sensors marked (None: all; else those within `around` metres
        of the robot, a square as Nav2 clears): how many marked cells were forgotten (-1: the navigation
        does not say, as move_base's clear_costmaps)."""
        ...


def path_planning(navigator: object) -> PathPlanning | None:
    """The navigator as a `PathPlanning` when it offers both, else None."""
    return navigator if isinstance(navigator, PathPlanning) else None
