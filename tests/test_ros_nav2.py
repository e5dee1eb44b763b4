"""Nav2's own navigate_to_pose_w_replanning_and_recovery.xml (trees/nav2, read unchanged) over ROS
(issue 42): `bwi run nav2 --hal ros` against `bwi sim serve nav2`, each its own process on a real
rosmaster, the tree planning through move_base's make_plan, checking paths against its global
costmap and clearing it through clear_costmaps (hal.ros.planning), driving through the move_base
action and recovering over cmd_vel. Checked tick by tick from the trace.

One served world for the module: the robot drives from the lab to room 113, then, from there, is sent
to a goal inside a wall, which make_plan finds no path to: Nav2's recoveries run, over ROS, in
Nav2's round-robin order, and the tree gives up."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from app.run.trace import Trace
from tests.conftest import REPO
from tests.ros_support import ros_or_skip, serve, start_master, stop

ros_or_skip()

RATE = "4"  # the served simulation's pace: times real time
NAV2 = REPO / "trees" / "nav2" / "navigate_to_pose_w_replanning_and_recovery.xml"
LOUNGE = (33.025, 3.025)  # l1_113's centre, where missions/nav2.yaml goes
WALL = (30.0, 6.0)  # inside the wall between room 113's row and the corridor
ROOT = "NavigateToLocation/NavigateToPoseWReplanningAndRecovery/NavigateRecovery"
PIPELINE = f"{ROOT}/NavigateWithReplanning"
PLAN = f"{PIPELINE}/rate_controller/ComputePathToPose/FallbackComputePathToPose/compute_path_to_pose"
VALIDATE = f"{PIPELINE}/rate_controller/ComputePathToPose/FallbackComputePathToPose/CheckIfNewPathNeeded/validate_path"
PLAN_CLEAR = f"{PIPELINE}/rate_controller/ComputePathToPose/sequence/ClearGlobalCostmap-Context"
FOLLOW = f"{PIPELINE}/FollowPath/follow_path"
ACTIONS = f"{ROOT}/sequence/RecoveryFallback/RecoveryActions"
RECOVERIES = [f"{ACTIONS}/ClearingActions", f"{ACTIONS}/spin", f"{ACTIONS}/nav2_wait", f"{ACTIONS}/back_up"]


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    master = start_master(tmp_path_factory.mktemp("ros_nav2"))
    robot = serve(master, "nav2", "--rate", RATE)
    try:
        yield master
    finally:
        stop(robot)
        master.stop()


def run(master, mission, trace_file, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", "run", str(mission), "--hal", "ros", "--trace",
                           str(trace_file), "--summary", "json", "--quiet", *args], env=master.env, cwd=REPO,
                          capture_output=True, text=True, timeout=300)


def finished(trace, path: str) -> list[tuple[int, str]]:
    return [(r["tick"], r["status"][path]) for r in trace.records
            if r.get("status", {}).get(path) in ("SUCCESS", "FAILURE")]


def test_nav2s_tree_drives_the_robot_to_the_lounge_over_ros(served, tmp_path):
    trace_file = tmp_path / "trace.jsonl"
    done = run(served, "nav2", trace_file)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["outcome"] == "succeeded" and summary["distance_m"] > 10
    trace = Trace.load(trace_file)
    assert trace.header["hal"] == "ros"
    # tick 1: a plan from move_base's make_plan, from the robot to the goal, and FollowPath under way
    assert trace.status(PLAN, 1) == "SUCCESS" and trace.status(FOLLOW, 1) == "RUNNING"
    path = trace.blackboard("/NavigateToPoseWReplanningAndRecovery/path", 1)
    start = pose_at(trace, 1)
    assert math.dist(path["points"][0], start[:2]) < 0.3 and math.dist(path["points"][-1], LOUNGE) < 0.01
    assert all(math.dist(a, b) < 0.75 for a, b in zip(path["points"], path["points"][1:]))
    # replanned through make_plan once a second (RateController at 1 Hz, ticks at 10 Hz) until the goal is
    # near; then the path kept is checked against move_base's global costmap, and found clear
    plans = [t for t, _ in trace.events("path")]
    assert len(plans) >= 10 and all(8 <= b - a <= 12 for a, b in zip(plans, plans[1:])), plans
    assert ("SUCCESS" in {status for _, status in finished(trace, VALIDATE)})
    # the goal went to move_base as one goal, reached; the robot ends at the lounge
    navigate = [e for _, e in trace.events("navigate")]
    assert [(e["x"], e["y"]) for e in navigate] == [LOUNGE]
    assert finished(trace, FOLLOW)[-1][1] == "SUCCESS"
    assert math.dist(pose_at(trace, trace.last_tick)[:2], LOUNGE) < 0.35  # a record has a pose only if it moved


def test_with_no_path_nav2s_recoveries_run_over_ros_in_order_and_it_gives_up(served, tmp_path):
    tree = tmp_path / "into_the_wall.xml"
    tree.write_text(f"""<root BTCPP_format="4" main_tree_to_execute="NavigateToLocation">
  <include path="{NAV2}"/>
  <BehaviorTree ID="NavigateToLocation">
    <Sequence>
      <GoalPose x="{WALL[0]}" y="{WALL[1]}" goal="{{goal}}"/>
      <SubTree ID="NavigateToPoseWReplanningAndRecovery" goal="{{goal}}"/>
    </Sequence>
  </BehaviorTree>
</root>
""")
    mission = tmp_path / "into_the_wall.yaml"
    mission.write_text((REPO / "missions" / "nav2.yaml").read_text()
                       .replace("../trees/nav2/navigate_to_location.xml", str(tree))
                       .replace("params:\n  location: l1_113\n", ""))
    trace_file = tmp_path / "trace.jsonl"
    done = run(served, mission, trace_file, "--start", "l1_113")  # where the first test left the robot
    assert done.returncode == 1, done.stderr
    assert json.loads(done.stdout)["outcome"] == "failed"
    trace = Trace.load(trace_file)
    # make_plan finds no path: Nav2's planner error, and the planner's recovery (clear_costmaps) runs
    fails = [e for _, e in trace.events("failed") if e["skill"] == "compute_path_to_pose"]
    assert fails and all("no path" in e["reason"] and "make_plan found none" in e["reason"] for e in fails)
    assert {status for _, status in finished(trace, PLAN_CLEAR)} == {"SUCCESS"}
    cleared = [e for _, e in trace.events("cleared")]
    assert cleared and {e["cells"] for e in cleared} == {-1}  # move_base's clear_costmaps does not say how many
    # Nav2's recoveries in its round-robin order, each done over ROS (clear_costmaps, cmd_vel), each
    # followed by a plan that fails again; after the last, the tree gives up
    began = {path: first_running(trace, path) for path in RECOVERIES[1:]}
    assert None not in began.values() and list(began.values()) == sorted(began.values()), began
    clearing = [t for t, e in trace.events("cleared") if e["service"] == "local_costmap/clear_entirely_local_costmap"]
    assert clearing and clearing[0] <= began[RECOVERIES[1]]  # ClearingActions: the local costmap, then on
    assert finished(trace, RECOVERIES[3])[-1][1] == "SUCCESS" and finished(trace, ROOT)[-1][1] == "FAILURE"
    assert trace.outcome == "failed" and not list(trace.events("navigate"))  # never sent move_base a goal
    turned = abs(math.remainder(pose_at(trace, began[RECOVERIES[2]])[2] - pose_at(trace, 1)[2], 2 * math.pi))
    # Nav2's spin, through cmd_vel: 1.57 rad by odometry; the heading believed turns a little less, as AMCL
    # corrects the heading --start told it at first (the first test left the robot within 0.3 rad of it)
    assert turned > 1.0
    backed = math.dist(pose_at(trace, trace.last_tick)[:2], pose_at(trace, began[RECOVERIES[3]])[:2])
    assert 0.2 < backed < 0.45  # its 0.30 m back-up


def first_running(trace, path: str) -> int | None:
    return next((r["tick"] for r in trace.records if r.get("status", {}).get(path) == "RUNNING"), None)


def pose_at(trace, tick: int) -> list:
    """The robot's pose as the trace last recorded it at or before `tick`."""
    return [r["poses"]["bwibot"] for r in trace.records if r["tick"] <= tick and "poses" in r][-1]
