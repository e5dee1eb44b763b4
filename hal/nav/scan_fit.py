"""What a scan says of a pose on the map, for the particle filter (`hal.nav.localization`): how well it
fits there, counting only beams that should have met a wall of the map and did not (short returns met what
the map lacks: people, other robots); whether the global search found a place that fits clearly better (a
relocalization is taken only to one); the places that fit as well (rooms alike)."""

from __future__ import annotations

import math

import numba
import numpy as np

from hal.interfaces import LidarScan, Pose2D, wrap_angle
from hal.robot_description import sensor_pose

OUTLIERS = 0.1  # share of beams the lost test leaves out: those on what the map does not have
SHORT_MARGIN = 0.3  # metres: a beam ending this far off a wall, and before any, met what the map lacks
MIN_JUDGED = 0.25  # share of a scan's beams that must meet the map for the short ones to be left out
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


class ScanFit:
    """The fit of a scan from a pose, and the second opinions of the global search: a part of
    ParticleFilter (which has the grid, config, good_fit, estimate(), beam_log_likelihood() and
    _hypotheses() these use)."""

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
        crosses = _crosses(g.cells, np.cos(heading), np.sin(heading), steps, ranges - SHORT_MARGIN, x, y,
                           float(g.origin[0]), float(g.origin[1]), float(g.resolution))
        return (per_beam < near_wall) & ~crosses


@numba.njit(cache=True, nogil=True)
def _crosses(cells: np.ndarray, cos: np.ndarray, sin: np.ndarray, steps: np.ndarray, before: np.ndarray, x: float,
             y: float, ox: float, oy: float, res: float) -> np.ndarray:  # pragma: no cover (compiled)
    """Whether each beam from (x, y) along (cos, sin) meets a cell that is not free (or the map's
    outside) at one of the points `steps` metres along it short of `before` metres: the points a numpy
    grid of beams by steps would test, walked one beam at a time up to its first wall."""
    rows, cols = cells.shape
    out = np.zeros(len(cos), dtype=np.bool_)
    for i in range(len(cos)):
        for j in range(len(steps)):
            if not steps[j] < before[i]:
                break
            c = math.floor((x + cos[i] * steps[j] - ox) / res)
            r = math.floor((y + sin[i] * steps[j] - oy) / res)
            if not (0 <= r < rows and 0 <= c < cols) or cells[r, c] != 0:
                out[i] = True
                break
    return out
