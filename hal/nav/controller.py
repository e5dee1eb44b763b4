"""The local controller: a dynamic window approach (DWA) that follows the global path and keeps
off whatever the costmap (walls and what the lidar sees) says is close.

Each control step samples the velocities reachable within the acceleration limits, rolls each
out for `horizon` seconds, drops those that would come within `clearance` of anything (the
costmap's distance field: walls and lidar obstacles), and scores the rest on
progress towards a look-ahead point on the path, staying near the path, clearance and speed.
DWA rather than elastic bands: it needs no band state to repair when the path is replanned,
and the whole window is a few hundred rollouts, computed and scored compiled (numba) in the same
arithmetic numpy did, so runs are the same as they were.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from hal.interfaces import DriveLimits, Pose2D, Velocity, wrap_angle
from hal.nav.costmap import INSCRIBED, Costmap
from hal.nav.planner import ahead, nearest

ESCAPE_HEADING = math.radians(60)  # how far from straight away a robot that touches may drive off


@dataclass(frozen=True)
class ControllerConfig:
    limits: DriveLimits = field(default_factory=DriveLimits)
    period: float = 0.1  # seconds between commands
    horizon: float = 1.6  # seconds each candidate is rolled out
    linear_samples: int = 9
    angular_samples: int = 21
    lookahead: float = 1.2  # metres along the path
    clearance: float = 0.02  # metres the robot keeps between its body and anything it sees
    # Near what the lidar sees and the map lacks (people most of all, who move), it drives slowly: the
    # window's rollouts take the world as standing still, and a person walks 0.8 m/s into them (Nav2's
    # collision monitor has such a slowdown zone).
    slow_within: float = 1.0  # metres between its body and something it sees
    slow_speed: float = 0.3  # m/s
    room: float = 0.08  # metres of clearance beyond `clearance` it makes when boxed in close to something
    room_distance: float = 0.25  # and at most this far
    rotate_first: float = 0.9  # radians: turn on the spot before driving when the path is this far off
    w_progress: float = 2.0
    w_path: float = 1.0
    w_cost: float = 0.6
    w_speed: float = 0.4


class DWAController:
    def __init__(self, config: ControllerConfig | None = None):
        self.config = config or ControllerConfig()
        self._room_from: tuple[float, float] | None = None  # where it began making room, while it does
        self._gave_up_at: tuple[float, float] | None = None  # where making room gained nothing

    def reset(self) -> None:
        """Forget what the last path left behind (a new goal)."""
        self._room_from = self._gave_up_at = None

    def target(self, pose: Pose2D, path: np.ndarray) -> tuple[np.ndarray, int]:
        """The look-ahead point on `path`, and the index of the path point nearest the robot."""
        near, _ = nearest(path, pose.x, pose.y)
        return path[ahead(path, near, self.config.lookahead)], near

    def command(self, pose: Pose2D, velocity: Velocity, path: np.ndarray, costmap: Costmap) -> Velocity:
        """The velocity to send now, or zero when every option collides (the caller replans)."""
        c = self.config
        here = float(costmap.distance_at(np.array([pose.x]), np.array([pose.y]))[0])
        body = costmap.config.robot_radius + c.clearance
        if self._room_from is not None and (here >= body + c.room or math.hypot(
                pose.x - self._room_from[0], pose.y - self._room_from[1]) >= c.room_distance):
            self._room_from = None
        if self._gave_up_at is not None and math.hypot(
                pose.x - self._gave_up_at[0], pose.y - self._gave_up_at[1]) >= c.room_distance:
            self._gave_up_at = None
        if self._room_from is None and here <= body:
            self._room_from = (pose.x, pose.y)
        if self._room_from is not None:
            room = self._make_room(pose, velocity, costmap, here)
            if room is not None:
                return room
        target, nearest = self.target(pose, path)
        heading_error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.theta)
        if abs(heading_error) > c.rotate_first and math.hypot(target[0] - pose.x, target[1] - pose.y) > 0.05:
            return self._rotate(heading_error, velocity)
        radius = costmap.config.robot_radius
        seen = costmap.seen_distance_at(pose.x, pose.y, radius + c.slow_within) - radius
        v, w, x, y, theta = self._rollouts(pose, velocity, c.slow_speed if seen < c.slow_within else None)
        clearance = costmap.distance_at(x, y)
        cost = costmap.cost_at(x, y)
        near_path = np.ascontiguousarray(path[nearest:nearest + 60], dtype=np.float64)
        score, ok = _scores(x, y, v, clearance, cost, float(target[0]), float(target[1]), near_path, body,
                            c.w_progress, c.w_path, c.w_cost, c.w_speed, c.limits.max_linear)
        if not np.any(ok & (v > 0.01)) and here < body + c.room and self._gave_up_at is None:
            # Close to something and facing the path leaves no way forward: make room first,
            # or turning to the path and back to what blocks it would go on forever.
            self._room_from = (pose.x, pose.y)
            room = self._make_room(pose, velocity, costmap, here)
            if room is not None:
                return room
        if not ok.any():
            return Velocity()
        best = int(np.argmax(score))
        return Velocity(float(v[best]), float(w[best]))

    def _rollouts(self, pose: Pose2D, velocity: Velocity, top: float | None = None) -> tuple[np.ndarray, ...]:
        """Velocities in the dynamic window (v, w), at most `top` m/s forward if given, and the poses
        along each rollout (x, y, theta)."""
        c, lim = self.config, self.config.limits
        dv, dw = lim.linear_accel * c.period, lim.angular_accel * c.period
        fastest = min(lim.max_linear, velocity.linear + dv, math.inf if top is None else top)
        v, w = _window(min(max(0.0, velocity.linear - dv), fastest), fastest, c.linear_samples,
                       max(-lim.max_angular, velocity.angular - dw), min(lim.max_angular, velocity.angular + dw),
                       c.angular_samples)
        x, y, theta = _rollouts(pose.x, pose.y, pose.theta, v, w, c.period, int(round(c.horizon / c.period)))
        return v, w, x, y, theta

    def _make_room(self, pose: Pose2D, velocity: Velocity, costmap: Costmap, here: float) -> Velocity | None:
        """Move away from what is closest: face up the distance field, then drive off along it.

        Every rollout starts along the robot's heading, and pressing on towards what it touches
        would not move it, so it turns until it faces away before it drives. None when no move
        gains room (between two things, as in a narrow passage): it gives up until it has moved.
        """
        away = self._away(pose, costmap)
        if away is not None and abs(away) > ESCAPE_HEADING:
            return self._rotate(away, velocity)
        v, w, x, y, _ = self._rollouts(pose, velocity)
        clearance = costmap.distance_at(x, y)
        ok = (clearance.min(axis=1) >= here - 1e-6) & (clearance[:, -1] > here + 1e-6) & (v > 0.01)
        if away is None or not ok.any():
            self._room_from, self._gave_up_at = None, (pose.x, pose.y)
            return None
        gain = np.where(ok, clearance[:, -1], -np.inf)
        best = int(np.argmax(gain))
        return Velocity(float(v[best]), float(w[best]))

    @staticmethod
    def _away(pose: Pose2D, costmap: Costmap) -> float | None:
        """Heading error towards more clearance (up the distance field's gradient); None if flat."""
        h = 2 * costmap.grid.resolution
        d = costmap.distance_at(np.array([pose.x + h, pose.x - h, pose.x, pose.x]),
                                np.array([pose.y, pose.y, pose.y + h, pose.y - h]))
        gx, gy = float(d[0] - d[1]), float(d[2] - d[3])
        if gx == 0.0 and gy == 0.0:
            return None
        return wrap_angle(math.atan2(gy, gx) - pose.theta)

    def _rotate(self, error: float, velocity: Velocity) -> Velocity:
        c = self.config
        want = math.copysign(min(c.limits.max_angular, max(0.3, abs(error))), error)
        dw = c.limits.angular_accel * c.period
        return Velocity(max(0.0, velocity.linear - c.limits.linear_accel * c.period),
                        max(velocity.angular - dw, min(velocity.angular + dw, want)))

    def turn_to(self, pose: Pose2D, theta: float, velocity: Velocity) -> Velocity:
        """Rotate on the spot towards heading `theta` (the goal's), slowing near it."""
        error = wrap_angle(theta - pose.theta)
        c = self.config
        want = math.copysign(min(c.limits.max_angular, max(0.15, 1.5 * abs(error))), error)
        dw = c.limits.angular_accel * c.period
        return Velocity(0.0, max(velocity.angular - dw, min(velocity.angular + dw, want)))


@numba.njit(cache=True, nogil=True)
def _spaced(start: float, stop: float, num: int) -> np.ndarray:  # pragma: no cover (compiled)
    """np.linspace(start, stop, num), value for value."""
    out = np.empty(num)
    step = (stop - start) / (num - 1) if num > 1 else 0.0
    for i in range(num):
        out[i] = i * step + start
    if num > 1:
        out[num - 1] = stop
    return out


@numba.njit(cache=True, nogil=True)
def _window(v0: float, v1: float, nv: int, w0: float, w1: float,
            nw: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (compiled)
    """Every (v, w) of the dynamic window, as np.meshgrid(linspace(v), linspace(w)) ravelled."""
    vs, ws = _spaced(v0, v1, nv), _spaced(w0, w1, nw)
    v, w = np.empty(nv * nw), np.empty(nv * nw)
    for j in range(nw):
        for i in range(nv):
            v[j * nv + i], w[j * nv + i] = vs[i], ws[j]
    return v, w


@numba.njit(cache=True, nogil=True)
def _rollouts(x0: float, y0: float, th0: float, v: np.ndarray, w: np.ndarray, period: float,
              steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover (compiled)
    """Poses along each (v, w) held for `steps` periods (circular arcs; straight when w is ~0)."""
    n = len(v)
    x, y, theta = np.empty((n, steps)), np.empty((n, steps)), np.empty((n, steps))
    s0, c0 = math.sin(th0), math.cos(th0)
    for i in range(n):
        straight = abs(w[i]) < 1e-6
        turn = 1e-6 if straight else w[i]
        for k in range(steps):
            t = (k + 1) * period
            theta[i, k] = th0 + w[i] * t
            if straight:
                x[i, k] = x0 + v[i] * t * c0
                y[i, k] = y0 + v[i] * t * s0
            else:
                x[i, k] = x0 + v[i] / turn * (math.sin(theta[i, k]) - s0)
                y[i, k] = y0 - v[i] / turn * (math.cos(theta[i, k]) - c0)
    return x, y, theta


@numba.njit(cache=True, nogil=True)
def _mean32(row: np.ndarray) -> np.float32:  # pragma: no cover (compiled)
    """numpy's float32 mean of a short row, summed in numpy's (pairwise) order, for equal results."""
    n = len(row)
    if n < 8:
        total = np.float32(0.0)
        for i in range(n):
            total = np.float32(total + row[i])
    else:
        r = np.empty(8, dtype=np.float32)
        for j in range(8):
            r[j] = row[j]
        i = 8
        while i < n - n % 8:
            for j in range(8):
                r[j] = np.float32(r[j] + row[i + j])
            i += 8
        total = np.float32(np.float32(np.float32(r[0] + r[1]) + np.float32(r[2] + r[3]))
                           + np.float32(np.float32(r[4] + r[5]) + np.float32(r[6] + r[7])))
        while i < n:
            total = np.float32(total + row[i])
            i += 1
    return np.float32(total / np.float32(n))


@numba.njit(cache=True, nogil=True)
def _scores(x: np.ndarray, y: np.ndarray, v: np.ndarray, clearance: np.ndarray, cost: np.ndarray, tx: float,
            ty: float, near_path: np.ndarray, body: float, w_progress: float, w_path: float, w_cost: float,
            w_speed: float, max_linear: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover (compiled)
    """Each rollout's score (-inf if it comes closer than `body` to anything) and whether it is allowed:
    progress to the target, staying near the path, low cost, speed."""
    n, steps = x.shape
    score, ok = np.empty(n), np.empty(n, dtype=np.bool_)
    for i in range(n):
        ok[i] = clearance[i].min() > body
        ex, ey = x[i, steps - 1], y[i, steps - 1]
        progress = np.hypot(tx - ex, ty - ey)
        off_path = np.inf
        for k in range(len(near_path)):
            off_path = min(off_path, np.hypot(ex - near_path[k, 0], ey - near_path[k, 1]))
        dear = np.float32(np.float32(np.float32(w_cost) * np.float32(_mean32(cost[i]) - np.float32(1.0)))
                          / np.float32(INSCRIBED))
        value = -w_progress * progress - w_path * off_path - np.float64(dear) + w_speed * v[i] / max_linear
        score[i] = value if ok[i] else -np.inf
    return score, ok
