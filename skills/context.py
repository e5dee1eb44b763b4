"""What a skill may touch while it runs: the clock, the robot (HAL), randomness, the trace, the
building, the knowledge base and its planner, the data folder, and a way to show long work.

The runner builds one `Context` per mission run and hands it to every node of the tree, so a
skill never reaches for globals. Skills report what they sense as fluents with `observe`; whoever
runs the plan (skills/planning) takes them into the knowledge base after the action.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from hal.clock import Clock, SimClock
from hal.interfaces import Robot
from perception.battery import BatteryGauge
from world.building import Building
from world.knowledge import KnowledgeBase
from world.planner import Planner
from world.stop import StopRequest
from world.storage import data_dir

Emit = Callable[[dict[str, Any]], None]


def _discard(event: dict[str, Any]) -> None:
    return None


def _unshown(task: str, done: int, total: int) -> None:
    return None


def _unkept() -> None:
    return None


Progress = Callable[[str, int, int], None]  # (what it is doing, steps done, steps in all)


class Traffic(Protocol):
    """A fleet robot's turns at shared resources (app/fleet/gate.py), as the plan executor sees them:
    told each plan, asked before each action whether it may start now (else the robot waits where
    it is), told every tick while an action runs and when it ends; and the other robots'
    reservations in its way (resource, start, end: seconds from now), for the planner to plan around."""

    def planned(self, actions: list[str], step_costs: list[float], states: list[frozenset[str]]) -> None: ...

    def may_start(self, step: int) -> bool: ...

    def during(self, step: int) -> None: ...

    def finished(self, step: int, succeeded: bool = True) -> None: ...

    def reserved(self) -> list[tuple[str, float, float]]: ...


@dataclass
class Context:
    """Everything a tree's nodes share during one run."""

    clock: Clock = field(default_factory=SimClock)
    robot: Robot | None = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    emit: Emit = _discard
    building: Building | None = None
    knowledge: KnowledgeBase | None = None
    planner: Planner | None = None  # over `knowledge`
    observations: list[str] = field(default_factory=list)  # sensed fluents not yet in the knowledge base
    actions: dict[str, str] = field(default_factory=dict)  # the mission's planner action -> skill map
    data: Path = field(default_factory=data_dir)  # learned data and caches (world.storage)
    # Long work inside a tick (solving a dialog policy) says how far it is; shown, never traced.
    progress: Progress = _unshown
    shortfalls: list[str] = field(default_factory=list)  # what was asked and not done (fell_short)
    lexicon: Any = None  # what dialogs learned this run, when it is kept nowhere else (skills/language.py)
    gauge: BatteryGauge = field(default_factory=BatteryGauge)  # battery readings checked (perception/battery.py)
    checkpoint: Callable[[], None] = _unkept  # write what the run knows to its journal, if any (app/run/journal.py)
    traffic: Traffic | None = None  # a fleet robot's turns at shared resources; None: it plans alone
    # Ctrl-C, as a request: long work inside a tick looks at it between its steps (world/stop.py).
    stop: StopRequest = field(default_factory=StopRequest)

    def observe(self, *fluents: str) -> None:
        """Note what the robot sensed (`open(d1)`, `-open(d1)`, `loc(o1)`) for the knowledge base."""
        self.observations.extend(fluents)
        self.emit({"kind": "observe", "fluents": list(fluents)})

    def fell_short(self, what: str) -> None:
        """Note part of the job left undone (a patrol stop skipped, and why): the mission then ends
        `partial`, not `succeeded`, even when its tree succeeds."""
        self.shortfalls.append(what)
        self.emit({"kind": "shortfall", "what": what})

    def take_observations(self) -> list[str]:
        taken, self.observations = self.observations, []
        return taken

    def require_planner(self, who: str) -> Planner:
        if self.planner is None:
            raise RuntimeError(f"{who} needs a planner, but this run has no building knowledge")
        return self.planner

    def require_robot(self, who: str) -> Robot:
        if self.robot is None:
            raise RuntimeError(f"{who} needs a robot, but this run has none (mission without robots?)")
        return self.robot
