"""Lost or not, among robots on GDC floor 3 as a fleet navigates (FLEET_NAVIGATION): a robot boxed in by
others is not declared lost and never searches the floor, while one carried off still notices, relocalizes
and ends within 0.5 m of where it really is. Tick by tick, from the sim's ground truth.

100 robots on GDC floor 3 (bench/sim_speed.py) had 16 of them relocalize in a minute while they stood
within 0.06 m of the truth: a robot jostling in a crowd turns up to a correction's 30 degrees between two
corrections, and its give-up judged the scan from the last correction's pose."""

import math
from dataclasses import replace

import pytest

from hal.interfaces import Pose2D, Velocity
from hal.nav.floor_maps import FLEET_NAVIGATION
from hal.sim import SimBackend, SimConfig
from tests.conftest import data_set
from world.loader import load_building

GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"
DT = 0.1
# A corridor of GDC floor 3 (2.75 m wide) and the way along it; quick to give up, to reach the verdict soon.
HERE, AHEAD = Pose2D(-30.0, -4.9, 0.0, "3"), Pose2D(-20.0, -4.9, 0.0, "3")
QUICK = replace(FLEET_NAVIGATION, patience=3.0, stuck_time=5.0)
RING = [(0.75, 0.0), (-0.75, 0.0), (0.4, 0.65), (0.4, -0.65), (-0.4, 0.65), (-0.4, -0.65)]


def error(backend: SimBackend, name: str = "r") -> float:
    truth, believed = backend.world.robot_poses[name], backend.robots[0].navigator.pose()
    return math.hypot(truth.x - believed.x, truth.y - believed.y)


@pytest.mark.data("utexas_gdc")
def test_a_robot_boxed_in_by_other_robots_gives_up_its_goal_without_thinking_itself_lost():
    crowd = [(f"c{i}", Pose2D(HERE.x + dx, HERE.y + dy, 0.0, "3")) for i, (dx, dy) in enumerate(RING)]
    events: list[dict] = []
    b = SimBackend(load_building(str(GDC3)), [("r", HERE), *crowd], 0, events.append,
                   SimConfig(navigation=QUICK, navigation_threads=1))
    robot = b.robots[0]
    # It turns on the spot by less than a correction's turn first (no goal: no correction at all), as a
    # robot jostled in a crowd does: its particles stay where the last correction left them.
    robot.base.set_velocity(Velocity(0.0, 0.5))
    for _ in range(9):
        b.step(DT)
    robot.base.stop()
    assert robot.navigator.filter.relocalizations == 0 and error(b) < 0.1
    request = robot.navigator.go_to(AHEAD)
    for _ in range(120):
        b.step(DT)
        assert error(b) < 0.2
        if not request.pending:
            break
    assert request.status == "failed" and "blocked" in request.reason  # it did give up, boxed in
    mine = [e for e in events if e.get("robot") == "r" and e.get("kind") == "nav"]
    assert not [e for e in mine if e["event"] in ("recovery", "relocalized", "kept tracking")], mine
    assert robot.navigator.filter.searches == 0  # the scan fitted where it was: no floor-wide search
    b.close()


@pytest.mark.data("utexas_gdc")
def test_a_fleet_robot_carried_off_still_notices_relocalizes_and_ends_where_it_is():
    events: list[dict] = []
    b = SimBackend(load_building(str(GDC3)), [("r", HERE)], 0, events.append,
                   SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    navigator = b.robots[0].navigator
    navigator.go_to(AHEAD)
    for _ in range(20):
        b.step(DT)
    assert error(b) < 0.2
    assert b.world.move_robot("r", Pose2D(9.0, 9.3, 1.5, "3"))  # carried into a room far off
    found = None
    for tick in range(300):
        b.step(DT)
        done = [e for e in events if e.get("event") == "recovered" and e.get("recovery") == "relocalize"]
        if done:
            found = tick
            break
    assert found is not None, [e for e in events if e.get("kind") == "nav"]
    (lost,) = [e for e in events if e.get("event") == "recovery"]
    assert lost["recovery"] == "relocalize" and lost["fit"] < 0.5
    assert not [e for e in events if e.get("event") == "relocalization undone"]
    assert error(b) < 0.5
    b.close()
