"""Finding people in a lidar scan: clusters of returns that the building's map does not explain.

A leg/body detector in the spirit of the ROS leg_detector: beam end points more than
`MAP_MARGIN` from any wall of the map are grouped into clusters of neighbouring beams; a cluster
as wide as a person (or their legs together) is a person, its centre pushed back from the
surface by a body's radius. Uses only the scan and the robot's own pose estimate, never the
simulator's ground truth.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import cv2
import numpy as np

from hal.interfaces import LidarScan, Pose2D
from hal.robot_description import sensor_pose
from world.occupancy import OccupancyGrid

MAP_MARGIN = 0.25  # metres: returns this close to the map's walls are the walls
GAP = 0.15  # metres between neighbouring returns of one cluster
WIDTH = (0.15, 0.75)  # metres: how wide a person looks to a lidar at hip height
MIN_POINTS = 3
BODY_RADIUS = 0.2


@dataclass(frozen=True)
class Detection:
    """A person seen: where (map frame), how wide the cluster was, from how many returns."""

    x: float
    y: float
    width: float
    points: int


_DISTANCES: dict[int, np.ndarray] = {}  # by id(grid), dropped when the grid goes (weakref.finalize)


def _wall_distance(grid: OccupancyGrid) -> np.ndarray:
    """Metres from each cell to the nearest wall of the map (computed once per grid, kept while it lives:
    a process that loads building after building, as a sweep's worker does, would otherwise keep them all)."""
    known = _DISTANCES.get(id(grid))
    if known is None:
        free = (~grid.blocked).astype(np.uint8)
        known = _DISTANCES[id(grid)] = cv2.distanceTransform(free, cv2.DIST_L2, 5) * grid.resolution
        weakref.finalize(grid, _DISTANCES.pop, id(grid), None)
    return known


def detect_people(scan: LidarScan, pose: Pose2D, grid: OccupancyGrid, max_range: float = 8.0) -> list[Detection]:
    """People in `scan`, taken from `pose` (the robot's estimate) on the floor mapped by `grid`."""
    ranges = np.asarray(scan.ranges, dtype=float)
    ok = np.isfinite(ranges) & (ranges < max_range)
    x, y, theta = sensor_pose(pose.x, pose.y, pose.theta, scan.mount)  # beams start at the lidar, not the base
    angles = np.asarray(scan.angles) + theta
    near = np.where(ok, ranges, 0.0)  # no return: no point (and no inf * 0)
    xs, ys = x + near * np.cos(angles), y + near * np.sin(angles)
    distance = _wall_distance(grid)
    unexplained = np.zeros(len(ranges), bool)
    for i in np.flatnonzero(ok):
        row, col = grid.cell_of(xs[i], ys[i])
        if 0 <= row < grid.rows and 0 <= col < grid.cols:
            unexplained[i] = distance[row, col] > MAP_MARGIN
    found: list[Detection] = []
    cluster: list[int] = []

    def close(members: list[int]) -> None:
        if len(members) < MIN_POINTS:
            return
        px, py = xs[members], ys[members]
        width = math.hypot(px[-1] - px[0], py[-1] - py[0])
        if not WIDTH[0] <= width <= WIDTH[1]:
            return
        cx, cy = float(px.mean()), float(py.mean())
        away = math.atan2(cy - pose.y, cx - pose.x)
        found.append(Detection(cx + BODY_RADIUS * math.cos(away), cy + BODY_RADIUS * math.sin(away),
                               round(width, 3), len(members)))

    order = list(range(len(ranges)))
    # Start where the scan has a gap, so a cluster straddling the scan's seam is not cut in two.
    seam = next((i for i in order if not unexplained[i]), None)
    if seam is not None:
        order = order[seam:] + order[:seam]
    for i in order:
        if not unexplained[i]:
            close(cluster)
            cluster = []
        elif cluster and math.hypot(xs[i] - xs[cluster[-1]], ys[i] - ys[cluster[-1]]) > GAP:
            close(cluster)
            cluster = [i]
        else:
            cluster.append(i)
    close(cluster)
    return found
