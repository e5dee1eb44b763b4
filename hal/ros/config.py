"""The robot-side contract of the ROS backend as plain data: topic names (relative to the robot's
namespace unless they start with /), frames and timeouts, read from a mission's
`hal: {backend: ros, ros: {...}}`. Importing this needs no ROS."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from hal.robot_description import RobotDescription

TOPICS = {"cmd_vel": "cmd_vel", "odom": "odom", "scan": "scan", "amcl_pose": "amcl_pose",
          "initialpose": "initialpose", "move_base": "move_base", "map": "map", "floor": "floor",
          "change_floor": "change_floor", "battery": "battery",
          "rgb": "camera/rgb/image_raw", "depth": "camera/depth/image_raw", "camera_info": "camera/rgb/camera_info",
          "dialog_say": "dialog/say", "dialog_ask": "dialog/ask", "dialog_answer": "dialog/answer",
          "arm_command": "arm/command", "arm_result": "arm/result"}
FRAMES = {"map": "map"}
SECONDS = ("silence", "master_timeout", "start_timeout", "clock_timeout")  # the timeouts a mission may set


@dataclass(frozen=True)
class RosConfig:
    """The robot-side contract: names of topics (relative to `namespace`), frames, timeouts."""

    namespace: str = ""
    topics: dict[str, str] = field(default_factory=lambda: dict(TOPICS))
    frames: dict[str, str] = field(default_factory=lambda: dict(FRAMES))
    silence: float = 2.0  # seconds a required topic may be silent before the mission fails
    master_timeout: float = 5.0
    start_timeout: float = 10.0  # seconds to wait for the first odom and scan
    # wall seconds a simulator's /clock may stand still (paused, or gone) before the mission fails. Longer
    # than `silence`, which counts ROS time: a simulator on a loaded machine stalls for seconds (CI saw 2 s)
    clock_timeout: float = 10.0
    # metres forward of the base's centre, up from the floor, until /tf_static places the camera: a BWIBot's
    camera_mount: tuple[float, float] = (RobotDescription().camera.x, RobotDescription().camera.z)

    def topic(self, role: str) -> str:
        name = self.topics.get(role, TOPICS[role])
        if name.startswith("/"):
            return name
        return f"{self.namespace.rstrip('/')}/{name}" if self.namespace else name

    def under(self, namespace: str) -> "RosConfig":
        return RosConfig(namespace, self.topics, self.frames, self.silence, self.master_timeout, self.start_timeout,
                         self.clock_timeout, self.camera_mount)

    @classmethod
    def read(cls, options: dict[str, Any]) -> "RosConfig":
        """From a mission's `ros:` mapping (already checked by `problems`)."""
        return cls(namespace=str(options.get("namespace", "")),
                   topics={**TOPICS, **options.get("topics", {})}, frames={**FRAMES, **options.get("frames", {})},
                   **{k: float(options[k]) for k in SECONDS if k in options},
                   **({"camera_mount": tuple(float(v) for v in options["camera_mount"])}
                      if "camera_mount" in options else {}))


def namespace_of(name: str, robots: int) -> str:
    """Where a robot's topics are when nobody says: at the root for a single robot, as on most real
    robots; under /<name> when there are several (the convention `bwi sim serve` follows too)."""
    return f"/{name}" if robots > 1 else ""


def problems(options: Any) -> list[tuple[str, str]]:
    """What is wrong with a mission's `ros:` mapping: (key, message) pairs."""
    if not isinstance(options, dict):
        return [("", "ros: must be a mapping of namespace, topics, frames, silence, master_timeout, start_timeout, "
                 "clock_timeout, camera_mount")]
    known = {f.name for f in fields(RosConfig)}
    out = [(k, f"unknown ros: key '{k}' (known: {', '.join(sorted(known))})") for k in options if k not in known]
    for key, names in (("topics", TOPICS), ("frames", FRAMES)):
        given = options.get(key, {})
        if not isinstance(given, dict):
            out.append((key, f"ros: {key} must be a mapping"))
            continue
        out += [(key, f"unknown {key[:-1]} '{k}' (known: {', '.join(names)})") for k in given if k not in names]
        out += [(key, f"ros: {key}: {k} must be a name") for k, v in given.items() if not isinstance(v, str) or not v]
    for key in SECONDS:
        value = options.get(key, 1.0)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            out.append((key, f"ros: {key} must be a number of seconds above 0"))
    mount = options.get("camera_mount", [0.0, 0.0])
    if not isinstance(mount, (list, tuple)) or len(mount) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in mount):
        out.append(("camera_mount", "ros: camera_mount must be [forward, up] in metres"))
    if not isinstance(options.get("namespace", ""), str):
        out.append(("namespace", "ros: namespace must be a name such as /robot1"))
    return out
