"""Simulated sensors: a planar lidar (`hal.sim.raycast`) and an RGB-D camera."""

from __future__ import annotations

import math

import numpy as np
import pybullet

from hal.interfaces import CameraImage, CameraIntrinsics, LidarScan
from hal.sim import bodies
from hal.sim.world import SimWorld


class SimLidar:
    """360° (by default) scan; refreshed by the backend, which casts every robot's rays in one batch."""

    OFFSET = bodies.ROBOT_RADIUS + 0.02  # metres from the robot's centre where its rays start, outside its body

    def __init__(self, world: SimWorld, robot: str):
        c = world.config
        self.world, self.robot = world, robot
        self.angles = np.linspace(-math.pi, math.pi, c.lidar_rays, endpoint=False)
        self.range_max = c.lidar_range
        self.period = 1.0 / c.lidar_rate
        self.next_due = 0.0
        self.rng = world.spawn_rng()
        self._scan = LidarScan(self.angles, np.full(c.lidar_rays, np.inf), self.range_max, 0.0)
        # Faults (hal/sim/faults.py): no scans until then; phantom returns (until, how many, drawn from)
        self.silent_until = -math.inf
        self.phantoms: tuple[float, int, np.random.Generator] | None = None

    def due(self, now: float) -> bool:
        return now >= self.next_due - 1e-9

    def beams(self) -> tuple[str, np.ndarray, np.ndarray, float]:
        """This robot's rays in its floor's map frame: floor, starts (just outside its body), unit
        directions, and their length."""
        pose = self.world.robot_poses[self.robot]
        a = self.angles + pose.theta
        unit = np.stack([np.cos(a), np.sin(a)], axis=1)
        return pose.floor, np.array([pose.x, pose.y]) + unit * self.OFFSET, unit, self.range_max - self.OFFSET

    def update(self, fractions: np.ndarray, now: float) -> None:
        if now < self.silent_until - 1e-9:
            self.next_due = now + self.period
            return
        ranges = self.OFFSET + fractions * (self.range_max - self.OFFSET)
        ranges = ranges + self.rng.normal(0.0, self.world.config.lidar_noise, len(ranges))
        ranges[fractions >= 1.0] = np.inf
        if self.phantoms is not None:
            until, count, rng = self.phantoms
            if now < until - 1e-9:
                beams = rng.choice(len(ranges), size=min(count, len(ranges)), replace=False)
                ranges[beams] = rng.uniform(self.OFFSET + 0.2, 3.0, len(beams))
            else:
                self.phantoms = None
        self._scan = LidarScan(self.angles, ranges, self.range_max, now)
        self.next_due = now + self.period

    def scan(self) -> LidarScan:
        return self._scan


class SimCamera:
    """An RGB-D camera 1.0 m up, looking ahead; pybullet's tiny renderer draws the picture."""

    HEIGHT, FORWARD = 1.0, 0.31
    NEAR, FAR = 0.1, 20.0

    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        w, h = world.config.camera_size
        fov = world.config.camera_fov
        fy = h / 2 / math.tan(math.radians(fov) / 2)
        self._intrinsics = CameraIntrinsics(w, h, fy, fy, w / 2, h / 2)
        self._projection = pybullet.computeProjectionMatrixFOV(fov, w / h, self.NEAR, self.FAR)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    @property
    def mount(self) -> tuple[float, float]:
        return self.FORWARD, self.HEIGHT

    def capture(self) -> CameraImage:
        pose = self.world.robot_poses[self.robot]
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        eye = self.world.to_sim(pose.floor, pose.x + self.FORWARD * c, pose.y + self.FORWARD * s, self.HEIGHT)
        target = self.world.to_sim(pose.floor, pose.x + 5 * c, pose.y + 5 * s, self.HEIGHT)
        view = pybullet.computeViewMatrix(eye, target, [0, 0, 1])
        w, h = self._intrinsics.width, self._intrinsics.height
        _, _, rgba, depth_buffer, _ = pybullet.getCameraImage(
            w, h, view, self._projection, renderer=pybullet.ER_TINY_RENDERER, physicsClientId=self.world.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        d = np.asarray(depth_buffer, dtype=np.float64).reshape(h, w)
        depth = self.FAR * self.NEAR / (self.FAR - (self.FAR - self.NEAR) * d)
        depth[d >= 1.0 - 1e-7] = np.inf
        self.world.emit({"kind": "hal", "robot": self.robot, "command": "camera"})
        return CameraImage(rgb, depth.astype(np.float32), self._intrinsics, self.world.now)
