"""Must show (issue 42): Nav2's own navigate_to_pose_w_replanning_and_recovery.xml, read unchanged from
navigation2 (trees/nav2, Apache-2.0), drives our robot across GDC floor 3 in simulation; a
box across the one corridor between the building's south and north wings makes its recovery
branch run, checked tick by tick: the plan, FollowPath failing, the recoveries in Nav2's round-robin
order (clear both costmaps, spin, wait), a new plan once the corridor is cleared, arrival.

The fourth recovery, BackUp, is not reached here: Nav2's RoundRobin (without wrap_around, as this tree
has it) fails once its last child has finished, so a backing-up that succeeds ends the navigation
with FAILURE (tests/test_nav2_nodes.py shows that); the box is taken away after the wait."""

import dataclasses
import math
from pathlib import Path

import pybullet
import pytest

from app.run.runner import Runner
from app.testing import tree_mission
from hal.interfaces import Pose2D
from hal.sim import bodies
from skills.nav2 import codes
from world.loader import load_building

from .conftest import data_set

TREE = Path(__file__).parents[1] / "trees" / "nav2" / "navigate_to_pose_w_replanning_and_recovery.xml"
START = Pose2D(-3.0, -4.5, 0.0, "3")  # in the south wing's corridor (l3_200)
BOX = (2.92, -1.0)  # across the corridor north to the middle of the floor: the only way there
ROOT = "NavigateRecovery"
PIPELINE = f"{ROOT}/NavigateWithReplanning"
PLAN = f"{PIPELINE}/rate_controller/ComputePathToPose/FallbackComputePathToPose/compute_path_to_pose"
PLAN_CLEAR = f"{PIPELINE}/rate_controller/ComputePathToPose/sequence/ClearGlobalCostmap-Context"
FOLLOW = f"{PIPELINE}/FollowPath/follow_path"
FOLLOW_CLEAR = f"{PIPELINE}/FollowPath/sequence/ClearLocalCostmap-Context"
ACTIONS = f"{ROOT}/sequence/RecoveryFallback/RecoveryActions"
RECOVERIES = [f"{ACTIONS}/ClearingActions", f"{ACTIONS}/spin", f"{ACTIONS}/nav2_wait", f"{ACTIONS}/back_up"]


def finished(trace, path: str) -> list[tuple[int, str]]:
    """(tick, SUCCESS or FAILURE) each time node `path` finished."""
    return [(r["tick"], r["status"][path]) for r in trace.records
            if r.get("status", {}).get(path) in ("SUCCESS", "FAILURE")]


@pytest.mark.data("utexas_gdc")
def test_nav2_tree_recovers_from_a_blocked_corridor_and_arrives_on_gdc_floor_3():
    gdc = str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml")
    goal = Pose2D(*load_building(gdc).locations["l3_100"].centre, 0.0, "3")  # north, across the floor
    runner = Runner(tree_mission(TREE, building=gdc, start=START), blackboard={"goal": goal})
    world, robot = runner.backend.world, runner.context.robot
    # Blocked, our navigation gives a goal up after 2 s (not 10), looking again every 2 s: Nav2's tree decides
    # what then (and a failed search of the whole south wing is the dearest part of the test's run).
    robot.navigator.config = dataclasses.replace(robot.navigator.config, patience=2.0, retry=2.0)
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[3.0, 0.1, 0.5], physicsClientId=world.client)
    box = pybullet.createMultiBody(0, shape, physicsClientId=world.client)
    bodies.place(world.client, box, *world.to_sim("3", *BOX, 0.5))
    wait = dict(runner.built.nodes)[RECOVERIES[2]]
    cleared_at = None
    while runner.ticks < 1200 and not runner.lifecycle.finished:
        runner.tick()
        if cleared_at is None and wait.status.name == "SUCCESS":  # after the third recovery, someone moves it
            cleared_at = runner.ticks
            bodies.place(world.client, box, *world.to_sim("3", *BOX, bodies.PARKED))
    trace = runner.result().trace
    assert trace.outcome == "succeeded" and cleared_at is not None

    # Tick 1: the selectors, a plan to the goal, and FollowPath under way.
    assert trace.status(PLAN, 1) == "SUCCESS" and trace.status(FOLLOW, 1) == "RUNNING"
    first = trace.blackboard("/path", 1)
    assert first["goal"]["x"] == goal.x and math.dist(first["points"][0], (START.x, START.y)) < 0.3
    assert any(abs(x - BOX[0]) < 3 and abs(y - BOX[1]) < 0.3 for x, y in first["points"])  # through the corridor
    assert trace.blackboard("/selected_controller", 1) == "FollowPath"

    # Once the lidar sees the box, the planner finds no way: planner error, the planner's own recovery
    # (clear the global costmap) and a plan again on the emptied costmap; FollowPath fails as blocked.
    plan_fails = [(t, e["error_code"]) for t, e in trace.events("failed") if e["skill"] == "compute_path_to_pose"]
    assert plan_fails and {code for _, code in plan_fails} == {codes.PLAN_NO_VALID_PATH}
    plan_fails = [t for t, _ in plan_fails]
    assert finished(trace, PLAN_CLEAR)[0] == (plan_fails[0], "SUCCESS")
    follow_fails = [(t, e["error_code"]) for t, e in trace.events("failed") if e["skill"] == "follow_path"]
    assert {code for _, code in follow_fails} == {codes.FOLLOW_NO_VALID_CONTROL}
    follow_fails = [t for t, _ in follow_fails]
    assert finished(trace, FOLLOW_CLEAR)[0] == (follow_fails[0], "SUCCESS")  # FollowPath's own recovery

    # The recovery branch: each time the pipeline fails, the round robin's next action, in Nav2's order.
    done = [finished(trace, path) for path in RECOVERIES]
    assert [len(d) for d in done] == [1, 1, 1, 0] and all(s == "SUCCESS" for d in done for _, s in d)
    assert trace.first_tick(path=RECOVERIES[3], status="RUNNING") is None  # BackUp never ran
    done = done[:3]
    ticks = [d[0][0] for d in done]
    assert ticks == sorted(ticks) and ticks[-1] == cleared_at
    for before, after in zip([0, *ticks], ticks):  # two FollowPath failures (try, recover, try) before each
        assert len([t for t in follow_fails if before < t <= after]) == 2
    wait_began = trace.first_tick(path=RECOVERIES[2], status="RUNNING")
    assert trace.at(ticks[2])["time"] - trace.at(wait_began)["time"] == pytest.approx(5.0, abs=0.11)
    assert trace.status(ROOT, ticks[-1]) == "RUNNING"  # recovered, not finished
    cleared = [e for _, e in trace.events("cleared") if e["skill"] == "clear_entire_costmap"]
    assert any(e["cells"] > 0 for e in cleared)  # the clearing forgot the box's marks, it did not do nothing

    # With the corridor free: a plan through it, FollowPath to the goal, the tree succeeds, the robot is there.
    replans = [r["blackboard"]["/path"] for r in trace.records
               if r["tick"] > cleared_at and "/path" in r.get("blackboard", {})]
    assert replans and all(p["points"] for p in replans)  # planned again, and found a way each time
    assert any(abs(x - BOX[0]) < 3 and abs(y - BOX[1]) < 0.3 for x, y in replans[0]["points"])  # where the box was
    assert finished(trace, FOLLOW)[-1][1] == "SUCCESS" and trace.status(ROOT, trace.last_tick) == "SUCCESS"
    truth = world.robot_poses["bwibot"]
    assert math.hypot(truth.x - goal.x, truth.y - goal.y) < 0.35
    runner.backend.close()
