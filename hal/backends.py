"""The HAL backends a mission can name, and how each one is made: factory(building, robots
as (name, start pose), seed, emit, gui, world) -> Backend. `world` is the mission's `world:` section
(doors: {door: open}, people_at: {person: location}): how a simulated world differs from the
building's defaults; a real robot's backend ignores it."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.interfaces import Backend, Pose2D
from hal.sim import SimBackend, SimConfig
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
BackendFactory = Callable[[Building, list[tuple[str, Pose2D]], int, Emit, bool, dict[str, Any]], Backend]


def _sim(building: Building, robots: list[tuple[str, Pose2D]], seed: int, emit: Emit, gui: bool,
         world: dict[str, Any]) -> Backend:
    return SimBackend(building, robots, seed, emit, SimConfig(gui=gui, **world))


BACKENDS: dict[str, BackendFactory] = {"sim": _sim}
"""Backend name -> factory. `sim` is the default; `ros` joins when the real robot does."""
