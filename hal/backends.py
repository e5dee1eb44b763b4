"""The HAL backends a mission can name, and how each one is made: factory(building, robots
as (name, start pose), seed, emit, gui, world) -> Backend. `world` is the mission's `world:` section
(doors: {door: open}, people_at: {person: location}, battery, error_rate, misheard, misplaced, colleagues, interactive,
activities: {every, kinds, scenes: [[at, kind]]}, faults: [{kind, at, robot, args}]):
how a simulated world differs from the building's defaults; a real robot's backend ignores it. (`speech`
is the app's: it wraps any backend's voice, app/run/runner.py.) No backend here imports dialog or
perception: they sit above the HAL."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.interfaces import Backend, Pose2D
from hal.sim import SimBackend, SimConfig
from hal.sim.faults import make_fault
from hal.sim.humans.director import MIX, ActivityConfig
from hal.sim.people import PeopleConfig
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
# (building, robots, seed, emit, gui, world, options): options is the mission's `hal:` mapping less
# `backend` (for ros: {ros: {namespace, topics, frames, ...}}).
BackendFactory = Callable[[Building, list[tuple[str, Pose2D]], int, Emit, bool, dict[str, Any], dict[str, Any]],
                          Backend]


# The keys of world: that are about how people behave.
PEOPLE_KEYS = ("error_rate", "misheard", "misplaced", "non_yielding", "interactive", "wants", "colleagues", "ispy")


def sim_config(world: dict[str, Any], gui: bool = False) -> SimConfig:
    """The simulation's settings from a mission's `world:` section."""
    people = PeopleConfig(**{k: v for k, v in world.items() if k in PEOPLE_KEYS})
    rest = {k: v for k, v in world.items() if k not in PEOPLE_KEYS and k not in ("speech", "activities", "faults")}
    rest["faults"] = [make_fault(f["kind"], f["at"], f["args"], f.get("robot", "")) for f in world.get("faults", [])]
    if "activities" in world:
        scenes = world["activities"]
        rest["activities"] = ActivityConfig(every=float(scenes.get("every", 0.0)),
                                            kinds=dict(scenes.get("kinds") or MIX),
                                            scenes=[(float(at), str(kind)) for at, kind in scenes.get("scenes", [])])
    return SimConfig(gui=gui, people=people, **rest)


def _sim(building: Building, robots: list[tuple[str, Pose2D]], seed: int, emit: Emit, gui: bool,
         world: dict[str, Any], options: dict[str, Any]) -> Backend:
    return SimBackend(building, robots, seed, emit, sim_config(world, gui))


def _ros(building: Building, robots: list[tuple[str, Pose2D]], seed: int, emit: Emit, gui: bool,
         world: dict[str, Any], options: dict[str, Any]) -> Backend:
    """Robots over ROS 1 (hal/ros); the simulated world's settings do not apply to them."""
    from hal.ros.backend import RosBackend
    from hal.ros.config import RosConfig

    return RosBackend(building, robots, RosConfig.read(options.get("ros", {})), emit)


BACKENDS: dict[str, BackendFactory] = {"sim": _sim, "ros": _ros}
"""Backend name -> factory. `sim` is the default."""
