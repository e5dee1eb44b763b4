"""A run recorded as MCAP for Foxglove (`bwi run ... --mcap run.mcap`), in Foxglove's well-known
schemas so the Foxglove app opens it as it is (foxglove-sdk writes it).

Channels (log times are the mission's time, in nanoseconds from its start):
- `/map/<floor>`            foxglove.Grid, each floor's occupancy map once, in frame `floor_<floor>`
                            (0 free, 100 occupied, 255 unknown, one uint8 `occupancy` field)
- `/tf`                     foxglove.FrameTransforms: `floor_<floor>` -> `<robot>` each tick, where
                            the robot believes it is
- `/<robot>/pose`           foxglove.PoseInFrame, the same pose in its floor's frame
- `/<robot>/scan`           foxglove.LaserScan, each new scan, in frame `<robot>`
- `/events`                 foxglove.Log, every trace event as JSON (planner calls, questions, answers)
- `/tree`                   foxglove.Log, a line per node whose status changed: `path: STATUS`
- `/trace`                  the trace's records as they are written (JSON, schema `bwi.TraceRecord`), so
                            that `bwi view --replay run.mcap` shows what the trace would
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove import channels as ch
from foxglove import messages as fm

from hal.interfaces import Pose2D
from world.building import Building

UNKNOWN = 255
TRACE_SCHEMA = "bwi.TraceRecord"
CHUNK = 256 * 1024  # bytes of messages per chunk


def _time(seconds: float) -> fm.Timestamp:
    whole = math.floor(seconds)
    return fm.Timestamp(sec=int(whole), nsec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


def _where(x: float, y: float, theta: float) -> tuple[fm.Vector3, fm.Quaternion]:
    return fm.Vector3(x=x, y=y, z=0.0), fm.Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2))


def _pose(x: float, y: float, theta: float) -> fm.Pose:
    position, orientation = _where(x, y, theta)
    return fm.Pose(position=position, orientation=orientation)


def floor_frame(floor: str) -> str:
    return f"floor_{floor}"


class McapLog:
    """Writes one run; `event` gets the runner's events, `tick` is called after every tick."""

    def __init__(self, path: str | Path, runner: Any):
        self.runner = runner
        self.context = foxglove.Context()
        # Small chunks: a run that is killed loses only its last seconds (bwi view --replay reads the rest).
        self.writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=self.context,
                                         writer_options=foxglove.mcap.MCAPWriteOptions(chunk_size=CHUNK))
        self.tf = ch.FrameTransformsChannel("/tf", context=self.context)
        self.events = ch.LogChannel("/events", context=self.context)
        self.tree = ch.LogChannel("/tree", context=self.context)
        self.poses = {r.name: ch.PoseInFrameChannel(f"/{r.name}/pose", context=self.context) for r in runner.robots}
        self.scans = {r.name: ch.LaserScanChannel(f"/{r.name}/scan", context=self.context) for r in runner.robots}
        self._scan_stamps: dict[str, float] = {}
        self._statuses: dict[str, str] = {}
        self._maps(runner.context.building)
        runner.watch(self.event)
        if runner.recorder is not None:
            self.trace = foxglove.Channel("/trace", message_encoding="json", context=self.context,
                                          schema=foxglove.Schema(name=TRACE_SCHEMA, encoding="jsonschema",
                                                                 data=b'{"type": "object"}'))
            self.trace.log(runner.recorder.first.encode(), log_time=0)
            runner.recorder.listeners.append(self.record)

    def _maps(self, building: Building | None) -> None:
        if building is None:
            return
        for name, floor in building.floors.items():
            grid = floor.grid
            cells = np.where(grid.cells < 0, UNKNOWN, grid.cells).astype(np.uint8)
            channel = ch.GridChannel(f"/map/{name}", context=self.context)
            channel.log(fm.Grid(timestamp=_time(0.0), frame_id=floor_frame(name),
                                pose=_pose(grid.origin[0], grid.origin[1], grid.origin[2]), column_count=grid.cols,
                                cell_size=fm.Vector2(x=grid.resolution, y=grid.resolution), row_stride=grid.cols,
                                cell_stride=1, fields=[fm.PackedElementField(name="occupancy", offset=0,
                                                                             type=fm.PackedElementFieldNumericType.Uint8)],
                                data=cells.tobytes()), log_time=0)

    def record(self, record: dict[str, Any], line: str) -> None:
        self.trace.log(line.encode(), log_time=_ns(record["time"]))

    def event(self, event: dict[str, Any]) -> None:
        now = self.runner.clock.now()
        self.events.log(fm.Log(timestamp=_time(now), level=fm.LogLevel.Info, name=str(event.get("kind", "")),
                               message=json.dumps(event, sort_keys=True, default=str)), log_time=_ns(now))

    def tick(self) -> None:
        now = self.runner.clock.now()
        transforms = []
        for robot in self.runner.robots:
            if robot.navigator is None:
                continue
            here: Pose2D = robot.navigator.pose()
            translation, rotation = _where(here.x, here.y, here.theta)
            transforms.append(fm.FrameTransform(timestamp=_time(now), parent_frame_id=floor_frame(here.floor),
                                                child_frame_id=robot.name, translation=translation, rotation=rotation))
            self.poses[robot.name].log(fm.PoseInFrame(timestamp=_time(now), frame_id=floor_frame(here.floor),
                                                      pose=_pose(here.x, here.y, here.theta)), log_time=_ns(now))
            scan = robot.lidar.scan()
            if scan.stamp > self._scan_stamps.get(robot.name, -1.0):
                self._scan_stamps[robot.name] = scan.stamp
                ranges = np.where(np.isfinite(scan.ranges), scan.ranges, 0.0)  # 0: no return, as Foxglove draws none
                self.scans[robot.name].log(fm.LaserScan(
                    timestamp=_time(now), frame_id=robot.name, pose=_pose(0.0, 0.0, 0.0),
                    start_angle=float(scan.angles[0]), end_angle=float(scan.angles[-1]),
                    ranges=ranges.astype(float).tolist(), intensities=[]), log_time=_ns(now))
        if transforms:
            self.tf.log(fm.FrameTransforms(transforms=transforms), log_time=_ns(now))
        for path, node in self.runner.built.nodes:
            status = node.status.name  # as the trace writes it
            if self._statuses.get(path) != status:
                self._statuses[path] = status
                self.tree.log(fm.Log(timestamp=_time(now), level=fm.LogLevel.Info, name="tree",
                                     message=f"{path}: {status}"), log_time=_ns(now))

    def close(self) -> None:
        self.writer.close()
