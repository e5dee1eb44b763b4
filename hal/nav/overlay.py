"""A robot's additions to the static costs of a floor, by 32 x 32-cell tiles (compiled with numba).

`Overlay` holds, for the cells near what the robot's lidar marked, their distance and cost, and
which cells those are; every other cell reads the shared static layer. Tiles keep what one robot
writes within few memory pages, so memory follows what it has seen. The functions here are the
loops over cells and beams that numpy would make many temporary arrays for.
"""

from __future__ import annotations

import math
import mmap

import numba
import numpy as np

TILE = 32
SHIFT = 5  # log2(TILE)
_NOTHING = np.zeros((0, 0), np.float32)  # a new field over no cells (forget: every marked cell goes)


def sparse_zeros(shape: tuple[int, ...], dtype: type) -> np.ndarray:
    """Zeros whose memory is taken only where they are written: an anonymous mapping of its own.
    (numpy asks the kernel for huge pages for large arrays, and then each write takes 2 MB.)"""
    size = int(np.prod(shape)) * np.dtype(dtype).itemsize
    if size == 0:
        return np.zeros(shape, dtype)
    return np.frombuffer(mmap.mmap(-1, size), dtype=dtype).reshape(shape)


class Overlay:
    """Marked cells with their own distance and cost; everywhere else the static layer holds."""

    def __init__(self, rows: int, cols: int):
        tiles = (-(-rows // TILE), -(-cols // TILE))
        self.rows, self.cols = rows, cols
        self.marked = sparse_zeros(tiles + (TILE, TILE), np.bool_)
        self.distance = sparse_zeros(tiles + (TILE, TILE), np.float32)
        self.cost = sparse_zeros(tiles + (TILE, TILE), np.float32)
        self.count = np.zeros(tiles, dtype=np.int32)  # marked cells per tile

    def full(self, static: np.ndarray, layer: np.ndarray) -> np.ndarray:
        out = static.copy()
        _paint(out, self.marked, layer, self.count)
        return out

    def forget(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Back to the static layer in rows r0:r1, columns c0:c1."""
        _store(self.marked, self.distance, self.cost, self.count, r0, r1, c0, c1, 0, 0, _NOTHING, 1.0, _NOTHING,
               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def store(self, r0: int, r1: int, c0: int, c1: int, s0: int, t0: int, cells: np.ndarray, res: float,
              static_distance: np.ndarray, far: float, shape: tuple[float, float, float, float], top: float,
              half_diagonal: float) -> None:
        """Window r0:r1, c0:c1 from a new distance field over its part from (s0, t0), in cells from
        centre to centre (cv2's distance transform): cells nearer than `far` to a mark (and nearer to
        it than to the walls) take its distance and cost (`hal.nav.costmap.cost_of` with the costs'
        `shape` and `top`; a face is `half_diagonal` cells nearer than a centre), the rest the static ones."""
        radius, safety, inflation, scaling = shape
        _store(self.marked, self.distance, self.cost, self.count, r0, r1, c0, c1, s0, t0,
               np.ascontiguousarray(cells, np.float32), res, static_distance, far, radius, safety, inflation, scaling,
               top, half_diagonal)

    def at_points(self, static: np.ndarray, layer: np.ndarray, x: np.ndarray, y: np.ndarray,
                  origin: tuple[float, float], resolution: float, outside: float) -> np.ndarray:
        """The layer's values at map points (any shape), `outside` beyond the grid."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        out = _at_points(static, self.marked, layer, self.count, x.ravel(), y.ravel(), origin[0], origin[1],
                         resolution, outside)
        return out.reshape(x.shape)

    def cells_cost(self, static_cost: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Cost of the cells with these flat (row-major) indices."""
        return _gather(static_cost.ravel(), self.marked, self.cost, self.count, cells, self.cols)


@numba.njit(cache=True, nogil=True)
def _paint(out, marked, layer, count):  # pragma: no cover (compiled)
    rows, cols = out.shape
    for tr in range(count.shape[0]):
        for tc in range(count.shape[1]):
            if count[tr, tc] == 0:
                continue
            for i in range(TILE):
                r = tr * TILE + i
                if r >= rows:
                    break
                for j in range(TILE):
                    c = tc * TILE + j
                    if c >= cols:
                        break
                    if marked[tr, tc, i, j]:
                        out[r, c] = layer[tr, tc, i, j]


@numba.njit(cache=True, nogil=True)
def _cost(v, radius, safety, inflation, scaling, top):  # pragma: no cover (compiled)
    """`hal.nav.costmap.cost_of` of one distance."""
    inscribed = radius + safety
    if v < radius * 0.5:
        return np.inf
    if v <= inscribed:
        return top
    if v > inscribed + inflation:
        return 1.0
    return 1.0 + (top - 1.0) * math.exp(-scaling * (v - inscribed))


@numba.njit(cache=True, nogil=True)
def _store(marked, distance, cost, count, r0, r1, c0, c1, s0, t0, cells, res, static_distance, far, radius, safety,
           inflation, scaling, top, half_diagonal):  # pragma: no cover (compiled)
    s1, t1 = s0 + cells.shape[0], t0 + cells.shape[1]
    for tr in range(r0 >> SHIFT, ((r1 - 1) >> SHIFT) + 1):
        for tc in range(c0 >> SHIFT, ((c1 - 1) >> SHIFT) + 1):
            a0, a1 = max(tr * TILE, r0), min(tr * TILE + TILE, r1)
            b0, b1 = max(tc * TILE, c0), min(tc * TILE + TILE, c1)
            touches = a0 < s1 and a1 > s0 and b0 < t1 and b1 > t0
            if not touches and count[tr, tc] == 0:
                continue
            for r in range(a0, a1):
                i = r - tr * TILE
                for c in range(b0, b1):
                    j = c - tc * TILE
                    near = False
                    if s0 <= r < s1 and t0 <= c < t1:
                        v = max((cells[r - s0, c - t0] - half_diagonal) * res, 0.0)
                        if v < far and v < static_distance[r, c]:
                            near = True
                            if not marked[tr, tc, i, j]:
                                marked[tr, tc, i, j] = True
                                count[tr, tc] += 1
                            distance[tr, tc, i, j] = v
                            cost[tr, tc, i, j] = _cost(v, radius, safety, inflation, scaling, top)
                    if not near and count[tr, tc] > 0 and marked[tr, tc, i, j]:
                        marked[tr, tc, i, j] = False
                        count[tr, tc] -= 1


@numba.njit(cache=True, nogil=True)
def _at_points(static, marked, layer, count, x, y, ox, oy, res, outside):  # pragma: no cover (compiled)
    rows, cols = static.shape
    out = np.empty(len(x), dtype=np.float32)
    for n in range(len(x)):
        r, c = math.floor((y[n] - oy) / res), math.floor((x[n] - ox) / res)
        if not (0 <= r < rows and 0 <= c < cols):
            out[n] = outside
            continue
        tr, tc = r >> SHIFT, c >> SHIFT
        if count[tr, tc] > 0 and marked[tr, tc, r & (TILE - 1), c & (TILE - 1)]:
            out[n] = layer[tr, tc, r & (TILE - 1), c & (TILE - 1)]
        else:
            out[n] = static[r, c]
    return out


@numba.njit(cache=True, nogil=True)
def _gather(static_flat, marked, layer, count, cells, cols):  # pragma: no cover (compiled)
    out = np.empty(len(cells), dtype=np.float32)
    for n in range(len(cells)):
        cell = cells[n]
        r, c = cell // cols, cell % cols
        tr, tc = r >> SHIFT, c >> SHIFT
        if count[tr, tc] > 0 and marked[tr, tc, r & (TILE - 1), c & (TILE - 1)]:
            out[n] = layer[tr, tc, r & (TILE - 1), c & (TILE - 1)]
        else:
            out[n] = static_flat[cell]
    return out


@numba.njit(cache=True, nogil=True)
def clear_and_mark(obstacles, marks, static_distance, x, y, ox, oy, res, theta, angles, spacing, reach, hit,
                   ranges):  # pragma: no cover (compiled)
    """Clear each marked cell a beam passes (its centre nearer than a cell before the reach of the
    beam nearest its bearing); mark the cells of the beams' hits where `hit`, unless they are (next
    to) the map's own walls. `angles` (ascending, `spacing` apart) are the beams' in the robot's
    frame. The walk is over the marked cells in reach, not along the beams: `marks` counts the
    marked cells of each tile, and a tile without any has nothing to clear. Returns how many cells
    it cleared or marked."""
    rows, cols = obstacles.shape
    changed = 0
    n = len(angles)
    reach_max = 0.0
    for k in range(n):
        reach_max = max(reach_max, reach[k])
    r0 = max(math.floor((y - reach_max - oy) / res), 0) >> SHIFT
    r1 = min(math.floor((y + reach_max - oy) / res), rows - 1) >> SHIFT
    c0 = max(math.floor((x - reach_max - ox) / res), 0) >> SHIFT
    c1 = min(math.floor((x + reach_max - ox) / res), cols - 1) >> SHIFT
    for tr in range(r0, r1 + 1):
        for tc in range(c0, c1 + 1):
            if marks[tr, tc] == 0:
                continue
            for r in range(tr * TILE, min(tr * TILE + TILE, rows)):
                for c in range(tc * TILE, min(tc * TILE + TILE, cols)):
                    if not obstacles[r, c]:
                        continue
                    dx, dy = ox + (c + 0.5) * res - x, oy + (r + 0.5) * res - y
                    d = math.hypot(dx, dy)
                    if not d < reach_max - res:
                        continue
                    bearing = math.atan2(dy, dx) - theta
                    bearing = (bearing + math.pi) % (2.0 * math.pi) - math.pi
                    lo, hi = 0, n  # the first beam at or after the bearing
                    while lo < hi:
                        mid = (lo + hi) // 2
                        if angles[mid] < bearing:
                            lo = mid + 1
                        else:
                            hi = mid
                    best, gap = -1, np.inf
                    for k in (lo - 1, lo, 0, n - 1):  # either side, and across the wrap of a full turn
                        if 0 <= k < n:
                            off = abs((bearing - angles[k] + math.pi) % (2.0 * math.pi) - math.pi)
                            if off < gap:
                                best, gap = k, off
                    if best >= 0 and gap <= 0.5 * spacing + 1e-9 and d < reach[best] - res:
                        obstacles[r, c] = False
                        marks[tr, tc] -= 1
                        changed += 1
    for k in range(n):
        if not hit[k]:
            continue
        a = theta + angles[k]
        r = math.floor((y + math.sin(a) * ranges[k] - oy) / res)
        c = math.floor((x + math.cos(a) * ranges[k] - ox) / res)
        if 0 <= r < rows and 0 <= c < cols and static_distance[r, c] > 2 * res and not obstacles[r, c]:
            obstacles[r, c] = True
            marks[r >> SHIFT, c >> SHIFT] += 1
            changed += 1
    return changed


@numba.njit(cache=True, nogil=True)
def bounds(obstacles, marks, r0, r1, c0, c1):  # pragma: no cover (compiled)
    """(any, first row, last row + 1, first col, last col + 1) of the marks in the window."""
    lo_r, hi_r, lo_c, hi_c = r1, r0, c1, c0
    for tr in range(r0 >> SHIFT, ((r1 - 1) >> SHIFT) + 1):
        for tc in range(c0 >> SHIFT, ((c1 - 1) >> SHIFT) + 1):
            if marks[tr, tc] == 0:
                continue
            for r in range(max(tr * TILE, r0), min(tr * TILE + TILE, r1)):
                for c in range(max(tc * TILE, c0), min(tc * TILE + TILE, c1)):
                    if obstacles[r, c]:
                        lo_r, hi_r = min(lo_r, r), max(hi_r, r + 1)
                        lo_c, hi_c = min(lo_c, c), max(hi_c, c + 1)
    return hi_r > lo_r, lo_r, hi_r, lo_c, hi_c
