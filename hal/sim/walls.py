"""Walls for the simulation: an occupancy grid merged into few boxes, built as a few pybullet bodies.

One box per cell would make pybullet slow to build and to ray-cast; runs of occupied cells in
a row are merged, then identical runs in consecutive rows are merged into one rectangle.
"""

from __future__ import annotations

import numpy as np
import pybullet

from world.occupancy import OccupancyGrid

WALL_HEIGHT = 2.0


def merge_cells(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the True cells with rectangles (row0, col0, row1, col1), ends exclusive."""
    rects: list[tuple[int, int, int, int]] = []
    open_rects: dict[tuple[int, int], int] = {}  # (col0, col1) -> row0
    padded = np.zeros((mask.shape[0] + 1, mask.shape[1] + 2), dtype=np.int8)
    padded[:-1, 1:-1] = mask
    for row in range(padded.shape[0]):
        edges = np.flatnonzero(np.diff(padded[row]))
        runs = set(zip(edges[0::2].tolist(), edges[1::2].tolist()))
        for key in list(open_rects):
            if key not in runs:
                rects.append((open_rects.pop(key), key[0], row, key[1]))
        for key in runs:
            open_rects.setdefault(key, row)
    return rects


def wall_boxes(grid: OccupancyGrid, mask: np.ndarray) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """(centre xy, half extents xy) in metres for each merged rectangle of `mask`."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    out = []
    for r0, c0, r1, c1 in merge_cells(mask):
        out.append(((ox + (c0 + c1) / 2 * res, oy + (r0 + r1) / 2 * res), ((c1 - c0) / 2 * res, (r1 - r0) / 2 * res)))
    return out


TILE = 10.0  # metres: walls are grouped by tile so a ray only tests the bodies near it
BOXES_PER_MESH = 1000  # pybullet refuses meshes of more than about 8,000 vertices
# The four sides of a box (no top or bottom: a planar lidar and a level camera never see them,
# and leaving them out makes ray tests about a third faster).
SIDES = [(0, 4, 5), (0, 5, 1), (1, 5, 6), (1, 6, 2), (2, 6, 7), (2, 7, 3), (3, 7, 4), (3, 4, 0)]


def build_walls(client: int, boxes: list, elevation: float, colour=(0.55, 0.55, 0.6, 1.0),
                visual: bool = True) -> list[int]:
    """Static triangle-mesh bodies holding the boxes, grouped by tile. Returns their body ids.

    Meshes rather than compound shapes: pybullet's createCollisionShapeArray silently keeps
    only the first 16 shapes of an array, and one body per box ray-tests twice as slowly.
    """
    groups: dict[tuple[int, int], list] = {}
    for box in boxes:
        (cx, cy), _ = box
        groups.setdefault((int(cx // TILE), int(cy // TILE)), []).append(box)
    bodies = []
    for key in sorted(groups):
        group = groups[key]
        for start in range(0, len(group), BOXES_PER_MESH):
            vertices, indices = [], []
            for (cx, cy), (hx, hy) in group[start:start + BOXES_PER_MESH]:
                base = len(vertices)
                for z in (0.0, WALL_HEIGHT):
                    vertices += [[cx - hx, cy - hy, z], [cx + hx, cy - hy, z], [cx + hx, cy + hy, z],
                                 [cx - hx, cy + hy, z]]
                for a, b, c in SIDES:
                    indices += [base + a, base + b, base + c]
            shape = pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices, indices=indices,
                                                  flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
            look = -1
            if visual:
                look = pybullet.createVisualShape(pybullet.GEOM_MESH, vertices=vertices, indices=indices,
                                                  rgbaColor=list(colour), physicsClientId=client)
            bodies.append(pybullet.createMultiBody(0, shape, look, basePosition=[0, 0, elevation],
                                                   physicsClientId=client))
    return bodies
