"""The simulated robot's Kinect v2 body tracking (the BodyTracker interface): the skeletons of the
actors in view (hal/sim/humans/director.py), as hal/sim/humans/kinect.py reports them, and each
one's depth pixels from the camera, at the Kinect's mount on the robot, 10 frames a second.

Walls hide people: a body is seen only when the line from the camera to its chest is clear. The
depth image is rendered at a quarter of the Kinect's 512 x 424 and cut to the person's pixels, as
the SDK's body index does. `truth` says what an actor was really doing: for recording a labelled
dataset, never for the robot's own use.
"""

from __future__ import annotations

import math

import numpy as np

from hal.interfaces import BodyFrame, TrackedBody
from hal.robot_description import sensor_pose
from hal.sim.humans.kinect import FAR, FOV_V, NEAR, Kinect, depth_noise
from hal.sim.raycast import WALL_GROUP
from hal.sim.world import SimWorld

PERIOD = 0.1  # seconds between frames
DEPTH_SIZE = (128, 106)  # columns, rows


class SimSkeletons:
    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.kinect = Kinect(world.named_rng(f"kinect/{robot}"))
        self._frame = BodyFrame((), -math.inf)

    def frame(self) -> BodyFrame:
        now = self.world.now
        if now - self._frame.stamp < PERIOD - 1e-9:
            return self._frame
        self._frame = BodyFrame(tuple(self._sense()), now)
        return self._frame

    def camera(self) -> tuple[str, float, float, float, float]:
        """floor, x, y, height and heading of the camera, in the floor's frame."""
        pose, link = self.world.robot_poses[self.robot], self.world.config.robot.camera
        x, y, heading = sensor_pose(pose.x, pose.y, pose.theta, link.planar)
        return pose.floor, x, y, link.z, heading

    def _sense(self) -> list[TrackedBody]:
        director = self.world.director
        if director is None or director.actor is None:
            return []
        floor, x, y, z, heading = self.camera()
        actor = director.actor
        if director.floor != floor or math.hypot(actor.x - x, actor.y - y) > FAR + 1.0:
            return []
        joints = actor.joints(self.world.now)
        chest = joints["SpineMid"]
        starts, ends = np.array([self.world.to_sim(floor, x, y, z)]), np.array([self.world.to_sim(floor, *chest)])
        if self.world.cast_rays(starts, ends, WALL_GROUP)[0] < 1.0:
            return []  # behind a wall
        seen = self.kinect.sense({actor.name: joints}, (x, y, z, heading))
        out = []
        for name, skeleton in seen.items():
            eye = [x, y, z]
            target = [x + math.cos(heading), y + math.sin(heading), z]
            depth = actor.body.depth(eye, target, DEPTH_SIZE, math.degrees(FOV_V), NEAR, FAR + 1.0)
            rows, cols = np.nonzero(depth)
            crop = depth_noise(depth[rows.min():rows.max() + 1, cols.min():cols.max() + 1], self.kinect.rng) \
                if len(rows) else None
            out.append(TrackedBody(name, {j: p.position for j, p in skeleton.items()},
                                   frozenset(j for j, p in skeleton.items() if p.state == "inferred"), crop))
        return out

    def truth(self, body: str) -> str | None:
        """What the actor tracked as `body` is really doing (None: nobody by that id now)."""
        director = self.world.director
        actor = director.actor if director is not None else None
        return actor.kind if actor is not None and actor.name == body else None
