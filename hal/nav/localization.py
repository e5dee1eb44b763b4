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
from hal.nav.relocalization import GlobalSearch
from hal.nav.shared import per_map
from hal.odometry import motion_step
from hal.robot_description import in_base, sensor_pose
from world.occupancy import OccupancyGrid

LOST_RATIO = 0.6  # short-term over long-term scan fit below which the filter counts as lost
OUTLIERS = 0.1  # share of beams the lost test leaves out: those on what the map does not have
SHORT_MARGIN = 0.3  # metres: a beam ending this far off a wall, and before any, met what the map lacks
MIN_JUDGED = 0.25  # share of a scan's beams that must meet the map for the short ones to be left out
KEEP = 0.1  # share of the particles a relocalization keeps where they were (in case it was not lost)
CLUSTER = 1.0  # metres: particles this close belong to one hypothesis of the estimate
SPREAD = (0.15, 0.15, 0.05)  # metres, metres, radians: particles around each relocalization hypothesis
ELSEWHERE = 2.0  # metres from the estimate: a place that fits better there is another place
# Mean log-likelihood per beam by which another place must fit better. Seed-0 soak: a right pose scored
# -0.102 to -0.106 and the best place elsewhere as much or worse; carried to l3_802, -0.22 to -0.30 against
# -0.105 to -0.109 elsewhere (and to l3_414, -0.755 against -0.108).
BETTER = 0.1
# ... and within which another place fits as well: from inside the default building's offices, six rooms
# alike (three of them turned half round) scored -0.104 to -0.109, the right one among them.
ALIKE = 0.01
# A relocalization is taken only to a place whose scan fits by `fit` this much better than from the estimate
# (and at least PLACE_FIT): elsewhere the search's place is no reason to leave the track it keeps.
CLEARLY_BETTER = 0.25
PLACE_FIT = 0.8
REFINED = 4  # of the global search's best places, how many are refined and judged by `fit`
REFINE_STEP = (0.06, 0.06, 0.02)  # metres, metres, radians: the first grid's spacing refining a place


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


class ParticleFilter:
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

    def relocalize(self, scan: LidarScan, within: Callable[[float, float], bool] | None = None) -> None:
        """Restart most particles from the poses where `scan` fits the map best (sensor resetting),
        or best `within` a part of the map (a room a person named).

        Each hypothesis gets an equal share: from inside one of several identical rooms the scan
        cannot tell them apart, and the weights of the scans to come will."""
        hypotheses = [h for h in self._hypotheses(scan) if within is None or within(h[0].x, h[0].y)]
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
        self._estimate = None  # moved in place

    def _hypotheses(self, scan: LidarScan) -> list[tuple[Pose2D, float]]:
        """Where on the map `scan` fits best (the global search), where the robot can be."""
        if self._search is None:
            self._search = per_map(self.grid, ("search", self.max_range),
                                   lambda: GlobalSearch(self.grid, self.max_range))
        if self._searched is None or self._searched[0] is not scan:
            self.searches += 1
            found = [h for h in self._search.best(scan) if self.can_be is None or self.can_be(h[0].x, h[0].y)]
            self._searched = (scan, found)
        return self._searched[1]

    def _rivals(self, scan: LidarScan, pose: Pose2D | None = None) -> tuple[float, list[tuple[Pose2D, float, float]]]:
        """How well `scan` fits the map from `pose` (the estimate), and the global search's places where it
        fits best, each with its score and its distance from there (best first)."""
        pose = pose or self.estimate()[0]
        found = self._hypotheses(scan)
        assert self._search is not None
        return self._search.score(scan, pose), [(p, s, math.hypot(p.x - pose.x, p.y - pose.y)) for p, s in found]

    def elsewhere(self, scan: LidarScan, pose: Pose2D | None = None) -> float | None:
        """How far from the estimate the place is where `scan` fits the map clearly better than from the
        estimate (None: nowhere, or the best place is here). A second opinion for when the fit passes
        but nothing works: beams that end short of the map's walls count for nothing in `fit` (they are
        most often people), and a robot carried into a smaller room sees nearly all of them end short."""
        here, found = self._rivals(scan, pose)
        if not found:
            return None
        _, score, away = found[0]
        return away if away >= ELSEWHERE and score - here >= BETTER else None

    def alike(self, scan: LidarScan, pose: Pose2D | None = None) -> list[Pose2D]:
        """The places at least ELSEWHERE from the estimate where `scan` fits the map as well as it does
        here, best first (none: the scan tells this place apart). After a relocalization, a robot in one
        of several rooms alike cannot know which from its scans; a person can say."""
        here, found = self._rivals(scan, pose)
        here = max([here, *(s for _, s, away in found if away < ELSEWHERE)])
        return [p for p, s, away in found if away >= ELSEWHERE and s >= here - ALIKE]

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
        usable = np.flatnonzero(np.isfinite(scan.ranges) & (scan.ranges < self.max_range))
        if len(usable) == 0:
            return
        pick = usable[np.linspace(0, len(usable) - 1, min(self.config.beams, len(usable))).astype(int)]
        per_beam = self.beam_log_likelihood(scan.angles[pick], scan.ranges[pick], mount=scan.mount)
        log_w = per_beam.sum(axis=1, dtype=np.float64)
        peak = log_w.max()
        w = np.exp(log_w - peak) * self.weights
        total = w.sum()
        if not np.isfinite(total) or total <= 0:
            w, total = np.ones(len(w)), float(len(w))
        self.weights = w / total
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

    def fit(self, scan: LidarScan, pose: Pose2D | None = None, short_all_round: bool = True) -> float:
        """How well `scan` fits the map from `pose` (the robot's pose now: by default the estimate, which
        is where the particles were at the last correction), as a share of how a matching scan fits (about
        1 when the robot is where it believes; the same worst tenth of beams left out as for `lost`).

        The pose must be the one the scan was taken from: a robot jostling in a crowd turns up to a
        correction's turn (30 degrees in a fleet) between two corrections, and its scan judged from the
        last correction's pose fitted 0.04-0.7 while it stood within 0.06 m of the truth (100 robots on
        GDC floor 3: 16 relocalizations in a minute, all of them of robots that were not lost).

        Beams that end in open space short of the map's first wall along them met something the map
        lacks, people crowding round a blocked robot most often: they are left out, for they say
        nothing of where it is (from a wrong pose, beams cross walls instead), unless nearly every beam
        is short: then, for a robot driving on (`short_all_round`), it is more likely in a smaller place
        than it believes, and all of them count; for one boxed in, it is the crowd (the fit is then 1:
        nothing contradicts the pose; robots 0.75 m all round a GDC corridor's made it 0.02)."""
        beams = self._beams_from(scan, pose)
        if beams is None:
            return 1.0  # nothing to go by: no reason to think it is lost
        per_beam, short = beams
        judged = per_beam[~short]
        if len(judged) < MIN_JUDGED * len(per_beam):
            if not short_all_round:
                return 1.0
            judged = per_beam  # short nearly all round: more like a room smaller than it believes than a crowd
        return self._fit_of(judged)

    def _fit_of(self, judged: np.ndarray) -> float:
        kept = max(1, int(len(judged) * (1.0 - OUTLIERS)))
        return float(np.exp(np.sort(judged)[-kept:].mean(dtype=np.float64))) / self.good_fit

    def judged(self, scan: LidarScan, pose: Pose2D) -> float | None:
        """`fit` from `pose` of the beams that did not end short only (None when fewer than MIN_JUDGED of
        them are left: the scan then meets nothing of the map there, which is no reason to be there)."""
        beams = self._beams_from(scan, pose)
        if beams is None or (~beams[1]).sum() < MIN_JUDGED * len(beams[1]):
            return None
        return self._fit_of(beams[0][~beams[1]])

    def _beams_from(self, scan: LidarScan, pose: Pose2D | None) -> tuple[np.ndarray, np.ndarray] | None:
        """The log-likelihood of the scan's beams from `pose` (the estimate), and which of them end short."""
        usable = np.flatnonzero(np.isfinite(scan.ranges) & (scan.ranges < self.max_range))
        if len(usable) == 0:
            return None
        pick = usable[np.linspace(0, len(usable) - 1, min(self.config.beams, len(usable))).astype(int)]
        pose = pose or self.estimate()[0]
        angles, ranges = scan.angles[pick], scan.ranges[pick]
        per_beam = self.beam_log_likelihood(angles, ranges, np.array([[pose.x, pose.y, pose.theta]]), scan.mount)[0]
        return per_beam, self._ends_short(pose, angles, ranges, per_beam, scan.mount)

    def better_place(self, scan: LidarScan, pose: Pose2D) -> tuple[Pose2D, float] | None:
        """A place at least ELSEWHERE from the estimate where `scan` fits the map clearly better (by
        CLEARLY_BETTER, and at least PLACE_FIT) than from the estimate, with its fit; None: keep tracking.
        The global search's best places, each refined to the filter's finer field first (its lattice is a
        quarter metre and 5 degrees: far beams miss their walls from it), are judged by `fit`, which
        counts only beams that cross the map's walls: the search's own score counts a crowd's returns
        against the right pose, and a narrow place elsewhere that happens to explain them won (a robot
        0.04 m from the truth sent 42 m off)."""
        here = self.fit(scan, pose)
        best: tuple[Pose2D, float] | None = None
        for place, _, away in self._rivals(scan, pose)[1][:REFINED]:
            if away < ELSEWHERE:
                continue
            place = self.refine(scan, place)
            fit = self.judged(scan, place)
            if fit is None:  # a place where the scan meets nothing of the map is no better for it
                continue
            if math.hypot(place.x - pose.x, place.y - pose.y) >= ELSEWHERE and (best is None or fit > best[1]):
                best = (place, fit)
        if best is None or best[1] < max(here + CLEARLY_BETTER, PLACE_FIT):
            return None
        return best

    def refine(self, scan: LidarScan, pose: Pose2D) -> Pose2D:
        """`pose` moved to where `scan`'s best-fitting beams fit the filter's field best nearby: a few
        rounds of a 5 x 5 x 5 grid of poses, each half as wide as the last (deterministic: no draws)."""
        usable = np.flatnonzero(np.isfinite(scan.ranges) & (scan.ranges < self.max_range))
        if len(usable) == 0:
            return pose
        pick = usable[np.linspace(0, len(usable) - 1, min(self.config.beams, len(usable))).astype(int)]
        angles, ranges = scan.angles[pick], scan.ranges[pick]
        kept = max(1, int(len(pick) * (1.0 - OUTLIERS)))
        steps = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
        grid = np.stack(np.meshgrid(steps, steps, steps, indexing="ij"), axis=-1).reshape(-1, 3)
        centre, scale = np.array([pose.x, pose.y, pose.theta]), np.array(REFINE_STEP)
        for _ in range(3):
            poses = centre + grid * scale
            per_beam = self.beam_log_likelihood(angles, ranges, poses, scan.mount)
            score = np.sort(per_beam, axis=1)[:, -kept:].sum(axis=1, dtype=np.float64)
            centre, scale = poses[int(np.argmax(score))], scale / 2
        return Pose2D(float(centre[0]), float(centre[1]), float(wrap_angle(centre[2])), pose.floor)

    def _ends_short(self, pose: Pose2D, angles: np.ndarray, ranges: np.ndarray, per_beam: np.ndarray,
                    mount: tuple[float, float, float]) -> np.ndarray:
        """Which beams end off any wall with no wall of the map before their end (walking each beam
        cell by cell from the lidar on a base at `pose`; unknown cells and the map's outside count as wall)."""
        g, c = self.grid, self.config
        off = c.z_hit * math.exp(-SHORT_MARGIN ** 2 / (2 * c.sigma_hit ** 2)) + c.z_rand / self.max_range
        near_wall = math.log(off)
        steps = np.arange(0.0, float(ranges.max()), g.resolution)
        x, y, theta = sensor_pose(pose.x, pose.y, pose.theta, mount)
        heading = angles + theta
        cols = np.floor((x + np.cos(heading)[:, None] * steps - g.origin[0]) / g.resolution).astype(np.int64)
        rows = np.floor((y + np.sin(heading)[:, None] * steps - g.origin[1]) / g.resolution).astype(np.int64)
        inside = (rows >= 0) & (cols >= 0) & (rows < g.rows) & (cols < g.cols)
        wall = np.ones(rows.shape, dtype=bool)
        wall[inside] = g.cells[rows[inside], cols[inside]] != 0
        crosses = (wall & (steps[None, :] < (ranges - SHORT_MARGIN)[:, None])).any(axis=1)
        return (per_beam < near_wall) & ~crosses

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
