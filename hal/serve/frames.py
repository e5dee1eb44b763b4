"""A served robot's tf tree as REP 105 has it: `map -> odom` (localization) and `odom -> base_link`
(odometry) on `/tf` each step, the mounts of its robot description (`base_link -> base_laser`,
`base_link -> camera_link -> camera_optical`, an arm's base) on `/tf_static`, and the description
itself as URDF on the parameter server (`robot_description`, under the robot's namespace). Frame
ids are the robot's namespace + name (`r1/base_link`) when several robots are served, bare for one;
`map` is shared.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import rospy
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

from hal.interfaces import Pose2D, wrap_angle
from hal.robot_description import Mount, RobotDescription
from hal.ros import messages as m

STATIC_TOPIC = "/tf_static"


class RobotFrames:
    """The frames of one robot: names, its static transforms and its moving ones."""

    def __init__(self, description: RobotDescription, namespace: str, frame: Callable[[str], str]):
        self.description, self.frame = description, frame
        self.laser, self.camera = frame("base_laser"), frame("camera_optical")
        self.param = f"{namespace.rstrip('/')}/robot_description"
        self.prefix = frame("")

    def static(self, epoch: float) -> list[TransformStamped]:
        """Every mount of the description, stamped at the start (static transforms hold for all time)."""
        return [mounted(self.frame(j.parent), self.frame(j.child), j.mount, 0.0, epoch)
                for j in self.description.joints()]

    def moving(self, odom: Pose2D, believed: Pose2D, now: float, epoch: float) -> list[TransformStamped]:
        """map -> odom (what puts odometry's pose where localization believes the robot is) and
        odom -> base_link (the odometry)."""
        yaw = wrap_angle(believed.theta - odom.theta)
        c, s = math.cos(yaw), math.sin(yaw)
        offset = Mount(believed.x - (c * odom.x - s * odom.y), believed.y - (s * odom.x + c * odom.y), yaw=yaw)
        return [mounted("map", self.frame("odom"), offset, now, epoch),
                mounted(self.frame("odom"), self.frame("base_link"), Mount(odom.x, odom.y, yaw=odom.theta), now, epoch)]

    def describe(self) -> None:
        """Put the URDF on the parameter server, its links named as the tf frames."""
        rospy.set_param(self.param, self.description.urdf(self.prefix))


def mounted(parent: str, child: str, mount: Mount, t: float, epoch: float) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = m.ros_time(t, epoch), parent, child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = mount.x, mount.y, mount.z
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = mount.quaternion
    return msg


class StaticFrames:
    """`/tf_static`, latched: one message with every served robot's mounts (a latched topic keeps only
    its last message, and tf2 listeners joining later must get them all)."""

    def __init__(self, robots: list[RobotFrames], epoch: float):
        self.publisher = rospy.Publisher(STATIC_TOPIC, TFMessage, queue_size=1, latch=True)
        self.publisher.publish(TFMessage(transforms=[t for robot in robots for t in robot.static(epoch)]))
        for robot in robots:
            robot.describe()

    def close(self) -> None:
        self.publisher.unregister()
