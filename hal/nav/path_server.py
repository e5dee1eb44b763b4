"""Nav2's planner server and costmap clearing on our navigator (hal/paths.PathPlanning): the
navigator's own planner searched without driving, and its obstacle layer forgotten in whole or
around the robot. `Navigator` (hal/nav/navigator.py) takes this in as a base."""

from __future__ import annotations

import numpy as np

from hal.interfaces import Pose2D
from hal.nav import overlay
from hal.nav.astar import refusal as astar_refusal
from hal.nav.costmap import INSCRIBED, Costmap
from hal.nav.planner import refusal as dijkstra_refusal
from hal.nav.planner import thinned
from hal.paths import PlannedPath

SPACING = 0.5  # metres between the points of a planned path


class PathServer:
    """plan_path and clear_costmap over the navigator's state: its costmap, graph, lidar and search."""

    def plan_path(self, start: Pose2D, goal: Pose2D) -> PlannedPath:
        if goal.floor and goal.floor != self.floor:
            return PlannedPath((), f"the goal is on floor {goal.floor} and the robot on floor {self.floor}")
        # Between goals the navigator does not take scans into its costmap; a planner asked now must.
        if self.lidar.scan().stamp > self._costmap_at:
            self._update_costmap()
        ends = (start.x, start.y), (goal.x, goal.y)
        if self.config.planner == "astar":
            why = astar_refusal(self.costmap, *ends, by_map=True)
        else:
            why = dijkstra_refusal(self.graph, *ends)
        if why:
            return PlannedPath((), why)
        plan = self._search(*ends)
        if not plan.found:
            return PlannedPath((), plan.reason)
        return PlannedPath(tuple(thinned(plan.points, SPACING)))

    def first_blocked(self, points: tuple[tuple[float, float], ...]) -> int:
        if not points:
            return -1
        xy = np.array(points, dtype=np.float64)
        touching = np.flatnonzero(~(self.costmap.cost_at(xy[:, 0], xy[:, 1]) < INSCRIBED))
        return int(touching[0]) if len(touching) else -1

    def clear_costmap(self, around: float | None = None) -> int:
        here = self.pose()
        forgotten = clear_marks(self.costmap, None if around is None else (here.x, here.y, around))
        self._costmap_version += 1  # the planner's graph takes its weights again
        self.emit({"kind": "nav", "robot": self.robot, "event": "costmap cleared", "cells": forgotten,
                   **({} if around is None else {"around": round(around, 2)})})
        return forgotten


def clear_marks(costmap: Costmap, square: tuple[float, float, float] | None) -> int:
    """Forget the lidar's marks: all of them, or those in the square of half-side square[2] around
    (square[0], square[1]). How many marked cells went."""
    marked = int(costmap.marks.sum())
    if square is None:
        costmap.clear_obstacles()
        return marked
    x, y, half = square
    g = costmap.grid
    (r0, c0), (r1, c1) = g.cell_of(x - half, y - half), g.cell_of(x + half, y + half)
    r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1 + 1, g.rows), min(c1 + 1, g.cols)
    if r0 >= r1 or c0 >= c1:
        return 0
    window = costmap.obstacles[r0:r1, c0:c1]
    rows, cols = np.nonzero(window)
    if len(rows) == 0:
        return 0
    np.subtract.at(costmap.marks, ((rows + r0) >> overlay.SHIFT, (cols + c0) >> overlay.SHIFT), 1)
    window[rows, cols] = False
    costmap._inflate_around(x, y)  # the distance field of the window around the robot, without them
    return len(rows)
