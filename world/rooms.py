"""Turning room shapes between pixels, metres and cells: label masks, polygons, interior points."""

from __future__ import annotations

import cv2
import numpy as np

from world.geometry import Point
from world.occupancy import OccupancyGrid


def pixel_polygon_to_metres(flat: list[float], grid: OccupancyGrid) -> list[Point]:
    """BWI polygons are [x0, y0, x1, y1, ...] in image pixels (row 0 at the top)."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    return [(ox + flat[i] * res, oy + (grid.rows - flat[i + 1]) * res) for i in range(0, len(flat), 2)]


def centre_of_mask(mask: np.ndarray, grid: OccupancyGrid) -> Point:
    """A point well inside a region (inside it even when the region is not convex)."""
    rows, cols = np.nonzero(mask)
    r0, c0 = rows.min(), cols.min()
    crop = mask[r0:rows.max() + 1, c0:cols.max() + 1]
    padded = np.pad(crop.astype(np.uint8), 1)
    distance = cv2.distanceTransform(padded, cv2.DIST_L2, 3)[1:-1, 1:-1]
    # Of the cells nearly as deep inside as the deepest, the one closest to the region's centroid:
    # the middle of a corridor, not its first deepest cell.
    deep = np.argwhere(distance >= 0.9 * distance.max())
    centroid = np.argwhere(crop).mean(axis=0)
    row, col = deep[int(np.argmin(((deep - centroid) ** 2).sum(axis=1)))]
    return grid.centre_of(int(row + r0), int(col + c0))


def fill_polygon(mask: np.ndarray, polygon: list[Point], grid: OccupancyGrid, value: int) -> None:
    """Set every cell whose centre lies inside `polygon` (metres) to `value`."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    pts = np.array([[(x - ox) / res - 0.5, (y - oy) / res - 0.5] for x, y in polygon], dtype=np.float64)
    cv2.fillPoly(mask, [np.round(pts * 16).astype(np.int32)], value, lineType=cv2.LINE_8, shift=4)
