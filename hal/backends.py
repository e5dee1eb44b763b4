"""The HAL backends a mission can name, and how each one is made: factory(building, robots
as (name, start pose), seed, emit, gui, world) -> Backend. `world` is the mission's `world:` section
(doors: {door: open}, people_at: {person: location}, battery, error_rate, misheard, misplaced, colleagues, interactive,
speech):
how a simulated world differs from the building's defaults; a real robot's backend ignores it."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.interfaces import Backend, Pose2D
from hal.sim import SimBackend, SimConfig
from hal.sim.people import PeopleConfig
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
BackendFactory = Callable[[Building, list[tuple[str, Pose2D]], int, Emit, bool, dict[str, Any]], Backend]


# The keys of world: that are about how people behave.
PEOPLE_KEYS = ("error_rate", "misheard", "misplaced", "interactive", "wants", "colleagues")


def _sim(building: Building, robots: list[tuple[str, Pose2D]], seed: int, emit: Emit, gui: bool,
         world: dict[str, Any]) -> Backend:
    people = PeopleConfig(**{k: v for k, v in world.items() if k in PEOPLE_KEYS})
    rest = {k: v for k, v in world.items() if k not in PEOPLE_KEYS and k != "speech"}
    backend = SimBackend(building, robots, seed, emit, SimConfig(gui=gui, people=people, **rest))
    if world.get("speech"):
        # The whole audio loop: Festival speaks, pocketsphinx listens to what people answer.
        from dialog.people_db import load_people
        from dialog.voice import speech_voice_for

        items = list(load_people().items)
        for robot in backend.robots:
            robot.voice = speech_voice_for(robot.voice, building, items, backend.world.at, emit)
    return backend


BACKENDS: dict[str, BackendFactory] = {"sim": _sim}
"""Backend name -> factory. `sim` is the default; `ros` joins when the real robot does."""
