"""Where a robot's sensors are mounted, read as a ROS node reads it: from `/tf_static` (what
robot_state_publisher, static_transform_publisher or `bwi sim serve` latch there).

Every latched message is kept (each publisher latches its own), and a frame's mount is its chain of
static transforms up to the static tree's root: the robot's base (base_link or base_footprint),
whose own parent, odom, moves and so is on `/tf`. The lidar and camera ask for the frame their
messages are stamped in.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import rospy
from tf2_msgs.msg import TFMessage

from hal.robot_description import pose_matrix
from hal.ros import checks

TOPIC = "/tf_static"
DEPTH = 16  # static transforms a chain may have before it counts as a loop


def transforms(msg: Any) -> Any:
    """tf2_msgs/TFMessage: frame ids, finite translations, quaternions with a direction."""
    for i, t in enumerate(msg.transforms):
        checks.header(t.header)
        checks.frame(t.child_frame_id, f"transforms[{i}].child_frame_id", empty=False)
        tr = t.transform.translation
        checks.finite(((f"transforms[{i}].translation.{k}", getattr(tr, k)) for k in "xyz"), checks.POSITION_LIMIT)
        checks.quaternion(t.transform.rotation, f"transforms[{i}].rotation")
    return msg


def _matrix(t: Any) -> np.ndarray:
    q, p = t.transform.rotation, t.transform.translation
    quaternion = np.array([q.x, q.y, q.z, q.w]) / np.linalg.norm([q.x, q.y, q.z, q.w])
    return pose_matrix((p.x, p.y, p.z), tuple(quaternion))


class StaticFrames:
    """The static transforms heard so far, by child frame."""

    def __init__(self) -> None:
        self._parents: dict[str, tuple[str, np.ndarray]] = {}
        self._lock = threading.Lock()
        self.subscriber = rospy.Subscriber(TOPIC, TFMessage, checks.guarded(TOPIC, transforms, self._on), queue_size=10)

    def _on(self, msg: Any) -> None:
        with self._lock:
            for t in msg.transforms:
                self._parents[t.child_frame_id.lstrip("/")] = (t.header.frame_id.lstrip("/"), _matrix(t))

    def in_base(self, frame: str) -> np.ndarray | None:
        """The 4 x 4 pose of `frame` in the root of its static tree (None: no static transform names
        it, or its chain loops)."""
        frame = frame.lstrip("/")
        with self._lock:
            if frame not in self._parents:
                return None
            pose = np.eye(4)
            for _ in range(DEPTH):
                if frame not in self._parents:
                    return pose
                frame, step = self._parents[frame]
                pose = step @ pose
        return None

    def upside_down(self, frame: str) -> bool:
        """Whether `frame`'s z axis points down (a lidar hung under its plate, as a BWIBot v2's Hokuyo)."""
        pose = self.in_base(frame)
        return pose is not None and bool(pose[2, 2] < 0.0)

    def planar(self, frame: str) -> tuple[float, float, float] | None:
        """(x, y, yaw) of `frame` on its base, for a level sensor (or one upside down: where its x axis points)."""
        pose = self.in_base(frame)
        if pose is None:
            return None
        return float(pose[0, 3]), float(pose[1, 3]), float(np.arctan2(pose[1, 0], pose[0, 0]))

    def close(self) -> None:
        self.subscriber.unregister()

