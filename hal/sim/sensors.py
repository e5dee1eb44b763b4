"""Simulated sensors: a planar lidar (`hal.sim.raycast`) and an RGB-D camera."""

from __future__ import annotations

import math

import numpy as np
import pybullet

from hal.interfaces import CameraImage, CameraIntrinsics, LidarScan
from hal.robot_description import sensor_pose
from hal.sim import bodies
from hal.sim.world import SimWorld


class SimLidar:
    """360° (by default) scan from where the robot description mounts the lidar; refreshed by the
    backend, which casts every robot's rays in one batch."""

    OFFSET = bodies.ROBOT_RADIUS + 0.02  # metres from the robot's centre where its rays start, outside its body

    def __init__(self, world: SimWorld, robot: str):
        c = world.config
        self.world, self.robot = world, robot
        self.angles = np.linspace(-math.pi, math.pi, c.lidar_rays, endpoint=False)
        self.range_max = c.lidar_range
        self.period = 1.0 / c.lidar_rate
        self.next_due = 0.0
        self.rng = world.spawn_rng()
        self.mount = c.robot.laser.planar
        self.starts, self.lengths = ray_starts(self.angles, self.mount, self.OFFSET, self.range_max)
        self._scan = LidarScan(self.angles, np.full(c.lidar_rays, np.inf), self.range_max, 0.0, self.mount)
        # Faults (hal/sim/faults.py): no scans until then; phantom returns (until, how many, drawn from)
        self.silent_until = -math.inf
        self.phantoms: tuple[float, int, np.random.Generator] | None = None
        # What its rays last met (hal/sim/scans.py): what they depended on, and the fraction of each ray's length
        self.last_cast: tuple[tuple, np.ndarray] | None = None

    def due(self, now: float) -> bool:
        return now >= self.next_due - 1e-9

    def pose(self) -> tuple[str, float, float, float]:
        """The lidar's floor, and its x, y and heading in the floor's map frame."""
        pose = self.world.robot_poses[self.robot]
        return (pose.floor, *sensor_pose(pose.x, pose.y, pose.theta, self.mount))

    def beams(self) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
        """This robot's rays in its floor's map frame: floor, starts (just outside its body), unit
        directions, and their lengths."""
        floor, x, y, heading = self.pose()
        a = self.angles + heading
        unit = np.stack([np.cos(a), np.sin(a)], axis=1)
        return floor, np.array([x, y]) + unit * self.starts[:, None], unit, self.lengths

    def update(self, fractions: np.ndarray, now: float) -> None:
        if now < self.silent_until - 1e-9:
            self.next_due = now + self.period
            return
        ranges = self.starts + fractions * self.lengths
        ranges = ranges + self.rng.normal(0.0, self.world.config.lidar_noise, len(ranges))
        ranges[fractions >= 1.0] = np.inf
        if self.phantoms is not None:
            until, count, rng = self.phantoms
            if now < until - 1e-9:
                beams = rng.choice(len(ranges), size=min(count, len(ranges)), replace=False)
                ranges[beams] = rng.uniform(self.OFFSET + 0.2, 3.0, len(beams))
            else:
                self.phantoms = None
        self._scan = LidarScan(self.angles, ranges, self.range_max, now, self.mount)
        self.next_due = now + self.period

    def scan(self) -> LidarScan:
        return self._scan


def ray_starts(angles: np.ndarray, mount: tuple[float, float, float], body: float,
               range_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Metres from the lidar along each ray to where it leaves the robot's body (a circle of radius
    `body` about the base's centre: the rays see nothing of their own robot), and the length left of
    each up to `range_max`. A lidar at the centre starts every ray `body` out."""
    mx, my, yaw = mount
    if mx == 0.0 and my == 0.0:
        starts = np.full(len(angles), body)
    else:
        a = angles + yaw
        along = mx * np.cos(a) + my * np.sin(a)  # the mount's offset along each ray
        inside = body * body - (mx * mx + my * my)
        starts = np.maximum(-along + np.sqrt(np.maximum(along * along + inside, 0.0)), 0.0) if inside > 0 \
            else np.zeros(len(angles))
    return starts, range_max - starts


class SimCamera:
    """An RGB-D camera where the robot description mounts it (a BWIBot's Kinect by default, 0.72 m up
    and 0.11 m behind the base's centre, looking ahead: its own body is not drawn from inside);
    pybullet's tiny renderer draws the picture."""

    NEAR, FAR = 0.1, 20.0

    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.link = world.config.robot.camera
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
        return self.link.x, self.link.z

    def capture(self) -> CameraImage:
        pose = self.world.robot_poses[self.robot]
        link = self.link
        x, y, heading = sensor_pose(pose.x, pose.y, pose.theta, link.planar)
        ahead = 5.0 * math.cos(link.pitch)  # a camera pitched down (URDF: positive pitch) looks at the floor
        eye = self.world.to_sim(pose.floor, x, y, link.z)
        target = self.world.to_sim(pose.floor, x + ahead * math.cos(heading), y + ahead * math.sin(heading),
                                   link.z - 5.0 * math.sin(link.pitch))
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
