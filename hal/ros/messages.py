"""ROS messages <-> HAL types: the only place that knows both.

Pure conversions, no topics and no node: the transport (`hal.ros.node`) moves messages, these
functions say what they mean. Times in the HAL are seconds since the run started; `epoch` is the
ROS time (seconds) the run started at. A ROS 2 transport would reuse the same field mapping.
"""

from __future__ import annotations

import math

import numpy as np
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped, Quaternion, Twist
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Odometry as OdometryMsg
from sensor_msgs.msg import BatteryState, CameraInfo, Image, LaserScan

from hal.interfaces import CameraIntrinsics, LidarScan, Odometry, Pose2D, Velocity, wrap_angle
from hal.ros import checks
from world.occupancy import OccupancyGrid

KNOWN = 1e-9  # variance of what a planar robot knows exactly (and the floor under every variance)
PLANAR = (0, 1, 5)  # x, y, yaw in ROS's 6 x 6 covariance layout

# Encodings we read (sensor_msgs/image_encodings): bytes per pixel, channels, numpy type.
ENCODINGS = {"rgb8": (3, "u1"), "bgr8": (3, "u1"), "mono8": (1, "u1"), "16UC1": (1, "u2"), "32FC1": (1, "f4")}


class BadMessage(ValueError):
    """A message we cannot make sense of (an encoding we do not read, sizes that disagree)."""


# -- time and angles --------------------------------------------------------------------------

def seconds(stamp: rospy.Time, epoch: float) -> float:
    return stamp.to_sec() - epoch


def ros_time(t: float, epoch: float) -> rospy.Time:
    return rospy.Time.from_sec(max(0.0, t + epoch))


def yaw_of(q: Quaternion) -> float:
    """The heading of `q`, normalised or not (drivers' quaternions are not always of length 1)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


def quaternion_of(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


# -- base -------------------------------------------------------------------------------------

def twist_of(command: Velocity) -> Twist:
    msg = Twist()
    msg.linear.x, msg.angular.z = command.linear, command.angular
    return msg


def velocity_of(msg: Twist) -> Velocity:
    return Velocity(msg.linear.x, msg.angular.z)


def odometry_of(msg: OdometryMsg, floor: str, epoch: float) -> Odometry:
    p = msg.pose.pose
    return Odometry(Pose2D(p.position.x, p.position.y, yaw_of(p.orientation), floor),
                    velocity_of(msg.twist.twist), seconds(msg.header.stamp, epoch))


def odometry_msg(odometry: Odometry, frame: str, child: str, epoch: float, pose_covariance: np.ndarray | None = None,
                 twist_covariance: np.ndarray | None = None) -> OdometryMsg:
    """Odometry, with the 3 x 3 covariances over (x, y, yaw) and (v, 0, w) when given (zeros: unknown)."""
    msg = OdometryMsg()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = ros_time(odometry.stamp, epoch), frame, child
    msg.pose.pose.position.x, msg.pose.pose.position.y = odometry.pose.x, odometry.pose.y
    msg.pose.pose.orientation = quaternion_of(odometry.pose.theta)
    msg.twist.twist = twist_of(odometry.velocity)
    if pose_covariance is not None:
        msg.pose.covariance = covariance_6x6(pose_covariance)
    if twist_covariance is not None:
        msg.twist.covariance = covariance_6x6(twist_covariance)
    return msg


# -- poses ------------------------------------------------------------------------------------

def pose_of(msg: PoseWithCovarianceStamped, floor: str) -> Pose2D:
    p = msg.pose.pose
    return Pose2D(p.position.x, p.position.y, yaw_of(p.orientation), floor)


def pose_msg(pose: Pose2D, frame: str, t: float, epoch: float,
             spread: tuple[float, float, float] = (0.25, 0.25, 0.07),
             covariance: np.ndarray | None = None) -> PoseWithCovarianceStamped:
    """A pose with a 3 x 3 `covariance` over (x, y, yaw), or else a diagonal one of `spread`
    (standard deviations: x, y metres, yaw radians)."""
    msg = PoseWithCovarianceStamped()
    msg.header.stamp, msg.header.frame_id = ros_time(t, epoch), frame
    msg.pose.pose.position.x, msg.pose.pose.position.y = pose.x, pose.y
    msg.pose.pose.orientation = quaternion_of(pose.theta)
    planar = np.diag(np.square(spread)) if covariance is None else covariance
    msg.pose.covariance = covariance_6x6(planar)
    return msg


def covariance_6x6(planar: np.ndarray) -> list[float]:
    """A 3 x 3 covariance over (x, y, yaw) in ROS's row-major 6 x 6 over (x, y, z, roll, pitch, yaw).
    A robot on the floor knows its z, roll and pitch: they get KNOWN, as does every variance at least,
    so that the matrix is positive-definite (a zero there says "unknown" to robot_localization)."""
    full = np.eye(6) * KNOWN
    full[np.ix_(PLANAR, PLANAR)] = np.asarray(planar, dtype=np.float64) + np.eye(3) * KNOWN
    return [float(v) for v in full.ravel()]


def planar_covariance(covariance: list[float] | tuple[float, ...]) -> np.ndarray:
    """The (x, y, yaw) block of a ROS 6 x 6 covariance."""
    return np.asarray(covariance, dtype=np.float64).reshape(6, 6)[np.ix_(PLANAR, PLANAR)]


# -- lidar ------------------------------------------------------------------------------------

def scan_of(msg: LaserScan, epoch: float) -> LidarScan:
    """Angles wrapped to [-pi, pi) and sorted; returns outside [range_min, range_max] are inf."""
    ranges = np.asarray(msg.ranges, dtype=np.float64)
    raw = msg.angle_min + np.arange(len(ranges)) * msg.angle_increment
    angles = wrap_angle(raw)
    # -pi sent as float32 is a hair below -pi, and wraps to +pi: it is -pi
    angles = np.maximum(np.where(angles >= math.pi - 1e-5, angles - 2 * math.pi, angles), -math.pi)
    order = np.argsort(angles, kind="stable")
    angles, ranges = angles[order], ranges[order]
    ranges[~np.isfinite(ranges) | (ranges < msg.range_min) | (ranges > msg.range_max)] = np.inf
    return LidarScan(angles, ranges, float(msg.range_max), seconds(msg.header.stamp, epoch))


def scan_msg(scan: LidarScan, frame: str, epoch: float, range_min: float = 0.05) -> LaserScan:
    msg = LaserScan()
    msg.header.stamp, msg.header.frame_id = ros_time(scan.stamp, epoch), frame
    msg.angle_min = float(scan.angles[0])
    msg.angle_increment = float(scan.angles[1] - scan.angles[0]) if len(scan.angles) > 1 else 0.0
    msg.angle_max = msg.angle_min + msg.angle_increment * (len(scan.angles) - 1)
    msg.range_min, msg.range_max = range_min, float(scan.range_max)
    msg.ranges = np.where(np.isfinite(scan.ranges), scan.ranges, np.inf).astype(np.float32).tolist()
    return msg


# -- camera -----------------------------------------------------------------------------------

def image_of(msg: Image) -> np.ndarray:
    """An Image as numpy: H x W x 3 uint8 RGB for colour (bgr8 swapped), H x W for mono and depth;
    depth in metres (16UC1 is millimetres; 0 means no reading and becomes inf)."""
    if msg.encoding not in ENCODINGS:
        raise BadMessage(f"image encoding '{msg.encoding}' is not one of {', '.join(ENCODINGS)}")
    channels, kind = ENCODINGS[msg.encoding]
    dtype = np.dtype(kind).newbyteorder(">" if msg.is_bigendian else "<")
    row_bytes = msg.width * channels * dtype.itemsize
    if msg.step < row_bytes or len(msg.data) < msg.step * msg.height:
        raise BadMessage(f"image of {msg.width} x {msg.height} {msg.encoding} with step {msg.step} "
                         f"and {len(msg.data)} bytes")
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(msg.height, msg.step)[:, :row_bytes]
    pixels = raw.copy().view(dtype).reshape(msg.height, msg.width, channels).astype(dtype.newbyteorder("="))
    if msg.encoding == "bgr8":
        return pixels[:, :, ::-1].copy()
    if channels == 3:
        return pixels
    plane = pixels[:, :, 0]
    if msg.encoding == "16UC1":
        return np.where(plane == 0, np.inf, plane / 1000.0)
    if msg.encoding == "32FC1":
        return np.where(np.isfinite(plane) & (plane > 0), plane.astype(np.float64), np.inf)
    return plane


def image_msg(pixels: np.ndarray, encoding: str, frame: str, t: float, epoch: float) -> Image:
    """numpy -> Image: uint8 RGB (rgb8), uint8 grey (mono8) or float depth in metres (32FC1)."""
    msg = Image()
    msg.header.stamp, msg.header.frame_id = ros_time(t, epoch), frame
    msg.height, msg.width = int(pixels.shape[0]), int(pixels.shape[1])
    msg.encoding, msg.is_bigendian = encoding, 0
    channels, kind = ENCODINGS[encoding]
    data = np.ascontiguousarray(pixels, dtype=np.dtype(kind).newbyteorder("<"))
    msg.step = msg.width * channels * data.dtype.itemsize
    msg.data = data.tobytes()
    return msg


def intrinsics_of(msg: CameraInfo) -> CameraIntrinsics:
    k = msg.K
    return CameraIntrinsics(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))


def camera_info_msg(k: CameraIntrinsics, frame: str, t: float, epoch: float) -> CameraInfo:
    msg = CameraInfo()
    msg.header.stamp, msg.header.frame_id = ros_time(t, epoch), frame
    msg.width, msg.height, msg.distortion_model = k.width, k.height, "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0]
    msg.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.P = [k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


# -- battery ----------------------------------------------------------------------------------

def battery_of(msg: BatteryState) -> tuple[float, bool]:
    """Percent left (BatteryState.percentage is 0..1) and whether it is charging."""
    return 100.0 * float(msg.percentage), msg.power_supply_status == BatteryState.POWER_SUPPLY_STATUS_CHARGING


def battery_msg(percent: float, charging: bool, t: float, epoch: float) -> BatteryState:
    msg = BatteryState()
    msg.header.stamp = ros_time(t, epoch)
    msg.percentage, msg.present = percent / 100.0, True
    msg.power_supply_status = (BatteryState.POWER_SUPPLY_STATUS_CHARGING if charging
                               else BatteryState.POWER_SUPPLY_STATUS_DISCHARGING)
    return msg


# -- maps -------------------------------------------------------------------------------------

def grid_msg(grid: OccupancyGrid, frame: str, t: float, epoch: float) -> GridMsg:
    """Our occupancy grid as map_server publishes it (row 0 at the origin, both sides)."""
    msg = GridMsg()
    msg.header.stamp, msg.header.frame_id = ros_time(t, epoch), frame
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution = grid.resolution
    msg.info.width, msg.info.height = grid.cols, grid.rows
    msg.info.origin.position.x, msg.info.origin.position.y = grid.origin[0], grid.origin[1]
    msg.info.origin.orientation = quaternion_of(grid.origin[2])
    msg.data = grid.cells.astype(np.int8).ravel().tolist()
    return msg


def grid_of(msg: GridMsg) -> OccupancyGrid:
    """A map as map_server sends it; BadMessage for one whose sizes do not add up (hal.ros.checks.grid)."""
    try:
        checks.grid(msg)
    except checks.Bad as exc:
        raise BadMessage(str(exc)) from None
    cells = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    o = msg.info.origin
    return OccupancyGrid(cells, float(msg.info.resolution), (o.position.x, o.position.y, yaw_of(o.orientation)))
