"""Turning room shapes between pixels, metres and cells: label masks, polygons, interior points."""

from __future__ import annotations

import cv2
import numpy as np

from world.geometry import Point
from world.occupancy import FREE, OccupancyGrid


def pixel_polygon_to_metres(flat: list[float], grid: OccupancyGrid) -> list[Point]:
    """BWI polygons are [x0, y0, x1, y1, ...] in image pixels (row 0 at the top)."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    return [(ox + flat[i] * res, oy + (grid.rows - flat[i + 1]) * res) for i in range(0, len(flat), 2)]


def central_cells(mask: np.ndarray, grid: OccupancyGrid) -> np.ndarray:
    """The free cells of a region as (row, col), most central first: those nearly as far from the
    region's edge and its walls as the deepest, nearest the centroid first (the middle of a corridor,
    not its first deepest cell), then the rest, deepest first. Empty when no cell of it is free."""
    free = mask & (grid.cells == FREE)
    if not free.any():
        return np.zeros((0, 2), dtype=np.int64)
    rows, cols = np.nonzero(free)
    r0, c0 = rows.min(), cols.min()
    crop = free[r0:rows.max() + 1, c0:cols.max() + 1]
    distance = cv2.distanceTransform(np.pad(crop.astype(np.uint8), 1), cv2.DIST_L2, 3)[1:-1, 1:-1]
    cells = np.argwhere(crop)
    depth = distance[cells[:, 0], cells[:, 1]]
    off_centre = ((cells - cells.mean(axis=0)) ** 2).sum(axis=1)
    deep = depth >= 0.9 * depth.max()
    order = np.lexsort((off_centre, np.where(deep, off_centre, -depth), ~deep))
    return cells[order] + (r0, c0)


def centre_of_mask(mask: np.ndarray, grid: OccupancyGrid) -> Point:
    """A point well inside a region (inside it even when the region is not convex): its most central
    free cell, else (a region the map leaves no free cell in) its most central cell."""
    cells = central_cells(mask, grid)
    if len(cells):
        return grid.centre_of(int(cells[0, 0]), int(cells[0, 1]))
    rows, cols = np.nonzero(mask)
    r0, c0 = rows.min(), cols.min()
    crop = mask[r0:rows.max() + 1, c0:cols.max() + 1]
    distance = cv2.distanceTransform(np.pad(crop.astype(np.uint8), 1), cv2.DIST_L2, 3)[1:-1, 1:-1]
    deep = np.argwhere(distance >= 0.9 * distance.max())
    centroid = np.argwhere(crop).mean(axis=0)
    row, col = deep[int(np.argmin(((deep - centroid) ** 2).sum(axis=1)))]
    return grid.centre_of(int(row + r0), int(col + c0))


def fill_polygon(mask: np.ndarray, polygon: list[Point], grid: OccupancyGrid, value: int) -> None:
    """Set every cell whose centre lies inside `polygon` (metres) to `value`."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    pts = np.array([[(x - ox) / res - 0.5, (y - oy) / res - 0.5] for x, y in polygon], dtype=np.float64)
    cv2.fillPoly(mask, [np.round(pts * 16).astype(np.int32)], value, lineType=cv2.LINE_8, shift=4)
