"""A recorded run read back for the page: a trace (`bwi run --trace run.jsonl`), an MCAP file
(`bwi run --mcap run.mcap`, whose `/trace` channel holds the same records, with the scans) or a
ROS 1 bag of a mission's topics (app/view/bag_replay.py makes its records from the robot's messages).

Whatever the page shows at tick N comes from these records (and the floor maps). A file that
stops short or goes wrong part of the way is read as far as it is good, and each problem is
located (`file:line` in a trace, the message's number and time in an MCAP file); a file that is
not ours, or from another version of the trace format, is refused.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from app.run.trace import Trace, check_header, read_records
from app.view.scene import Scene, grid_scene, scan_points, scene_of, shown_pictures
from world.building import Building
from world.diagnostics import Diagnostic, LoadError


@dataclass
class Recording:
    """A run's records (record 0 first), the scans it holds (tick -> robot -> points) and what was wrong."""

    source: str
    records: list[dict[str, Any]]
    scene: Scene
    scans: dict[int, dict[str, dict[str, Any]]] = field(default_factory=dict)
    problems: list[Diagnostic] = field(default_factory=list)

    @property
    def pictures(self) -> set[str]:
        return {picture for record in self.records for picture in shown_pictures(record)}

    def hello(self) -> dict[str, Any]:
        return {"type": "hello", "mode": "replay", "scene": self.scene.as_dict(), "answerable": False,
                "problems": [str(p) for p in self.problems], "source": self.source}

    def since(self, seen: dict[str, Any]) -> list[str]:
        """Everything at once: the page scrubs through it."""
        if seen.get("sent"):
            return []
        seen["sent"] = True
        return [json.dumps({"type": "records", "records": self.records[1:]}, separators=(",", ":")),
                json.dumps({"type": "scans", "scans": self.scans}, separators=(",", ":")),
                json.dumps({"type": "end", "outcome": Trace(self.records).outcome, "reason": ""})]

    def answer(self, number: int, text: str) -> bool:
        return False  # a recording cannot be changed

    def was_drawn(self, tick: int, oldest: int) -> None:
        pass


def building_of(header: dict[str, Any], problems: list[Diagnostic], source: str) -> Building | None:
    from world.loader import load_building

    try:
        return load_building(header.get("building") or "default")
    except (LoadError, OSError) as exc:
        problems.append(Diagnostic(source, 1, 1, f"the run's building '{header.get('building')}' cannot be "
                                                 f"read ({exc}): drawn from what the file holds"))
        return None


def _messages(f: Any) -> Iterator[tuple[Any, Any, Any]]:
    """(schema, channel, message) in time order; from a file without its summary (a run that was
    killed, a copy cut short) in the order written, as far as it goes."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, make_reader

    try:
        messages = make_reader(f).iter_messages(log_time_order=True)
        first = next(messages, None)
    except McapError:
        f.seek(0)
        yield from NonSeekingReader(f).iter_messages(log_time_order=False)
        return
    if first is not None:
        yield first
        yield from messages


def occupancy(grid: Any) -> np.ndarray:
    """A foxglove.Grid's `occupancy` field (app/run/foxglove_encode.py) as an occupancy grid (-1 unknown)."""
    offset = next((f.offset for f in grid.fields if f.name == "occupancy"), 0)
    rows = len(grid.data) // grid.row_stride
    cells = np.frombuffer(grid.data, dtype=np.uint8).reshape(rows, grid.row_stride)
    cells = cells[:, offset:offset + grid.column_count * grid.cell_stride:grid.cell_stride]
    return np.where(cells == 255, -1, cells).astype(np.int8)


def read_mcap(path: Path) -> Recording:
    from mcap.exceptions import McapError
    from mcap_protobuf.decoder import DecoderFactory

    source = str(path)
    records: list[dict[str, Any]] = []
    problems: list[Diagnostic] = []
    grids: dict[str, tuple[np.ndarray, tuple[float, float], float]] = {}
    poses: dict[str, tuple[float, float, float, str]] = {}
    scans: dict[int, dict[str, dict[str, Any]]] = {}
    tick_at: dict[int, int] = {}  # log time -> tick
    floors: dict[str, str] = {}  # robot -> its floor, as the trace last said
    lasers: dict[str, tuple[float, float, float]] = {}  # robot ("" for one alone) -> its lidar on the base
    count = 0
    with open(path, "rb") as f:
        try:
            factory, decoders = DecoderFactory(), {}
            for schema, channel, message in _messages(f):
                count += 1
                topic, decoded = channel.topic, None
                if channel.message_encoding == "protobuf" and schema is not None:
                    if channel.id not in decoders:
                        decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
                    decoded = decoders[channel.id](message.data)
                if topic == "/trace":
                    record = json.loads(message.data)
                    if not records and (why := check_header(record)):
                        raise LoadError([Diagnostic(source, count, 1, f"/trace: {why}")])
                    records.append(record)
                    tick_at[message.log_time] = record["tick"]
                    for robot, where in record.get("poses", {}).items():
                        floors[robot] = str(where[3])
                elif topic.startswith("/map/"):
                    grids[topic[5:]] = (occupancy(decoded), (decoded.pose.position.x, decoded.pose.position.y),
                                        decoded.cell_size.x)
                elif topic.endswith("/pose"):
                    q, robot = decoded.pose.orientation, topic[1:-5]
                    poses[robot] = (decoded.pose.position.x, decoded.pose.position.y, 2 * math.atan2(q.z, q.w),
                                    floors.get(robot, ""))
                elif topic == "/tf_static":
                    for t in decoded.transforms:
                        if t.child_frame_id.endswith("base_laser"):  # `r1/base_laser`, or one robot's own
                            owner = t.child_frame_id.rpartition("/")[0]
                            q = t.rotation
                            lasers[owner] = (t.translation.x, t.translation.y, 2 * math.atan2(q.z, q.w))
                elif topic.endswith("/scan") and (robot := topic[1:-5]) in poses:
                    x, y, theta, floor = poses[robot]
                    angles = np.linspace(decoded.start_angle, decoded.end_angle, len(decoded.ranges))
                    mount = lasers.get(robot, lasers.get("", (0.0, 0.0, 0.0)))
                    points = scan_points(x, y, theta, angles, decoded.ranges, mount)  # 0: no return, as written
                    tick = tick_at.get(message.log_time, records[-1]["tick"] if records else 0)
                    scans.setdefault(tick, {})[robot] = {"floor": floor, "points": points}
        except LoadError:
            raise
        except (McapError, ValueError, KeyError, EOFError, OSError, AttributeError) as exc:
            if count == 0:
                raise LoadError([Diagnostic(source, 1, 1, f"not an MCAP file we can read: {exc}")]) from exc
            why = "the file ends inside it (cut short)" if type(exc).__name__ == "EndOfFile" else \
                f"{type(exc).__name__}: {exc}"
            upto = records[-1]["tick"] if records else 0
            problems.append(Diagnostic(source, count, 1, f"message {count} cannot be read ({why}); read up to "
                                                         f"tick {upto}"))
    if not records:
        raise LoadError([Diagnostic(source, 1, 1, "no /trace channel: not recorded by bwi run --mcap")])
    building = building_of(records[0], problems, source)
    scene = scene_of(records[0], building) if building is not None else grid_scene(records[0], grids)
    return Recording(source, records, scene, scans, problems)


def read_recording(path: str | Path) -> Recording:
    """A trace (.jsonl), MCAP file (.mcap) or ROS bag (.bag) for the page. Raises LoadError when nothing
    can be shown."""
    path = Path(path)
    if not path.is_file():
        raise LoadError([Diagnostic(str(path), 1, 1, "no such file")])
    with open(path, "rb") as f:
        head = f.read(13)
    if path.suffix == ".mcap" or head.startswith(b"\x89MCAP"):
        return read_mcap(path)
    if path.suffix == ".bag" or head.startswith(b"#ROSBAG "):
        from app.view.bag_replay import read_bag

        run = read_bag(path)
        return Recording(str(path), run.records, run.scene, run.scans, run.problems)
    records, problems = read_records(path)
    building = building_of(records[0], problems, str(path))
    return Recording(str(path), records, scene_of(records[0], building), {}, problems)
