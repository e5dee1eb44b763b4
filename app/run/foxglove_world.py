"""The world's Foxglove channels, what needs only a building and its robots: each floor's map, the
robots' tf and mounts, their poses and scans, and the scene. A run's channels
(app/run/foxglove_channels.py) add its trace, events and tree to these; the served simulation's
(`bwi sim serve --foxglove`, app/run/foxglove_sim.py) feed the scene from the world's own state.

Channels (frames and times: app/run/foxglove_encode.py):
- `/map/<floor>`    foxglove.Grid, each floor's map once, in `map` at the floor's elevation
- `/tf_static`      foxglove.FrameTransforms, once (and again when a robot's lidar mount is learnt)
- `/tf`             foxglove.FrameTransforms: map -> odom -> base_link of each robot
- `/<robot>/pose`   foxglove.PoseInFrame, where the robot believes it is, in `map`
- `/<robot>/scan`   foxglove.LaserScan, each new scan, in `base_laser`
- `/scene`          foxglove.SceneUpdate (app/run/foxglove_scene.py)

A robot here is anything with a `name`, a `navigator` (its `pose()`, or None for a robot that does
not move), a `base` (its `odometry()`), a `lidar` (its `scan()`) and a `camera` (its `mount`): the
HAL's robots, on any backend. Everything is logged under one lock, which `resend` (a live viewer
subscribing, on the server's thread) also takes.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import foxglove
from foxglove import channels as ch
from foxglove import messages as fm

from app.run import foxglove_encode as enc
from app.run.foxglove_scene import WorldScene
from hal.interfaces import Pose2D
from world.building import Building


class WorldChannels:
    """The world's channels in `context`; log times are `base_ns` + the world's time (`now()`).
    A subclass adds its own channels, then calls `start()`."""

    def __init__(self, context: foxglove.Context, building: Building | None, robots: list[Any],
                 now: Callable[[], float], base_ns: int, every: float | None = None):
        """`every`: hold the messages and log them together after the first tick that ends `every`
        seconds of wall time after the last burst, with the robots' transforms, poses and scans as
        they are then (the live server: each message logged alone wakes the server's sending thread,
        which on a machine of few cores takes the tick loop's core from it; in a burst, only the first
        does). None: every message logged at once (a file)."""
        self.robots = robots
        self.now = now
        self.every = every
        self._pending: list[tuple[Any, Any, int]] = []
        self._burst_at = time.perf_counter()
        self.spent = 0.0  # seconds of the tick loop's time spent here (bench/view.py reports it)
        self._moved_at = -1.0  # the world's time of the transforms, poses and scans last logged
        self.base_ns = base_ns
        self.lock = threading.Lock()
        names = [r.name for r in robots]
        self.several = len(names) > 1
        self.building = building
        self.scene = WorldScene(building, names)
        self.grids = {name: ch.GridChannel(f"/map/{name}", context=context)
                      for name in (building.floors if building is not None else {})}
        self.tf_static = ch.FrameTransformsChannel("/tf_static", context=context)
        self.tf = ch.FrameTransformsChannel("/tf", context=context)
        self.poses = {name: ch.PoseInFrameChannel(f"/{name}/pose", context=context) for name in names}
        self.scans = {name: ch.LaserScanChannel(f"/{name}/scan", context=context) for name in names}
        self.scene_channel = ch.SceneUpdateChannel("/scene", context=context)
        self._scan_stamps: dict[str, float] = {}
        self._laser_mounts: dict[str, tuple[float, float, float]] = {}  # as the robots' scans say
        self._static = fm.FrameTransforms(transforms=[])

    def log_time(self, seconds: float) -> int:
        return self.base_ns + enc.nanoseconds(seconds)

    def mounted(self) -> list[fm.FrameTransform]:
        """What is fixed on the robots: each one's lidar (where its scans say) and camera."""
        transforms = []
        for robot in self.robots:
            laser = self._laser_mounts.get(robot.name, (0.0, 0.0, 0.0))
            transforms += enc.mounted_transforms(robot.name, self.several, robot.camera.mount, laser)
        return transforms

    def start(self) -> None:
        """What is logged once, at the start (time 0): the maps, the robots' mounts and bodies."""
        at = self.log_time(0.0)
        if self.building is not None:
            for name, floor in self.building.floors.items():
                self.grids[name].log(enc.floor_grid(floor), log_time=at)
        for robot in self.robots:  # the mount the scans say already (a run starts once it has a scan)
            if robot.navigator is not None and robot.name not in self._laser_mounts:
                self._laser_mounts[robot.name] = robot.lidar.scan().mount
        self._static = fm.FrameTransforms(transforms=self.mounted())
        self.tf_static.log(self._static, log_time=at)
        self.scene_channel.log(self.scene.at_start(), log_time=at)

    # -- the tick loop's side --------------------------------------------------------------

    @contextmanager
    def _working(self) -> Iterator[None]:
        """Under the lock, the time taken counted in `spent` (bench/view.py reports it)."""
        started = time.perf_counter()
        with self.lock:
            yield
        self.spent += time.perf_counter() - started

    def _log(self, channel: Any, message: Any, at: int) -> None:
        if self.every is not None:
            self._pending.append((channel, message, at))
        else:
            channel.log(message, log_time=at)

    def _flush(self) -> None:
        for channel, message, at in self._pending:
            channel.log(message, log_time=at)
        self._pending.clear()
        self._burst_at = time.perf_counter()

    def observe(self, now: float, at: int) -> None:
        """Before the robots' transforms are logged: what else the world says (nothing here)."""

    def tick(self) -> None:
        """After each tick: the robots' transforms and poses, and each new scan; live, only when a
        burst is due, the latest of them (as the web view sends the latest scan of each frame)."""
        with self._working():
            if self.every is None:
                self._moving()
            elif time.perf_counter() - self._burst_at >= self.every:
                self._moving()
                self._flush()

    def _moving(self) -> None:
        now = self.now()
        at = self.log_time(now)
        self._moved_at = now
        self.observe(now, at)
        transforms = []
        for robot in self.robots:
            if robot.navigator is None:
                continue
            here: Pose2D = robot.navigator.pose()
            z = self.scene.elevation(here.floor)
            transforms += enc.moving_transforms(robot.name, self.several, robot.base.odometry().pose, here, z, now)
            self._log(self.poses[robot.name], fm.PoseInFrame(timestamp=enc.timestamp(now), frame_id=enc.MAP,
                                                             pose=enc.pose(here.x, here.y, here.theta, z)), at)
            scan = robot.lidar.scan()
            if scan.stamp > self._scan_stamps.get(robot.name, -1.0):
                self._scan_stamps[robot.name] = scan.stamp
                if self._laser_mounts.get(robot.name, (0.0, 0.0, 0.0)) != scan.mount:
                    self._laser_mounts[robot.name] = scan.mount  # a lidar off the base's centre: say where
                    self._static = fm.FrameTransforms(transforms=self.mounted())
                    self.tf_static.log(self._static, log_time=at)
                self._log(self.scans[robot.name], enc.laser_scan(robot.name, self.several, now, scan.angles,
                                                                 scan.ranges), at)
        if transforms:
            self._log(self.tf, fm.FrameTransforms(transforms=transforms), at)

    def flush(self) -> None:
        """The run is over: what is held logged now, with where the robots ended (live)."""
        with self._working():
            if self.every is not None and self._moved_at != self.now():
                self._moving()
            self._flush()

    # -- a live viewer's side ----------------------------------------------------------------

    def resend(self, topic: str) -> None:
        """A viewer subscribed to `topic`: what it would have missed, for a topic whose messages last
        (a map, the mounts, the scene as it is now). Every subscriber of the topic gets it again:
        the same message twice changes nothing on a viewer."""
        with self.lock:
            now = self.now()
            at = self.log_time(now)
            if topic.startswith("/map/") and self.building is not None and topic[5:] in self.grids:
                self.grids[topic[5:]].log(enc.floor_grid(self.building.floors[topic[5:]]), log_time=at)
            elif topic == "/tf_static":
                self.tf_static.log(self._static, log_time=at)
            elif topic == "/scene":
                self.scene_channel.log(self.scene.snapshot(now), log_time=at)
