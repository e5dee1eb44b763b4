"""The robot's body as its frames see it: where the lidar, the camera and an arm's base are mounted on
`base_link` (REP 105: the base's centre, on the floor), the one place every backend reads them from.

The simulation casts its lidar from `laser` and renders its camera from `camera`; `bwi sim serve`
publishes these mounts on `/tf_static` and `urdf()` as `robot_description`; the navigation stack
(hal/nav) turns a scan into points through the mount the scan carries (`LidarScan.mount`).
`camera_link` follows REP 103 (x forward, z up); `camera_optical` is the camera's optical frame
(z forward, x right, y down), in which images are stamped.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np


@dataclass(frozen=True)
class Mount:
    """A fixed pose of a child frame in its parent's: metres, and URDF's roll, pitch, yaw (radians,
    about the parent's fixed x, y, z axes in that order)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    @property
    def planar(self) -> tuple[float, float, float]:
        """(x, y, yaw): where a level sensor sits on the floor plane of its parent."""
        return self.x, self.y, self.yaw

    @property
    def quaternion(self) -> tuple[float, float, float, float]:
        """(x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll), as URDF's rpy means it."""
        cr, sr = math.cos(self.roll / 2), math.sin(self.roll / 2)
        cp, sp = math.cos(self.pitch / 2), math.sin(self.pitch / 2)
        cy, sy = math.cos(self.yaw / 2), math.sin(self.yaw / 2)
        return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
                cr * cp * cy + sr * sp * sy)


# REP 103's optical frame in its camera's body frame: z forward, x right, y down.
OPTICAL = Mount(roll=-math.pi / 2, yaw=-math.pi / 2)


@dataclass(frozen=True)
class Joint:
    """A fixed joint: `child` mounted on `parent` (frame names without a robot's prefix)."""

    parent: str
    child: str
    mount: Mount


DESCRIPTIONS = Path(__file__).resolve().parent / "descriptions"
BWIBOT_URDF = DESCRIPTIONS / "segbot_v2.urdf"  # utexas-bwi/segbot's, expanded (scripts/segbot_urdf.py)
# Our frames, and the links of a BWIBot's URDF they are, first found first: our base_link is REP 105's
# base on the floor, the segbot's base_footprint (its base_link is the Segway's body, 0.2165 m up); the
# lidar is the Hokuyo's scan centre, the camera the Kinect's RGB camera (its optical frame is REP 103's
# below it, as the segbot's nav_kinect_rgb_optical_frame); an arm's base the Kinova's mount (segbot_v2.arm).
FRAMES = {"base_link": ("base_footprint", "base_link"), "base_laser": ("base_laser", "nav_hokuyo_laser_link"),
          "camera_link": ("camera_link", "nav_kinect_rgb_frame"), "arm_base": ("arm_base", "arm_link")}
PLACES = 9  # a composed chain's floating-point residue (xacro's M_PI is 3.14159265359) is below a nanometre


class DescriptionError(ValueError):
    """A URDF we cannot take the mounts from: the message names the place (file:line:col when known)."""


def pose_matrix(translation: tuple[float, float, float], quaternion: tuple[float, float, float, float]) -> np.ndarray:
    """The 4x4 homogeneous transform of a translation and a unit quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    pose = np.eye(4)
    pose[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    pose[:3, 3] = translation
    return pose


def _matrix(mount: Mount) -> np.ndarray:
    return pose_matrix((mount.x, mount.y, mount.z), mount.quaternion)


def _mount(pose: np.ndarray) -> Mount:
    """The pose's URDF rpy (pitch within +-90 degrees), rounded to PLACES."""
    r = pose[:3, :3]
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    roll, yaw = math.atan2(r[2, 1], r[2, 2]), math.atan2(r[1, 0], r[0, 0])
    return Mount(*(round(float(v), PLACES) + 0.0 for v in (*pose[:3, 3], roll, pitch, yaw)))  # + 0.0: no -0.0


def _joints(root: ET.Element, where: str) -> dict[str, tuple[str, str, str, Mount]]:
    """Every joint of the robot by its child link (names without a robot's prefix): parent, type,
    name and origin."""
    out: dict[str, tuple[str, str, str, Mount]] = {}
    for joint in root.findall("joint"):  # the robot's own: <gazebo> and <transmission> elements name joints too
        what = f"{where}: joint '{joint.get('name')}'"
        child, parent = joint.find("child"), joint.find("parent")
        if child is None or parent is None:
            raise DescriptionError(f"{what}: a joint needs a <parent> and a <child> link")
        origin = joint.find("origin")
        try:
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        except ValueError:
            raise DescriptionError(f"{what}: origin xyz and rpy must be numbers") from None
        if len(xyz) != 3 or len(rpy) != 3 or not all(map(math.isfinite, xyz + rpy)):
            raise DescriptionError(f"{what}: origin xyz and rpy need three numbers each")
        below, above = (end.get("link", "").rsplit("/", 1)[-1] for end in (child, parent))
        out[below] = (above, joint.get("type", ""), joint.get("name", ""), Mount(*xyz, *rpy))
    return out


def _placed(joints: dict[str, tuple[str, str, str, Mount]], link: str, base: str, where: str) -> Mount:
    """`link`'s pose in `base` through its chain of fixed joints (one joint's origin as it is written)."""
    pose, at, steps, first = np.eye(4), link, 0, None
    while at != base:
        if at not in joints:
            raise DescriptionError(f"{where}: link '{link}' is not mounted on '{base}'")
        parent, kind, name, origin = joints[at]
        if kind != "fixed":
            raise DescriptionError(f"{where}: joint '{name}' between '{base}' and '{link}' is {kind or 'untyped'}, "
                                   "not fixed: a sensor's mount must not move")
        pose, at, steps, first = _matrix(origin) @ pose, parent, steps + 1, first or origin
        if steps > len(joints):
            raise DescriptionError(f"{where}: the joints above '{link}' form a loop")
    return first if steps == 1 and first is not None else _mount(pose)


def _level(laser: Mount) -> Mount:
    """A lidar hung upside down (its z axis down, as the BWIBot v2's Hokuyo: roll 180 degrees) scans the
    same plane as one standing at the same place: the level frame there, beams counted anticlockwise
    seen from above (the simulation is that frame's driver; hal/ros turns a real one's scans over).
    Any other lidar is as it is (RobotDescription refuses a tilted one)."""
    r = _matrix(laser)[:3, :3]
    if r[2, 2] > -1 + 1e-9:
        return laser
    return Mount(laser.x, laser.y, laser.z, yaw=round(math.atan2(r[1, 0], r[0, 0]), PLACES) + 0.0)


def read_mounts(text: str, where: str) -> tuple[str, dict[str, Mount]]:
    """The robot's name and the mounts of the FRAMES it has on its base (`base_laser` required)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        raise DescriptionError(f"{where}:{line}:{col + 1}: not XML ({str(exc).split(':')[0]})") from None
    if root.tag != "robot":
        raise DescriptionError(f"{where}: the root element is <{root.tag}>, not <robot>")
    joints = _joints(root, where)
    links = {link.get("name", "").rsplit("/", 1)[-1] for link in root.iter("link")} | set(joints)
    named = {frame: next((n for n in names if n in links), None) for frame, names in FRAMES.items()}
    if named["base_laser"] is None:
        raise DescriptionError(f"{where}: no joint mounts base_laser (the lidar) on the base")
    base = named["base_link"] or "base_link"
    mounts = {frame: _placed(joints, link, base, where) for frame, link in named.items()
              if link is not None and frame != "base_link"}
    mounts["base_laser"] = _level(mounts["base_laser"])
    return root.get("name", "bwibot"), mounts


_BWIBOT = read_mounts(BWIBOT_URDF.read_text(), str(BWIBOT_URDF))[1]


@dataclass(frozen=True)
class RobotDescription:
    """A BWIBot's mounts, by default the segbot v2's (hal/descriptions/segbot_v2.urdf). The lidar must
    be level (it scans the floor plane); `arm` is None for a robot without an arm on its base (the
    simulated Panda stands at a table of its own, hal/sim/arm.py)."""

    name: str = "bwibot"
    radius: float = 0.3  # the base's cylinder, as hal/sim/bodies builds it
    height: float = 1.0
    laser: Mount = _BWIBOT["base_laser"]
    camera: Mount = _BWIBOT["camera_link"]
    arm: Mount | None = _BWIBOT.get("arm_base")

    def __post_init__(self) -> None:
        if self.laser.roll or self.laser.pitch:
            raise ValueError(f"the lidar must be level (roll {self.laser.roll:g}, pitch {self.laser.pitch:g})")

    def joints(self) -> list[Joint]:
        """Every fixed joint from base_link out, parents before children."""
        out = [Joint("base_link", "base_laser", self.laser), Joint("base_link", "camera_link", self.camera),
               Joint("camera_link", "camera_optical", OPTICAL)]
        if self.arm is not None:
            out.append(Joint("base_link", "arm_base", self.arm))
        return out

    def urdf(self, prefix: str = "") -> str:
        """The description as URDF, its links named `prefix` + frame (a robot's namespace, as its tf frames)."""
        def link(name: str, body: str = "") -> str:
            return f"  <link name={quoteattr(prefix + name)}>{body}</link>"

        cylinder = (f"<geometry><cylinder radius=\"{self.radius:g}\" length=\"{self.height:g}\"/></geometry>"
                    f"<origin xyz=\"0 0 {self.height / 2:g}\" rpy=\"0 0 0\"/>")
        lines = [f"<?xml version=\"1.0\"?>\n<robot name={quoteattr(self.name)}>",
                 link("base_link", f"<visual>{cylinder}</visual><collision>{cylinder}</collision>")]
        for joint in self.joints():
            j = joint.mount
            lines.append(link(joint.child))
            parent, child = quoteattr(prefix + joint.parent), quoteattr(prefix + joint.child)
            lines.append(f"  <joint name={quoteattr(prefix + joint.child + '_joint')} type=\"fixed\">"
                         f"<parent link={parent}/><child link={child}/>"
                         f"<origin xyz=\"{j.x!r} {j.y!r} {j.z!r}\" rpy=\"{j.roll!r} {j.pitch!r} {j.yaw!r}\"/></joint>")
        lines.append("</robot>\n")
        return "\n".join(lines)


def from_urdf(text: str, where: str = "<urdf>") -> RobotDescription:
    """The mounts of a URDF's base_laser, camera_link and arm_base (with or without a robot's prefix, as
    `urdf()` writes them) or of a BWIBot's links for them (FRAMES), through their chains of fixed
    joints; the lidar's is required, the camera's defaults to the BWIBot's."""
    name, mounts = read_mounts(text, where)
    default = RobotDescription()
    try:
        return RobotDescription(name, default.radius, default.height, mounts["base_laser"],
                                mounts.get("camera_link", default.camera), mounts.get("arm_base"))
    except ValueError as exc:
        raise DescriptionError(f"{where}: {exc}") from None


def in_base(angles: np.ndarray, ranges: np.ndarray, mount: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The endpoints of beams (angles and ranges in the lidar's frame) in base_link: x, y."""
    mx, my, yaw = mount
    heading = angles + yaw
    return mx + ranges * np.cos(heading), my + ranges * np.sin(heading)


def turned_over(angles: np.ndarray, ranges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A scan of a lidar hung upside down (its z axis down) as its level twin at the same place and
    heading sees it: each beam at the mirrored angle, angles ascending again in [-pi, pi)."""
    mirrored = -angles
    mirrored = np.where(mirrored >= math.pi - 1e-9, mirrored - 2 * math.pi, mirrored)  # -(-pi) is -pi
    order = np.argsort(mirrored, kind="stable")
    return mirrored[order], ranges[order]


def sensor_pose(x: float, y: float, theta: float, mount: tuple[float, float, float]) -> tuple[float, float, float]:
    """Where a sensor mounted at `mount` on a base at (x, y, theta) is: (x, y, heading)."""
    c, s = math.cos(theta), math.sin(theta)
    return x + c * mount[0] - s * mount[1], y + s * mount[0] + c * mount[1], theta + mount[2]
