"""The ROS 1 backend: the HAL over rospy, for a real robot running move_base and amcl (or for
`bwi sim serve`, the simulation dressed as one).

ROS 1 comes from Debian (`scripts/install-debian.sh`), not from PyPI, so its Python packages live
in Debian's `dist-packages`. Only this package reaches there (importing it adds that path), and
only a mission that asks for `hal: ros` imports it: the default simulation path never does.
Debian's path goes after ours, so the project's own numpy and pyyaml win.
"""

from __future__ import annotations

import importlib.util
import sys

DEBIAN_PYTHON = "/usr/lib/python3/dist-packages"


from hal.interfaces import BackendError  # noqa: E402


class RosUnavailable(BackendError):
    """rospy and the ROS message packages are not installed (see scripts/install-debian.sh)."""


if importlib.util.find_spec("rospy") is None and DEBIAN_PYTHON not in sys.path:
    sys.path.append(DEBIAN_PYTHON)


def reach_ros() -> None:
    """Say what to install when rospy or the message packages are missing."""
    missing = [m for m in ("rospy", "actionlib", "move_base_msgs", "nav_msgs", "sensor_msgs", "tf2_msgs", "tf2_ros",
                           "std_srvs", "visualization_msgs")
               if importlib.util.find_spec(m) is None]
    if missing:
        raise RosUnavailable(f"ROS 1 is not installed (missing {', '.join(missing)}): run scripts/install-debian.sh")


def ros_available() -> bool:
    try:
        reach_ros()
    except RosUnavailable:
        return False
    return True
