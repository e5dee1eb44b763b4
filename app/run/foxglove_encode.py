"""What each Foxglove channel of a run carries, as Foxglove's well-known schemas: the one encoding that
the MCAP file (`bwi run --mcap`) and the live server (`bwi run --foxglove`) both log.

Frames are ROS's (REP 105), the names the ROS side publishes (hal/serve/server.py): `map` (every
floor's map lies in it, at the floor's elevation), `odom` (where the wheels' odometry started),
`base_link` (the robot), `base_laser` (its lidar: the sim measures ranges from the base's centre,
so it sits on `base_link`), `camera_link` (the camera's mount) and `camera_optical` (z ahead, x
right, y down). With several robots each robot's frames get its name before them (`r1/odom`).

Times: a message's own timestamp is the mission's (simulated) time, so that the same seed gives the
same messages; the log time is `base` + that time, `base` being the run's start on the wall clock
(or the `--start-time` given), so that Foxglove's timeline shows when the run happened.
"""

from __future__ import annotations

import math

import numpy as np
from foxglove import messages as fm

from app.run.map_greys import FREE, OCCUPIED, UNKNOWN
from hal.interfaces import Pose2D
from hal.robot_description import Joint
from world.building import Floor

MAP, ODOM, BASE, LASER, CAMERA, OPTICAL = "map", "odom", "base_link", "base_laser", "camera_link", "camera_optical"
UNKNOWN_CELL = 255  # the occupancy field's value for a cell no one has seen (0 free, 100 occupied)
UNKNOWN_ALPHA = 128  # unknown cells half seen through, as rviz draws them
OPTICAL_ROTATION = (-0.5, 0.5, -0.5, 0.5)  # x, y, z, w: base_link's axes to an optical frame's (REP 103)
U8 = fm.PackedElementFieldNumericType.Uint8
GRID_FIELDS = [fm.PackedElementField(name=name, offset=offset, type=U8)
               for offset, name in enumerate(("occupancy", "red", "green", "blue", "alpha"))]


def frame(robot: str, name: str, several: bool) -> str:
    """A robot's frame: its name before the frame's when there are several robots."""
    return f"{robot}/{name}" if several else name


def timestamp(seconds: float) -> fm.Timestamp:
    whole = math.floor(seconds)
    nsec = int(round((seconds - whole) * 1e9))
    if nsec >= 1_000_000_000:  # rounded up to the next second
        whole, nsec = whole + 1, nsec - 1_000_000_000
    return fm.Timestamp(sec=int(whole), nsec=nsec)


def nanoseconds(seconds: float) -> int:
    return int(round(seconds * 1e9))


def quaternion(theta: float) -> fm.Quaternion:
    return fm.Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2))


def pose(x: float, y: float, theta: float = 0.0, z: float = 0.0) -> fm.Pose:
    return fm.Pose(position=fm.Vector3(x=x, y=y, z=z), orientation=quaternion(theta))


def grid_bytes(cells: np.ndarray) -> bytes:
    """An occupancy grid (-1 unknown, 0..100 occupied) as the Grid's cells: the occupancy (unknown
    255) and the colour the map is drawn in, the web view's grey levels: free white, walls dark,
    unknown light grey and half transparent (Foxglove's colour maps would draw 255 brightest)."""
    unknown, occupied = cells < 0, cells >= 50
    grey = np.where(unknown, UNKNOWN, np.where(occupied, OCCUPIED, FREE)).astype(np.uint8)
    alpha = np.where(unknown, UNKNOWN_ALPHA, 255).astype(np.uint8)
    occupancy = np.where(unknown, UNKNOWN_CELL, cells).astype(np.uint8)
    return np.stack([occupancy, grey, grey, grey, alpha], axis=-1).tobytes()


def floor_grid(floor: Floor) -> fm.Grid:
    """A floor's map in the `map` frame, at the floor's elevation (row 0 at the map's lowest y)."""
    grid = floor.grid
    return fm.Grid(timestamp=timestamp(0.0), frame_id=MAP,
                   pose=pose(grid.origin[0], grid.origin[1], grid.origin[2], floor.elevation),
                   column_count=grid.cols, cell_size=fm.Vector2(x=grid.resolution, y=grid.resolution),
                   row_stride=grid.cols * len(GRID_FIELDS), cell_stride=len(GRID_FIELDS), fields=GRID_FIELDS,
                   data=grid_bytes(grid.cells))


def transform(parent: str, child: str, now: float, x: float, y: float, theta: float, z: float = 0.0,
              rotation: fm.Quaternion | None = None) -> fm.FrameTransform:
    return fm.FrameTransform(timestamp=timestamp(now), parent_frame_id=parent, child_frame_id=child,
                             translation=fm.Vector3(x=x, y=y, z=z), rotation=rotation or quaternion(theta))


def map_to_odom(odom: Pose2D, believed: Pose2D) -> tuple[float, float, float]:
    """map -> odom: what puts odometry's pose where localization believes the robot is."""
    yaw = believed.theta - odom.theta
    c, s = math.cos(yaw), math.sin(yaw)
    return believed.x - (c * odom.x - s * odom.y), believed.y - (s * odom.x + c * odom.y), yaw


def moving_transforms(robot: str, several: bool, odom: Pose2D, believed: Pose2D, elevation: float,
                      now: float) -> list[fm.FrameTransform]:
    """map -> odom (at the robot's floor's elevation) and odom -> base_link, as at time `now`."""
    x, y, yaw = map_to_odom(odom, believed)
    return [transform(MAP, frame(robot, ODOM, several), now, x, y, yaw, elevation),
            transform(frame(robot, ODOM, several), frame(robot, BASE, several), now, odom.x, odom.y, odom.theta)]


def mounted_transforms(robot: str, several: bool, camera_mount: tuple[float, float],
                       laser: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> list[fm.FrameTransform]:
    """What is fixed on the robot: the lidar (x, y, yaw on the base, as its scans say), and the camera
    (forward, up) and its optical frame."""
    base, camera = frame(robot, BASE, several), frame(robot, CAMERA, several)
    forward, up = camera_mount
    x, y, z, w = OPTICAL_ROTATION
    return [transform(base, frame(robot, LASER, several), 0.0, *laser),
            transform(base, camera, 0.0, forward, 0.0, 0.0, up),
            transform(camera, frame(robot, OPTICAL, several), 0.0, 0.0, 0.0, 0.0,
                      rotation=fm.Quaternion(x=x, y=y, z=z, w=w))]


def described_transforms(robot: str, several: bool, joints: list[Joint]) -> list[fm.FrameTransform]:
    """A robot description's fixed joints (hal/robot_description.py) with their whole mounts, as the
    ROS side's /tf_static has them (hal/serve/frames.py): the lidar, the camera, an arm's base."""
    out = []
    for joint in joints:
        j = joint.mount
        x, y, z, w = j.quaternion
        out.append(transform(frame(robot, joint.parent, several), frame(robot, joint.child, several), 0.0,
                             j.x, j.y, 0.0, j.z, rotation=fm.Quaternion(x=x, y=y, z=z, w=w)))
    return out


def laser_scan(robot: str, several: bool, now: float, angles: np.ndarray, ranges: np.ndarray) -> fm.LaserScan:
    """A scan in `base_laser`; 0 where a beam had no return, which Foxglove draws as nothing."""
    ranges = np.where(np.isfinite(ranges), ranges, 0.0)
    return fm.LaserScan(timestamp=timestamp(now), frame_id=frame(robot, LASER, several), pose=pose(0.0, 0.0),
                        start_angle=float(angles[0]), end_angle=float(angles[-1]),
                        ranges=ranges.astype(float).tolist(), intensities=[])


def log_line(now: float, name: str, message: str) -> fm.Log:
    return fm.Log(timestamp=timestamp(now), level=fm.LogLevel.Info, name=name, message=message)
