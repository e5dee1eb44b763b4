"""The robot description (hal/robot_description.py): its URDF reads back as the same mounts, urdfdom's
check_urdf accepts it, REP 103's optical frame is where it should be, and a URDF we cannot use is
refused with where and why (and `bwi sim serve --description` exits 2 with that)."""

import math
import shutil
import subprocess
import sys

import numpy as np
import pytest

from hal.robot_description import OPTICAL, DescriptionError, Mount, RobotDescription, from_urdf
from hal.sim import bodies
from tests.conftest import REPO
from tests.ros_support import ros_or_skip

LASER_ENDS = "<parent link='base_link'/><child link='base_laser'/>"
ARMED = RobotDescription(laser=Mount(0.2, -0.1, 0.35, yaw=-0.4), camera=Mount(0.3, 0.02, 1.2, pitch=0.3),
                         arm=Mount(0.15, 0.0, 0.75, yaw=math.pi / 2))


def rotation(mount: Mount) -> np.ndarray:
    x, y, z, w = mount.quaternion
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_the_urdf_reads_back_as_the_same_mounts_under_any_prefix():
    for prefix in ("", "r1/"):
        assert from_urdf(ARMED.urdf(prefix)) == ARMED
    assert from_urdf(RobotDescription().urdf()) == RobotDescription()
    assert RobotDescription().radius == bodies.ROBOT_RADIUS and RobotDescription().height == bodies.ROBOT_HEIGHT


def test_the_optical_frame_looks_along_the_camera_with_x_right_and_y_down():
    r = rotation(OPTICAL)  # columns: the optical frame's axes in camera_link's
    assert np.allclose(r[:, 2], [1, 0, 0]) and np.allclose(r[:, 0], [0, -1, 0]) and np.allclose(r[:, 1], [0, 0, -1])
    turned = rotation(Mount(roll=0.3, pitch=-0.2, yaw=1.1))  # URDF's rpy: Rz(yaw) Ry(pitch) Rx(roll)
    c, s = math.cos, math.sin
    rz = np.array([[c(1.1), -s(1.1), 0], [s(1.1), c(1.1), 0], [0, 0, 1]])
    ry = np.array([[c(-0.2), 0, s(-0.2)], [0, 1, 0], [-s(-0.2), 0, c(-0.2)]])
    rx = np.array([[1, 0, 0], [0, c(0.3), -s(0.3)], [0, s(0.3), c(0.3)]])
    assert np.allclose(turned, rz @ ry @ rx)


def test_check_urdf_accepts_the_description(tmp_path):
    if shutil.which("check_urdf") is None:
        pytest.skip("check_urdf is missing: scripts/install-debian.sh installs it (liburdfdom-tools)")
    path = tmp_path / "r.urdf"
    path.write_text(ARMED.urdf("r1/"))
    checked = subprocess.run(["check_urdf", str(path)], capture_output=True, text=True, timeout=30)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "root Link: r1/base_link has 3 child(ren)" in checked.stdout and "r1/camera_optical" in checked.stdout


@pytest.mark.parametrize("text, message", [
    ("<robot name='x'>\n  <link name='a'>\n</robot>", "r.urdf:3:3: not XML (mismatched tag)"),
    ("<robot/>", "r.urdf: no joint mounts base_laser"),
    ("<model/>", "r.urdf: the root element is <model>, not <robot>"),
    (f"<robot><joint name='j' type='fixed'>{LASER_ENDS}<origin xyz='0 0'/></joint></robot>",
     "r.urdf: joint 'j': origin xyz and rpy need three numbers each"),
    (f"<robot><joint name='j' type='fixed'>{LASER_ENDS}<origin xyz='0 0 0.3' rpy='0.1 0 0'/></joint></robot>",
     "r.urdf: the lidar must be level"),
])
def test_a_urdf_we_cannot_use_is_refused_saying_where_and_why(text, message):
    with pytest.raises(DescriptionError) as raised:
        from_urdf(text, "r.urdf")
    assert str(raised.value).startswith(message), str(raised.value)


def test_sim_serve_refuses_a_bad_description_with_exit_2(tmp_path):
    ros_or_skip()  # the command says what to install before it reads anything
    path = tmp_path / "bad.urdf"
    path.write_text("<robot/>")
    run = subprocess.run([sys.executable, "-m", "app", "sim", "serve", "--description", str(path)], cwd=REPO,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and f"--description: {path}: no joint mounts base_laser" in run.stderr, run.stderr
    assert "Traceback" not in run.stderr


def _urdf_pose(root, link: str, base: str = "base_footprint") -> np.ndarray:
    """`link` in `base` straight from the URDF's joints (this test's own composition)."""
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    pose = np.eye(4)
    while link != base:
        joint = joints[link]
        origin = joint.find("origin")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0.0] * 3
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0.0] * 3
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = rotation(Mount(0, 0, 0, *rpy)), xyz
        pose, link = step @ pose, joint.find("parent").get("link")
    return pose


def test_the_default_robot_is_the_segbot_v2_of_its_shipped_urdf():
    import xml.etree.ElementTree as ET

    from hal.robot_description import BWIBOT_URDF, turned_over

    text = BWIBOT_URDF.read_text()
    licence = (BWIBOT_URDF.parent / "LICENSE.segbot").read_text()
    assert "utexas-bwi/segbot" in text and "Redistribution and use" in licence
    default, root = RobotDescription(), ET.fromstring(text)
    assert from_urdf(text).laser == default.laser and from_urdf(text).camera == default.camera
    hokuyo = _urdf_pose(root, "nav_hokuyo_laser_link")
    # The Hokuyo hangs upside down 6.25 in ahead of the centre: the level twin of its frame, same place
    assert np.allclose(hokuyo[:3, 3], [0.15875, 0.0, 0.383925]) and hokuyo[2, 2] < -0.999
    assert (default.laser.x, default.laser.y, default.laser.z, default.laser.yaw) == pytest.approx(
        (*hokuyo[:3, 3], math.atan2(hokuyo[1, 0], hokuyo[0, 0])), abs=1e-9)
    angles = np.array([-1.0, 0.2, 1.3])  # a beam the upside-down frame counts at a is at -a for its twin
    device = (hokuyo[:3, :3] @ np.stack([np.cos(angles), np.sin(angles), 0 * angles]))[:2]
    level, _ = turned_over(angles, np.ones(3))
    assert np.allclose(np.sort(np.arctan2(device[1], device[0])), level + default.laser.yaw)
    # camera_link is the Kinect's RGB camera; its optical frame below it is the segbot's own
    optical = _urdf_pose(root, "nav_kinect_rgb_optical_frame")
    camera = default.camera
    ours = np.eye(4)
    ours[:3, :3], ours[:3, 3] = rotation(camera) @ rotation(OPTICAL), (camera.x, camera.y, camera.z)
    assert np.allclose(ours, optical, atol=1e-9) and default.arm is None  # segbot_v2 carries no arm


@pytest.mark.parametrize("joints, message", [
    ("<joint name='w' type='continuous'><parent link='base_link'/><child link='base_laser'/></joint>",
     "r.urdf: joint 'w' between 'base_link' and 'base_laser' is continuous, not fixed"),
    ("<joint name='a' type='fixed'><parent link='b'/><child link='base_laser'/></joint>"
     "<joint name='b' type='fixed'><parent link='base_laser'/><child link='b'/></joint>",
     "r.urdf: the joints above 'base_laser' form a loop"),
    ("<joint name='j' type='fixed'><parent link='plate'/><child link='base_laser'/></joint>",
     "r.urdf: link 'base_laser' is not mounted on 'base_link'"),
])
def test_a_chain_that_is_no_mount_is_refused(joints, message):
    with pytest.raises(DescriptionError) as raised:
        from_urdf(f"<robot><link name='base_link'/>{joints}</robot>", "r.urdf")
    assert str(raised.value).startswith(message), str(raised.value)
