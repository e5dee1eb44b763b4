"""The HAL backends a mission can name, and how each one makes its robots."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.interfaces import Pose2D, Robot
from hal.sim import SimRobot

Emit = Callable[[dict[str, Any]], None]
RobotFactory = Callable[[str, Pose2D, Emit], Robot]

BACKENDS: dict[str, RobotFactory] = {
    "sim": lambda name, start, emit: SimRobot(name, start, emit),
}
"""Backend name -> factory. `sim` is the default; `ros` joins when the real robot does."""
