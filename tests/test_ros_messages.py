"""ROS messages <-> HAL types (hal/ros/messages.py) on real genpy messages: every conversion there
and back, each image encoding a camera driver sends, and maps laid out as map_server lays them."""

import json
import math

import numpy as np
import pytest

from tests.ros_support import ros_or_skip

ros_or_skip()

from hal.interfaces import CameraIntrinsics, LidarScan, Odometry, Pose2D, Velocity  # noqa: E402
from hal.ros import messages as m  # noqa: E402
from world.loader import load_building  # noqa: E402

EPOCH = 1000.0


def serialised(message):
    """The message as it crosses the wire and back (what a subscriber receives)."""
    from io import BytesIO

    buffer = BytesIO()
    message.serialize(buffer)
    return type(message)().deserialize(buffer.getvalue())


def test_odometry_and_poses_survive_the_wire():
    odometry = Odometry(Pose2D(1.5, -2.0, 3.0, "2"), Velocity(0.4, -0.3), 12.25)
    back = m.odometry_of(serialised(m.odometry_msg(odometry, "odom", "base_link", EPOCH)), "2", EPOCH)
    assert back.pose.x == pytest.approx(1.5) and back.pose.theta == pytest.approx(3.0)
    assert back.velocity == Velocity(pytest.approx(0.4), pytest.approx(-0.3)) and back.stamp == pytest.approx(12.25)
    pose = m.pose_of(serialised(m.pose_msg(Pose2D(4.0, 5.0, -math.pi / 2), "map", 3.0, EPOCH)), "1")
    assert (pose.x, pose.y, pose.theta, pose.floor) == (4.0, 5.0, pytest.approx(-math.pi / 2), "1")
    assert m.velocity_of(serialised(m.twist_of(Velocity(0.5, 1.0)))) == Velocity(0.5, 1.0)


def test_a_scan_from_a_driver_with_its_own_angles_and_limits():
    msg = m.LaserScan()
    msg.angle_min, msg.angle_increment = 0.0, math.pi / 2  # a driver whose scan starts ahead, counter-clockwise
    msg.range_min, msg.range_max = 0.1, 10.0
    msg.ranges = [1.0, 0.05, float("inf"), 12.0]  # ahead, too close, no return, beyond range
    msg.header.stamp = m.rospy.Time.from_sec(EPOCH + 2.0)
    scan = m.scan_of(serialised(msg), EPOCH)
    assert np.all(np.diff(scan.angles) > 0) and scan.angles[0] >= -math.pi and scan.angles[-1] < math.pi
    by_angle = dict(zip(np.round(scan.angles, 6), scan.ranges))
    assert by_angle[0.0] == 1.0 and np.isinf(by_angle[round(math.pi / 2, 6)]) and np.isinf(by_angle[round(-math.pi, 6)])
    assert scan.stamp == pytest.approx(2.0) and scan.range_max == 10.0
    ours = LidarScan(np.linspace(-math.pi, math.pi, 8, endpoint=False), np.array([1, 2, np.inf, 4, 5, 6, 7, 8.0]),
                     20.0, 1.0)
    again = m.scan_of(serialised(m.scan_msg(ours, "laser", EPOCH)), EPOCH)
    assert np.allclose(again.angles, ours.angles) and np.array_equal(np.isinf(again.ranges), np.isinf(ours.ranges))


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8", "mono8", "16UC1", "32FC1"])
def test_every_image_encoding_we_read(encoding):
    rng = np.random.default_rng(1)
    msg = m.Image()
    msg.height, msg.width, msg.encoding, msg.is_bigendian = 3, 4, encoding, 0
    if encoding in ("rgb8", "bgr8"):
        pixels = rng.integers(0, 255, (3, 4, 3), dtype=np.uint8)
        raw = pixels[:, :, ::-1] if encoding == "bgr8" else pixels
    elif encoding == "mono8":
        pixels = raw = rng.integers(0, 255, (3, 4), dtype=np.uint8)
    elif encoding == "16UC1":
        raw = np.array([[0, 1000, 1500, 2000]] * 3, dtype="<u2")  # millimetres; 0 = no reading
        pixels = np.where(raw == 0, np.inf, raw / 1000.0)
    else:
        raw = np.array([[np.nan, 1.0, 1.5, 2.0]] * 3, dtype="<f4")
        pixels = np.where(np.isfinite(raw), raw, np.inf)
    row = raw.reshape(3, -1).view(np.uint8).reshape(3, -1)
    padded = np.concatenate([row, np.zeros((3, 2), np.uint8)], axis=1)  # drivers may pad each row
    msg.step, msg.data = padded.shape[1], padded.tobytes()
    assert np.array_equal(m.image_of(serialised(msg)), pixels)


def test_an_image_that_does_not_add_up_is_refused_by_name():
    msg = m.Image()
    msg.height, msg.width, msg.encoding, msg.step, msg.data = 2, 2, "yuv422", 4, bytes(8)
    with pytest.raises(m.BadMessage, match="yuv422"):
        m.image_of(msg)
    msg.encoding, msg.data = "rgb8", bytes(3)
    with pytest.raises(m.BadMessage, match="2 x 2 rgb8"):
        m.image_of(msg)


def test_images_camera_info_and_battery_we_publish_read_back():
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    assert np.array_equal(m.image_of(serialised(m.image_msg(rgb, "rgb8", "camera", 1.0, EPOCH))), rgb)
    depth = np.array([[1.0, np.inf, 2.5]], dtype=np.float32)
    assert np.array_equal(m.image_of(serialised(m.image_msg(depth, "32FC1", "camera", 1.0, EPOCH))), depth)
    k = CameraIntrinsics(160, 120, 100.0, 101.0, 80.0, 60.0)
    assert m.intrinsics_of(serialised(m.camera_info_msg(k, "camera", 1.0, EPOCH))) == k
    assert m.battery_of(serialised(m.battery_msg(42.0, True, 1.0, EPOCH))) == (pytest.approx(42.0), True)


def test_a_floor_map_is_laid_out_as_map_server_lays_it():
    grid = load_building("default").floors["1"].grid
    msg = serialised(m.grid_msg(grid, "map", 0.0, EPOCH))
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (grid.cols, grid.rows, pytest.approx(0.05))
    # row 0 of the data is the bottom of the map (y = origin), as in map_server's messages
    x, y = 3.0, 0.0 + 0.025  # on the building's south wall
    row, col = grid.cell_of(x, y)
    assert msg.data[row * msg.info.width + col] == grid.cells[row, col]
    back = m.grid_of(msg)
    assert np.array_equal(back.cells, grid.cells) and back.origin[:2] == pytest.approx(grid.origin[:2])


def test_the_mission_schema_knows_every_ros_option():
    from dataclasses import fields

    from app.run.mission_schema import _ros_options
    from hal.ros.config import FRAMES, TOPICS, RosConfig

    options = _ros_options()["properties"]
    assert set(options["topics"]["properties"]) == set(TOPICS)
    assert set(options["frames"]["properties"]) == set(FRAMES)
    assert set(options) == {f.name for f in fields(RosConfig)}


def test_what_each_side_sends_passes_the_other_sides_checks():
    """hal.ros.checks drops nothing a well-behaved robot or mission sends (what messages.py builds)."""
    from hal.ros import checks

    odometry = Odometry(Pose2D(1.5, -2.0, 3.0, "2"), Velocity(0.4, -0.3), 12.25)
    checks.odometry(serialised(m.odometry_msg(odometry, "r1/odom", "r1/base_link", EPOCH)))
    checks.pose_with_covariance(serialised(m.pose_msg(Pose2D(4.0, 5.0, -1.0), "map", 3.0, EPOCH)))
    for beams in (1, 2, 360, 1081):
        angles = np.linspace(-math.pi, math.pi, beams, endpoint=False)
        checks.scan(serialised(m.scan_msg(LidarScan(angles, np.full(beams, np.inf), 20.0, 1.0), "laser", EPOCH)))
    checks.image(serialised(m.image_msg(np.zeros((120, 160, 3), np.uint8), "rgb8", "camera", 1.0, EPOCH)))
    checks.image(serialised(m.image_msg(np.full((120, 160), np.inf, np.float32), "32FC1", "camera", 1.0, EPOCH)))
    checks.camera_info(serialised(m.camera_info_msg(CameraIntrinsics(160, 120, 100.0, 101.0, 80.0, 60.0), "camera",
                                                    1.0, EPOCH)))
    checks.battery(serialised(m.battery_msg(100.0, True, 1.0, EPOCH)))
    for floor in load_building("default").floors.values():
        checks.grid(serialised(m.grid_msg(floor.grid, "map", 0.0, EPOCH)))
    from std_msgs.msg import String

    for kind, body in (("dialog/answer", {"v": 1, "id": 3, "status": "done", "result": [["yes", 0.93], ["no", 0.0]],
                                          "reason": "", "feedback": {"person": "carol", "typed": True}}),
                       ("dialog/answer", {"v": 1, "id": 4, "status": "failed", "result": None, "reason": "nobody"}),
                       ("dialog/ask", {"v": 1, "id": 1, "channel": "voice", "timeout": 180.0, "question": {
                           "text": "Open?", "kind": "open_door", "about": "d1", "choices": [], "to": ""}}),
                       ("dialog/ask", {"v": 1, "id": 2, "channel": "listen", "timeout": 5, "question": None}),
                       ("dialog/say", {"v": 1, "channel": "screen", "text": "hi", "image": "/tmp/a.png"}),
                       ("arm/command", {"v": 1, "id": 1, "action": "reach", "target": "o1_mug"}),
                       ("arm/result", {"v": 1, "id": 1, "status": "done", "reason": "", "forces": [0.0] * 6,
                                       "joints": [0.1] * 9, "features": {"grasp/haptics": [0.5] * 60}})):
        assert checks.payload(kind, String(json.dumps(body))) == body


def test_a_bad_message_names_what_is_wrong():
    from hal.ros import checks

    scan = m.scan_msg(LidarScan(np.linspace(-math.pi, math.pi, 360, endpoint=False), np.ones(360), 20.0, 1.0), "l",
                      EPOCH)
    scan.ranges = scan.ranges[:10]
    with pytest.raises(checks.Bad, match="10 ranges for about 360 angles"):
        checks.scan(scan)
    odometry = m.odometry_msg(Odometry(Pose2D(0, 0, 0), Velocity(), 0.0), "odom", "base", EPOCH)
    odometry.pose.pose.orientation.w = 0.0
    with pytest.raises(checks.Bad, match="pose.pose.orientation has length 0"):
        checks.odometry(odometry)
    from std_msgs.msg import String

    for text, why in (('{"v": 1, "id": 1e999, "status": "done"}', "overflows to inf"),
                      ('{"v": 1, "id": 1, "status": "done", "result": [["a", NaN]]}', "NaN is not a number"),
                      ('{"v": 2, "id": 1, "status": "done"}', "version 2"), ("x" * 70_000, "more than 65536"),
                      ('{"v": 1, "id": "1", "status": "done"}', "id: '1' is not of type 'integer'")):
        with pytest.raises(checks.Bad, match=why):
            checks.payload("dialog/answer", String(text))
