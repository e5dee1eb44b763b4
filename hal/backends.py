"""The HAL backends a mission can name, and how each one is made."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.interfaces import Backend, Pose2D
from hal.sim import SimBackend
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
BackendFactory = Callable[[Building, list[tuple[str, Pose2D]], int, Emit], Backend]

BACKENDS: dict[str, BackendFactory] = {
    "sim": lambda building, robots, seed, emit: SimBackend(building, robots, seed, emit),
}
"""Backend name -> factory. `sim` is the default; `ros` joins when the real robot does."""
