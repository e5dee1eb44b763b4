"""A run's Foxglove channels, logged into a `foxglove.Context`: whatever sinks the context has (an MCAP
file, app/run/mcap_log.py; the live WebSocket server, app/view/foxglove_live.py) get the same messages.

Channels (frames and times: app/run/foxglove_encode.py):
- `/map/<floor>`    foxglove.Grid, each floor's map once, in `map` at the floor's elevation: a cell's
                    `occupancy` (0 free, 100 occupied, 255 unknown) and its colour (`red`, `green`,
                    `blue`, `alpha`: Foxglove draws those as they are)
- `/tf_static`      foxglove.FrameTransforms, once: base_link -> base_laser, -> camera_link -> camera_optical
- `/tf`             foxglove.FrameTransforms each tick: map -> odom -> base_link
- `/<robot>/pose`   foxglove.PoseInFrame each tick, where the robot believes it is, in `map`
- `/<robot>/scan`   foxglove.LaserScan, each new scan, in `base_laser`
                    (these three live: the latest of each burst, at most ten a second of wall time)
- `/scene`          foxglove.SceneUpdate: doors, people, elevators, paths, goals, footprints (app/run/foxglove_scene.py)
- `/events`         foxglove.Log, every event as JSON (planner calls, questions, answers)
- `/tree`           foxglove.Log, a line per node whose status changed: `path: STATUS`
- `/trace`          the trace's records as written (JSON, schema `bwi.TraceRecord`), which
                    `bwi view --replay run.mcap` reads

Everything is driven by the tick loop (`record` from the trace's recorder, `event` from the runner,
`tick` after each tick) under one lock, which `resend` (a live viewer subscribing, on the server's
thread) also takes: what never changes again, and the scene as it is, are sent once more for it.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import foxglove
from foxglove import channels as ch
from foxglove import messages as fm

from app.run import foxglove_encode as enc
from app.run.foxglove_scene import WorldScene
from hal.interfaces import Pose2D

TRACE_SCHEMA = "bwi.TraceRecord"


class RunChannels:
    """One run's channels in `context`; log times are `base_ns` + the mission's time."""

    def __init__(self, context: foxglove.Context, runner: Any, base_ns: int, every: float | None = None):
        """`every`: hold the messages and log them together after the first tick that ends `every`
        seconds of wall time after the last burst, with the robots' transforms, poses and scans as
        they are then (the live server: each message logged alone wakes the server's sending thread,
        which on a machine of few cores takes the tick loop's core from it; in a burst, only the first
        does). None: every message logged at once (a file)."""
        self.runner = runner
        self.every = every
        self._pending: list[tuple[Any, Any, int]] = []
        self._burst_at = time.perf_counter()
        self.spent = 0.0  # seconds of the tick loop's time spent here (bench/view.py reports it)
        self._moved_at = -1.0  # the mission's time of the transforms, poses and scans last logged
        self.base_ns = base_ns
        self.lock = threading.Lock()
        names = [r.name for r in runner.robots]
        self.several = len(names) > 1
        self.building = runner.context.building
        self.scene = WorldScene(self.building, names)
        self.grids = {name: ch.GridChannel(f"/map/{name}", context=context)
                      for name in (self.building.floors if self.building is not None else {})}
        self.tf_static = ch.FrameTransformsChannel("/tf_static", context=context)
        self.tf = ch.FrameTransformsChannel("/tf", context=context)
        self.poses = {name: ch.PoseInFrameChannel(f"/{name}/pose", context=context) for name in names}
        self.scans = {name: ch.LaserScanChannel(f"/{name}/scan", context=context) for name in names}
        self.scene_channel = ch.SceneUpdateChannel("/scene", context=context)
        self.events = ch.LogChannel("/events", context=context)
        self.tree = ch.LogChannel("/tree", context=context)
        self.trace = foxglove.Channel("/trace", message_encoding="json", context=context,
                                      schema=foxglove.Schema(name=TRACE_SCHEMA, encoding="jsonschema",
                                                             data=b'{"type": "object"}'))
        self._scan_stamps: dict[str, float] = {}
        self._laser_mounts: dict[str, tuple[float, float, float]] = {}  # as the robots' scans say
        self._first_trace = runner.recorder.first if runner.recorder is not None else None
        self._static = self._mounted()
        self._start()
        runner.watch(self.event)
        if runner.recorder is not None:
            runner.recorder.listeners.append(self.record)

    def log_time(self, seconds: float) -> int:
        return self.base_ns + enc.nanoseconds(seconds)

    def _mounted(self) -> fm.FrameTransforms:
        transforms = []
        for robot in self.runner.robots:
            laser = self._laser_mounts.get(robot.name, (0.0, 0.0, 0.0))
            transforms += enc.mounted_transforms(robot.name, self.several, robot.camera.mount, laser)
        return fm.FrameTransforms(transforms=transforms)

    def _start(self) -> None:
        """What is logged once, at the start (time 0): the maps, the robots' mounts and bodies, record 0."""
        start = self.log_time(0.0)
        if self.building is not None:
            for name, floor in self.building.floors.items():
                self.grids[name].log(enc.floor_grid(floor), log_time=start)
        self.tf_static.log(self._static, log_time=start)
        self.scene_channel.log(self.scene.at_start(), log_time=start)
        if self._first_trace is not None:
            self.trace.log(self._first_trace.encode(), log_time=start)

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

    def record(self, record: dict[str, Any], line: str) -> None:
        """A trace record (tick >= 1): the record itself, the tree's changes, the scene's."""
        now = record["time"]
        at = self.log_time(now)
        with self._working():
            self._log(self.trace, line.encode(), at)
            for path, status in record.get("status", {}).items():
                self._log(self.tree, enc.log_line(now, "tree", f"{path}: {status}"), at)
            self.scene.record(record)
            for update in (self.scene.update_world(now, record), self.scene.update_paths(now, record)):
                if update is not None:
                    self._log(self.scene_channel, update, at)

    def event(self, event: dict[str, Any]) -> None:
        now = self.runner.clock.now()
        with self._working():
            self.scene.event(event)
            self._log(self.events, enc.log_line(now, str(event.get("kind", "")),
                                                json.dumps(event, sort_keys=True, default=str)), self.log_time(now))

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
        now = self.runner.clock.now()
        at = self.log_time(now)
        self._moved_at = now
        transforms = []
        for robot in self.runner.robots:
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
                    self._static = self._mounted()
                    self.tf_static.log(self._static, log_time=at)
                self._log(self.scans[robot.name], enc.laser_scan(robot.name, self.several, now, scan.angles,
                                                                 scan.ranges), at)
        if transforms:
            self._log(self.tf, fm.FrameTransforms(transforms=transforms), at)

    def flush(self) -> None:
        """The run is over: what is held logged now, with where the robots ended (live)."""
        with self._working():
            if self.every is not None and self._moved_at != self.runner.clock.now():
                self._moving()
            self._flush()

    # -- a live viewer's side ----------------------------------------------------------------

    def resend(self, topic: str) -> None:
        """A viewer subscribed to `topic`: what it would have missed, for a topic whose messages last
        (a map, the mounts, the scene as it is now). Every subscriber of the topic gets it again:
        the same message twice changes nothing on a viewer."""
        with self.lock:
            now = self.runner.clock.now()
            at = self.log_time(now)
            if topic.startswith("/map/") and self.building is not None and topic[5:] in self.grids:
                self.grids[topic[5:]].log(enc.floor_grid(self.building.floors[topic[5:]]), log_time=at)
            elif topic == "/tf_static":
                self.tf_static.log(self._static, log_time=at)
            elif topic == "/scene":
                self.scene_channel.log(self.scene.snapshot(now), log_time=at)
