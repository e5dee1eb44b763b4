"""A robot over ROS 1: the HAL devices as topics and a move_base action client.

Base: `cmd_vel` out (our DriveLimits enforced here: speeds and accelerations are clamped before
they are sent), `odom` in. Lidar: `scan` (mounted where `/tf_static` says). Camera:
`camera/rgb/image_raw`, `camera/depth/image_raw` and `camera/rgb/camera_info`. Battery: `battery`.
Navigator: `move_base` goals in the map frame, `amcl_pose` for where the robot believes it is,
`initialpose` at start and after a floor change, and move_base's make_plan, global costmap and
clear_costmaps for Nav2's trees (hal.ros.planning).
All names come from `RosConfig` (hal.ros.config); times from the run's RosClock (`now()`: seconds
since the run started; `epoch`: the ROS time it started at).
"""

from __future__ import annotations

import dataclasses
import math

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry as OdometryMsg
from sensor_msgs.msg import BatteryState, CameraInfo, Image, LaserScan

from hal.interfaces import (
    CameraImage,
    CameraIntrinsics,
    DriveLimits,
    LidarScan,
    NavigationFeedback,
    Odometry,
    Pose2D,
    Velocity,
)
from hal.paths import PlannedPath
from hal.request import Request
from hal.robot_description import turned_over
from hal.ros import checks
from hal.ros import messages as m
from hal.ros.clock import RosClock
from hal.ros.config import RosConfig
from hal.ros.node import Latest, TopicSilent
from hal.ros.planning import MoveBasePlanning
from hal.ros.static_frames import StaticFrames
from world.building import Building

FAILED_STATES = {GoalStatus.ABORTED: "aborted", GoalStatus.REJECTED: "rejected", GoalStatus.LOST: "lost",
                 GoalStatus.PREEMPTED: "preempted", GoalStatus.RECALLED: "recalled"}


class RosBase:
    """Velocity control over `cmd_vel`, clamped to the base's limits; odometry from `odom`."""

    def __init__(self, config: RosConfig, clock: RosClock, floor: str, limits: DriveLimits | None = None):
        self.limits = limits or DriveLimits()
        self.clock, self.epoch, self.floor = clock, clock.epoch, floor
        self.publisher = rospy.Publisher(config.topic("cmd_vel"), Twist, queue_size=1)
        self.odom: Latest[OdometryMsg] = Latest(config.topic("odom"), OdometryMsg, checks.odometry, required=True,
                                                   now=clock.now)
        self._sent = self._target = Velocity()
        self._sent_at: float | None = None

    def set_velocity(self, command: Velocity) -> None:
        self._target = self.limits.clip(command)
        self.step()

    def step(self) -> None:
        """Ramp towards the command and send it; once per tick, since bases stop when cmd_vel stops."""
        if self._target == self._sent == Velocity():
            return  # standing: leave cmd_vel to whoever else drives (move_base)
        now = self.clock.now()
        dt = 0.1 if self._sent_at is None else max(0.0, now - self._sent_at)
        self._sent, self._sent_at = self.limits.ramp(self._sent, self._target, dt), now
        self.publisher.publish(m.twist_of(self._sent))

    def stop(self) -> None:
        """Zero velocity at once (a stop is not ramped)."""
        self._target = self._sent = Velocity()
        self._sent_at = self.clock.now()
        self.publisher.publish(Twist())

    def odometry(self) -> Odometry:
        message = self.odom.message
        if message is None:
            raise TopicSilent(f"no odometry on {self.odom.topic} yet")
        return m.odometry_of(message, self.floor, self.epoch)


class RosLidar:
    """The latest scan, with where the lidar is mounted on the base: from `/tf_static` for the frame
    the scan is stamped in (a lidar no static transform names is taken at the base's centre, said once;
    one hung upside down, as a BWIBot v2's Hokuyo in nav_hokuyo_laser_link, is turned over)."""

    def __init__(self, config: RosConfig, clock: RosClock):
        self.epoch = clock.epoch
        self.topic: Latest[LaserScan] = Latest(config.topic("scan"), LaserScan, checks.scan, required=True,
                                                  now=clock.now)
        self.frames = StaticFrames()
        self._converted: tuple[int, bool, LidarScan] | None = None
        self._unplaced: str | None = None  # the frame said to have no mount

    def scan(self) -> LidarScan:
        message = self.topic.message
        if message is None:
            raise TopicSilent(f"no scan on {self.topic.topic} yet")
        frame = message.header.frame_id
        mount, over = self.mount(frame), bool(frame) and self.frames.upside_down(frame)
        known = self._converted
        if known is None or known[:2] != (self.topic.count, over) or known[2].mount != mount:
            scan = m.scan_of(message, self.epoch)  # converted once per scan (and again when its mount is heard)
            if over:  # hung upside down: its beams as a level lidar at the same place counts them
                angles, ranges = turned_over(scan.angles, scan.ranges)
                scan = dataclasses.replace(scan, angles=angles, ranges=ranges)
            self._converted = (self.topic.count, over, dataclasses.replace(scan, mount=mount))
        return self._converted[2]

    def mount(self, frame: str) -> tuple[float, float, float]:
        placed = self.frames.planar(frame) if frame else None
        if placed is None:
            if self._unplaced != frame:
                self._unplaced = frame
                rospy.logwarn(f"no static transform places the lidar's frame '{frame}' on the base (/tf_static): "
                              "taking it at the base's centre")
            return (0.0, 0.0, 0.0)
        return placed


class RosCamera:
    """The latest colour and depth images (published by the robot's camera driver); where the camera is
    from `/tf_static` for the images' frame once heard, else the mission's `camera_mount`."""

    def __init__(self, config: RosConfig, clock: RosClock):
        self.clock, self.epoch, self._mount = clock, clock.epoch, config.camera_mount
        self.rgb: Latest[Image] = Latest(config.topic("rgb"), Image, checks.image)
        self.depth: Latest[Image] = Latest(config.topic("depth"), Image, checks.image)
        self.info: Latest[CameraInfo] = Latest(config.topic("camera_info"), CameraInfo, checks.camera_info)
        self.frames = StaticFrames()
        self.timeout = config.start_timeout

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return m.intrinsics_of(self.info.wait(self.timeout))

    @property
    def mount(self) -> tuple[float, float]:
        """Metres forward of the base's centre and up from the floor."""
        message = self.info.message or self.rgb.message
        pose = self.frames.in_base(message.header.frame_id) if message is not None else None
        return self._mount if pose is None else (float(pose[0, 3]), float(pose[2, 3]))

    def capture(self) -> CameraImage:
        """The first pair of images taken from now on (a camera streams; a picture is asked for now)."""
        asked = self.clock.now() + self.epoch - 1e-6

        def taken(image: Image) -> bool:
            return image.header.stamp.to_sec() >= asked

        rgb, depth = self.rgb.wait(self.timeout, taken), self.depth.wait(self.timeout, taken)
        return CameraImage(m.image_of(rgb), m.image_of(depth), self.intrinsics, m.seconds(rgb.header.stamp, self.epoch))


class RosBattery:
    def __init__(self, config: RosConfig):
        self.topic: Latest[BatteryState] = Latest(config.topic("battery"), BatteryState, checks.battery)

    def level(self) -> float:
        return m.battery_of(self.topic.message)[0] if self.topic.message is not None else 100.0

    def charging(self) -> bool:
        return m.battery_of(self.topic.message)[1] if self.topic.message is not None else False


class RosNavigator:
    """move_base as the Navigator: one goal at a time, feedback as the distance left. The map is the
    robot side's (hal.ros.maps); after a floor change it sends a new initial pose. It plans without
    driving, checks paths against the global costmap and clears it through move_base's services
    (hal/paths.PathPlanning: hal.ros.planning)."""

    def __init__(self, config: RosConfig, clock: RosClock, start: Pose2D, base: RosBase, building: Building):
        self.config, self.clock, self.epoch, self.floor, self.base = config, clock, clock.epoch, start.floor, base
        self.building = building
        self.client = actionlib.SimpleActionClient(config.topic("move_base"), MoveBaseAction)
        self.amcl: Latest[PoseWithCovarianceStamped] = Latest(config.topic("amcl_pose"), PoseWithCovarianceStamped,
                                                                  checks.pose_with_covariance)
        self.initial = rospy.Publisher(config.topic("initialpose"), PoseWithCovarianceStamped, queue_size=1, latch=True)
        self.request: Request[NavigationFeedback] | None = None
        self.goal: Pose2D | None = None
        self._believed, self._told_at = start, 0.0
        self._paused_until: float | None = None  # pause(): when the goal is sent again
        self.planning = MoveBasePlanning(config, clock, lambda: self.floor)
        self.set_pose(start)

    def set_pose(self, pose: Pose2D) -> None:
        """Tell localization where the robot is (`initialpose`, on the robot side's map of the floor), as
        an operator does in rviz."""
        self.floor, self._believed, self._told_at = pose.floor, pose, self.clock.now()
        self.initial.publish(m.pose_msg(pose, self.config.frames["map"], self.clock.now(), self.epoch))

    def pose(self) -> Pose2D:
        message = self.amcl.message
        # an estimate from before the robot was told where it is (on another floor, say) is stale
        if message is not None and m.seconds(message.header.stamp, self.epoch) >= self._told_at - 1e-6:
            self._believed = m.pose_of(message, self.floor)
        return self._believed

    def path(self) -> list[tuple[float, float]]:
        """Empty: move_base's global plan is not read yet (a real robot's view shows no planned path)."""
        return []

    def plan_path(self, start: Pose2D, goal: Pose2D) -> PlannedPath:
        """move_base's make_plan from `start` to `goal` (on this floor)."""
        return self.planning.plan_path(start, goal)

    def first_blocked(self, points: tuple[tuple[float, float], ...]) -> int:
        """The first point where the body touches something on move_base's global costmap (-1: none)."""
        return self.planning.first_blocked(points)

    def clear_costmap(self, around: float | None = None) -> int:
        """move_base's clear_costmaps (its whole costmaps, whatever `around`); -1: it does not say how many."""
        return self.planning.clear_costmap(around)

    def localize_at(self, pose: Pose2D, std: tuple[float, float, float]) -> None:
        """Start localization again around `pose` (`initialpose`, with the covariance it always sends)."""
        self.set_pose(Pose2D(pose.x, pose.y, pose.theta, self.floor))

    def can_reach(self, floor: str, x: float, y: float) -> bool:
        """True: move_base's map and footprint are its own, and it is not asked here (a goal it cannot
        reach fails, and the plan is made again)."""
        return True

    def change_floor(self, floor: str, pose: Pose2D) -> None:
        """The robot is now on `floor` at `pose` (after an elevator ride)."""
        self.cancel()
        self.set_pose(Pose2D(pose.x, pose.y, pose.theta, floor))

    def go_to(self, pose: Pose2D) -> Request[NavigationFeedback]:
        self.cancel()
        request: Request[NavigationFeedback] = Request(f"go to ({pose.x:.2f}, {pose.y:.2f}) on floor {pose.floor}")
        if pose.floor and pose.floor != self.floor:
            request.fail(f"the goal is on floor {pose.floor} and the robot on floor {self.floor}: take an elevator")
            return request
        if not self.client.wait_for_server(rospy.Duration(self.config.start_timeout)):
            request.fail(f"no move_base action server at {self.config.topic('move_base')}")
            return request
        self.request, self.goal = request, pose
        self._send(pose)
        return request

    def _send(self, pose: Pose2D) -> None:
        target = PoseStamped()
        target.header.frame_id = self.config.frames["map"]
        target.header.stamp = m.ros_time(self.clock.now(), self.epoch)
        target.pose = m.pose_msg(pose, "", 0.0, self.epoch).pose.pose
        self.base.stop()  # move_base drives the base from now on
        self.client.send_goal(MoveBaseGoal(target_pose=target))

    def cancel(self) -> None:
        if self.request is not None and self.request.pending:
            self.client.cancel_goal()
            self.request.cancel()
        self.request, self.goal, self._paused_until = None, None, None

    def pause(self, seconds: float) -> None:
        """move_base has no pause: its goal is cancelled and sent again when the pause is over, the
        request staying pending meanwhile."""
        if self.request is None or self.goal is None or not self.request.pending:
            return
        if seconds > 0:
            if self._paused_until is None:
                self.client.cancel_goal()
                self.base.stop()
            self._paused_until = self.clock.now() + seconds
        elif self._paused_until is not None:
            self._paused_until = None
            self._send(self.goal)

    def step(self) -> None:
        """Follow the goal's state (called by the backend each tick)."""
        request, goal = self.request, self.goal
        if request is None or goal is None or not request.pending:
            return
        here = self.pose()
        request.feedback["distance_left"] = math.hypot(goal.x - here.x, goal.y - here.y)
        if self._paused_until is not None:
            if self.clock.now() < self._paused_until:
                return
            self.pause(0.0)
        state = self.client.get_state()
        if state == GoalStatus.SUCCEEDED:
            request.finish(NavigationFeedback(here.distance_to(goal), self.clock.now()))
        elif state in FAILED_STATES:
            text = checks.status_text(self.client.get_goal_status_text() or "no reason given")
            request.fail(f"move_base {FAILED_STATES[state]} the goal: {text}")
        else:
            return
        self.request, self.goal = None, None
