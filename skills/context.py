"""What a skill may touch while it runs: the clock, the robot (HAL), randomness, and the trace.

The runner builds one `Context` per mission run and hands it to every node of the tree.
Later layers (building, knowledge base, dialog) are added here as fields, so a skill never
reaches for globals.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hal.clock import Clock, SimClock
from hal.interfaces import Robot

Emit = Callable[[dict[str, Any]], None]


def _discard(event: dict[str, Any]) -> None:
    return None


@dataclass
class Context:
    """Everything a tree's nodes share during one run."""

    clock: Clock = field(default_factory=SimClock)
    robot: Robot | None = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    emit: Emit = _discard
    building: Any = None

    def require_robot(self, who: str) -> Robot:
        if self.robot is None:
            raise RuntimeError(f"{who} needs a robot, but this run has none (mission without robots?)")
        return self.robot
