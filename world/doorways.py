"""Doors drawn closed on a map: BWI's maps were made with some doors shut, so the occupancy grid
has a wall across their doorway. A door in doors.yaml is a door, though: its doorway is cleared in
the grid (the robot can pass once it is opened) and the door starts closed, as it was drawn. The
simulation then puts a closed leaf there, the lidar sees it, and the robot asks for it to be
opened or plans around it, as with any closed door.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from world.building import Door
from world.occupancy import FREE, OccupancyGrid

DRAWN_SHUT = 0.4  # share of a line across the doorway on occupied cells that makes it drawn closed
NEAR_LINE = 0.1  # metres: how far from the corners' line the drawn door may lie
MAX_WALL = 0.4  # metres: the thickest wall a doorway is cleared through, to each side


def _samples(grid: OccupancyGrid, a: tuple[float, float], b: tuple[float, float], inset: float) -> np.ndarray:
    """Points along the segment a-b every half cell, leaving `inset` metres at each end."""
    length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
    if length <= 2 * inset:
        return np.empty((0, 2))
    t = np.arange(inset, length - inset, grid.resolution / 2) / length
    return np.column_stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])


def _cells(grid: OccupancyGrid, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rows = np.floor((points[:, 1] - grid.origin[1]) / grid.resolution).astype(int)
    cols = np.floor((points[:, 0] - grid.origin[0]) / grid.resolution).astype(int)
    inside = (rows >= 0) & (rows < grid.rows) & (cols >= 0) & (cols < grid.cols)
    return rows[inside], cols[inside]


def _across(door: Door) -> tuple[float, float]:
    (x1, y1), (x2, y2) = door.corners
    length = float(np.hypot(x2 - x1, y2 - y1))
    return -(y2 - y1) / length, (x2 - x1) / length


def _shut(grid: OccupancyGrid, line: np.ndarray, offset: float, across: tuple[float, float]) -> float:
    """The share of the doorway's line, moved `offset` metres across the wall, on occupied cells."""
    rows, cols = _cells(grid, line + [offset * across[0], offset * across[1]])
    return float(grid.blocked[rows, cols].mean()) if len(rows) else 0.0


def drawn_closed(grid: OccupancyGrid, door: Door) -> bool:
    """Whether the door's doorway is drawn as wall on the map (the door was shut when it was mapped)."""
    line, across = _samples(grid, *door.corners, inset=2 * grid.resolution), _across(door)
    offsets = np.arange(-NEAR_LINE, NEAR_LINE + 1e-9, grid.resolution / 2)
    return len(line) > 0 and max(_shut(grid, line, o, across) for o in offsets) >= DRAWN_SHUT


def open_drawn_doors(grid: OccupancyGrid, doors: list[Door]) -> tuple[OccupancyGrid, list[Door]]:
    """The grid with the doorway of every door drawn closed cleared, and those doors closed."""
    cells = grid.cells.copy()
    out = []
    step = grid.resolution / 2
    for door in doors:
        if not drawn_closed(grid, door):
            out.append(door)
            continue
        line, across = _samples(grid, *door.corners, inset=grid.resolution), _across(door)
        offsets = np.arange(-NEAR_LINE, NEAR_LINE + 1e-9, step)
        middle = max(offsets, key=lambda o: _shut(grid, line, o, across))
        # From the line where the door is drawn, outwards to both sides while the wall goes on.
        for direction in (1.0, -1.0):
            offset = middle
            while abs(offset - middle) <= MAX_WALL and _shut(grid, line, offset, across) >= DRAWN_SHUT:
                rows, cols = _cells(grid, line + [offset * across[0], offset * across[1]])
                cells[rows, cols] = np.where(grid.blocked[rows, cols], FREE, cells[rows, cols])
                offset += direction * step
        out.append(replace(door, open_by_default=False))
    return OccupancyGrid(cells, grid.resolution, grid.origin), out
