"""Walls for the simulation: the outline of an occupancy grid's occupied cells, merged into long
segments and built as a few static triangle-mesh bodies (never one body per cell).
"""

from __future__ import annotations

import numpy as np
import pybullet

from world.occupancy import OccupancyGrid

WALL_HEIGHT = 2.0

TILE = 10.0  # metres: walls are grouped by tile so a ray only tests the bodies near it
SEGMENTS_PER_MESH = 2000  # pybullet refuses meshes of more than about 8,000 vertices


def boundary_segments(grid: OccupancyGrid, mask: np.ndarray) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The outline of the True cells: segments on cell edges between a True and a False cell,
    merged along rows and columns. Only these faces can be seen or touched from free space."""
    res, (ox, oy, _) = grid.resolution, grid.origin
    m = np.pad(mask.astype(np.int8), 1)
    segments = []
    # Padded index i is grid index i - 1. horizontal[k] marks the edge between grid rows k - 1
    # and k, which lies at y = oy + k * res; vertical[:, k] likewise at x = ox + k * res.
    horizontal = np.diff(m, axis=0) != 0
    for k in range(horizontal.shape[0]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], horizontal[k].astype(np.int8), [0]])))
        y = oy + k * res
        for c0, c1 in zip(edges[0::2], edges[1::2]):
            segments.append(((ox + (c0 - 1) * res, y), (ox + (c1 - 1) * res, y)))
    vertical = np.diff(m, axis=1) != 0
    for k in range(vertical.shape[1]):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], vertical[:, k].astype(np.int8), [0]])))
        x = ox + k * res
        for r0, r1 in zip(edges[0::2], edges[1::2]):
            segments.append(((x, oy + (r0 - 1) * res), (x, oy + (r1 - 1) * res)))
    return segments


def build_walls(client: int, segments: list, origin: tuple[float, float, float],
                colour=(0.55, 0.55, 0.6, 1.0), visual: bool = True) -> list[int]:
    """Static triangle-mesh bodies of vertical wall faces over `segments`, grouped by tile.

    Faces rather than boxes: a box per merged rectangle also has faces between neighbouring
    boxes and tops, which cost ray tests and show nothing. Meshes rather than compound shapes:
    pybullet's createCollisionShapeArray silently keeps only the first 16 shapes of an array.
    """
    groups: dict[tuple[int, int], list] = {}
    for seg in segments:
        (x0, y0), (x1, y1) = seg
        groups.setdefault((int((x0 + x1) / 2 // TILE), int((y0 + y1) / 2 // TILE)), []).append(seg)
    bodies = []
    for key in sorted(groups):
        group = groups[key]
        for start in range(0, len(group), SEGMENTS_PER_MESH):
            vertices, indices = [], []
            for (x0, y0), (x1, y1) in group[start:start + SEGMENTS_PER_MESH]:
                base = len(vertices)
                vertices += [[x0, y0, 0.0], [x1, y1, 0.0], [x1, y1, WALL_HEIGHT], [x0, y0, WALL_HEIGHT]]
                indices += [base, base + 1, base + 2, base, base + 2, base + 3]
            shape = pybullet.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices, indices=indices,
                                                  flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
            look = -1
            if visual:
                # The renderer culls back faces: draw each face both ways round so it shows from either side.
                both = indices + [i for k in range(0, len(indices), 3) for i in indices[k:k + 3][::-1]]
                look = pybullet.createVisualShape(pybullet.GEOM_MESH, vertices=vertices, indices=both,
                                                  rgbaColor=list(colour), physicsClientId=client)
            # A static rigid body (maximal coordinates) ray-tests a little faster than a multibody.
            bodies.append(pybullet.createMultiBody(0, shape, look, basePosition=list(origin),
                                                   useMaximalCoordinates=True, physicsClientId=client))
    return bodies
