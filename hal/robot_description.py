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


@dataclass(frozen=True)
class RobotDescription:
    """A BWIBot's mounts. The lidar must be level (it scans the floor plane); `arm` is None for a
    robot without an arm on its base (the simulated Panda stands at a table of its own, hal/sim/arm.py)."""

    name: str = "bwibot"
    radius: float = 0.3  # the base's cylinder, as hal/sim/bodies builds it
    height: float = 1.0
    laser: Mount = Mount(z=0.3)
    camera: Mount = Mount(x=0.31, z=1.0)
    arm: Mount | None = None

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


class DescriptionError(ValueError):
    """A URDF we cannot take the mounts from: the message names the place (file:line:col when known)."""


def from_urdf(text: str, where: str = "<urdf>") -> RobotDescription:
    """The mounts of a URDF's fixed joints whose children are base_laser, camera_link and arm_base (with
    or without a robot's prefix, as `urdf()` writes them); the lidar's is required, the others default."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        raise DescriptionError(f"{where}:{line}:{col + 1}: not XML ({str(exc).split(':')[0]})") from None
    if root.tag != "robot":
        raise DescriptionError(f"{where}: the root element is <{root.tag}>, not <robot>")
    mounts: dict[str, Mount] = {}
    for joint in root.iter("joint"):
        what = f"{where}: joint '{joint.get('name')}'"
        child = joint.find("child")
        name = (child.get("link", "") if child is not None else "").rsplit("/", 1)[-1]
        if name not in ("base_laser", "camera_link", "arm_base"):
            continue
        origin = joint.find("origin")
        try:
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        except ValueError:
            raise DescriptionError(f"{what}: origin xyz and rpy must be numbers") from None
        if len(xyz) != 3 or len(rpy) != 3 or not all(map(math.isfinite, xyz + rpy)):
            raise DescriptionError(f"{what}: origin xyz and rpy need three numbers each")
        mounts[name] = Mount(*xyz, *rpy)
    if "base_laser" not in mounts:
        raise DescriptionError(f"{where}: no joint mounts base_laser (the lidar) on the base")
    default = RobotDescription()
    try:
        return RobotDescription(root.get("name", default.name), default.radius, default.height, mounts["base_laser"],
                                mounts.get("camera_link", default.camera), mounts.get("arm_base"))
    except ValueError as exc:
        raise DescriptionError(f"{where}: {exc}") from None


def in_base(angles: np.ndarray, ranges: np.ndarray, mount: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The endpoints of beams (angles and ranges in the lidar's frame) in base_link: x, y."""
    mx, my, yaw = mount
    heading = angles + yaw
    return mx + ranges * np.cos(heading), my + ranges * np.sin(heading)


def sensor_pose(x: float, y: float, theta: float, mount: tuple[float, float, float]) -> tuple[float, float, float]:
    """Where a sensor mounted at `mount` on a base at (x, y, theta) is: (x, y, heading)."""
    c, s = math.cos(theta), math.sin(theta)
    return x + c * mount[0] - s * mount[1], y + s * mount[0] + c * mount[1], theta + mount[2]
