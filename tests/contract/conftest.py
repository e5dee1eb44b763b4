"""The rig the HAL contract tests run on: a robot in a known setting and a way to let time pass.

Every backend provides the same rig (same names, same layout as lab.yaml), so the contract
tests are written once. The simulation builds it from lab.yaml; a real-robot backend will
provide it for a lab set up the same way.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from hal.interfaces import Pose2D, Robot
from hal.request import Request
from hal.sim import SimBackend
from world.loader import load_building

LAB = Path(__file__).with_name("lab.yaml")
DT = 0.1


@dataclass
class Rig:
    robot: Robot
    advance: Callable[[float], None]
    place_in_elevator: Callable[[], None]  # put the robot in the cab of `elevator` on its current floor
    near_door: str = "d1_lab"  # in sight, closed, ann within reach of it
    far_door: str = "d1_office"  # out of sight
    helper: str = "ann"
    reachable: str = "o1_mug"
    unreachable: str = "o1_crate"
    elevator: str = "elev"
    here: str = "1"
    there: str = "2"

    def wait_for(self, request: Request, limit: float = 60.0) -> Request:
        waited = 0.0
        while request.pending and waited < limit:
            self.advance(DT)
            waited += DT
        return request


def sim_rig() -> tuple[Rig, SimBackend]:
    building = load_building(LAB)
    events: list[dict] = []
    backend = SimBackend(building, [("bwibot", Pose2D(9.0, 5.5, math.pi, "1"))], seed=3, emit=events.append)

    def advance(seconds: float) -> None:
        for _ in range(int(round(seconds / DT))):
            backend.step(DT)

    def place_in_elevator() -> None:
        floor = backend.elevators.car["elev"]
        cab = building.locations[building.elevators["elev"].stops[floor].location]
        backend.world.teleport_robot("bwibot", Pose2D(cab.centre[0], cab.centre[1], 1.5708, floor))

    return Rig(backend.robots[0], advance, place_in_elevator), backend


@pytest.fixture(params=["sim"])
def rig(request):
    made, backend = sim_rig()
    yield made
    backend.close()
