"""The global planner of the BWIBots' NavFn: Dijkstra on the costmap's 8-connected grid, on scipy's
sparse graphs (`hal.nav.astar` is the other). Both minimise the same path cost: length times the
mean cost of the two cells of each step, so paths keep to the middle of corridors.

The graph of a floor is built once (`GridGraph`) and its structure shared by the robots on that
floor (`GridGraph.alike`); each plan only refreshes the robot's own edge weights from its current
costs, so a plan after an obstacle appears costs no setup.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from hal.nav.costmap import ESCAPE, INSCRIBED, Costmap, StaticCosts
from world.occupancy import OccupancyGrid

STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))  # each undirected 8-neighbour step once
BOUND = 3.0  # first search radius of Dijkstra, in path cost per metre of straight line
LETHAL = 1e9  # weight of a cell the robot cannot be in


@dataclass
class Plan:
    """A path in map coordinates (metres), or why there is none."""

    points: np.ndarray  # (n, 2)
    cost: float
    reason: str = ""

    @property
    def found(self) -> bool:
        return len(self.points) > 0

    @property
    def length(self) -> float:
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum()) if len(self.points) > 1 else 0.0


def nearest(points: np.ndarray, x: float, y: float) -> tuple[int, float]:
    """The index of the path point nearest (x, y), and the metres from there to the path's end: to
    that point, then along the path (a robot's progress is measured along its plan)."""
    index, left = _nearest(points, x, y)
    return int(index), float(left)


def ahead(points: np.ndarray, index: int, metres: float) -> int:
    """The index of the first path point at least `metres` along it from point `index` (else the last)."""
    return int(_ahead(points, index, metres))


@numba.njit(cache=True, nogil=True)
def _nearest(points: np.ndarray, x: float, y: float) -> tuple[int, float]:  # pragma: no cover (compiled)
    best, gap = 0, np.inf
    for i in range(len(points)):
        d = math.hypot(points[i, 0] - x, points[i, 1] - y)
        if d < gap:
            best, gap = i, d
    left = gap
    for i in range(best, len(points) - 1):
        left += math.hypot(points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1])
    return best, left


@numba.njit(cache=True, nogil=True)
def _ahead(points: np.ndarray, index: int, metres: float) -> int:  # pragma: no cover (compiled)
    along = 0.0
    for i in range(index, len(points) - 1):
        if along >= metres:
            return i
        along += math.hypot(points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1])
    return len(points) - 1


def grid_edges(grid: OccupancyGrid, static_cost: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                     tuple[np.ndarray, np.ndarray], np.ndarray]:
    """The cells where the robot fits (cost below INSCRIBED), each cell's node (-1: none), and the
    8-neighbour edges between them in both directions (their ends as nodes, their lengths in metres)."""
    rows, cols = static_cost.shape
    cells = np.flatnonzero((static_cost < INSCRIBED).ravel())
    index = np.full(rows * cols, -1, dtype=np.int64)
    index[cells] = np.arange(len(cells))
    rr, cc = np.divmod(cells, cols)
    heads, tails, lengths = [], [], []
    for dr, dc in STEPS:
        r2, c2 = rr + dr, cc + dc
        inside = (r2 >= 0) & (r2 < rows) & (c2 >= 0) & (c2 < cols)
        a = np.flatnonzero(inside)
        b = index[r2[inside] * cols + c2[inside]]
        linked = b >= 0
        heads.append(a[linked])
        tails.append(b[linked])
        lengths.append(np.full(int(linked.sum()), math.hypot(dr, dc)))
    head, tail, length = np.concatenate(heads), np.concatenate(tails), np.concatenate(lengths)
    return cells, index, (np.concatenate([head, tail]), np.concatenate([tail, head])), \
        np.concatenate([length, length]) * grid.resolution


class GridGraph:
    """The cells where the robot fits in the static map (cost below INSCRIBED) as a sparse graph.

    Leaving out the band where the robot would touch a wall keeps the graph a third smaller
    (and Dijkstra a third faster) on GDC floor 3; a start or goal in that band is attached to
    the nearest cell where the robot fits.
    """

    def __init__(self, grid: OccupancyGrid, static_cost: np.ndarray):
        self.grid = grid
        self.cells, self.index, self.ends, self.length = grid_edges(grid, static_cost)
        n = len(self.cells)
        # Build once with each edge's id as its weight, to learn where scipy put each edge.
        graph = csr_matrix((np.arange(1, len(self.length) + 1, dtype=np.float64), self.ends), shape=(n, n))
        self.order = graph.data.astype(np.int64) - 1
        self.slot = np.empty_like(self.order)  # edge id -> its place in graph.data
        self.slot[self.order] = np.arange(len(self.order))
        # The edges at each node (both directions), to reweigh only around nodes whose cost changed.
        incident = csr_matrix((np.ones(2 * len(self.length), np.int8),
                               (np.concatenate(self.ends), np.tile(np.arange(len(self.length)), 2))),
                              shape=(n, len(self.length)))
        self.incident_ptr, self.incident_edges = incident.indptr, incident.indices
        self.graph = graph
        self.version: tuple = ()
        self.node_cost: np.ndarray | None = None  # the per-node cost the weights were last taken from

    def alike(self) -> GridGraph:
        """A graph of the same floor sharing this one's structure, with weights of its own."""
        twin = object.__new__(GridGraph)
        twin.__dict__.update(self.__dict__)
        twin.graph = csr_matrix((self.graph.data.copy(), self.graph.indices, self.graph.indptr),
                                shape=self.graph.shape, copy=False)
        twin.version, twin.node_cost = (), None
        twin._prototype = self  # kept alive while a robot plans on its structure
        return twin

    def _nodes_near(self, row: int, col: int, radius: float) -> np.ndarray:
        reach = int(radius / self.grid.resolution)
        window = self.index.reshape(self.grid.rows, self.grid.cols)[
            max(row - reach, 0):row + reach + 1, max(col - reach, 0):col + reach + 1]
        return window[window >= 0]

    def node(self, row: int, col: int, snap: float = 0.6) -> int:
        """The graph node at a cell, or the nearest one within `snap` metres (-1: none)."""
        if not (0 <= row < self.grid.rows and 0 <= col < self.grid.cols):
            return -1
        found = int(self.index[row * self.grid.cols + col])
        if found >= 0:
            return found
        reach = int(snap / self.grid.resolution)
        r0, c0 = max(row - reach, 0), max(col - reach, 0)
        window = self.index.reshape(self.grid.rows, self.grid.cols)[r0:row + reach + 1, c0:col + reach + 1]
        near = np.argwhere(window >= 0)
        if len(near) == 0:
            return -1
        best = near[np.argmin(((near - [row - r0, col - c0]) ** 2).sum(axis=1))]
        return int(window[best[0], best[1]])

    def refresh(self, costmap: Costmap, version: int, start: tuple[int, int] | None = None) -> None:
        """Take edge weights from `costmap`, unless they are already from this `version` of it.

        Cells where the robot would touch something (cost INSCRIBED or more) stay nodes at a
        prohibitive weight, except around `start`: a robot standing there may drive out.
        """
        key = (version, start)
        if key == self.version:
            return
        self.version = key
        c = costmap.near.cells_cost(costmap.static_cost, self.cells).astype(np.float64)
        blocked = ~(c < INSCRIBED)
        if start is not None:
            near = self._nodes_near(*start, ESCAPE)
            blocked[near] &= ~np.isfinite(c[near])
        c = np.where(blocked, LETHAL, c)
        previous, self.node_cost = self.node_cost, c
        changed = np.flatnonzero(c != previous) if previous is not None else None
        if changed is None or len(changed) > len(c) // 8:
            weight = self.length * 0.5 * (c[self.ends[0]] + c[self.ends[1]])
            self.graph.data = weight[self.order]
            return
        # A new scan changes the obstacle layer around the robot only: reweigh the edges there.
        starts, stops = self.incident_ptr[changed], self.incident_ptr[changed + 1]
        counts = stops - starts
        if not counts.sum():
            return
        positions = np.repeat(stops - counts.cumsum(), counts) + np.arange(counts.sum())
        edges = np.unique(self.incident_edges[positions])
        a, b = self.ends[0][edges], self.ends[1][edges]
        self.graph.data[self.slot[edges]] = self.length[edges] * 0.5 * (c[a] + c[b])


def refusal(graph: GridGraph, start: tuple[float, float], goal: tuple[float, float]) -> str:
    """Why Dijkstra would not search from start to goal at all ("" if it would): an end with no node near it."""
    return _ends(graph, start, goal)[2]


def _ends(graph: GridGraph, start: tuple[float, float], goal: tuple[float, float]) -> tuple[int, int, str]:
    s = graph.node(*graph.grid.cell_of(*start))
    g = graph.node(*graph.grid.cell_of(*goal))
    if s < 0:
        return s, g, f"the start ({start[0]:.2f}, {start[1]:.2f}) is not in free space"
    if g < 0:
        return s, g, f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is not in free space"
    return s, g, ""


def _points(graph: GridGraph, nodes: list[int]) -> np.ndarray:
    cells = graph.cells[np.array(nodes, dtype=np.int64)]
    rows, cols = np.divmod(cells, graph.grid.cols)
    res, (ox, oy, _) = graph.grid.resolution, graph.grid.origin
    return np.column_stack([ox + (cols + 0.5) * res, oy + (rows + 0.5) * res])


def plan_dijkstra(graph: GridGraph, costmap: Costmap, start: tuple[float, float], goal: tuple[float, float],
                  version: int = 0) -> Plan:
    """Dijkstra from start over the graph; `version` names the state of `costmap` (same version: same costs)."""
    s, g, why = _ends(graph, start, goal)
    if why:
        return Plan(np.empty((0, 2)), math.inf, why)
    graph.refresh(costmap, version, graph.grid.cell_of(*start))
    # Explore only as far as a path of this cost first (most plans end there, and it halves the
    # time on GDC floor 3); search everything only if the goal lies beyond it.
    straight = math.hypot(goal[0] - start[0], goal[1] - start[1])
    distance, previous = dijkstra(graph.graph, indices=s, return_predecessors=True, limit=BOUND * straight + 5.0)
    if not np.isfinite(distance[g]):
        distance, previous = dijkstra(graph.graph, indices=s, return_predecessors=True)
    # One step into a cell the robot cannot be in costs at least half a cell times LETHAL.
    if not np.isfinite(distance[g]) or distance[g] >= 0.5 * graph.grid.resolution * LETHAL:
        return Plan(np.empty((0, 2)), math.inf, "no path: the goal cannot be reached from the start")
    nodes = [g]
    while nodes[-1] != s:
        nodes.append(int(previous[nodes[-1]]))
    return Plan(_points(graph, nodes[::-1]), float(distance[g]))


def thinned(points: np.ndarray, spacing: float) -> list[tuple[float, float]]:
    """A path's points about `spacing` metres apart along it, first and last kept, to the centimetre
    (to draw it, or to record it in a trace)."""
    if len(points) == 0:
        return []
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    keep = np.flatnonzero(np.diff(np.floor(along / spacing), prepend=-1.0) > 0)
    if keep[-1] != len(points) - 1:
        keep = np.append(keep, len(points) - 1)
    return [(round(float(x), 2), round(float(y), 2)) for x, y in points[keep]]


def in_driveable_part(grid: OccupancyGrid, shared: StaticCosts, x: float, y: float) -> bool:
    """Whether the static map lets the robot's centre be at (x, y) (a finite cost) in the floor's
    driveable part (within ESCAPE of the largest region it joins up): not a pocket, nor a room whose
    doorways the map leaves too narrow to plan through."""
    row, col = grid.cell_of(x, y)
    if not (0 <= row < grid.rows and 0 <= col < grid.cols) or not np.isfinite(shared.cost[row, col]):
        return False
    near = int(ESCAPE / grid.resolution)
    box = shared.regions[max(row - near, 0):row + near + 1, max(col - near, 0):col + near + 1]
    return bool(np.any(box == shared.main_region))


def where_it_fits(costmap: Costmap, graph: GridGraph | None) -> Callable[[float, float], bool]:
    """Whether the robot can be at (x, y) by the static map: where the planner can start from, in the
    floor's driveable part (the largest the map joins up): not a pocket it could never have driven into."""
    grid = costmap.grid

    def fits(x: float, y: float) -> bool:
        row, col = grid.cell_of(x, y)
        if graph is not None and 0 <= row < grid.rows and 0 <= col < grid.cols and graph.node(row, col) < 0:
            return False
        return in_driveable_part(grid, costmap.shared, x, y)

    return fits
