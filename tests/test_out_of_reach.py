"""Doors whose approach point the robot's navigation cannot drive to (GDC floor 3's l3_710a: its
doorways are narrower on the real map than the robot with its safety margin): the planner is told,
so it plans no way the navigation refuses, and the default patrol leaves such doors out, saying so."""

from pathlib import Path

import pytest

from app.run.mission import load_mission
from app.run.runner import Runner
from skills.patrol import patrol_doors
from tests.conftest import data_set

ROOT = Path(__file__).parents[1]
GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"
pytestmark = pytest.mark.data("utexas_gdc")


@pytest.fixture(scope="module")
def patrol_to_d3_710a2():
    """A patrol of one door, d3_710a2, from l3_700: the short way is through l3_710a, which the
    robot cannot enter; the other side of the door, in l3_800, it can reach."""
    mission = load_mission(ROOT / "missions" / "patrol.yaml", {"targets": ["d3_710a2"]}, str(GDC3), 0,
                           start="l3_700")
    runner = Runner(mission)
    return runner, runner.run()


def test_the_planner_is_told_which_door_sides_are_out_of_reach(patrol_to_d3_710a2):
    runner, _ = patrol_to_d3_710a2
    out = set(runner.context.planner.out_of_reach)
    assert {("d3_710a1", "l3_710a"), ("d3_710a2", "l3_710a"), ("d3_710a3", "l3_710"), ("d3_710a3", "l3_710a")} <= out
    assert ("d3_710a1", "l3_700") not in out and ("d3_710a2", "l3_800") not in out
    assert not any(door.startswith("d3_elev") for door, _ in out)


def test_a_door_is_approached_from_the_side_the_robot_can_drive_to(patrol_to_d3_710a2):
    _, result = patrol_to_d3_710a2
    trace = result.trace
    assert result.outcome == "succeeded", result.reason
    actions = [e["action"] for _, e in trace.events("action") if e["event"] == "start"]
    assert "gothrough(d3_710a1)" not in actions and actions[-1] == "approach(d3_710a2)"
    (_, done), = trace.events("patrol_done")
    assert done["visits"] == 1 and not done["skipped"]
    # where it stood: l3_800's side of the door, not l3_710a's
    arrived = [e for _, e in trace.events("observe") if any(f.startswith("loc(") for f in e["fluents"])]
    assert arrived[-1]["fluents"] == ["loc(l3_800)"]


def test_the_default_patrol_leaves_out_doors_it_cannot_drive_to(patrol_to_d3_710a2):
    runner, _ = patrol_to_d3_710a2
    building = runner.context.building
    out = set(runner.context.planner.out_of_reach)
    every = patrol_doors(building, "l3_700")
    kept = patrol_doors(building, "l3_700", out)
    assert set(every) - set(kept) == {"d3_710a3"}  # both its sides are in l3_710 / l3_710a
    assert "d3_710a2" in kept and "d3_710a1" in kept  # each has a side in reach


def test_a_scan_that_fits_clearly_better_elsewhere_is_a_second_opinion_on_where_the_robot_is(patrol_to_d3_710a2):
    """When a goal fails and the fit passes (beams that end short count for nothing in it: people, or
    a smaller room than believed), the global search is asked whether the scan fits better elsewhere."""
    from hal.interfaces import Pose2D

    runner, _ = patrol_to_d3_710a2
    robot = runner.backend.robots[0]
    scan, navigator = robot.lidar.scan(), robot.navigator
    assert navigator.filter.elsewhere(scan) is None  # where it is: the best place is here
    truth = runner.backend.world.robot_poses[robot.name]
    navigator.filter.initialise(Pose2D(-29.4, -8.6, truth.theta, truth.floor), std=(0.05, 0.05, 0.02))
    away = navigator.filter.elsewhere(scan)
    assert away is not None and away > 30  # the right place, 40-odd metres off
