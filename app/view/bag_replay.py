"""A ROS 1 bag of a mission (`rosbag record` of its robot's topics) read back for the page.

A bag holds no trace, so the records are made from the robot's own messages: one record per pose
(`amcl_pose`, or where `/tf` puts `base_link` in `map` when the bag has no `amcl_pose`), its tick the
pose's number and its time the pose's stamp since the first pose (record 0's `ros_time` is that first
stamp, in ROS seconds). The floor is the latest `floor` (std_msgs/String, the multimap server's) and
each floor's map the `map` sent with it (one floor, `map`, when the bag has no `floor`); scans are
placed by the pose of their stamp and the lidar's mount on `/tf_static`. Several robots come under
their namespaces (`/r1/amcl_pose`, frames `r1/base_laser`); one at the root is the mission's default
robot, `bwibot`.

A bag that was not closed (rosbag record killed) or is cut short is reindexed on a copy and read as
far as it goes, with the problem said; a file that is not a bag, or one without poses, is refused.
"""

from __future__ import annotations

import bisect
import math
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from app.view.scene import Scene, grid_scene, scan_points
from hal.interfaces import wrap_angle
from world.diagnostics import Diagnostic, LoadError

ROOT_ROBOT = "bwibot"  # the name a mission gives a robot it does not name (app/run/mission.py)
WANTED = ("amcl_pose", "scan", "map", "floor")  # under a robot's namespace; /tf and /tf_static besides
CHAIN_LIMIT = 8  # frames walked from base_link up to map (a tree deeper than this is not a robot's)


@dataclass
class BagRun:
    """What a bag gives the page (app/view/replay.py makes it a Recording): records, scene, scans, problems."""

    records: list[dict[str, Any]]
    scene: Scene
    scans: dict[int, dict[str, dict[str, Any]]]
    problems: list[Diagnostic]


@dataclass
class Robot:
    """What the bag says of one robot: its poses (stamp, x, y, theta, floor) in order, scans, floors."""

    name: str
    prefix: str  # its frames' prefix: "r1/" under /r1, "" at the root
    poses: list[tuple[float, float, float, float, str]] = field(default_factory=list)
    tf_poses: list[tuple[float, float, float, float, str]] = field(default_factory=list)  # base_link in map
    scans: list[tuple[float, Any]] = field(default_factory=list)
    floor: str = ""  # the latest `floor`; "" before the first
    maps: list[tuple[float, Any]] = field(default_factory=list)  # (bag time, OccupancyGrid)
    floors: list[tuple[float, str]] = field(default_factory=list)  # (bag time, name)


def robot_of(topic: str) -> tuple[str, str]:
    """(namespace, last name) of a topic: `/r1/amcl_pose` -> ("r1", "amcl_pose")."""
    namespace, _, name = topic.strip("/").rpartition("/")
    return namespace, name


def yaw(q: Any) -> float:
    from hal.ros.messages import yaw_of

    return yaw_of(q)


def open_bag(path: Path, problems: list[Diagnostic]) -> tuple[Any, Path | None]:
    """The bag, reindexed on a copy (returned, to be removed) when it was not closed or is cut short."""
    import hal.ros  # noqa: F401  (Debian's ROS python packages on the path)

    try:
        import rosbag
    except ImportError as exc:
        raise LoadError([Diagnostic(str(path), 1, 1, f"reading a ROS bag needs rosbag ({exc}): "
                                                     "run scripts/install-debian.sh")]) from exc
    try:
        return rosbag.Bag(str(path)), None
    except rosbag.ROSBagUnindexedException:
        why = "the bag has no index (rosbag record did not close it, or the file is cut short)"
    except (rosbag.ROSBagException, OSError, ValueError, KeyError) as exc:
        with open(path, "rb") as f:
            if not f.read(13).startswith(b"#ROSBAG V2.0"):
                raise LoadError([Diagnostic(str(path), 1, 1, f"not a ROS bag we can read: {exc}")]) from exc
        why = f"its index cannot be read ({exc}): the file is cut short"
    copy = Path(tempfile.mkdtemp(prefix="bwi-bag-")) / path.name
    shutil.copyfile(path, copy)
    try:
        bag = rosbag.Bag(str(copy), "a", allow_unindexed=True)
        for _ in bag.reindex():
            pass
        bag.close()
        bag = rosbag.Bag(str(copy))
    except Exception as exc:  # rosbag raises what its reader meets (struct.error, genpy's, ...)
        shutil.rmtree(copy.parent, ignore_errors=True)
        raise LoadError([Diagnostic(str(path), 1, 1, f"{why}, and cannot be reindexed: {exc}")]) from exc
    problems.append(Diagnostic(str(path), 1, 1, f"{why}: reindexed and read as far as it goes"))
    return bag, copy


def messages(bag: Any, path: Path, problems: list[Diagnostic]) -> Iterator[tuple[str, Any, float]]:
    """(topic, message, bag time) of the topics a replay needs, in bag time order, as far as they can be read."""
    topics = [t for t in bag.get_type_and_topic_info().topics
              if t in ("/tf", "/tf_static") or robot_of(t)[1] in WANTED]
    count = 0
    try:
        for topic, message, t in bag.read_messages(topics=topics):
            count += 1
            yield topic, message, t.to_sec()
    except Exception as exc:  # as above: what the reader meets in a damaged chunk
        problems.append(Diagnostic(str(path), count + 1, 1, f"message {count + 1} cannot be read "
                                                            f"({type(exc).__name__}: {exc}); read up to it"))


class Frames:
    """The latest planar transform between each pair of frames, and where `base_link` is in `map`."""

    def __init__(self) -> None:
        self.parent: dict[str, tuple[str, float, float, float]] = {}  # child -> (parent, x, y, yaw)
        self.lasers: dict[str, tuple[float, float, float]] = {}  # prefix -> its lidar's mount on the base

    def add(self, t: Any) -> None:
        child, parent = t.child_frame_id.lstrip("/"), t.header.frame_id.lstrip("/")
        move = t.transform.translation
        self.parent[child] = (parent, move.x, move.y, yaw(t.transform.rotation))
        if child.endswith("base_laser") and parent.endswith("base_link"):
            self.lasers[child[:-len("base_laser")]] = self.parent[child][1:]

    def in_map(self, frame: str) -> tuple[float, float, float] | None:
        x, y, theta = 0.0, 0.0, 0.0
        for _ in range(CHAIN_LIMIT):
            if frame == "map":
                return x, y, wrap_angle(theta)
            if frame not in self.parent:
                return None
            frame, px, py, ptheta = self.parent[frame]
            c, s = math.cos(ptheta), math.sin(ptheta)
            x, y, theta = px + c * x - s * y, py + s * x + c * y, ptheta + theta
        return None


def gather(source: Iterator[tuple[str, Any, float]]) -> tuple[dict[str, Robot], Frames, bool]:
    """Each robot's messages, the frames, and whether any robot has amcl_pose (else poses from /tf)."""
    robots: dict[str, Robot] = {}
    frames = Frames()

    def robot(namespace: str) -> Robot:
        if namespace not in robots:
            robots[namespace] = Robot(namespace or ROOT_ROBOT, f"{namespace}/" if namespace else "")
        return robots[namespace]

    for topic, message, t in source:
        if topic in ("/tf", "/tf_static"):
            for transform in message.transforms:
                frames.add(transform)
                child = transform.child_frame_id.lstrip("/")
                if topic == "/tf" and child.endswith("base_link") and (where := frames.in_map(child)):
                    here = robot(child[:-len("base_link")].rstrip("/"))
                    here.tf_poses.append((transform.header.stamp.to_sec(), *where, here.floor))
            continue
        namespace, name = robot_of(topic)
        here = robot(namespace)
        if name == "amcl_pose":
            p = message.pose.pose
            here.poses.append((message.header.stamp.to_sec(), p.position.x, p.position.y, yaw(p.orientation),
                               here.floor))
        elif name == "floor":
            here.floor = str(message.data)
            here.floors.append((t, here.floor))
        elif name == "map":
            here.maps.append((t, message))
        elif name == "scan":
            here.scans.append((message.header.stamp.to_sec(), message))
    by_amcl = any(r.poses for r in robots.values())
    for here in robots.values():
        # latched topics come in any order when recording starts: a pose before the first `floor` is on it
        first = here.floors[0][1] if here.floors else "map"
        here.poses = [(*p[:4], p[4] or first) for p in (here.poses if by_amcl else here.tf_poses)]
    return robots, frames, by_amcl


def floor_maps(robots: dict[str, Robot]) -> dict[str, tuple[np.ndarray, tuple[float, float], float]]:
    """Each floor's map: the `map` sent nearest in bag time to each `floor` (the multimap server sends
    them together), or the last map as floor `map` for a bag without `floor`."""
    grids: dict[str, tuple[np.ndarray, tuple[float, float], float]] = {}
    for robot in robots.values():
        if not robot.maps:
            continue
        named = robot.floors or [(robot.maps[-1][0], "map")]
        for t, floor in named:
            _, grid = min(robot.maps, key=lambda m: abs(m[0] - t))
            info = grid.info
            cells = np.asarray(grid.data, dtype=np.int8).reshape(info.height, info.width)
            grids[floor] = (cells, (info.origin.position.x, info.origin.position.y), info.resolution)
    return grids


def build(path: Path, robots: dict[str, Robot], frames: Frames, by_amcl: bool,
          problems: list[Diagnostic]) -> BagRun:
    moving = {n: r for n, r in robots.items() if r.poses}
    if not moving:
        if problems:  # a damaged bag may have lost all it held
            said = "; ".join(p.message for p in problems)
            raise LoadError([Diagnostic(str(path), 1, 1, f"no poses left to read: {said}")])
        raise LoadError([Diagnostic(str(path), 1, 1, "no poses: the bag has no amcl_pose topic and no /tf from "
                                                     "map to base_link")])
    timeline = sorted((p[0], name, p) for name, r in moving.items() for p in r.poses)
    start = timeline[0][0]
    span = timeline[-1][0] - start
    rate = round(len(timeline) / span, 1) if span > 0 else 10.0
    names = [moving[n].name for n in sorted(moving)]
    header = {"tick": 0, "time": 0.0, "format": "bwi-bag/1", "mission": path.stem, "hal": "ros", "rate": rate,
              "robots": names, "tree": [], "ros_time": start,
              "events": [{"kind": "hal", "robot": name, "backend": "ros",
                          "poses_from": "amcl_pose" if by_amcl else "tf"} for name in names]}
    records: list[dict[str, Any]] = [header]
    ticks: dict[str, list[tuple[float, int]]] = {n: [] for n in moving}
    for tick, (stamp, namespace, (_, x, y, theta, floor)) in enumerate(timeline, start=1):
        name = moving[namespace].name
        records.append({"tick": tick, "time": round(stamp - start, 6),
                        "poses": {name: [round(x, 4), round(y, 4), round(theta, 4), floor]}})
        ticks[namespace].append((stamp, tick))
    scans: dict[int, dict[str, dict[str, Any]]] = {}
    for namespace, robot in moving.items():
        stamps = [p[0] for p in robot.poses]
        mount = frames.lasers.get(robot.prefix, (0.0, 0.0, 0.0))
        for stamp, scan in robot.scans:
            i = bisect.bisect_right(stamps, stamp + 1e-6) - 1
            if i < 0:
                continue  # before the first pose: nowhere to put it
            _, x, y, theta, floor = robot.poses[i]
            ranges = np.asarray(scan.ranges, dtype=float)
            ranges[(ranges < scan.range_min) | (ranges > scan.range_max)] = np.inf
            angles = scan.angle_min + np.arange(len(ranges)) * scan.angle_increment
            scans.setdefault(ticks[namespace][i][1], {})[robot.name] = {
                "floor": floor, "points": scan_points(x, y, theta, angles, ranges, mount)}
    return BagRun(records, grid_scene(header, floor_maps(robots)), scans, problems)


def read_bag(path: Path) -> BagRun:
    """A ROS 1 bag for the page. Raises LoadError when nothing can be shown."""
    problems: list[Diagnostic] = []
    bag, copy = open_bag(path, problems)
    try:
        robots, frames, by_amcl = gather(messages(bag, path, problems))
    finally:
        bag.close()
        if copy is not None:
            shutil.rmtree(copy.parent, ignore_errors=True)
    return build(path, robots, frames, by_amcl, problems)
