"""The map multiplexer: the robot drives into the elevator, rides, and navigates on the other floor."""

import math
from pathlib import Path

from hal.interfaces import Pose2D
from hal.sim import SimBackend
from world.loader import load_building

LAB = Path(__file__).parent / "contract" / "lab.yaml"


def run_until_done(backend, request, seconds):
    for _ in range(int(seconds / 0.1)):
        if not request.pending:
            break
        backend.step(0.1)
    return request


def test_ride_the_elevator_and_navigate_upstairs():
    events = []
    building = load_building(LAB)
    backend = SimBackend(building, [("bwibot", Pose2D(13.0, 5.5, 0.0, "1"))], 2, events.append)
    robot = backend.robots[0]
    assert run_until_done(backend, robot.elevator.call("elev", "1"), 30).status == "done"
    cab = building.locations["l1_elev"].centre
    inside = run_until_done(backend, robot.navigator.go_to(Pose2D(cab[0], cab[1], -math.pi / 2, "1")), 40)
    assert inside.status == "done", inside.reason
    ride = run_until_done(backend, robot.elevator.ride("elev", "2"), 30)
    assert ride.status == "done" and robot.navigator.floor == "2"
    assert backend.world.robot_poses["bwibot"].floor == "2"
    out = run_until_done(backend, robot.navigator.go_to(Pose2D(5.0, 5.5, math.pi, "2")), 60)
    assert out.status == "done", out.reason
    truth, estimate = backend.world.robot_poses["bwibot"], robot.navigator.pose()
    assert truth.floor == estimate.floor == "2"
    assert math.hypot(truth.x - 5.0, truth.y - 5.5) < 0.4
    assert math.hypot(truth.x - estimate.x, truth.y - estimate.y) < 0.2
    assert {"kind": "nav", "robot": "bwibot", "event": "floor", "floor": "2"} in events
    backend.close()
