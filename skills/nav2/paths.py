"""How Nav2's blackboard data are held here, and the path arithmetic its nodes share.

Nav2 puts a `geometry_msgs/PoseStamped` under `{goal}` and a `nav_msgs/Path` under `{path}`. Here:

- a goal is our `Pose2D` (x, y, theta in the floor's map frame; its `floor` is the PoseStamped's
  frame), and `{goals}` a list of them;
- a path is a `Path`: its points (x, y) about half a metre apart from where it was planned to the
  goal, the floor it is on, the goal pose it ends at (the heading to arrive with), and the poses it
  was planned through on the way (ComputePathThroughPoses' goals but the last), which FollowPath
  passes in order: our navigators take a goal, not a path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hal.interfaces import Pose2D


@dataclass(frozen=True)
class Path:
    """Nav2's nav_msgs/Path: the way to `goal` on `floor` (points in metres, first to last)."""

    points: tuple[tuple[float, float], ...]
    floor: str
    goal: Pose2D
    via: tuple[Pose2D, ...] = ()

    def __len__(self) -> int:
        return len(self.points)

    def length(self, start: int = 0) -> float:
        """Metres along the path from point `start` to its end."""
        p = self.points
        return sum(math.hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]) for i in range(start, len(p) - 1))

    def nearest(self, x: float, y: float, begin: int = 0, search: float = math.inf) -> int:
        """The index of the point nearest (x, y) among those from `begin` up to `search` metres along
        the path from it (Nav2's pruned search of the robot's place on its path)."""
        p, best, gap, along = self.points, begin, math.inf, 0.0
        for i in range(begin, len(p)):
            if i > begin:
                along += math.hypot(p[i][0] - p[i - 1][0], p[i][1] - p[i - 1][1])
                if along > search:
                    break
            d = math.hypot(p[i][0] - x, p[i][1] - y)
            if d < gap:
                best, gap = i, d
        return best

    def tracking_error(self, pose: Pose2D) -> tuple[float, float]:
        """How far `pose` is off the path (metres, positive: to the path's left) and off its heading
        (radians), from the nearest of its segments (Nav2's TrackingFeedback errors)."""
        p = self.points
        if len(p) < 2:
            return 0.0, 0.0
        best = (math.inf, 0.0, 0.0)
        for (ax, ay), (bx, by) in zip(p, p[1:]):
            dx, dy = bx - ax, by - ay
            length2 = dx * dx + dy * dy or 1e-12
            t = min(max(((pose.x - ax) * dx + (pose.y - ay) * dy) / length2, 0.0), 1.0)
            gap = math.hypot(pose.x - ax - t * dx, pose.y - ay - t * dy)
            if gap < abs(best[0]):
                side = math.copysign(gap, dx * (pose.y - ay) - dy * (pose.x - ax))
                best = (side, math.atan2(dy, dx), gap)
        heading = (pose.theta - best[1] + math.pi) % (2 * math.pi) - math.pi
        return best[0], heading

    def cut(self, first: int, last: int) -> Path:
        return Path(self.points[first:last + 1], self.floor, self.goal, self.via)


def along(points: tuple[tuple[float, float], ...], index: int, metres: float, step: int) -> int:
    """The index reached going `metres` along the points from `index`, forward (step 1) or back (-1)."""
    travelled, i = 0.0, index
    while 0 <= i + step < len(points) and travelled < metres:
        a, b = points[i], points[i + step]
        travelled += math.hypot(b[0] - a[0], b[1] - a[1])
        i += step
    return i
