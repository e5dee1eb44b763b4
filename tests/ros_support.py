"""Real ROS 1 for tests (hal.ros.launch: a rosmaster on a free loopback port, `bwi sim serve`,
each its own process, waited for and stopped by its pid). Tests that need them skip, saying why,
only where ROS is not installed (scripts/install-debian.sh installs it), and fail instead under CI=true."""

from __future__ import annotations

import time

from hal.ros.launch import START_LIMIT, Master, free_port, serve, start_master, stop
from tests.services import need

__all__ = ["Master", "free_port", "serve", "start_master", "stop", "ros_or_skip", "wait_until"]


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
