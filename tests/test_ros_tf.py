"""The served robot's tf tree, description and covariances as a ROS user's own tools see them: tf2_ros's
Buffer and TransformListener, check_urdf (liburdfdom-tools) and plain rospy subscribers, against the
real rosmaster and `bwi sim serve` (two robots, so frames are namespaced; their lidar mounted off
the base's centre by a URDF given with --description). The mission side's RosLidar and RosCamera
read their mounts from /tf_static."""

import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from tests.ros_support import process_master, ros_or_skip, serve, stop, wait_until

ros_or_skip()

import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from hal.interfaces import Velocity  # noqa: E402
from hal.robot_description import Mount, RobotDescription, from_urdf, sensor_pose  # noqa: E402
from hal.ros import messages as m  # noqa: E402
from hal.ros.clock import RosClock  # noqa: E402
from hal.ros.config import RosConfig  # noqa: E402
from hal.ros.node import Latest, node  # noqa: E402
from hal.ros.robot import RosCamera, RosLidar  # noqa: E402
from hal.serve.server import STEP  # noqa: E402

DESCRIPTION = RobotDescription(laser=Mount(0.22, -0.06, 0.32, yaw=0.25), camera=Mount(0.27, 0.0, 1.1),
                               arm=Mount(0.1, 0.0, 0.8))
A, B = (5.0, 7.5, 0.0), (9.0, 3.0, math.pi / 2)  # standing and driven robots, on floor 1 of the default building
LIMIT = 60.0  # wall seconds to wait for what the served robot publishes (its start too: 30 ran out under load)


class Served:
    def __init__(self, tmp_path):
        self.master = process_master()
        urdf = tmp_path / "bwibot.urdf"
        urdf.write_text(DESCRIPTION.urdf())
        self.process = serve(self.master, "--robot", "a@{},{},{},1".format(*A), "--robot", "b@{},{},{},1".format(*B),
                             "--description", str(urdf), "--seed", "1", "--rate", "2")
        node(RosConfig())
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.clock = Latest("/clock", Clock, lambda message: message)
        self.odom = Latest("/b/odom", Odometry, lambda message: message)
        self.amcl = Latest("/a/amcl_pose", PoseWithCovarianceStamped, lambda message: message)
        self.drive = rospy.Publisher("/b/cmd_vel", Twist, queue_size=1)

    def lookup(self, target: str, source: str, stamp=None):
        stamp = stamp or rospy.Time(0)
        wait_until(lambda: self.buffer.can_transform(target, source, stamp), LIMIT, f"tf {target} -> {source}")
        return self.buffer.lookup_transform(target, source, stamp)

    def close(self):
        self.listener.unregister()
        for topic in (self.clock, self.odom, self.amcl):
            topic.close()
        self.drive.unregister()
        stop(self.process)


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    made = Served(tmp_path_factory.mktemp("tf"))
    yield made
    made.close()


def matrix(t):
    q = t.transform.rotation
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_map_to_base_laser_is_the_mounted_lidar_where_the_robot_stands(served):
    t = served.lookup("map", "a/base_laser")
    laser = DESCRIPTION.laser
    x, y, heading = sensor_pose(*A, laser.planar)
    p = t.transform.translation
    assert math.hypot(p.x - x, p.y - y) < 0.1  # the truth, through localization's error
    assert p.z == pytest.approx(laser.z, abs=1e-9)
    assert m.yaw_of(t.transform.rotation) == pytest.approx(heading, abs=0.05)
    # map -> odom -> base_link composes to AMCL's pose, at the same stamp: of an AMCL pose the buffer has
    # the transforms at (one stamped before the listener last cleared its buffer never will: rospy clears
    # it when this process's ROS time goes back, as it does when the served clock starts after another
    # test's; waited for at such a stamp, the lookup ran out twice in loaded suites)
    served.amcl.wait(LIMIT)
    poses = []

    def composable() -> bool:
        message = served.amcl.message
        if message is not None and served.buffer.can_transform("map", "a/base_link", message.header.stamp):
            poses.append(message)
            return True
        return False

    wait_until(composable, LIMIT, "tf map -> a/base_link at an AMCL pose's stamp")
    believed = m.pose_of(poses[0], "1")
    base = served.buffer.lookup_transform("map", "a/base_link", poses[0].header.stamp)
    assert base.transform.translation.x == pytest.approx(believed.x, abs=1e-6)
    assert base.transform.translation.y == pytest.approx(believed.y, abs=1e-6)


def test_odom_to_camera_optical_follows_the_odometry_within_a_step(served):
    def driven() -> bool:
        served.drive.publish(m.twist_of(Velocity(0.4, 0.3)))
        message = served.odom.message
        return message is not None and math.hypot(message.pose.pose.position.x, message.pose.pose.position.y) > 0.3

    wait_until(driven, LIMIT, "robot b to drive")
    served.drive.publish(Twist())
    odom = served.odom.message
    t = served.lookup("b/odom", "b/camera_optical", odom.header.stamp)
    pose = m.odometry_of(odom, "1", 0.0).pose
    cam = DESCRIPTION.camera
    x, y, heading = sensor_pose(pose.x, pose.y, pose.theta, cam.planar)
    p = t.transform.translation
    assert (p.x, p.y, p.z) == pytest.approx((x, y, cam.z), abs=1e-6)
    # REP 103's optical frame: z looks ahead, x to the right, y down
    r = matrix(t)
    ahead = np.array([math.cos(heading), math.sin(heading), 0.0])
    right = np.array([math.sin(heading), -math.cos(heading), 0.0])
    assert np.allclose(r[:, 2], ahead, atol=1e-6) and np.allclose(r[:, 0], right, atol=1e-6)
    assert np.allclose(r[:, 1], [0.0, 0.0, -1.0], atol=1e-6)
    # the newest transform is at most a served step behind the newest /clock
    latest = served.lookup("b/odom", "b/base_link")
    clock = served.clock.wait(LIMIT).clock
    assert (clock - latest.header.stamp).to_sec() <= 2 * STEP + 1e-6


def test_robot_description_is_urdf_and_agrees_with_tf_static(served, tmp_path):
    text = rospy.get_param("/a/robot_description")
    assert from_urdf(text) == DESCRIPTION
    assert "a/base_laser" in text and "b/" not in text
    if shutil.which("check_urdf") is None:
        why = "check_urdf is missing: scripts/install-debian.sh installs it (liburdfdom-tools)"
        pytest.fail(why) if os.environ.get("CI") == "true" else pytest.skip(why)
    path = tmp_path / "a.urdf"
    path.write_text(text)
    checked = subprocess.run(["check_urdf", str(path)], capture_output=True, text=True, timeout=30)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "root Link: a/base_link has 3 child(ren)" in checked.stdout
    for child, mount in (("a/base_laser", DESCRIPTION.laser), ("a/arm_base", DESCRIPTION.arm)):
        t = served.lookup("a/base_link", child).transform.translation
        assert (t.x, t.y, t.z) == pytest.approx((mount.x, mount.y, mount.z), abs=1e-9)


def test_covariances_are_positive_definite_and_odometry_grows_with_driving(served):
    def cov(values):
        full = np.asarray(values).reshape(6, 6)
        assert np.allclose(full, full.T)
        return np.linalg.eigvalsh(full)

    served.amcl.wait(LIMIT)
    assert cov(served.amcl.message.pose.covariance).min() > 0
    planar = m.planar_covariance(served.amcl.message.pose.covariance)
    assert 1e-6 < planar[0, 0] < 0.05 and 1e-6 < planar[1, 1] < 0.05  # the particles' spread: centimetres
    start = served.odom.wait(LIMIT)
    before = m.planar_covariance(start.pose.covariance)[0, 0] + m.planar_covariance(start.pose.covariance)[1, 1]

    def driven() -> bool:
        served.drive.publish(m.twist_of(Velocity(0.4, -0.2)))
        message = served.odom.message
        return (message.header.stamp - start.header.stamp).to_sec() > 2.0 and message.twist.twist.linear.x > 0.1

    wait_until(driven, LIMIT, "robot b to drive on")
    odom = served.odom.message
    served.drive.publish(Twist())
    assert cov(odom.pose.covariance).min() > 0 and cov(odom.twist.covariance).min() > 0
    after = m.planar_covariance(odom.pose.covariance)
    assert after[0, 0] + after[1, 1] > before + 1e-6  # dead reckoning grows less sure as it drives


def test_the_mission_side_reads_its_mounts_from_tf_static(served):
    config = RosConfig().under("/a")
    clock = RosClock()
    lidar, camera = RosLidar(config, clock), RosCamera(config, clock)
    try:
        wait_until(lambda: lidar.topic.message is not None and lidar.frames.planar("a/base_laser") is not None,
                   LIMIT, "a scan and /tf_static")
        scan = lidar.scan()
        assert scan.mount == pytest.approx(DESCRIPTION.laser.planar, abs=1e-9)
        # the server sends images while someone listens (the camera does), stamped in the optical frame
        wait_until(lambda: camera.info.message is not None and camera.frames.in_base("a/camera_optical") is not None,
                   LIMIT, "camera_info and /tf_static")
        assert camera.info.message.header.frame_id == "a/camera_optical"
        assert camera.mount == pytest.approx((DESCRIPTION.camera.x, DESCRIPTION.camera.z), abs=1e-9)
    finally:
        lidar.topic.close()
        lidar.frames.close()
        for topic in (camera.rgb, camera.depth, camera.info):
            topic.close()
        camera.frames.close()
        if clock.ticks is not None:
            clock.ticks.close()


def test_a_lidar_hung_upside_down_has_its_scan_turned_over(served):
    """A BWIBot v2's Hokuyo hangs under its plate: its driver stamps scans in nav_hokuyo_laser_link,
    whose z axis points down (roll 180 degrees, 6.25 in ahead, hal/descriptions/segbot_v2.urdf). The
    mission side puts every beam where that frame says it points, not mirrored."""
    from geometry_msgs.msg import TransformStamped
    from sensor_msgs.msg import LaserScan
    from tf2_msgs.msg import TFMessage

    from hal.interfaces import LidarScan
    from hal.robot_description import in_base

    frame, laser = "flip/nav_hokuyo_laser_link", RobotDescription().laser
    hung = TransformStamped()
    hung.header.frame_id, hung.child_frame_id = "flip/base_footprint", frame
    hung.transform.translation.x, hung.transform.translation.z = laser.x, laser.z
    hung.transform.rotation.x, hung.transform.rotation.w = 1.0, 0.0  # roll pi
    statics = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
    scans = rospy.Publisher("/flip/scan", LaserScan, queue_size=1, latch=True)
    lidar = RosLidar(RosConfig().under("/flip"), RosClock())
    try:
        statics.publish(TFMessage(transforms=[hung]))
        angles = np.linspace(-5 * math.pi / 12, 5 * math.pi / 12, 11)  # the Hokuyo's 150 degrees
        ranges = 1.0 + 0.1 * np.arange(11)  # each beam its own length
        scans.publish(m.scan_msg(LidarScan(angles, ranges, 20.0, 0.0), frame, 0.0))
        wait_until(lambda: lidar.topic.message is not None and lidar.frames.upside_down(frame), LIMIT,
                   "the scan and its upside-down frame")
        scan = lidar.scan()
        assert scan.mount == pytest.approx((laser.x, 0.0, 0.0), abs=1e-9)
        x, y = in_base(scan.angles, scan.ranges, scan.mount)
        truth = sorted(zip(laser.x + ranges * np.cos(angles), -ranges * np.sin(angles)))  # y mirrored by the roll
        assert np.allclose(sorted(zip(x, y)), truth, atol=1e-5)
    finally:
        lidar.topic.close()
        lidar.frames.close()
        statics.unregister()
        scans.unregister()
