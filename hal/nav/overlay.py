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
        _store(self.marked, self.distance, self.cost, self.count, r0, r1, c0, c1, 0, 0, _NOTHING, _NOTHING,
               _NOTHING, 0.0)

    def store(self, r0: int, r1: int, c0: int, c1: int, s0: int, t0: int, distance: np.ndarray, cost: np.ndarray,
              static_distance: np.ndarray, far: float) -> None:
        """Window r0:r1, c0:c1 from a new distance field over its part from (s0, t0): cells nearer
        than `far` to a mark (and nearer to it than to the walls) take its values, the rest the static ones."""
        _store(self.marked, self.distance, self.cost, self.count, r0, r1, c0, c1, s0, t0,
               np.ascontiguousarray(distance, np.float32), np.ascontiguousarray(cost, np.float32),
               static_distance, far)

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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _store(marked, distance, cost, count, r0, r1, c0, c1, s0, t0, d, k, static_distance,
           far):  # pragma: no cover (compiled)
    s1, t1 = s0 + d.shape[0], t0 + d.shape[1]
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
                        v = d[r - s0, c - t0]
                        if v < far and v < static_distance[r, c]:
                            near = True
                            if not marked[tr, tc, i, j]:
                                marked[tr, tc, i, j] = True
                                count[tr, tc] += 1
                            distance[tr, tc, i, j] = v
                            cost[tr, tc, i, j] = k[r - s0, c - t0]
                    if not near and count[tr, tc] > 0 and marked[tr, tc, i, j]:
                        marked[tr, tc, i, j] = False
                        count[tr, tc] -= 1


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def clear_and_mark(obstacles, marks, static_distance, x, y, ox, oy, res, cos_a, sin_a, reach, hit, ranges,
                   steps):  # pragma: no cover (compiled)
    """Clear the cells each beam passes (every half cell, up to a cell before its reach); mark the
    cells of its hit where `hit`, unless they are (next to) the map's own walls. `marks` counts the
    marked cells of each tile: where no tile within reach has any, there is nothing to clear."""
    rows, cols = obstacles.shape
    reach_max = steps[-1] + res if len(steps) else 0.0
    r0 = max(math.floor((y - reach_max - oy) / res), 0) >> SHIFT
    r1 = min(math.floor((y + reach_max - oy) / res), rows - 1) >> SHIFT
    c0 = max(math.floor((x - reach_max - ox) / res), 0) >> SHIFT
    c1 = min(math.floor((x + reach_max - ox) / res), cols - 1) >> SHIFT
    near = False
    for tr in range(r0, r1 + 1):
        for tc in range(c0, c1 + 1):
            if marks[tr, tc] > 0:
                near = True
    for n in range(len(cos_a) if near else 0):
        limit = reach[n] - res
        for s in steps:
            if not s < limit:
                break
            r = math.floor((y + sin_a[n] * s - oy) / res)
            c = math.floor((x + cos_a[n] * s - ox) / res)
            if 0 <= r < rows and 0 <= c < cols and obstacles[r, c]:
                obstacles[r, c] = False
                marks[r >> SHIFT, c >> SHIFT] -= 1
    for n in range(len(cos_a)):
        if not hit[n]:
            continue
        r = math.floor((y + sin_a[n] * ranges[n] - oy) / res)
        c = math.floor((x + cos_a[n] * ranges[n] - ox) / res)
        if 0 <= r < rows and 0 <= c < cols and static_distance[r, c] > 2 * res and not obstacles[r, c]:
            obstacles[r, c] = True
            marks[r >> SHIFT, c >> SHIFT] += 1


@numba.njit(cache=True)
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
