"""The simulated robot's Kinect v2 body tracking (the BodyTracker interface): the skeletons of
everyone in view, the scene actors (hal/sim/humans/director.py) and the people walking their routes
(hal/sim/humans/walkers.py) alike, as hal/sim/humans/kinect.py reports them, and each one's depth
pixels from the camera, at the Kinect's mount on the robot, 10 frames a second (depth only once
someone asks for it, `want_depth`: rendering it is most of the cost).

Walls hide people: a body is seen only when the line from the camera to its chest is clear. The
depth image is rendered at a quarter of the Kinect's 512 x 424, every body and piece of furniture in
view laid over each other (the nearest surface wins), and cut to the box of the person's own pixels:
what stands in front of them or behind them in that box is in their depth too. `truth` says what
a person was really doing and `source` what the tracker followed (person, clutter, partial,
overlap): for recording a labelled dataset, never for the robot's own use.
"""

from __future__ import annotations

import math

import numpy as np

from hal.interfaces import BodyFrame, TrackedBody
from hal.robot_description import sensor_pose
from hal.sim.humans.kinect import FAR, FOV_H, FOV_V, NEAR, Kinect, depth_noise
from hal.sim.raycast import WALL_GROUP
from hal.sim.world import SimWorld

PERIOD = 0.1  # seconds between frames
DEPTH_SIZE = (128, 106)  # columns, rows
BODY_REACH = 1.0  # metres: no part of a person's body is further from where they stand


class SimSkeletons:
    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.kinect = Kinect(world.named_rng(f"kinect/{robot}"))
        self.depth_rng = world.named_rng(f"kinect-depth/{robot}")  # its own: skeletons alike with or without
        self.depth = False
        self._frame = BodyFrame((), -math.inf)
        self._labels: dict[str, str | None] = {}
        self._sources: dict[str, str] = {}
        self._walkers = None  # WalkerBodies, made when a walker first comes near

    def frame(self) -> BodyFrame:
        now = self.world.now
        if now - self._frame.stamp < PERIOD - 1e-9:
            return self._frame
        self._frame = BodyFrame(tuple(self._sense()), now)
        return self._frame

    def want_depth(self) -> None:
        self.depth = True

    def camera(self) -> tuple[str, float, float, float, float]:
        """floor, x, y, height and heading of the camera, in the floor's frame."""
        pose, link = self.world.robot_poses[self.robot], self.world.config.robot.camera
        x, y, heading = sensor_pose(pose.x, pose.y, pose.theta, link.planar)
        return pose.floor, x, y, link.z, heading

    def _sense(self) -> list[TrackedBody]:
        floor, x, y, z, heading = self.camera()
        figures = self._figures(floor, x, y, heading)
        visible = {}
        if figures:
            chests = [self.world.to_sim(floor, *f[0]["SpineMid"]) for f in figures.values()]
            starts = np.repeat([self.world.to_sim(floor, x, y, z)], len(chests), axis=0)
            clear = self.world.cast_rays(starts, np.array(chests), WALL_GROUP) >= 1.0
            visible = {name: f for (name, f), seen in zip(figures.items(), clear) if seen}  # not behind a wall
        self._labels = {name: f[2] for name, f in visible.items()}
        self._sources = {name: f[3] for name, f in visible.items()}
        seen = self.kinect.sense({name: f[0] for name, f in visible.items()}, (x, y, z, heading))
        if not seen:
            return []
        crops = self._depth_crops(visible, list(seen), (x, y, z, heading)) if self.depth else {}
        return [TrackedBody(name, {j: p.position for j, p in skeleton.items()},
                            frozenset(j for j, p in skeleton.items() if p.state == "inferred"), crops.get(name))
                for name, skeleton in seen.items()]

    def _depth_crops(self, visible: dict[str, tuple], seen: list[str], camera: tuple[float, float, float, float]
                     ) -> dict[str, np.ndarray | None]:
        """Each seen person's depth crop: the scene of everyone visible, cut to the person's own pixels."""
        x, y, z, heading = camera
        eye, target = [x, y, z], [x + math.cos(heading), y + math.sin(heading), z]
        own = {name: _nearest([b.depth(eye, target, DEPTH_SIZE, math.degrees(FOV_V), NEAR, FAR + 1.0) for b in f[1]])
               for name, f in visible.items()}
        scene = _nearest(list(own.values()))
        crops: dict[str, np.ndarray | None] = {}
        for name in seen:
            rows, cols = np.nonzero(own[name])
            crops[name] = depth_noise(scene[rows.min():rows.max() + 1, cols.min():cols.max() + 1], self.depth_rng) \
                if len(rows) else None
        return crops

    def _figures(self, floor: str, x: float, y: float, heading: float) -> dict[str, tuple]:
        """Everyone near the camera: {tracking id: (joints, bodies to render, true activity, source)}."""
        reach = FAR + 1.0
        figures: dict[str, tuple] = {}
        director = self.world.director
        if director is not None and director.actor is not None and director.floor == floor:
            actor = director.actor
            if math.hypot(actor.x - x, actor.y - y) <= reach:
                figures[actor.name] = (actor.joints(self.world.now), actor.bodies(), actor.kind, actor.source)
        near = [p for p in self.world.people.values() if p.floor == floor and math.hypot(p.x - x, p.y - y) <= reach]
        if near or self._walkers is not None:
            if self._walkers is None:
                from hal.sim.humans.walkers import WalkerBodies  # the humanoid's clips: only once a walker comes near

                self._walkers = WalkerBodies(self.world.named_rng(f"walkers/{self.robot}"))
            walkers = self._walkers.near(near, floor, (x, y), reach, self.world.now)
            robot = self.world.robot_poses[self.robot]
            for name, person in walkers.items():
                if not _may_be_in_view(person.x - x, person.y - y, heading):
                    continue  # posing a body is the costly part, and the Kinect would not see this one
                figures[name] = (self._walkers.joints(name, person), [self._walkers.body(name)],
                                 self._walkers.activity(name, (robot.x, robot.y)), "person")
        return figures

    def truth(self, body: str) -> str | None:
        """What the person tracked as `body` is really doing (None: nobody by that id now)."""
        return self._labels.get(body)

    def source(self, body: str) -> str:
        """What the tracker is following as `body`: a person, or clutter, a partial body or two people
        overlapping (hal/sim/humans/scenes.py)."""
        return self._sources.get(body, "person")

    def close(self) -> None:
        if self._walkers is not None:
            self._walkers.close()


def _may_be_in_view(dx: float, dy: float, heading: float) -> bool:
    """Whether any of a body standing (dx, dy) from the camera can be in the Kinect's view (or in a
    depth image): the body is taken as anything within BODY_REACH of where the person stands."""
    forward = dx * math.cos(heading) + dy * math.sin(heading)
    side = abs(-dx * math.sin(heading) + dy * math.cos(heading))
    if not NEAR - BODY_REACH <= forward <= FAR + BODY_REACH:
        return False
    return side <= max(forward, 0.0) * math.tan(FOV_H / 2) + BODY_REACH / math.cos(FOV_H / 2)


def _nearest(images: list[np.ndarray]) -> np.ndarray:
    """Depth images laid over each other: each pixel the nearest surface any of them sees (0: none)."""
    stack = np.stack(images)
    stack = np.where(stack > 0, stack, np.inf)
    near = stack.min(axis=0)
    return np.where(np.isfinite(near), near, 0.0).astype(np.float32)
