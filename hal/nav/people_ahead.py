"""People ahead: who the lidar sees moving, where they will be in a second or two, and what the robot
does about it (the local controller takes the world as standing still).

Each new scan's returns that the floor's map does not explain (farther than MAP_MARGIN from its walls)
are grouped into clusters of neighbouring beams as wide as a person; each cluster is matched to the
nearest track within reach of a walking person, and a track's velocity is its centre's displacement
over the last HISTORY seconds. From the robot's own pose estimate and scans only, never the
simulator's truth. Before a command goes to the base, `guard` rolls it out for HORIZON seconds beside
each moving track carried on at its velocity: a command that would bring the robot's body within
MARGIN of someone's is swapped for the first of stopping, backing off or turning away that keeps
clear (the one that keeps clearest when none does). A person who walks at 1.4 m/s across a corridor
covers the DWA's 1.6 s rollout in 2.2 m: reacting to where they are leaves the robot in their way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from hal.interfaces import DriveLimits, LidarScan, Pose2D, Velocity
from hal.nav.costmap import INSCRIBED, Costmap
from hal.robot_description import sensor_pose

MAP_MARGIN = 0.25  # metres: returns this close to the map's walls are the walls
GAP = 0.15  # metres between neighbouring returns of one cluster
WIDTH = (0.1, 0.8)  # metres: how wide a person (or their legs) looks at the lidar's height
REACH = 0.5  # metres a track's centre may move between scans (and the cluster's centre wander) to be matched
HISTORY = 0.6  # seconds of a track's positions its velocity is taken over
FORGET = 0.5  # seconds unseen before a track is dropped
MOVING = 0.4  # m/s: slower than this, the costmap's marks do (someone standing is an obstacle)
HORIZON = 1.8  # seconds rolled out
STEP = 0.1  # seconds between the rollout's points
BODY = 0.3 + 0.25  # metres between centres at which the robot's body (0.3) touches a person's (up to 0.25)
MARGIN = 0.2  # metres kept between bodies


@dataclass
class Track:
    """One person the lidar follows: their positions (time, x, y), newest last, and velocity."""

    seen: list[tuple[float, float, float]] = field(default_factory=list)
    vx: float = 0.0
    vy: float = 0.0

    def at(self, t: float) -> tuple[float, float]:
        """Where they will be `t` seconds after they were last seen, walking on as they were."""
        _, x, y = self.seen[-1]
        return x + self.vx * t, y + self.vy * t


def clusters(scan: LidarScan, pose: Pose2D, costmap: Costmap) -> list[tuple[float, float]]:
    """Centres (map frame) of the clusters of returns in `scan` the map does not explain, as wide as a person."""
    x, y, theta = sensor_pose(pose.x, pose.y, pose.theta, scan.mount)
    g = costmap.grid
    centres = _clusters(np.asarray(scan.ranges, dtype=np.float64), np.asarray(scan.angles, dtype=np.float64),
                        x, y, theta, float(g.origin[0]), float(g.origin[1]), float(g.resolution),
                        costmap.static_distance, float(costmap.config.obstacle_range))
    return [(float(a), float(b)) for a, b in centres]


@numba.njit(cache=True, nogil=True)
def _clusters(ranges, angles, x, y, theta, ox, oy, res, static_distance, reach):  # pragma: no cover (compiled)
    """`clusters` in one pass over the beams (a fleet robot's every scan: numpy's calls cost more than the sums).
    A cluster is a run of returns farther than MAP_MARGIN from the map's walls, each within GAP of the last
    (beams between them missed or hit a wall); a person's when it has two returns or more and its ends are
    WIDTH apart."""
    rows, cols = static_distance.shape
    out = np.empty((len(ranges), 2))
    found = 0
    n, sx, sy, fx, fy, lx, ly = 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0  # the open cluster: count, sums, first, last
    for k in range(len(ranges) + 1):
        far = False
        if k < len(ranges) and math.isfinite(ranges[k]) and ranges[k] < reach:
            px, py = x + ranges[k] * math.cos(angles[k] + theta), y + ranges[k] * math.sin(angles[k] + theta)
            row, col = math.floor((py - oy) / res), math.floor((px - ox) / res)
            far = 0 <= row < rows and 0 <= col < cols and static_distance[row, col] > MAP_MARGIN
        if not far and k < len(ranges):
            continue
        if n > 0 and (k == len(ranges) or math.hypot(px - lx, py - ly) > GAP):  # the open cluster ends
            width = math.hypot(lx - fx, ly - fy)
            if n >= 2 and WIDTH[0] <= width <= WIDTH[1]:
                out[found, 0], out[found, 1] = sx / n, sy / n
                found += 1
            n, sx, sy = 0, 0.0, 0.0
        if k == len(ranges):
            break
        if n == 0:
            fx, fy = px, py
        n, sx, sy, lx, ly = n + 1, sx + px, sy + py, px, py
    return out[:found]


def velocity(seen: list[tuple[float, float, float]]) -> tuple[float, float]:
    """The least-squares slopes of x and y over time through `seen` (time, x, y): a handful of points, where
    np.polyfit's set-up took two thirds of a fleet robot's tracking."""
    n = len(seen)
    mt, mx, my = sum(s[0] for s in seen) / n, sum(s[1] for s in seen) / n, sum(s[2] for s in seen) / n
    tt = sum((s[0] - mt) ** 2 for s in seen)
    return sum((s[0] - mt) * (s[1] - mx) for s in seen) / tt, sum((s[0] - mt) * (s[2] - my) for s in seen) / tt


class PeopleAhead:
    """The people a robot's lidar tracks, and the guard on its commands."""

    def __init__(self, limits: DriveLimits, robot_radius: float = 0.3):
        self.limits, self.body = limits, BODY - 0.3 + robot_radius
        self.tracks: list[Track] = []

    def see(self, scan: LidarScan, pose: Pose2D, costmap: Costmap) -> None:
        """Take in a new scan, taken from `pose` (the robot's estimate)."""
        now = scan.stamp
        self.tracks = [t for t in self.tracks if now - t.seen[-1][0] <= FORGET + 1e-9]
        free = list(self.tracks)
        for cx, cy in clusters(scan, pose, costmap):
            best = min(free, key=lambda t: math.dist(t.at(now - t.seen[-1][0]), (cx, cy)), default=None)
            if best is None or math.dist(best.at(now - best.seen[-1][0]), (cx, cy)) > REACH:
                self.tracks.append(Track([(now, cx, cy)]))
                continue
            free.remove(best)
            best.seen = [s for s in best.seen if now - s[0] <= HISTORY + 1e-9] + [(now, cx, cy)]
            if now - best.seen[0][0] >= 0.15:  # a least-squares line through its centres: one off centre moves it less
                best.vx, best.vy = velocity(best.seen)

    def guard(self, pose: Pose2D, velocity: Velocity, command: Velocity, now: float, costmap: Costmap) -> Velocity:
        """`command`, or what keeps the robot clear of the moving people it tracks when that does not."""
        if not self.tracks:
            return command
        reach = self.body + MARGIN + self.limits.max_linear * HORIZON
        ahead = []  # each moving person who may come near: where they are now, and their velocity
        for t in self.tracks:
            speed, (x, y) = math.hypot(t.vx, t.vy), t.at(now - t.seen[-1][0])
            if speed >= MOVING and math.hypot(x - pose.x, y - pose.y) - speed * HORIZON < reach:
                ahead.append((x, y, t.vx, t.vy))
        if not ahead:
            return command
        walking = np.array(ahead)
        people = walking[:, None, :2] + walking[:, None, 2:] * STEPS[None, :, None]  # (people, steps, 2)
        back, turn = -0.3 * self.limits.max_linear, self.limits.max_angular
        # the command itself first; then standing, backing off, turning away; else whichever keeps clearest
        options = [command, Velocity(), Velocity(back, 0.0), Velocity(0.0, turn), Velocity(0.0, -turn),
                   Velocity(back, turn), Velocity(back, -turn)]
        rollouts, least, backing = _clearances(
            pose.x, pose.y, pose.theta, velocity.linear, velocity.angular,
            np.array([(o.linear, o.angular) for o in options]), people, self.limits.linear_accel * STEP,
            self.limits.angular_accel * STEP, STEP)
        kept = []  # the least distance between centres over the horizon; -inf when it would back into the
        for i, option in enumerate(options):  # map or what the lidar marked (ahead, the DWA kept it clear)
            into = backing[i] and not bool(np.all(costmap.cost_at(rollouts[i, :, 0], rollouts[i, :, 1]) < INSCRIBED))
            kept.append(-math.inf if into else float(least[i]))
            if kept[-1] >= self.body + MARGIN:
                return option
        return options[int(np.argmax(kept))]


STEPS = np.arange(1, int(round(HORIZON / STEP)) + 1) * STEP  # seconds ahead of each of the rollout's points


@numba.njit(cache=True, nogil=True)
def _clearances(x, y, theta, v, w, commands, people, dv, dw, step):  # pragma: no cover (compiled)
    """The robot driving each of `commands` (linear, angular) from (x, y, theta) at (v, w), within its
    accelerations (dv, dw a step): its rollouts (commands, steps, 2), the least distance of each to the
    people walking on (`people`: their centres at each step), and whether it backs at some step."""
    n, steps = commands.shape[0], people.shape[1]
    rollouts = np.empty((n, steps, 2))
    least = np.full(n, np.inf)
    backing = np.zeros(n, np.bool_)
    for i in range(n):
        xi, yi, ti, vi, wi = x, y, theta, v, w
        for k in range(steps):
            vi += max(-dv, min(dv, commands[i, 0] - vi))
            wi += max(-dw, min(dw, commands[i, 1] - wi))
            ti += wi * step
            xi, yi = xi + vi * math.cos(ti) * step, yi + vi * math.sin(ti) * step
            rollouts[i, k, 0], rollouts[i, k, 1] = xi, yi
            backing[i] = backing[i] or vi < 0
            for p in range(people.shape[0]):
                least[i] = min(least[i], math.hypot(people[p, k, 0] - xi, people[p, k, 1] - yi))
    return rollouts, least, backing
