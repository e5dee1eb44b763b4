"""Real ROS 1 for tests (hal.ros.launch: a rosmaster on a free loopback port, `bwi sim serve`,
each its own process, waited for and stopped by its pid). Tests that need them skip, saying why,
only where ROS is not installed (scripts/install-debian.sh installs it), and fail instead under CI=true."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
import time
from pathlib import Path

from hal.ros.launch import START_LIMIT, Master, free_port, serve, start_master, stop
from tests.services import need

__all__ = ["Master", "free_port", "serve", "start_master", "stop", "ros_or_skip", "wait_until", "process_master"]
_process_master: Master | None = None


def ros_or_skip() -> None:
    """Skip (fail under CI=true) the test or module where ROS 1 is missing (tests/services.py)."""
    need("ros")


def wait_until(condition, limit: float = START_LIMIT, why: str = "") -> None:
    """Poll for something another process does (its trace growing, say), up to `limit` seconds."""
    deadline = time.monotonic() + limit
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {limit:g} s for {why or condition}")
        time.sleep(0.05)  # polling another process, not timing the test


def process_master() -> Master:
    """This process's ROS master, for tests that run a node in the test process (the contract's ROS
    rig, tests/security): rospy binds a process's node to one master for the life of the process, so
    they all share this one, started by the first that asks (with ROS_MASTER_URI, ROS_HOSTNAME and
    ROS_HOME set for the process) and stopped when the process exits."""
    global _process_master
    if _process_master is None or _process_master.process.poll() is not None:
        home = Path(tempfile.mkdtemp(prefix="bwi-ros-"))
        _process_master = master = start_master(home)
        atexit.register(lambda: (master.stop(), shutil.rmtree(home, ignore_errors=True)))
    os.environ.pop("ROS_IP", None)
    os.environ.update({k: _process_master.env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME")})
    return _process_master
