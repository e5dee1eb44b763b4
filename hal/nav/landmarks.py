"""Landmark distances, the heuristic that makes A* fast across a large floor (ALT: A*, landmarks and
the triangle inequality; Goldberg & Harrelson 2005).

The octile distance is a weak guide where corridors cost more than open floor: A* with it still
expands most of GDC floor 3 for a path across it. From a few landmarks far apart, the exact path
cost to every cell of the static map is computed once per floor (scipy's Dijkstra) and shared by
every robot; |d(L, goal) - d(L, n)| is then a lower bound on the cost from n to the goal (the
triangle inequality), and what a robot's lidar adds only raises costs, so it stays one. Cells
outside the static graph (where the robot would touch a wall) fall back on the octile distance.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hal.nav.planner import grid_edges
from world.occupancy import OccupancyGrid

COUNT = 8


class Landmarks:
    """`distance[node, k]`: the static path cost from landmark k to each node of the floor's graph
    (inf where it cannot be reached), a node's costs side by side (A* reads them together: one cache
    line, not one per landmark); `index[cell]`: a cell's node (-1: not in the graph)."""

    def __init__(self, grid: OccupancyGrid, static_cost: np.ndarray, count: int = COUNT):
        cells, index, ends, length = grid_edges(grid, static_cost)
        c = static_cost.ravel()[cells].astype(np.float64)
        n = len(cells)
        graph = csr_matrix((length * 0.5 * (c[ends[0]] + c[ends[1]]), ends), shape=(n, n))
        del ends, length
        self.index = index.astype(np.int32)
        if n == 0:
            self.distance = np.zeros((0, 0), dtype=np.float32)
            return
        # Far apart: each next landmark is the node farthest (by path) from those chosen, starting from
        # the farthest from the widest open spot.
        seed = int(np.argmax(c < 1.5)) if np.any(c < 1.5) else 0
        nearest = dijkstra(graph, indices=seed)
        found: list[np.ndarray] = []
        for _ in range(min(count, n)):
            reachable = np.isfinite(nearest)
            pick = int(np.argmax(np.where(reachable, nearest, -1.0)))
            found.append(dijkstra(graph, indices=pick).astype(np.float32))
            nearest = np.minimum(nearest, found[-1]) if len(found) > 1 else found[-1].astype(np.float64)
        self.distance = np.ascontiguousarray(np.array(found).T)
        self.distance.flags.writeable = False
        self.index.flags.writeable = False
