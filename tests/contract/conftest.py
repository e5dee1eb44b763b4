"""The rig the HAL contract tests run on: a robot in a known setting and a way to let time pass.

Every backend provides the same rig (same names, same layout as lab.yaml), so the contract
tests are written once. The simulation builds it from lab.yaml; the ROS backend drives the same
lab served by `bwi sim serve` through a real rosmaster (the test process's, on a free port:
tests.ros_support.process_master).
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
from perception.doors import see_doors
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

    see_doors(backend.robots[0], building)
    return Rig(backend.robots[0], advance, place_in_elevator), backend


# The devices the ROS backend has (the arm through the served robot's, hal.ros.arm).
ROS_DEVICES = ("base", "lidar", "camera", "navigator", "doors", "asking", "voice", "screen", "elevator",
               "battery", "arm")
START = (9.0, 5.5, math.pi)


def ros_rig(name: str):
    from hal.ros.backend import RosBackend
    from hal.ros.config import RosConfig

    building = load_building(LAB)
    backend = RosBackend(building, [(name, Pose2D(*START, "1"))], RosConfig(), lambda event: None)

    def advance(seconds: float) -> None:
        for _ in range(int(round(seconds / DT))):
            backend.clock.advance(DT)
            backend.step(DT)

    def place_in_elevator() -> None:  # no teleporting a robot over ROS: it drives in, as a real one would
        cab = building.locations[building.elevators["elev"].stops["1"].location].centre
        request = backend.robots[0].navigator.go_to(Pose2D(cab[0], cab[1], math.pi / 2, "1"))
        waited = 0.0
        while request.pending and waited < 60.0:
            advance(DT)
            waited += DT
        assert request.status == "done", request.reason

    see_doors(backend.robots[0], building)
    return Rig(backend.robots[0], advance, place_in_elevator), backend


@pytest.fixture(scope="session")
def ros_master():
    from tests.ros_support import process_master, ros_or_skip

    ros_or_skip()
    return process_master()  # the process's: its rospy node, once started, stays bound to it


_served = iter(range(1, 10_000))


@pytest.fixture(params=["sim", "ros"])
def rig(request):
    if request.param == "sim":
        made, backend = sim_rig()
        yield made
        backend.close()
        return
    device = request.node.originalname.removeprefix("test_").split("_")[0]
    if device not in ROS_DEVICES:
        pytest.skip(f"the ROS backend has no {device}")
    from tests.ros_support import serve, stop

    master = request.getfixturevalue("ros_master")
    name = f"lab{next(_served)}"
    server = serve(master, "--building", str(LAB), "--robot", f"{name}@{START[0]},{START[1]},{START[2]},1",
                   "--seed", "3", "--rate", "4")
    try:
        made, backend = ros_rig(name)
        yield made
        backend.close()
    finally:
        stop(server)
