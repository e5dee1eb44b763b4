"""A 2D costmap: the floor's static map, an obstacle layer from the lidar, and inflation.

Cost is 1 in open space, rises near anything the robot could hit, is `INSCRIBED` where the
robot's body would touch it, and infinite (lethal) where the robot's centre cannot be at all.
The obstacle layer marks lidar hits and clears the cells the beams pass through, so a person
who stood in the corridor stops blocking it once they leave (BWI's stale-obstacle filter).

The static part (`StaticCosts`) is computed once per map and shared by every robot on the
floor (`hal.nav.shared`). What a robot's own lidar adds is kept as an overlay of 32 x 32-cell
tiles, written only near what it marked: its memory grows with what it has seen, not with the
floor (100 robots on GDC floor 3 would otherwise hold 2 GB of copies of the same costs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from hal.nav import overlay
from hal.nav.shared import made_once, per_map
from hal.robot_description import in_base, sensor_pose
from world.occupancy import OccupancyGrid

HALF_DIAGONAL = 0.7071
INSCRIBED = 10.0  # at most ten times the cost of open floor: paths keep off walls, not far around them
ESCAPE = 0.4  # metres around the start where a planner lets the robot touch cells, to drive out of them
FAR = 1.5  # metres: beyond this from anything it marked, a robot's distance field is the static map's


@dataclass(frozen=True)
class CostmapConfig:
    robot_radius: float = 0.3
    safety: float = 0.05  # kept clear beyond the radius, for localization error and the map's cells
    inflation_radius: float = 1.0  # metres beyond the robot's radius where cost decays to 1
    cost_scaling: float = 5.0  # how fast cost decays with distance (per metre)
    obstacle_range: float = 6.0  # lidar hits nearer than this are marked
    raytrace_range: float = 8.0  # and beams clear free space up to this
    window: float = 8.0  # half-size of the area around the robot refreshed from each scan
    update_period: float = 0.0  # seconds between the scans it takes in (0: every scan)

    @property
    def shape_of_costs(self) -> tuple[float, float, float, float]:
        """What the static costs depend on: robots whose configs differ otherwise share them."""
        return self.robot_radius, self.safety, self.inflation_radius, self.cost_scaling


def centre_cells(free: np.ndarray) -> np.ndarray:
    """Cells from each cell's centre to the nearest non-free cell's centre (float32)."""
    return cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def face_distance(free: np.ndarray, resolution: float) -> np.ndarray:
    """Metres from each cell's centre to the nearest face of a non-free cell.

    The distance transform measures centre to centre; an obstacle cell's faces are up to half
    a cell's diagonal nearer, and the robot touches faces, not centres.
    """
    return np.maximum(centre_cells(free) * resolution - resolution * HALF_DIAGONAL, 0.0)


def cost_of(distance: np.ndarray, c: CostmapConfig) -> np.ndarray:
    inscribed = c.robot_radius + c.safety
    cost = 1.0 + (INSCRIBED - 1.0) * np.exp(-c.cost_scaling * (distance - inscribed))
    cost = np.where(distance <= inscribed, INSCRIBED, cost)
    cost = np.where(distance > inscribed + c.inflation_radius, 1.0, cost)
    # A centre closer than half the radius to an obstacle is a collision: never plan there.
    return np.where(distance < c.robot_radius * 0.5, np.inf, cost).astype(np.float32)


class StaticCosts:
    """A floor's costs from its map alone, read-only and shared: blocked cells, distance, cost."""

    def __init__(self, grid: OccupancyGrid, config: CostmapConfig):
        self.blocked = grid.blocked
        self.distance = face_distance(~self.blocked, grid.resolution)
        self.cost = cost_of(self.distance, config)
        for layer in (self.blocked, self.distance, self.cost):
            layer.flags.writeable = False
        self._regions: np.ndarray | None = None
        self._main_region: int | None = None
        self.derived: dict[str, object] = {}  # what planners compute once from these costs (A*'s landmarks)

    @property
    def regions(self) -> np.ndarray:
        """Connected parts of the static map where a robot's centre may be planned through (cost
        below INSCRIBED: it touches nothing there), labelled from 1; 0 elsewhere. Made when first asked."""
        with made_once:
            if self._regions is None:
                free = (self.cost < INSCRIBED).astype(np.uint8)
                self._regions = cv2.connectedComponents(free, connectivity=8)[1]
        return self._regions

    @property
    def main_region(self) -> int:
        """The label of the largest region: the floor's driveable part (others are pockets the map
        leaves free that a robot could never have driven into)."""
        with made_once:
            if self._main_region is None:
                self._main_region = int(np.argmax(np.bincount(self.regions.ravel())[1:])) + 1
        return self._main_region


def static_costs(grid: OccupancyGrid, config: CostmapConfig) -> StaticCosts:
    """The floor's static costs, one copy for every robot whose costs are shaped alike."""
    return per_map(grid, ("costs", config.shape_of_costs), lambda: StaticCosts(grid, config))


class Costmap:
    """One robot's costs over one floor's grid: the shared static costs plus its lidar's overlay."""

    def __init__(self, grid: OccupancyGrid, config: CostmapConfig | None = None):
        self.grid = grid
        self.config = config or CostmapConfig()
        self.shared = static_costs(grid, self.config)
        self.static, self.static_distance, self.static_cost = (
            self.shared.blocked, self.shared.distance, self.shared.cost)
        self._clear_layers()

    def _clear_layers(self) -> None:
        # Untouched pages stay unmapped: a robot pays only for the tiles it wrote.
        self.obstacles = overlay.sparse_zeros(self.grid.cells.shape, np.bool_)
        self.near = overlay.Overlay(self.grid.rows, self.grid.cols)
        self.marks = np.zeros_like(self.near.count)  # marked obstacle cells per tile

    @property
    def cost(self) -> np.ndarray:
        """The whole cost layer (a new array): for drawing and tests; planners read the overlay."""
        return self.near.full(self.static_cost, self.near.cost)

    @property
    def distance(self) -> np.ndarray:
        return self.near.full(self.static_distance, self.near.distance)

    def update(self, x: float, y: float, theta: float, angles: np.ndarray, ranges: np.ndarray,
               mount: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        """Mark and clear from one scan taken by a lidar at `mount` on a base at (x, y, theta) in the
        map frame: beams are traced from the lidar, as costmap_2d traces them from the sensor's origin."""
        c, g = self.config, self.grid
        if len(angles) > 1 and not angles[0] < angles[-1]:
            angles, ranges = angles[::-1], ranges[::-1]  # a lidar that turns the other way
        # Beams clear what was marked up to just before their hit; hits on (or a cell off) the walls of
        # the map are the map: marking them again would only narrow doorways by the lidar's noise.
        reach = np.minimum(np.where(np.isfinite(ranges), ranges, c.raytrace_range), c.raytrace_range)
        if mount == (0.0, 0.0, 0.0):
            out = ranges
        else:  # how far from the base's centre each hit is
            out = np.hypot(*in_base(angles, np.where(np.isfinite(ranges), ranges, 0.0), mount))
        keep = np.isfinite(ranges) & (out > c.robot_radius + 0.05)  # not the robot's own body
        hit = keep & (ranges < c.obstacle_range)
        spacing = (angles[-1] - angles[0]) / (len(angles) - 1) if len(angles) > 1 else 2 * math.pi
        sx, sy, heading = sensor_pose(x, y, theta, mount)
        changed = overlay.clear_and_mark(self.obstacles, self.marks, self.static_distance, sx, sy, g.origin[0],
                                         g.origin[1], g.resolution, heading, np.ascontiguousarray(angles, np.float64),
                                         spacing, reach, hit, np.where(hit, ranges, 0.0))
        if changed:  # else the distance field around the marks is the one already stored
            self._inflate_around(x, y)

    def _inflate_around(self, x: float, y: float) -> None:
        c, g = self.config, self.grid
        half = int((c.window + c.robot_radius + c.inflation_radius) / g.resolution)
        row, col = g.cell_of(x, y)
        r0, r1 = max(row - half, 0), min(row + half + 1, g.rows)
        c0, c1 = max(col - half, 0), min(col + half + 1, g.cols)
        if r0 >= r1 or c0 >= c1:
            return
        found, b0, b1, d0, d1 = overlay.bounds(self.obstacles, self.marks, r0, r1, c0, c1)
        if not found:
            self.near.forget(r0, r1, c0, c1)
            return
        # Every obstacle in the window lies in the box: the distance field around it is exact out to FAR.
        margin = int(math.ceil(FAR / g.resolution)) + 1
        s0, s1, t0, t1 = max(b0 - margin, r0), min(b1 + margin, r1), max(d0 - margin, c0), min(d1 + margin, c1)
        cells = centre_cells(~self.obstacles[s0:s1, t0:t1])
        self.near.store(r0, r1, c0, c1, s0, t0, cells, g.resolution, self.static_distance, FAR, c.shape_of_costs,
                        INSCRIBED, HALF_DIAGONAL)

    def clear_obstacles(self) -> None:
        """Forget every obstacle the lidar marked (move_base's clearing recovery): marks of people
        who left where the beams no longer reach stay otherwise; the next scan marks what is there."""
        self._clear_layers()

    def joined_by_map(self, start: tuple[float, float], goal: tuple[float, float], escape: float = ESCAPE) -> bool:
        """Whether the static map alone has a way from start to goal, as a planner takes one (cells
        where the robot touches something only within `escape` of the start): if so, and the costmap
        has none, it is what the lidar sees (a person in a doorway) that blocks it."""
        regions = self.shared.regions
        (r0, c0), (r1, c1) = self.grid.cell_of(*start), self.grid.cell_of(*goal)
        rows, cols = self.grid.rows, self.grid.cols
        if not (0 <= r0 < rows and 0 <= c0 < cols and 0 <= r1 < rows and 0 <= c1 < cols):
            return False
        near = int(escape / self.grid.resolution)
        if abs(r1 - r0) <= near and abs(c1 - c0) <= near:
            return bool(np.isfinite(self.static_cost[r1, c1]))  # within reach of the start's escape
        there = regions[r1, c1]
        if there == 0:
            return False
        if regions[r0, c0] == there:
            return True
        # A start where the robot touches something: it may drive out of it into the goal's part.
        box = regions[max(r0 - near, 0):r0 + near + 1, max(c0 - near, 0):c0 + near + 1]
        return bool(np.any(box == there))

    def cost_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Cost at map points (inf outside the map)."""
        g = self.grid
        return self.near.at_points(self.static_cost, self.near.cost, x, y, g.origin[:2], g.resolution, np.inf)

    def distance_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Metres from map points to the nearest wall or marked obstacle (0 outside the map)."""
        g = self.grid
        return self.near.at_points(self.static_distance, self.near.distance, x, y, g.origin[:2], g.resolution, 0.0)

    def seen_distance_at(self, x: float, y: float, within: float) -> float:
        """Metres from a map point to the nearest cell the lidar marked (a person, a robot: what the map
        lacks) if one is within `within` metres; inf otherwise."""
        g = self.grid
        row, col = g.cell_of(x, y)
        k = int(math.ceil(within / g.resolution))
        r0, c0 = max(row - k, 0), max(col - k, 0)
        rows, cols = np.nonzero(self.obstacles[r0:max(row + k + 1, 0), c0:max(col + k + 1, 0)])
        if len(rows) == 0:
            return math.inf
        nearest = float(np.hypot(g.origin[0] + (c0 + cols + 0.5) * g.resolution - x,
                                 g.origin[1] + (r0 + rows + 0.5) * g.resolution - y).min())
        return nearest if nearest <= within else math.inf
