"""Global relocalization: where on this floor's map could a scan have been taken?

A correlative scan match (as in Olson 2009, and the global search of Karto and Cartographer):
every free pose on a coarse lattice (a quarter metre, 5 degrees) is scored by how close the scan's
endpoints fall to the map's walls on a blurred likelihood field, leaving out the worst fifth of the
beams (people, furniture the map lacks). The best distinct poses are the hypotheses a lost particle
filter restarts from ("sensor resetting", Lenser & Veloso 2000); driving on lets the filter tell
them apart where the building repeats itself (identical offices score alike from the inside).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from hal.interfaces import LidarScan, Pose2D, wrap_angle
from hal.robot_description import in_base
from world.occupancy import OccupancyGrid

Within = Callable[[float, float], bool]  # whether a point (x, y) is in a part of the map
Z_RAND = 0.1  # weight of the "random return" part of the likelihood field


@dataclass(frozen=True)
class SearchConfig:
    step: float = 0.25  # metres between candidate positions
    headings: int = 72  # candidate headings per position (5 degrees apart)
    beams: int = 60
    sigma: float = 0.4  # metres: blurrier than the filter's field, so a lattice pose near the truth still scores
    clearance: float = 0.25  # metres from the nearest wall for a candidate position
    trim: float = 0.2  # share of the worst-fitting beams left out of each score
    hypotheses: int = 24
    separation: float = 1.0  # metres between two hypotheses kept


class GlobalSearch:
    """The candidate lattice and blurred field of one map, built once; `best(scan)` per relocalization."""

    def __init__(self, grid: OccupancyGrid, max_range: float, config: SearchConfig | None = None):
        self.grid, self.max_range = grid, max_range
        self.config = c = config or SearchConfig()
        occupied = grid.cells >= 50
        distance = cv2.distanceTransform((~occupied).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        distance *= grid.resolution
        p = (1 - Z_RAND) * np.exp(-(distance ** 2) / (2 * c.sigma ** 2)) + Z_RAND / max_range
        self.log_field = np.log(p).astype(np.float32)
        self.outside = np.float32(math.log(Z_RAND / max_range))
        every = max(1, int(round(c.step / grid.resolution)))
        open_space = (grid.cells == 0) & (distance > c.clearance)
        lattice = np.zeros_like(open_space)
        lattice[::every, ::every] = True
        self.rows, self.cols = np.nonzero(open_space & lattice)
        self._within: tuple[Within, np.ndarray] | None = None  # the last part of the map searched, its candidates

    def _beams(self, scan: LidarScan) -> tuple[np.ndarray, np.ndarray, int] | None:
        """The beams scored (angles, ranges) and how many of the best-fitting of them count."""
        usable = np.flatnonzero(np.isfinite(scan.ranges) & (scan.ranges < self.max_range))
        if len(usable) == 0:
            return None
        pick = usable[np.linspace(0, len(usable) - 1, min(self.config.beams, len(usable))).astype(int)]
        kept = max(1, int(round(len(pick) * (1 - self.config.trim))))
        angles, ranges = scan.angles[pick], scan.ranges[pick]
        if scan.mount != (0.0, 0.0, 0.0):  # candidates are poses of the base: beams as seen from its centre
            x, y = in_base(angles, ranges, scan.mount)
            angles, ranges = np.arctan2(y, x), np.hypot(x, y)
        return angles, ranges, kept

    def score(self, scan: LidarScan, pose: Pose2D) -> float:
        """The score `best` gives a candidate at `pose` (mean log-likelihood of the kept beams)."""
        beams = self._beams(scan)
        if beams is None:
            return 0.0
        angles, ranges, kept = beams
        g = self.grid
        row, col = g.cell_of(pose.x, pose.y)
        rows = row + np.rint(ranges * np.sin(angles + pose.theta) / g.resolution).astype(np.int32)
        cols = col + np.rint(ranges * np.cos(angles + pose.theta) / g.resolution).astype(np.int32)
        inside = (rows >= 0) & (cols >= 0) & (rows < g.rows) & (cols < g.cols)
        per_beam = np.where(inside, self.log_field[np.clip(rows, 0, g.rows - 1), np.clip(cols, 0, g.cols - 1)],
                            self.outside)
        return float(np.sort(per_beam)[len(per_beam) - kept:].sum() / kept)

    def best(self, scan: LidarScan, within: Within | None = None) -> list[tuple[Pose2D, float]]:
        """The best-scoring distinct poses for `scan`, best first, with their scores (mean log-likelihood per
        beam); only candidates `within` a part of the map, if given (a room a person named: the floor's best
        places may all lie elsewhere when the scan is full of what the map lacks)."""
        c, g = self.config, self.grid
        beams = self._beams(scan)
        candidates = self._candidates(within)
        if beams is None or len(candidates) == 0:
            return []
        angles, ranges, kept = beams
        thetas = np.array([self._heading(h) for h in range(c.headings)])[:, None]
        d_cols = np.rint(ranges * np.cos(angles + thetas) / g.resolution).astype(np.int32)
        d_rows = np.rint(ranges * np.sin(angles + thetas) / g.resolution).astype(np.int32)
        rows, cols = self.rows[candidates].astype(np.int32), self.cols[candidates].astype(np.int32)
        drop = len(angles) - kept
        # Only the best 50 x `hypotheses` scores are ever looked at (_distinct). A pose's score (its best
        # `kept` beams) is at least kept / n of the sum over all its beams, and at most that sum less `drop`
        # times its worst beam: poses whose upper bound is below the best 50 x `hypotheses` lower bounds are
        # not scored in full (the trimming costs six times the sum; most of the floor is left out).
        total, worst = _sums(rows, cols, d_rows, d_cols, self.log_field, self.outside)
        top = min(total.size, 50 * c.hypotheses)
        floor = np.partition((total * (kept / len(angles))).ravel(), total.size - top)[total.size - top]
        heading, candidate = np.nonzero(total - drop * worst >= floor - 1e-6 * abs(floor))
        scores = np.full(total.shape, -np.inf, np.float32)
        scores[heading, candidate] = _trimmed_sums(rows[candidate], cols[candidate], d_rows[heading],
                                                   d_cols[heading], self.log_field, self.outside, drop)
        return self._distinct(scores, kept, candidates)

    def _candidates(self, within: Within | None) -> np.ndarray:
        """The indices of the lattice's candidates `within` the part of the map (all of them without one)."""
        if within is None:
            return np.arange(len(self.rows))
        cached = self._within  # one search serves every robot on the floor (a fleet's, in threads)
        if cached is None or cached[0] is not within:
            g = self.grid
            xs, ys = g.origin[0] + (self.cols + 0.5) * g.resolution, g.origin[1] + (self.rows + 0.5) * g.resolution
            cached = (within, np.flatnonzero([within(float(x), float(y)) for x, y in zip(xs, ys)]))
            self._within = cached
        return cached[1]

    def _heading(self, h: int) -> float:
        return -math.pi + 2 * math.pi * h / self.config.headings

    def _distinct(self, scores: np.ndarray, kept: int,
                  candidates: np.ndarray | None = None) -> list[tuple[Pose2D, float]]:
        """Best first, each at least `separation` from those before it or turned 45 degrees from them
        (`scores` per heading and candidate: of the lattice's `candidates`, by default all of them)."""
        c, g = self.config, self.grid
        candidates = np.arange(len(self.rows)) if candidates is None else candidates
        flat = scores.ravel()
        top = np.argpartition(flat, -min(len(flat), 50 * c.hypotheses))[-50 * c.hypotheses:]
        found: list[tuple[Pose2D, float]] = []
        for k in top[np.argsort(flat[top], kind="stable")[::-1]]:
            h, i = divmod(int(k), len(candidates))
            i = int(candidates[i])
            pose = Pose2D(float(g.origin[0] + (self.cols[i] + 0.5) * g.resolution),
                          float(g.origin[1] + (self.rows[i] + 0.5) * g.resolution), self._heading(h))
            if all(math.hypot(pose.x - p.x, pose.y - p.y) >= c.separation
                   or abs(wrap_angle(pose.theta - p.theta)) > math.pi / 4 for p, _ in found):
                found.append((pose, float(flat[k]) / kept))
                if len(found) == c.hypotheses:
                    break
        return found


@numba.njit(cache=True, nogil=True)
def _sums(rows: np.ndarray, cols: np.ndarray, d_rows: np.ndarray, d_cols: np.ndarray, field: np.ndarray,
          outside: np.float32) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (compiled)
    """For each heading (rows of d_rows, d_cols: each beam's end in cells) and candidate cell (rows, cols):
    the sum of the field at the beams' ends, and the lowest of them. Compiled and free of the GIL (a
    fleet's robots relocalize in its navigation threads); one beam of every candidate at a time, for
    the candidates lie in map order and so do their beams' ends."""
    headings, beams = d_rows.shape
    n_rows, n_cols = field.shape
    n = len(rows)
    total = np.zeros((headings, n), np.float64)
    worst = np.full((headings, n), np.inf, np.float32)
    for h in range(headings):
        for j in range(beams):
            dr, dc = d_rows[h, j], d_cols[h, j]
            for i in range(n):
                r, c = rows[i] + dr, cols[i] + dc
                v = field[r, c] if 0 <= r < n_rows and 0 <= c < n_cols else outside
                total[h, i] += v
                worst[h, i] = min(worst[h, i], v)
    return total, worst


@numba.njit(cache=True, nogil=True)
def _trimmed_sums(rows: np.ndarray, cols: np.ndarray, d_rows: np.ndarray, d_cols: np.ndarray, field: np.ndarray,
                  outside: np.float32, drop: int) -> np.ndarray:  # pragma: no cover (compiled)
    """For each pose k (cell rows[k], cols[k]; beams' ends d_rows[k], d_cols[k] in cells from it): the sum
    of the field at its beams' ends, the `drop` lowest left out."""
    n, beams = d_rows.shape
    n_rows, n_cols = field.shape
    out = np.empty(n, np.float32)
    lowest = np.empty(max(drop, 1), np.float32)
    for k in range(n):
        total = 0.0
        lowest[:] = np.inf
        top = 0  # where in `lowest` its highest value is
        for j in range(beams):
            r, c = rows[k] + d_rows[k, j], cols[k] + d_cols[k, j]
            v = field[r, c] if 0 <= r < n_rows and 0 <= c < n_cols else outside
            total += v
            if drop > 0 and v < lowest[top]:
                lowest[top] = v
                for m in range(drop):
                    if lowest[m] > lowest[top]:
                        top = m
        for m in range(drop):
            total -= lowest[m]
        out[k] = total
    return out
