"""What a node takes from a topic it does not own: every message checked before anything uses it.

ROS 1 has no authentication: anyone on the graph can publish on any topic. So each subscription,
on the mission side (hal.ros: odom, scan, amcl_pose, camera, battery, /clock, dialog/answer,
arm/result, make_plan's paths, the global costmap) and on the served robot's side (hal.serve:
cmd_vel, initialpose, move_base goals and simple goals, make_plan's requests, dialog/ask,
dialog/say, arm/command), runs its message through a check here. A message that fails
is dropped where it arrives, on rospy's thread, logged as a warning with its topic and the reason
(to the node's ROS log, ROS_HOME/log) and counted per topic in `DROPS`; it never reaches a tick.

- JSON payloads (std_msgs/String): at most `MAX_PAYLOAD` bytes, strict JSON (no NaN, Infinity or
  numbers that overflow to them), version 1, against the JSON Schema of their topic.
- genpy messages: finite numbers within a building's sizes, valid frame ids and stamps, quaternions
  that have a direction, and sizes that agree (a scan's ranges and its angles, an image's bytes and
  its step, a map's data and its width x height).
"""

from __future__ import annotations

import collections
import logging
import math
import re
import threading
from collections.abc import Callable, Iterable
from typing import Any, TypeVar

import jsonschema

from hal.payloads import PayloadError, read_payload, short

log = logging.getLogger(__name__)
M = TypeVar("M")
T = TypeVar("T")

VERSION = 1
MAX_PAYLOAD = 64 * 1024  # bytes of JSON in one message; an arm's result, with its features, may take more
MAX_ARM_RESULT = 1024 * 1024
POSITION_LIMIT = 1e5  # metres: no building is 100 km across
SPEED_LIMIT = 100.0  # m/s and rad/s: no base is that fast; anything faster is garbage
MAX_BEAMS = 65536  # a lidar's beams in one scan
MAX_PIXELS = 8192  # an image's width or height
MAX_CELLS = 25_000_000  # a map's cells: 250 m x 250 m at 5 cm
MAX_PATH = 200_000  # a planned path's poses: 10 km at 5 cm
FRAME_ID = re.compile(r"^/?[A-Za-z0-9_][A-Za-z0-9_./-]{0,255}$")
ENCODINGS = {"rgb8": 3, "bgr8": 3, "mono8": 1, "16UC1": 2, "32FC1": 4}  # bytes per pixel (hal.ros.messages)


class Bad(ValueError):
    """Why a message is dropped."""


class Drops:
    """Messages dropped, per topic, with the last reason for each; read by tests and the fuzzer."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.counts: collections.Counter[str] = collections.Counter()
        self.reasons: dict[str, str] = {}

    def drop(self, topic: str, reason: str) -> None:
        with self._lock:
            self.counts[topic] += 1
            self.reasons[topic] = reason
        log.warning("dropped a message on %s: %s", topic, reason)

    def count(self, topic: str | None = None) -> int:
        with self._lock:
            return sum(self.counts.values()) if topic is None else self.counts[topic]

    def by_topic(self) -> dict[str, int]:
        with self._lock:
            return dict(self.counts)


DROPS = Drops()  # one per process, as rospy's node is


def guarded(topic: str, check: Callable[[M], T], take: Callable[[T], None]) -> Callable[[M], None]:
    """A subscriber's callback: `take(check(message))`, or the message dropped with the reason."""

    def on(message: M) -> None:
        try:
            value = check(message)
        except Bad as exc:
            DROPS.drop(topic, str(exc))
            return
        except Exception as exc:  # noqa: BLE001 - a check tripping over a hostile message still drops it
            DROPS.drop(topic, f"{type(exc).__name__}: {exc}")
            return
        take(value)

    return on


# -- JSON payloads (std_msgs/String) -----------------------------------------------------------

def _text(limit: int) -> dict[str, Any]:
    return {"type": "string", "maxLength": limit}


_id = {"type": "integer", "minimum": 0, "maximum": 2**31 - 1}
_finite = {"type": "number", "minimum": -1e9, "maximum": 1e9}
_numbers = {"type": "array", "maxItems": 4096, "items": _finite}


def _object(required: list[str], **properties: Any) -> dict[str, Any]:
    return {"type": "object", "required": ["v", *required], "additionalProperties": False,
            "properties": {"v": {"const": VERSION}, **properties}}


SCHEMAS: dict[str, dict[str, Any]] = {
    # hal.ros.dialog: the robot side answers a question; a voice answer is [[text, score 0..1], ...]
    "dialog/answer": _object(
        ["id", "status"], id=_id, status={"enum": ["done", "failed"]},
        result={"anyOf": [{"type": "null"}, _text(4096),
                          {"type": "array", "maxItems": 32, "items": {
                              "type": "array", "minItems": 2, "maxItems": 2,
                              "prefixItems": [_text(4096), {"type": "number", "minimum": 0, "maximum": 1}]}}]},
        reason=_text(1024),
        feedback={"type": "object", "maxProperties": 32, "propertyNames": {"maxLength": 64},
                  "additionalProperties": {"anyOf": [_text(1024), _finite, {"type": "boolean"}]}}),
    # hal.ros.arm: what the arm did and felt
    "arm/result": _object(
        ["id", "status"], id=_id, status={"enum": ["done", "failed"]}, reason=_text(1024),
        forces={"type": "array", "minItems": 6, "maxItems": 6, "items": _finite},
        joints={**_numbers, "maxItems": 32},
        features={"type": "object", "maxProperties": 64,
                  "propertyNames": {"pattern": "^[a-z_]{1,32}/[a-z_]{1,32}$"}, "additionalProperties": _numbers}),
    # hal.serve.dialog: the mission asks and says
    "dialog/ask": _object(
        ["id", "channel"], id=_id, channel={"enum": ["voice", "screen", "listen"]},
        timeout={"type": "number", "exclusiveMinimum": 0, "maximum": 86400},
        question={"anyOf": [{"type": "null"}, {
            "type": "object", "required": ["text"], "additionalProperties": False,
            "properties": {"text": _text(4096), "kind": _text(64), "about": _text(1024), "to": _text(64),
                           "choices": {"type": "array", "maxItems": 64, "items": _text(256)}}}]}),
    "dialog/say": _object(["text"], channel={"enum": ["voice", "screen"]}, text=_text(4096), image=_text(4096)),
    # hal.serve.arm: the mission commands the arm (an action it has not is answered, as before)
    "arm/command": _object(["id", "action"], id=_id, action=_text(64), target=_text(256)),
}
_VALIDATORS = {kind: jsonschema.Draft202012Validator(schema) for kind, schema in SCHEMAS.items()}


def payload(kind: str, message: Any) -> dict[str, Any]:
    """The JSON object of a std_msgs/String on a topic of `kind` (a key of SCHEMAS), checked."""
    data = getattr(message, "data", None)
    if not isinstance(data, str):
        raise Bad(f"not a std_msgs/String but {type(message).__name__}")
    limit = MAX_ARM_RESULT if kind == "arm/result" else MAX_PAYLOAD
    if len(data) > limit:
        raise Bad(f"{len(data)} characters, more than {limit}")
    try:
        return read_payload(data, _VALIDATORS[kind], VERSION, "this side")
    except PayloadError as exc:
        raise Bad(str(exc)) from None


# -- numbers, frames, stamps ------------------------------------------------------------------

def finite(values: Iterable[tuple[str, float]], limit: float = math.inf) -> None:
    for name, value in values:
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise Bad(f"{name} is {value!r}")
        if abs(value) > limit:
            raise Bad(f"{name} is {value:g}, beyond {limit:g}")


def frame(name: str, what: str = "header.frame_id", empty: bool = True) -> None:
    if not isinstance(name, str) or (name or not empty) and not FRAME_ID.match(name):
        raise Bad(f"{what} {short(repr(name), 80)} is not a frame id")


def header(h: Any) -> None:
    frame(h.frame_id)
    if not 0 <= h.stamp.nsecs < 1_000_000_000:
        raise Bad(f"header.stamp has {h.stamp.nsecs} nanoseconds")


def quaternion(q: Any, what: str) -> None:
    finite([(f"{what}.{k}", getattr(q, k)) for k in "xyzw"])
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if norm < 1e-6:
        raise Bad(f"{what} has length {norm:g}: no orientation")


def pose(p: Any, what: str = "pose") -> None:
    finite(((f"{what}.position.{k}", getattr(p.position, k)) for k in "xyz"), POSITION_LIMIT)
    quaternion(p.orientation, f"{what}.orientation")


def twist(t: Any, what: str = "twist") -> None:
    finite(((f"{what}.{part}.{k}", getattr(getattr(t, part), k)) for part in ("linear", "angular") for k in "xyz"),
           SPEED_LIMIT)


def covariance(values: Any, what: str) -> None:
    if len(values) != 36:
        raise Bad(f"{what} has {len(values)} numbers, not 36")
    finite((f"{what}[{i}]", v) for i, v in enumerate(values))


# -- genpy messages, one check per type --------------------------------------------------------

def odometry(msg: Any) -> Any:
    """nav_msgs/Odometry."""
    header(msg.header)
    frame(msg.child_frame_id, "child_frame_id")
    pose(msg.pose.pose, "pose.pose")
    covariance(msg.pose.covariance, "pose.covariance")
    twist(msg.twist.twist, "twist.twist")
    covariance(msg.twist.covariance, "twist.covariance")
    return msg


def pose_with_covariance(msg: Any) -> Any:
    """geometry_msgs/PoseWithCovarianceStamped (amcl_pose, initialpose)."""
    header(msg.header)
    pose(msg.pose.pose, "pose.pose")
    covariance(msg.pose.covariance, "pose.covariance")
    return msg


def pose_stamped(msg: Any, what: str = "") -> Any:
    """geometry_msgs/PoseStamped (a move_base goal's target_pose)."""
    header(msg.header)
    pose(msg.pose, f"{what}pose")
    return msg


def path(msg: Any) -> Any:
    """nav_msgs/Path (make_plan's answer): at most MAX_PATH poses, each a pose, all in the path's frame."""
    header(msg.header)
    if len(msg.poses) > MAX_PATH:
        raise Bad(f"a path of {len(msg.poses)} poses (at most {MAX_PATH})")
    for i, stamped in enumerate(msg.poses):
        frame(stamped.header.frame_id, f"poses[{i}].header.frame_id")
        if stamped.header.frame_id.lstrip("/") not in ("", msg.header.frame_id.lstrip("/")):
            raise Bad(f"poses[{i}] is in '{stamped.header.frame_id}', the path in '{msg.header.frame_id}'")
        pose(stamped.pose, f"poses[{i}].pose")
    return msg


def velocity(msg: Any) -> Any:
    """geometry_msgs/Twist (cmd_vel)."""
    twist(msg)
    return msg


def scan(msg: Any) -> Any:
    """sensor_msgs/LaserScan: its ranges must be the beams its angles say."""
    header(msg.header)
    finite((k, getattr(msg, k)) for k in ("angle_min", "angle_max", "angle_increment", "time_increment",
                                          "scan_time", "range_min", "range_max"))
    n = len(msg.ranges)
    if not 0 < n <= MAX_BEAMS:
        raise Bad(f"{n} ranges (1 to {MAX_BEAMS} beams)")
    if not 0 <= msg.range_min < msg.range_max <= 1e4:
        raise Bad(f"range_min {msg.range_min:g} and range_max {msg.range_max:g} (0 <= min < max <= 10 km)")
    span, step = msg.angle_max - msg.angle_min, msg.angle_increment
    if n > 1 and (step == 0 or abs(step) * (n - 1) > 2 * math.pi + 1e-3):
        raise Bad(f"{n} beams {step:g} rad apart do not fit in one turn")
    # drivers disagree by one beam on whether angle_max is the last beam's angle or one past it
    if abs(step * (n - 1) - span) > abs(step) + 1e-4:
        expected = int(round(span / step)) + 1 if step else 1
        raise Bad(f"{n} ranges for about {expected} angles from angle_min {msg.angle_min:g} to angle_max "
                  f"{msg.angle_max:g} by {step:g}")
    if len(msg.intensities) not in (0, n):
        raise Bad(f"{len(msg.intensities)} intensities for {n} ranges")
    return msg


def image(msg: Any) -> Any:
    """sensor_msgs/Image in an encoding hal.ros.messages reads, its bytes what its sizes say."""
    header(msg.header)
    if msg.encoding not in ENCODINGS:
        raise Bad(f"image encoding {short(repr(msg.encoding), 40)} is not one of {', '.join(ENCODINGS)}")
    if not (0 < msg.width <= MAX_PIXELS and 0 < msg.height <= MAX_PIXELS):
        raise Bad(f"an image of {msg.width} x {msg.height} pixels (1 to {MAX_PIXELS} each way)")
    if msg.is_bigendian not in (0, 1):
        raise Bad(f"is_bigendian is {msg.is_bigendian}")
    row = msg.width * ENCODINGS[msg.encoding]
    if not row <= msg.step <= row + 64 or len(msg.data) != msg.step * msg.height:
        raise Bad(f"an image of {msg.width} x {msg.height} {msg.encoding} with step {msg.step} "
                  f"and {len(msg.data)} bytes")
    return msg


def camera_info(msg: Any) -> Any:
    """sensor_msgs/CameraInfo: a size and a focal length we can project with."""
    header(msg.header)
    if not (0 < msg.width <= MAX_PIXELS and 0 < msg.height <= MAX_PIXELS):
        raise Bad(f"a camera of {msg.width} x {msg.height} pixels")
    if len(msg.D) > 16:
        raise Bad(f"{len(msg.D)} distortion coefficients")
    finite([(f"K[{i}]", v) for i, v in enumerate(msg.K)] + [(f"D[{i}]", v) for i, v in enumerate(msg.D)], 1e6)
    if msg.K[0] <= 0 or msg.K[4] <= 0:
        raise Bad(f"focal lengths K[0] {msg.K[0]:g} and K[4] {msg.K[4]:g} must be above 0")
    return msg


def battery(msg: Any) -> Any:
    """sensor_msgs/BatteryState: a measured percentage, 0..1."""
    header(msg.header)
    if not (isinstance(msg.percentage, float) and 0.0 <= msg.percentage <= 1.0):
        raise Bad(f"percentage {msg.percentage!r} is not 0..1")
    if msg.power_supply_status not in range(5):
        raise Bad(f"power_supply_status {msg.power_supply_status}")
    return msg


def grid(msg: Any) -> Any:
    """nav_msgs/OccupancyGrid: width x height cells of -1 or 0..100, at a resolution."""
    header(msg.header)
    info = msg.info
    finite([("info.resolution", info.resolution)])
    if not 0.001 <= info.resolution <= 100:
        raise Bad(f"info.resolution {info.resolution:g} m")
    if not (0 < info.width and 0 < info.height and info.width * info.height <= MAX_CELLS):
        raise Bad(f"a map of {info.width} x {info.height} cells")
    if len(msg.data) != info.width * info.height:
        raise Bad(f"{len(msg.data)} cells of data for a map of {info.width} x {info.height}")
    pose(info.origin, "info.origin")
    return msg


def clock(msg: Any) -> Any:
    """rosgraph_msgs/Clock."""
    if not 0 <= msg.clock.nsecs < 1_000_000_000:
        raise Bad(f"clock has {msg.clock.nsecs} nanoseconds")
    return msg


def status_text(text: Any) -> str:
    """An action server's status text, as a reason a person reads: printable, at most 512 characters."""
    clean = "".join(c if c.isprintable() else "?" for c in str(text)[:512])
    return clean + ("..." if len(str(text)) > 512 else "")
