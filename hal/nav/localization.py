"""AMCL-style localization: a particle filter over the robot's pose on one floor's map.

Prediction samples the odometry motion model (Thrun et al.) with noise; correction weighs each
particle by a likelihood field (how far each of ~60 beam endpoints falls from the nearest wall),
then resamples (low variance) when the weights degenerate. With recovery on, augmented MCL's
averages notice when scans fit much worse than they should (lost); the filter then restarts most
of its particles from the poses a global scan match finds (`hal.nav.relocalization`), so a wrong
initial pose, or a robot carried elsewhere, recovers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numba
import numpy as np

from hal.interfaces import LidarScan, Pose2D, wrap_angle
from hal.nav.relocalization import GlobalSearch, Within
from hal.nav.scan_fit import OUTLIERS, ScanFit
from hal.nav.shared import per_map
from hal.odometry import motion_step
from hal.robot_description import in_base
from world.occupancy import OccupancyGrid

LOST_RATIO = 0.6  # short-term over long-term scan fit below which the filter counts as lost
KEEP = 0.1  # share of the particles a relocalization keeps where they were (in case it was not lost)
CLUSTER = 1.0  # metres: particles this close belong to one hypothesis of the estimate
SPREAD = (0.15, 0.15, 0.05)  # metres, metres, radians: particles around each relocalization hypothesis


@dataclass(frozen=True)
class LocalizationConfig:
    particles: int = 2000
    beams: int = 60
    sigma_hit: float = 0.15  # metres
    z_hit: float = 0.9
    z_rand: float = 0.1
    alphas: tuple[float, float, float, float] = (0.05, 0.02, 0.05, 0.02)  # rot/rot, rot/trans, trans/trans, trans/rot
    update_min_d: float = 0.1  # metres moved before the next correction
    update_min_a: float = 0.15  # radians turned before the next correction
    # Augmented MCL's averaging rates (Thrun et al.; AMCL's recovery_alpha_*). Off by default, as in
    # AMCL: a robot told where it starts needs no global search. Set e.g. 0.001 / 0.1 to notice being
    # lost and relocalize.
    alpha_slow: float = 0.0
    alpha_fast: float = 0.0


def likelihood_field(grid: OccupancyGrid, c: LocalizationConfig, max_range: float) -> np.ndarray:
    """log p(a beam ends in each cell), flat, with one extra cell at the end for "outside the map"."""
    occupied = grid.cells >= 50
    distance = cv2.distanceTransform((~occupied).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    distance *= grid.resolution
    p = c.z_hit * np.exp(-(distance ** 2) / (2 * c.sigma_hit ** 2)) + c.z_rand / max_range
    field = np.append(np.log(p).astype(np.float32).ravel(), np.float32(math.log(c.z_rand / max_range)))
    field.flags.writeable = False
    return field


class ParticleFilter(ScanFit):
    def __init__(self, grid: OccupancyGrid, config: LocalizationConfig | None = None,
                 rng: np.random.Generator | None = None, max_range: float = 20.0):
        self.grid = grid
        self.config = c = config or LocalizationConfig()
        self.rng = rng or np.random.default_rng(0)
        self.max_range = max_range
        # Every robot on this floor weighs its particles by the same field: one copy per map.
        self.log_field = per_map(grid, ("likelihood", c, max_range), lambda: likelihood_field(grid, c, max_range))
        self._search: GlobalSearch | None = None  # built at the first relocalization
        # The last scan searched for and what the search found: a goal given up on asks whether the scan
        # fits better elsewhere, then relocalizes from the same scan (seconds of search on a large floor).
        self._searched: tuple[LidarScan, list[tuple[Pose2D, float]]] | None = None
        self.searches = 0  # global searches made (each scores every free pose of the floor)
        # Where the robot can be (set by the navigator: where its planner can start from). A place the scan
        # fits but the robot cannot be, a gap too narrow for it or a pocket the map leaves free, is no
        # hypothesis: a filter sent there would leave the robot unable to plan a single step.
        self.can_be: Callable[[float, float], bool] | None = None
        self.relocalizations = 0
        self._estimate: tuple[Pose2D, float] | None = None
        self.particles = np.zeros((c.particles, 3))
        self.weights = np.full(c.particles, 1.0 / c.particles)
        # What a scan that matches the map scores per beam: each endpoint half a sigma_hit off the
        # wall. The averages start there, so a filter that starts in the wrong place sees at once
        # that its scans fit worse than they should (with averages started from the first scan, a
        # wrong start would be the norm it compares against, and it would never count as lost).
        self.good_fit = c.z_hit * math.exp(-1 / 8) + c.z_rand / max_range
        self.w_slow = self.w_fast = self.good_fit
        self._since = (0.0, 0.0)

    # -- initialisation ------------------------------------------------------------------

    def initialise(self, pose: Pose2D, std: tuple[float, float, float] = (0.2, 0.2, 0.1)) -> None:
        n = self.config.particles
        self.particles = np.column_stack([
            self.rng.normal(pose.x, std[0], n), self.rng.normal(pose.y, std[1], n),
            wrap_angle(self.rng.normal(pose.theta, std[2], n))])
        self.weights = np.full(n, 1.0 / n)
        self.w_slow = self.w_fast = self.good_fit

    def relocalize(self, scan: LidarScan, within: Within | None = None) -> None:
        """Restart most particles from the poses where `scan` fits the map best (sensor resetting),
        or best `within` a part of the map (a room a person named).

        Each hypothesis gets an equal share: from inside one of several identical rooms the scan
        cannot tell them apart, and the weights of the scans to come will."""
        hypotheses = self._hypotheses(scan, within)
        self.w_slow = self.w_fast = self.good_fit
        self.relocalizations += 1
        if not hypotheses:
            return
        n = len(self.particles)
        self._resample()
        fresh = self.rng.permutation(n)[:n - int(n * KEEP)]
        centres = np.array([(p.x, p.y, p.theta) for p, _ in hypotheses])[np.arange(len(fresh)) % len(hypotheses)]
        noise = self.rng.normal(0.0, 1.0, (len(fresh), 3)) * np.array(SPREAD)
        self.particles[fresh] = centres + noise
        self.particles[fresh, 2] = wrap_angle(self.particles[fresh, 2])
        if self.can_be is not None:  # strewn about a hypothesis by the spread, some fall where it cannot be
            off = fresh[[not self.can_be(float(x), float(y)) for x, y in self.particles[fresh, :2]]]
            self.weights[off] = 0.0
        # Weighed at once by the scan that placed them: with equal weights the estimate (the heaviest
        # cluster) would be the lattice cell holding most hypotheses until the next correction, however
        # badly the scan fits there (a robot tracking past furniture, relocalized from a dip in its fit,
        # was shown 3.5 m off for four ticks, the true place its search's best).
        self._weigh(scan)

    def _hypotheses(self, scan: LidarScan, within: Within | None = None) -> list[tuple[Pose2D, float]]:
        """Where on the map (or `within` a part of it) `scan` fits best (the global search), where the robot
        can be."""
        if self._search is None:
            self._search = per_map(self.grid, ("search", self.max_range),
                                   lambda: GlobalSearch(self.grid, self.max_range))
        if within is not None:  # a room's candidates alone: quick, and not the floor's to keep
            return [h for h in self._search.best(scan, within) if self.can_be is None or self.can_be(h[0].x, h[0].y)]
        if self._searched is None or self._searched[0] is not scan:
            self.searches += 1
            found = [h for h in self._search.best(scan) if self.can_be is None or self.can_be(h[0].x, h[0].y)]
            self._searched = (scan, found)
        return self._searched[1]

    # -- prediction ------------------------------------------------------------------------

    def predict(self, before: Pose2D, after: Pose2D) -> None:
        """Move every particle by the odometry step before -> after, with the motion model's noise."""
        rot1, trans, rot2 = motion_step(before, after, still=1e-4)
        a1, a2, a3, a4 = self.config.alphas
        n = len(self.particles)
        r = self.rng
        r1 = rot1 - r.normal(0, math.sqrt(a1 * rot1 ** 2 + a2 * trans ** 2) + 1e-9, n)
        t = trans - r.normal(0, math.sqrt(a3 * trans ** 2 + a4 * (rot1 ** 2 + rot2 ** 2)) + 1e-9, n)
        r2 = rot2 - r.normal(0, math.sqrt(a1 * rot2 ** 2 + a2 * trans ** 2) + 1e-9, n)
        p = self.particles
        self._estimate = None  # moved in place
        heading = p[:, 2] + r1
        p[:, 0] += t * np.cos(heading)
        p[:, 1] += t * np.sin(heading)
        p[:, 2] = wrap_angle(heading + r2)
        d, a = self._since
        self._since = (d + abs(trans), a + abs(wrap_angle(after.theta - before.theta)))

    # -- correction --------------------------------------------------------------------------

    def due(self, scale: float = 1.0, before: Pose2D | None = None, after: Pose2D | None = None) -> bool:
        """Moved or turned enough since the last correction (`scale` times the usual amounts), with
        the odometry step before -> after not yet predicted."""
        d, a = self._since
        if before is not None and after is not None:
            d += math.hypot(after.x - before.x, after.y - before.y)
            a += abs(wrap_angle(after.theta - before.theta))
        return d >= scale * self.config.update_min_d or a >= scale * self.config.update_min_a

    def correct(self, scan: LidarScan) -> None:
        """Weigh the particles by how well `scan` fits the map from each, then maybe resample."""
        self._since = (0.0, 0.0)
        per_beam = self._weigh(scan)
        if per_beam is None:
            return
        # Augmented MCL: track how well scans fit on average, to notice being lost. The fit is the
        # geometric mean likelihood of each particle's best-fitting beams, leaving out the worst
        # tenth: beams that hit people or furniture the map lacks must not make a robot that knows
        # where it is look lost, while a wrong pose misfits far more than a tenth of its beams.
        c = self.config
        if c.alpha_slow > 0:
            kept = max(1, int(per_beam.shape[1] * (1.0 - OUTLIERS)))
            best = np.sort(per_beam, axis=1)[:, -kept:]
            mean_fit = float(self.weights @ np.exp(best.mean(axis=1, dtype=np.float64)))
            self.w_slow += c.alpha_slow * (mean_fit - self.w_slow)
            self.w_fast += c.alpha_fast * (mean_fit - self.w_fast)
            if self.lost:
                self.relocalize(scan)
                return
        if 1.0 / np.sum(self.weights ** 2) < len(self.weights) / 2:
            self._resample()

    def _weigh(self, scan: LidarScan) -> np.ndarray | None:
        """Multiply the weights by how well `scan` fits from each particle; the per-beam log-likelihoods
        (None: no usable beam, the weights as they were)."""
        usable = np.flatnonzero(np.isfinite(scan.ranges) & (scan.ranges < self.max_range))
        if len(usable) == 0:
            return None
        pick = usable[np.linspace(0, len(usable) - 1, min(self.config.beams, len(usable))).astype(int)]
        per_beam = self.beam_log_likelihood(scan.angles[pick], scan.ranges[pick], mount=scan.mount)
        log_w = per_beam.sum(axis=1, dtype=np.float64)
        w = np.exp(log_w - log_w.max()) * self.weights
        total = w.sum()
        if not np.isfinite(total) or total <= 0:
            w, total = np.ones(len(w)), float(len(w))
        self.weights = w / total
        return per_beam

    @property
    def lost(self) -> bool:
        """Whether scans have lately fitted clearly worse than a matching scan does (recovery on)."""
        return self.w_fast < LOST_RATIO * self.w_slow

    def beam_log_likelihood(self, angles: np.ndarray, ranges: np.ndarray, poses: np.ndarray | None = None,
                            mount: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> np.ndarray:
        """log p(endpoint | map) of each beam (columns) from each particle, or each of `poses` (rows),
        the beams taken by a lidar at `mount` on the base (as AMCL takes the laser's pose from tf)."""
        p, g = self.particles if poses is None else poses, self.grid
        if mount == (0.0, 0.0, 0.0):  # at the centre: as it always was, in float32
            ca, sa = np.cos(angles).astype(np.float32), np.sin(angles).astype(np.float32)
            rx, ry = (ranges * ca).astype(np.float32), (ranges * sa).astype(np.float32)
        else:
            bx, by = in_base(angles, ranges, mount)
            rx, ry = bx.astype(np.float32), by.astype(np.float32)
        return _endpoint_fit(np.ascontiguousarray(p), rx, ry, g.origin[0], g.origin[1], np.float32(1.0 / g.resolution),
                             g.cols, g.rows, self.log_field)

    def _resample(self) -> None:
        n = len(self.particles)
        positions = (self.rng.random() + np.arange(n)) / n
        index = np.minimum(np.searchsorted(np.cumsum(self.weights), positions), n - 1)
        self.particles = self.particles[index]
        self.weights = np.full(n, 1.0 / n)

    # -- estimate ------------------------------------------------------------------------------

    @property
    def particles(self) -> np.ndarray:
        return self._particles

    @particles.setter
    def particles(self, value: np.ndarray) -> None:
        self._particles, self._estimate = value, None

    @property
    def weights(self) -> np.ndarray:
        return self._weights

    @weights.setter
    def weights(self, value: np.ndarray) -> None:
        self._weights, self._estimate = value, None

    def estimate(self) -> tuple[Pose2D, float]:
        """The pose of the heaviest cluster of particles, and the spread of all of them (metres),
        computed once per state of the particles (a tick asks for it several times)."""
        if self._estimate is None:
            self._estimate = self._cluster_estimate()
        return self._estimate

    def covariance(self) -> np.ndarray:
        """The particles' weighted covariance about the estimate, 3 x 3 over (x, y, yaw) as AMCL
        publishes it with its pose (yaw differences wrapped; a floor of 1e-9 keeps it positive-definite
        when every particle stands on one spot)."""
        pose, _ = self.estimate()
        w, p = self.weights, self.particles
        d = np.column_stack([p[:, 0] - pose.x, p[:, 1] - pose.y, wrap_angle(p[:, 2] - pose.theta)])
        return (d * w[:, None]).T @ d / max(float(w.sum()), 1e-300) + np.eye(3) * 1e-9

    def _cluster_estimate(self) -> tuple[Pose2D, float]:
        """As AMCL's published pose: the weighted mean of the cluster with the most weight, so that
        while several hypotheses live (after a relocalization) the estimate is one of them, not a
        point between them, and a few stray particles do not drag it off. Clusters are found on a
        one-metre lattice, then the heaviest cell's particles are widened to all within a metre.
        """
        w, p = self.weights, self.particles
        x, y = float(w @ p[:, 0]), float(w @ p[:, 1])
        spread = math.sqrt(float(w @ ((p[:, 0] - x) ** 2 + (p[:, 1] - y) ** 2)))
        if spread < CLUSTER / 2:  # one hypothesis (tracking): its mean is the estimate
            cluster = w
        else:
            cells = np.floor(p[:, :2] / CLUSTER).astype(np.int64)
            _, cell_of = np.unique(cells[:, 0] * (1 << 32) + cells[:, 1], return_inverse=True)
            cluster = w * (cell_of == np.bincount(cell_of, weights=w).argmax())
            for _ in range(2):
                cx, cy = float(cluster @ p[:, 0]) / cluster.sum(), float(cluster @ p[:, 1]) / cluster.sum()
                cluster = w * (np.hypot(p[:, 0] - cx, p[:, 1] - cy) < CLUSTER)
            cluster = cluster / cluster.sum()
            x, y = float(cluster @ p[:, 0]), float(cluster @ p[:, 1])
        theta = math.atan2(float(cluster @ np.sin(p[:, 2])), float(cluster @ np.cos(p[:, 2])))
        return Pose2D(x, y, theta), spread


@numba.njit(cache=True, nogil=True)
def _endpoint_fit(p: np.ndarray, rx: np.ndarray, ry: np.ndarray, ox: float, oy: float, inv: np.float32, cols: int,
                  rows: int, field: np.ndarray) -> np.ndarray:  # pragma: no cover (compiled)
    """The field's value at each beam's endpoint (particle + R(theta) (rx, ry), in cells) from each
    particle, in float32 as numpy computed it (so that runs stay as they were)."""
    n, m = p.shape[0], len(rx)
    out = np.empty((n, m), dtype=np.float32)
    outside = field[len(field) - 1]
    for i in range(n):
        ct, st = np.float32(math.cos(p[i, 2])), np.float32(math.sin(p[i, 2]))
        bx, by = np.float32(np.float32(p[i, 0] - ox) * inv), np.float32(np.float32(p[i, 1] - oy) * inv)
        for j in range(m):
            ex = np.float32(bx + np.float32(np.float32(np.float32(ct * rx[j]) - np.float32(st * ry[j])) * inv))
            ey = np.float32(by + np.float32(np.float32(np.float32(st * rx[j]) + np.float32(ct * ry[j])) * inv))
            if ex < 0 or ey < 0 or ex >= cols or ey >= rows:
                out[i, j] = outside
            else:
                out[i, j] = field[np.int32(ey) * cols + np.int32(ex)]
    return out
