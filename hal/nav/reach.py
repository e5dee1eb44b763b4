"""Where on a floor the robot's navigation can drive, and why not where it cannot: the same answer as
`planner.in_driveable_part`, said for a person checking a map (`bwi world check`) and for whole regions."""

from __future__ import annotations

import cv2
import numpy as np

from hal.nav.costmap import ESCAPE, StaticCosts
from hal.nav.planner import in_driveable_part
from world.occupancy import OccupancyGrid


def why_not_driveable(grid: OccupancyGrid, costs: StaticCosts, x: float, y: float,
                      robot_radius: float) -> str:
    """Why the robot cannot drive to (x, y) ("" when it can), naming the cell where it fails."""
    if in_driveable_part(grid, costs, x, y):
        return ""
    row, col = grid.cell_of(x, y)
    if not (0 <= row < grid.rows and 0 <= col < grid.cols):
        return "it is outside the map"
    cx, cy = grid.centre_of(row, col)
    cell = f"cell (row {row}, col {col}) at ({cx:.2f}, {cy:.2f}) m"
    if costs.blocked[row, col]:
        return f"{cell} is wall or unknown on the map"
    if not np.isfinite(costs.cost[row, col]):
        return (f"{cell} is {costs.distance[row, col]:.2f} m from a wall: too near for the robot's centre "
                f"(it needs {robot_radius * 0.5:.2f} m)")
    region = int(costs.regions[row, col])
    if region == 0:
        return (f"{cell} is {costs.distance[row, col]:.2f} m from a wall, where the robot's body would touch it, "
                f"and no cell it drives through is within {ESCAPE} m")
    area = float((costs.regions == region).sum()) * grid.resolution ** 2
    return (f"{cell} is in a pocket of {area:.1f} m² of free space that the floor's driveable part does not join "
            "(every way out is too narrow for the robot)")


def driveable_cells(grid: OccupancyGrid, costs: StaticCosts) -> np.ndarray:
    """Every cell where `in_driveable_part` holds (a finite cost within ESCAPE of the main region), as a mask."""
    near = int(ESCAPE / grid.resolution)
    main = (costs.regions == costs.main_region).astype(np.uint8)
    around = cv2.dilate(main, np.ones((2 * near + 1, 2 * near + 1), np.uint8)).astype(bool)
    return around & np.isfinite(costs.cost)

