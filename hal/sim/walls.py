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
    # Padded index i is grid index i - 1. horizontal[k] marks the edge between grid rows k - 1
    # and k, which lies at y = oy + k * res; vertical[:, k] likewise at x = ox + k * res.
    k, c0, c1 = _runs(np.diff(m, axis=0) != 0)
    y = (oy + k * res).tolist()
    horizontal = zip(zip((ox + (c0 - 1) * res).tolist(), y), zip((ox + (c1 - 1) * res).tolist(), y))
    k, r0, r1 = _runs((np.diff(m, axis=1) != 0).T)
    x = (ox + k * res).tolist()
    vertical = zip(zip(x, (oy + (r0 - 1) * res).tolist()), zip(x, (oy + (r1 - 1) * res).tolist()))
    return [*horizontal, *vertical]


def _runs(edges: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each run of True in each row of `edges`, row by row and left to right: (row, first, one past
    the last). A whole grid at once: a loop over the rows took a third of a second on a GDC floor."""
    rows, at = np.nonzero(np.diff(np.pad(edges.astype(np.int8), ((0, 0), (1, 1))), axis=1))
    return rows[0::2], at[0::2], at[1::2]  # a row's switches pair up: on, off, on, off ...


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
