"""A simulated battery: it drains with time and with distance driven, and charges at the charger.

The numbers are a BWIBot's order of magnitude scaled for simulation: some six hours standing,
a few kilometres of driving, and a fast charger (a few minutes from empty) so that a simulated
patrol spends its time patrolling. The robot charges while it stands within `DOCK_DISTANCE`
of the building's charger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hal.interfaces import Pose2D
from world.building import Building

DOCK_DISTANCE = 0.5  # metres from the charger's pose


@dataclass(frozen=True)
class BatteryModel:
    idle_drain: float = 0.005  # percent per second, whatever the robot does
    drive_drain: float = 0.03  # percent per metre driven
    charge_rate: float = 0.6  # percent per second at the charger


class SimBattery:
    """One robot's battery; `step` follows the robot's true pose."""

    def __init__(self, building: Building, level: float = 100.0, model: BatteryModel | None = None):
        self.model = model or BatteryModel()
        self._level = max(0.0, min(100.0, level))
        self.charger = building.charger
        self._last: Pose2D | None = None
        self._charging = False
        self.glitch: float | None = None  # a fault (hal/sim/faults.py): what level() reads meanwhile

    def step(self, pose: Pose2D, dt: float) -> None:
        m = self.model
        moved = 0.0
        if self._last is not None and self._last.floor == pose.floor:
            moved = math.hypot(pose.x - self._last.x, pose.y - self._last.y)
        self._last = pose
        c = self.charger
        self._charging = (c is not None and c.floor == pose.floor and moved < 1e-4
                          and math.hypot(c.pose.x - pose.x, c.pose.y - pose.y) <= DOCK_DISTANCE)
        change = m.charge_rate * dt if self._charging else -(m.idle_drain * dt + m.drive_drain * moved)
        self._level = max(0.0, min(100.0, self._level + change))

    def level(self) -> float:
        return self._level if self.glitch is None else self.glitch

    @property
    def true_level(self) -> float:
        """What the battery holds, glitch or not (ground truth, for judging a run)."""
        return self._level

    def charging(self) -> bool:
        return self._charging
