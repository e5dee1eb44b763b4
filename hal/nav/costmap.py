"""A 2D costmap: the floor's static map, an obstacle layer from the lidar, and inflation.

Cost is 1 in open space, rises near anything the robot could hit, is `INSCRIBED` where the
robot's body would touch it, and infinite (lethal) where the robot's centre cannot be at all.
The obstacle layer marks lidar hits and clears the cells the beams pass through, so a person
who stood in the corridor stops blocking it once they leave (BWI's stale-obstacle filter).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from world.occupancy import OccupancyGrid

HALF_DIAGONAL = 0.7071
INSCRIBED = 10.0  # at most ten times the cost of open floor: paths keep off walls, not far around them


@dataclass(frozen=True)
class CostmapConfig:
    robot_radius: float = 0.3
    safety: float = 0.05  # kept clear beyond the radius, for localization error and the map's cells
    inflation_radius: float = 1.0  # metres beyond the robot's radius where cost decays to 1
    cost_scaling: float = 5.0  # how fast cost decays with distance (per metre)
    obstacle_range: float = 6.0  # lidar hits nearer than this are marked
    raytrace_range: float = 8.0  # and beams clear free space up to this
    window: float = 8.0  # half-size of the area around the robot refreshed from each scan


class Costmap:
    """Costs over one floor's grid; `cost` is float32 (rows, cols), `np.inf` for lethal cells."""

    def __init__(self, grid: OccupancyGrid, config: CostmapConfig | None = None):
        self.grid = grid
        self.config = config or CostmapConfig()
        self.static = grid.blocked
        # Distance (m) from each cell to the nearest static obstacle, computed once.
        self.static_distance = self._distance(~self.static)
        self.obstacles = np.zeros(grid.cells.shape, dtype=bool)
        self.distance = self.static_distance.copy()  # to walls and what the lidar marked
        self.cost = self._cost_of(self.static_distance)
        self.static_cost = self.cost.copy()
        self._regions: np.ndarray | None = None  # connected free space of the static map, when first asked

    def _distance(self, free: np.ndarray) -> np.ndarray:
        """Metres from each cell's centre to the nearest face of a non-free cell.

        The distance transform measures centre to centre; an obstacle cell's faces are up to half
        a cell's diagonal nearer, and the robot touches faces, not centres.
        """
        res = self.grid.resolution
        d = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE) * res
        return np.maximum(d - res * HALF_DIAGONAL, 0.0)

    def _cost_of(self, distance: np.ndarray) -> np.ndarray:
        c = self.config
        inscribed = c.robot_radius + c.safety
        cost = 1.0 + (INSCRIBED - 1.0) * np.exp(-c.cost_scaling * (distance - inscribed))
        cost = np.where(distance <= inscribed, INSCRIBED, cost)
        cost = np.where(distance > inscribed + c.inflation_radius, 1.0, cost)
        # A centre closer than half the radius to an obstacle is a collision: never plan there.
        return np.where(distance < c.robot_radius * 0.5, np.inf, cost).astype(np.float32)

    def update(self, x: float, y: float, theta: float, angles: np.ndarray, ranges: np.ndarray) -> None:
        """Mark and clear from one scan taken at (x, y, theta) in the map frame."""
        c, g = self.config, self.grid
        res = g.resolution
        keep = np.isfinite(ranges) & (ranges > c.robot_radius + 0.05)  # not the robot's own body
        a = angles + theta
        reach = np.minimum(np.where(np.isfinite(ranges), ranges, c.raytrace_range), c.raytrace_range)
        # clear: sample each beam every half cell up to just before its hit
        steps = np.arange(0.0, c.raytrace_range, res / 2)
        along = steps[None, :] < (reach[:, None] - res)
        px = x + np.cos(a)[:, None] * steps[None, :]
        py = y + np.sin(a)[:, None] * steps[None, :]
        rows = np.floor((py[along] - g.origin[1]) / res).astype(np.int64)
        cols = np.floor((px[along] - g.origin[0]) / res).astype(np.int64)
        ok = (rows >= 0) & (rows < g.rows) & (cols >= 0) & (cols < g.cols)
        self.obstacles[rows[ok], cols[ok]] = False
        # mark: the hits within range
        hit = keep & (ranges < c.obstacle_range)
        hx, hy = x + np.cos(a[hit]) * ranges[hit], y + np.sin(a[hit]) * ranges[hit]
        rows = np.floor((hy - g.origin[1]) / res).astype(np.int64)
        cols = np.floor((hx - g.origin[0]) / res).astype(np.int64)
        ok = (rows >= 0) & (rows < g.rows) & (cols >= 0) & (cols < g.cols)
        rows, cols = rows[ok], cols[ok]
        # Hits on (or a cell off) the walls of the map are the map: marking them again would only
        # narrow doorways by the lidar's noise.
        new = self.static_distance[rows, cols] > 2 * res
        self.obstacles[rows[new], cols[new]] = True
        self._inflate_around(x, y)

    def _inflate_around(self, x: float, y: float) -> None:
        c, g = self.config, self.grid
        half = int((c.window + c.robot_radius + c.inflation_radius) / g.resolution)
        row, col = g.cell_of(x, y)
        r0, r1 = max(row - half, 0), min(row + half + 1, g.rows)
        c0, c1 = max(col - half, 0), min(col + half + 1, g.cols)
        if r0 >= r1 or c0 >= c1:
            return
        window = self.obstacles[r0:r1, c0:c1]
        if not window.any():
            self.cost[r0:r1, c0:c1] = self.static_cost[r0:r1, c0:c1]
            self.distance[r0:r1, c0:c1] = self.static_distance[r0:r1, c0:c1]
            return
        d = np.minimum(self._distance(~window), self.static_distance[r0:r1, c0:c1])
        self.distance[r0:r1, c0:c1] = d
        self.cost[r0:r1, c0:c1] = self._cost_of(d)

    def clear_obstacles(self) -> None:
        """Forget every obstacle the lidar marked (move_base's clearing recovery): marks of people
        who left where the beams no longer reach stay otherwise; the next scan marks what is there."""
        self.obstacles[:] = False
        self.cost[:] = self.static_cost
        self.distance[:] = self.static_distance

    def joined_by_map(self, start: tuple[float, float], goal: tuple[float, float]) -> bool:
        """Whether the static map alone has a way from start to goal: if so, and the costmap has
        none, it is what the lidar sees (a person in a doorway) that blocks it."""
        if self._regions is None:
            free = np.isfinite(self.static_cost).astype(np.uint8)
            self._regions = cv2.connectedComponents(free, connectivity=8)[1]
        (r0, c0), (r1, c1) = self.grid.cell_of(*start), self.grid.cell_of(*goal)
        rows, cols = self.grid.rows, self.grid.cols
        if not (0 <= r0 < rows and 0 <= c0 < cols and 0 <= r1 < rows and 0 <= c1 < cols):
            return False
        a, b = self._regions[r0, c0], self._regions[r1, c1]
        return bool(a != 0 and a == b)

    def cost_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Cost at map points (inf outside the map)."""
        return self._sample(self.cost, x, y, np.inf)

    def distance_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Metres from map points to the nearest wall or marked obstacle (0 outside the map)."""
        return self._sample(self.distance, x, y, 0.0)

    def _sample(self, layer: np.ndarray, x: np.ndarray, y: np.ndarray, outside: float) -> np.ndarray:
        g = self.grid
        rows = np.floor((np.asarray(y) - g.origin[1]) / g.resolution).astype(np.int64)
        cols = np.floor((np.asarray(x) - g.origin[0]) / g.resolution).astype(np.int64)
        inside = (rows >= 0) & (rows < g.rows) & (cols >= 0) & (cols < g.cols)
        out = np.full(rows.shape, outside, dtype=np.float32)
        out[inside] = layer[rows[inside], cols[inside]]
        return out
