"""A* on the costmap's 8-connected grid, compiled with numba: the same path cost as Dijkstra
(`hal.nav.planner`), found by expanding only what the heuristic leaves open: the larger of the
octile distance and the landmarks' bound (`hal.nav.landmarks`).

It reads a robot's costs where they are (the shared static layer and the robot's overlay) and
keeps its search state in one scratch set per floor, shared by every robot planning in the
process: a plan allocates nothing, and resets only the cells it touched.
"""

from __future__ import annotations

import math
import threading

import numba
import numpy as np

from hal.nav.costmap import INSCRIBED, Costmap
from hal.nav.landmarks import Landmarks
from hal.nav.overlay import SHIFT, TILE
from hal.nav.planner import ESCAPE, Plan
from hal.nav.shared import made_once

SCRATCH_KEPT = 4  # floor sizes whose scratch is kept (a building's floors often share one size)
_scratch = threading.local()  # each thread's scratch by floor size: robots' navigation may step in threads


class Scratch:
    """Search state for one floor's number of cells, all at "not reached" between searches."""

    def __init__(self, cells: int):
        # Cell numbers in 32 bits: a search is a walk over memory, half as much of it is faster.
        self.g = np.full(cells, np.inf)
        self.parent = np.full(cells, -1, dtype=np.int32)
        self.closed = np.zeros(cells, dtype=np.bool_)
        self.heap_key = np.empty(cells + 1, dtype=np.float64)
        self.heap_node = np.empty(cells + 1, dtype=np.int32)
        self.touched = np.empty(cells, dtype=np.int32)

    @staticmethod
    def of(cells: int) -> Scratch:
        """This thread's scratch for floors of this many cells."""
        kept: dict[int, Scratch] = _scratch.__dict__.setdefault("by_cells", {})
        if cells not in kept:
            while len(kept) >= SCRATCH_KEPT:
                kept.pop(next(iter(kept)))
            kept[cells] = Scratch(cells)
        return kept[cells]


@numba.njit(cache=True, nogil=True)
def _cell_cost(flat, marked, near, count, cols, cell):  # pragma: no cover (compiled)
    r, c = cell // cols, cell % cols
    tr, tc = r >> SHIFT, c >> SHIFT
    if count[tr, tc] > 0 and marked[tr, tc, r & (TILE - 1), c & (TILE - 1)]:
        return near[tr, tc, r & (TILE - 1), c & (TILE - 1)]
    return flat[cell]


@numba.njit(cache=True, nogil=True)
def _astar(static_cost: np.ndarray, marked: np.ndarray, near: np.ndarray, count: np.ndarray, start: int, goal: int,
           res: float, limit: float, escape: int, bound: float, g: np.ndarray, parent: np.ndarray, closed: np.ndarray,
           heap_key: np.ndarray, heap_node: np.ndarray, touched: np.ndarray, index: np.ndarray,
           landmarks: np.ndarray) -> np.ndarray:  # pragma: no cover (compiled)
    rows, cols = static_cost.shape
    lm = landmarks.shape[1] if index[goal] >= 0 else 0
    to_goal = np.empty(lm)
    for k in range(lm):
        to_goal[k] = landmarks[index[goal], k]
    flat = static_cost.ravel()
    capacity = len(heap_key)
    size = 0
    gr, gc = goal // cols, goal % cols
    sr, sc = start // cols, start % cols
    dr = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
    dc = np.array([-1, 0, 1, -1, 1, -1, 0, 1])
    step = np.array([1.4142135623730951, 1.0, 1.4142135623730951, 1.0, 1.0, 1.4142135623730951, 1.0,
                     1.4142135623730951]) * res
    g[start] = 0.0
    touched[0], reached = start, 1
    heap_key[0], heap_node[0], size = 0.0, start, 1
    while size > 0:
        node = heap_node[0]
        if heap_key[0] > bound:
            break  # every path left costs more than asked for
        size -= 1
        key, item = heap_key[size], heap_node[size]
        i = 0
        while True:  # sift down
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                child += 1
            if heap_key[child] >= key:
                break
            heap_key[i], heap_node[i] = heap_key[child], heap_node[child]
            i = child
        heap_key[i], heap_node[i] = key, item
        if closed[node]:
            continue
        closed[node] = True
        if node == goal:
            break
        r, c = node // cols, node % cols
        here = _cell_cost(flat, marked, near, count, cols, node)
        for k in range(8):
            r2, c2 = r + dr[k], c + dc[k]
            if r2 < 0 or r2 >= rows or c2 < 0 or c2 >= cols:
                continue
            nxt = r2 * cols + c2
            if closed[nxt]:
                continue
            there = _cell_cost(flat, marked, near, count, cols, nxt)
            if not np.isfinite(there):
                continue
            if there >= limit and (abs(r2 - sr) > escape or abs(c2 - sc) > escape):
                continue  # the robot would touch something there
            tentative = g[node] + step[k] * 0.5 * (here + there)
            if tentative < g[nxt] and size < capacity:
                if g[nxt] == np.inf:
                    touched[reached] = nxt
                    reached += 1
                g[nxt] = tentative
                parent[nxt] = node
                ar, ac = abs(r2 - gr), abs(c2 - gc)
                h = (max(ar, ac) + 0.41421356237309515 * min(ar, ac)) * res  # octile: exact for cost 1
                at = index[nxt]
                if at >= 0:
                    for m in range(lm):
                        bound_m = abs(to_goal[m] - landmarks[at, m])
                        if bound_m > h and np.isfinite(bound_m):
                            h = bound_m
                j = size  # sift up
                size += 1
                f = tentative + h
                while j > 0:
                    up = (j - 1) // 2
                    if heap_key[up] <= f:
                        break
                    heap_key[j], heap_node[j] = heap_key[up], heap_node[up]
                    j = up
                heap_key[j], heap_node[j] = f, nxt
    path = np.empty(0, dtype=np.int64)
    if closed[goal]:
        path = _walk_back(parent, start, goal)
    for k in range(reached):  # leave the scratch as found: nothing reached
        node = touched[k]
        g[node], parent[node], closed[node] = np.inf, -1, False
    return path


@numba.njit(cache=True, nogil=True)
def _walk_back(parent: np.ndarray, start: int, goal: int) -> np.ndarray:  # pragma: no cover (compiled)
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    path = np.empty(length, dtype=np.int64)
    node = goal
    for k in range(length - 1, -1, -1):
        path[k] = node
        node = parent[node]
    return path


def landmarks_of(costmap: Costmap) -> Landmarks:
    """The floor's landmark distances, made the first time any robot on it asks (about a second on
    GDC floor 3): a navigator asks when it makes its maps of a floor, as Dijkstra's graph is made."""
    with made_once:
        marks = costmap.shared.derived.get("landmarks")
        if marks is None:
            marks = costmap.shared.derived["landmarks"] = Landmarks(costmap.grid, costmap.static_cost)
    assert isinstance(marks, Landmarks)
    return marks


def refusal(costmap: Costmap, start: tuple[float, float], goal: tuple[float, float], by_map: bool = False) -> str:
    """Why A* would not search from start to goal at all ("" if it would): an end outside free space
    (by the map alone if `by_map`, else with what the lidar marked), or a goal the static map does not
    join to the start (a search would fail after all the start's side of the floor)."""
    grid = costmap.grid
    for p, what in ((start, "start"), (goal, "goal")):
        r, c = grid.cell_of(*p)
        if by_map:
            free = 0 <= r < grid.rows and 0 <= c < grid.cols and np.isfinite(costmap.static_cost[r, c])
        else:  # cost_at is inf outside the grid
            free = np.isfinite(costmap.cost_at(np.array([p[0]]), np.array([p[1]]))[0])
        if not free:
            return f"the {what} ({p[0]:.2f}, {p[1]:.2f}) is not in free space"
    if not costmap.joined_by_map(start, goal):
        return "no path: the goal cannot be reached from the start"
    return ""


def plan_astar(costmap: Costmap, start: tuple[float, float], goal: tuple[float, float],
               bound: float = math.inf) -> Plan:
    """The cheapest path, or none when it would cost more than `bound` (a search that gives up early)."""
    reason = refusal(costmap, start, goal)
    if reason:
        return Plan(np.empty((0, 2)), math.inf, reason)
    grid, near = costmap.grid, costmap.near
    sr, sc = grid.cell_of(*start)
    gr, gc = grid.cell_of(*goal)
    s = Scratch.of(grid.rows * grid.cols)
    marks = landmarks_of(costmap)
    path = _astar(costmap.static_cost, near.marked, near.cost, near.count, sr * grid.cols + sc,
                  gr * grid.cols + gc, grid.resolution, INSCRIBED, int(ESCAPE / grid.resolution), bound,
                  s.g, s.parent, s.closed, s.heap_key, s.heap_node, s.touched, marks.index, marks.distance)
    if len(path) == 0:
        if math.isfinite(bound):
            return Plan(np.empty((0, 2)), math.inf, f"no path costing at most {bound:.0f}")
        return Plan(np.empty((0, 2)), math.inf, "no path: the goal cannot be reached from the start")
    rows, cols = np.divmod(path, grid.cols)
    res, (ox, oy, _) = grid.resolution, grid.origin
    points = np.column_stack([ox + (cols + 0.5) * res, oy + (rows + 0.5) * res])
    steps = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(0)
    c = costmap.cost_at(points[:, 0], points[:, 1])
    return Plan(points, float((steps * 0.5 * (c[1:] + c[:-1])).sum()))
