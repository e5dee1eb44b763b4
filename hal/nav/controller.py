"""The local controller: a dynamic window approach (DWA) that follows the global path and keeps
off whatever the costmap (walls and what the lidar sees) says is close.

Each control step samples the velocities reachable within the acceleration limits, rolls each
out for `horizon` seconds, drops those that touch a lethal cell, and scores the rest on
progress towards a look-ahead point on the path, staying near the path, clearance and speed.
DWA rather than elastic bands: it needs no band state to repair when the path is replanned,
and the whole window is a few hundred numpy rollouts (well under a millisecond).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hal.interfaces import Pose2D, Velocity, wrap_angle
from hal.nav.costmap import INSCRIBED, Costmap

ESCAPE_FROM = 0.95  # share of INSCRIBED cost from which the robot counts as touching


@dataclass(frozen=True)
class ControllerConfig:
    max_linear: float = 0.75
    max_angular: float = 1.0
    linear_accel: float = 1.0
    angular_accel: float = 2.0
    period: float = 0.1  # seconds between commands
    horizon: float = 1.6  # seconds each candidate is rolled out
    linear_samples: int = 9
    angular_samples: int = 21
    lookahead: float = 1.2  # metres along the path
    rotate_first: float = 0.9  # radians: turn on the spot before driving when the path is this far off
    w_progress: float = 2.0
    w_path: float = 1.0
    w_cost: float = 0.6
    w_speed: float = 0.4


class DWAController:
    def __init__(self, config: ControllerConfig | None = None):
        self.config = config or ControllerConfig()

    def target(self, pose: Pose2D, path: np.ndarray) -> tuple[np.ndarray, int]:
        """The look-ahead point on `path`, and the index of the path point nearest the robot."""
        d = np.hypot(path[:, 0] - pose.x, path[:, 1] - pose.y)
        nearest = int(np.argmin(d))
        steps = np.hypot(*np.diff(path[nearest:], axis=0).T) if len(path) - nearest > 1 else np.zeros(0)
        along = np.concatenate([[0.0], np.cumsum(steps)])
        ahead = int(np.searchsorted(along, self.config.lookahead))
        return path[min(nearest + ahead, len(path) - 1)], nearest

    def command(self, pose: Pose2D, velocity: Velocity, path: np.ndarray, costmap: Costmap) -> Velocity:
        """The velocity to send now, or zero when every option collides (the caller replans)."""
        c = self.config
        target, nearest = self.target(pose, path)
        heading_error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.theta)
        if abs(heading_error) > c.rotate_first and math.hypot(target[0] - pose.x, target[1] - pose.y) > 0.05:
            return self._rotate(heading_error, velocity)
        dv, dw = c.linear_accel * c.period, c.angular_accel * c.period
        vs = np.linspace(max(0.0, velocity.linear - dv), min(c.max_linear, velocity.linear + dv), c.linear_samples)
        ws = np.linspace(max(-c.max_angular, velocity.angular - dw), min(c.max_angular, velocity.angular + dw),
                         c.angular_samples)
        v, w = (a.ravel() for a in np.meshgrid(vs, ws))
        steps = int(round(c.horizon / c.period))
        t = np.arange(1, steps + 1) * c.period
        theta = pose.theta + w[:, None] * t[None, :]
        safe_w = np.where(np.abs(w) < 1e-6, 1e-6, w)[:, None]
        x = pose.x + v[:, None] / safe_w * (np.sin(theta) - math.sin(pose.theta))
        y = pose.y - v[:, None] / safe_w * (np.cos(theta) - math.cos(pose.theta))
        straight = np.abs(w) < 1e-6
        x[straight] = pose.x + v[straight, None] * t[None, :] * math.cos(pose.theta)
        y[straight] = pose.y + v[straight, None] * t[None, :] * math.sin(pose.theta)
        cost = costmap.cost_at(x, y)
        # Touching an obstacle (inscribed or worse) anywhere along the rollout rules it out,
        # unless the robot already stands in that band and the rollout leads it out.
        here = float(costmap.cost_at(np.array([pose.x]), np.array([pose.y]))[0])
        if here < ESCAPE_FROM * INSCRIBED:
            ok = np.all(cost < INSCRIBED, axis=1)
        else:  # already at (or in) the band where it touches: any rollout that does not get closer
            ok = np.all(np.isfinite(cost), axis=1) & (cost.max(axis=1) <= max(here, INSCRIBED))
        if not ok.any():
            return Velocity()
        end_x, end_y = x[:, -1], y[:, -1]
        progress = np.hypot(target[0] - end_x, target[1] - end_y)
        near_path = path[nearest:nearest + 60]
        off_path = np.min(np.hypot(end_x[:, None] - near_path[None, :, 0], end_y[:, None] - near_path[None, :, 1]),
                          axis=1)
        score = (-c.w_progress * progress - c.w_path * off_path - c.w_cost * (cost.mean(axis=1) - 1.0) / INSCRIBED
                 + c.w_speed * v / c.max_linear)
        score[~ok] = -np.inf
        best = int(np.argmax(score))
        return Velocity(float(v[best]), float(w[best]))

    def _rotate(self, error: float, velocity: Velocity) -> Velocity:
        c = self.config
        want = math.copysign(min(c.max_angular, max(0.3, abs(error))), error)
        dw = c.angular_accel * c.period
        return Velocity(max(0.0, velocity.linear - c.linear_accel * c.period),
                        max(velocity.angular - dw, min(velocity.angular + dw, want)))

    def turn_to(self, pose: Pose2D, theta: float, velocity: Velocity) -> Velocity:
        """Rotate on the spot towards heading `theta` (the goal's), slowing near it."""
        error = wrap_angle(theta - pose.theta)
        c = self.config
        want = math.copysign(min(c.max_angular, max(0.15, 1.5 * abs(error))), error)
        dw = c.angular_accel * c.period
        return Velocity(0.0, max(velocity.angular - dw, min(velocity.angular + dw, want)))
