"""Nav2's control nodes tick by tick, as their C++ (nav2_behavior_tree/plugins) ticks them; Nav2's IDs
and ports read from XML; unknown IDs matched by meaning; a costmap cleared around the robot only."""

from pathlib import Path

import numpy as np
import pytest

from app.cli import main
from app.run.trace import to_json
from app.testing import run_mission, run_tree
from app.trees.loader import load_tree
from hal.interfaces import Pose2D
from hal.nav.costmap import Costmap
from hal.nav.path_server import clear_marks
from world.diagnostics import LoadError
from world.loader import load_building

S, F, R, I = "SUCCESS", "FAILURE", "RUNNING", "INVALID"


def counts(trace, node: str, ticks: int) -> list[int]:
    return [trace.blackboard(f"/_nodes/{node}/ticks", t, 0) for t in range(1, ticks + 1)]


@pytest.mark.parametrize(("retries", "history", "first", "recovery"), [
    (2, [R, R, S], [1, 2, 3], [1, 3, 4]),  # fail, recover, fail, recover, succeed
    (1, [R, F], [1, 2], [1, 2]),  # the one recovery spent: the second failure fails it
])
def test_recovery_node_retries_the_first_child_after_each_successful_recovery(retries, history, first, recovery):
    trace = run_tree(f"""
root:
  recovery_node:
    number_of_retries: {retries}
    children:
      - scripted: {{name: first, statuses: [failure, failure, success]}}
      - scripted: {{name: recovery, statuses: [running, success], loop: true}}
""", robot=False)
    assert trace.history("recovery_node") == history
    assert counts(trace, "recovery_node/first", len(history)) == first
    assert counts(trace, "recovery_node/recovery", len(history)) == recovery


def test_pipeline_reticks_the_earlier_children_while_a_later_one_runs():
    trace = run_tree("""
root:
  pipeline:
    - scripted: {name: first, statuses: [success], loop: true}
    - scripted: {name: second, statuses: [running, running, success]}
""", robot=False)
    assert trace.history("pipeline") == [R, R, S]
    assert counts(trace, "pipeline/first", 3) == [1, 2, 3]  # a memory sequence would tick it once
    trace = run_tree("""
root:
  pipeline:
    - scripted: {name: first, statuses: [success, failure]}
    - running: {name: second}
""", robot=False)
    assert trace.history("pipeline") == [R, F]
    assert trace.history("pipeline/second") == [R, I]  # halted when an earlier child failed


@pytest.mark.parametrize(("wrap", "history", "a", "b", "c"), [
    # run 1: a fails, b; run 2: c, the last: without wrap_around that is FAILURE, whatever c returned
    ("false", [R, F], [1, 1], [1, 1], [0, 1]),
    ("true", [R, R, S], [1, 1, 2], [1, 1, 2], [0, 1, 1]),  # run 2: c; run 3: a fails, b
])
def test_round_robin_starts_each_run_after_the_child_that_last_succeeded(wrap, history, a, b, c):
    trace = run_tree(f"""
root:
  repeat:
    times: 3
    child:
      round_robin:
        wrap_around: {wrap}
        children:
          - scripted: {{name: a, statuses: [failure], loop: true}}
          - scripted: {{name: b, statuses: [success], loop: true}}
          - scripted: {{name: c, statuses: [success], loop: true}}
""", robot=False)
    assert trace.history("repeat") == history
    base = "repeat/round_robin"
    ticks = len(history)
    assert (counts(trace, f"{base}/a", ticks), counts(trace, f"{base}/b", ticks), counts(trace, f"{base}/c", ticks)) \
        == (a, b, c)


def test_nav2s_recovery_branch_tries_each_recovery_once_then_gives_up():
    """The shape of Nav2's navigate_to_pose tree: a way that always fails, four recoveries that all work.
    RoundRobin without wrap_around ends with the last: the navigation fails after the fourth recovery,
    though two of its six retries are left."""
    trace = run_tree("""
root:
  recovery_node:
    number_of_retries: 6
    children:
      - scripted: {name: navigate, statuses: [failure], loop: true}
      - selector:
          memory: false
          children:
            - goal_updated:
            - round_robin:
                - scripted: {name: clear, statuses: [success], loop: true}
                - scripted: {name: spin, statuses: [running, success], loop: true}
                - scripted: {name: wait, statuses: [running, success], loop: true}
                - scripted: {name: back_up, statuses: [running, success], loop: true}
""", blackboard={"goal": 1}, robot=False)
    assert trace.history("recovery_node") == [R, R, R, F]
    recoveries = "recovery_node/selector/round_robin"
    assert [counts(trace, f"{recoveries}/{n}", 4) for n in ("clear", "spin", "wait", "back_up")] == [
        [1, 1, 1, 1], [1, 2, 2, 2], [0, 1, 2, 2], [0, 0, 1, 2]]  # each started, then done, one after another
    assert counts(trace, "recovery_node/navigate", 4) == [2, 3, 4, 4]


def test_rate_controller_ticks_its_child_at_its_rate_of_mission_time():
    trace = run_tree("""
root:
  pipeline:
    - rate_controller:
        hz: 2.5
        child: {scripted: {name: plan, statuses: [success], loop: true}}
    - running: {name: follow}
""", ticks=10, robot=False)
    assert counts(trace, "pipeline/rate_controller/plan", 10) == [1, 1, 1, 1, 2, 2, 2, 2, 3, 3]
    assert trace.history("pipeline/rate_controller")[:5] == [S, R, R, R, S]


NAV2_XML = """<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <RecoveryNode number_of_retries="3">
      <PipelineSequence>
        <RateController hz="2.0"><Wait wait_duration="0.5"/></RateController>
        <Wait seconds="0.2"/>
      </PipelineSequence>
      <RoundRobin wrap_around="true"><Spin/><BackUp backup_dist="0.3"/></RoundRobin>
    </RecoveryNode>
  </BehaviorTree>
</root>
"""


def test_nav2_ids_and_ports_are_read_from_xml(tmp_path: Path):
    path = tmp_path / "t.xml"
    path.write_text(NAV2_XML)
    nodes = {n.path: (n.kind, n.args) for n in load_tree(path).root.walk()}
    assert nodes["T"] == ("recovery_node", {"number_of_retries": 3})
    assert nodes["T/pipeline/rate_controller"] == ("rate_controller", {"hz": 2.0})
    assert nodes["T/pipeline/rate_controller/nav2_wait"] == ("nav2_wait", {"wait_duration": 0.5})
    assert nodes["T/pipeline/wait"][0] == "wait"  # ours, by its port
    assert nodes["T/round_robin"] == ("round_robin", {"wrap_around": True})
    assert nodes["T/round_robin/back_up"] == ("back_up", {"backup_dist": 0.3})
    path.write_text(NAV2_XML.replace('<RoundRobin wrap_around="true"><Spin/><BackUp backup_dist="0.3"/></RoundRobin>',
                                     ""))
    with pytest.raises(LoadError, match="RecoveryNode must have 2 children, found 1"):
        load_tree(path)


def test_an_unknown_id_is_matched_by_its_meaning_and_ports(tmp_path: Path):
    path = tmp_path / "t.xml"
    path.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
                    '<ControllerPicker default_controller="FollowPath" selected_controller="{c}"/>'
                    '<TurnAround spin_dist="3.14"/><ForgetObstacles reset_distance="2"/>'
                    '</Sequence></BehaviorTree></root>')
    with pytest.raises(LoadError) as error:
        load_tree(path)
    text = str(error.value)
    assert "unknown node ID 'ControllerPicker' (did you mean 'ControllerSelector'" in text  # not CallElevator
    assert "unknown node ID 'TurnAround' (did you mean 'Spin'" in text
    assert "unknown node ID 'ForgetObstacles' (did you mean 'ClearCostmapAroundRobot'" in text


def test_clearing_around_the_robot_forgets_only_the_marks_near_it():
    grid = load_building("default").floors["1"].grid
    costmap = Costmap(grid)
    angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    ranges = np.full(360, np.inf)
    ranges[180], ranges[0] = 1.0, 4.0  # something 1 m ahead and 4 m behind the robot at (10, 7.5), facing +x
    costmap.update(10.0, 7.5, 0.0, angles, ranges)
    near_cost = float(costmap.cost_at(np.array([11.0]), np.array([7.5]))[0])
    assert int(costmap.marks.sum()) == 2 and near_cost > 1.0
    assert clear_marks(costmap, (10.0, 7.5, 1.5)) == 1  # the square of side 3 m round the robot
    assert int(costmap.marks.sum()) == 1 and costmap.obstacles.sum() == 1
    assert float(costmap.cost_at(np.array([11.0]), np.array([7.5]))[0]) < near_cost
    assert float(costmap.cost_at(np.array([6.0]), np.array([7.5]))[0]) > 1.0  # the far mark stays
    assert clear_marks(costmap, None) == 1 and int(costmap.marks.sum()) == 0


def test_the_nav2_mission_runs_nav2s_tree_from_a_location_name():
    result = run_mission(Path(__file__).parents[1] / "missions" / "nav2.yaml")
    assert result.outcome == "succeeded", result.reason
    goal = result.trace.blackboard("/goal", 1)
    assert result.trace.blackboard("/NavigateToPoseWReplanningAndRecovery/path", 1)["goal"] == goal
    arrived = [t for t, e in result.trace.events("nav") if e["event"] == "arrived"]
    assert len(arrived) == 1 and arrived[0] == result.trace.last_tick
    again = run_mission(Path(__file__).parents[1] / "missions" / "nav2.yaml")
    assert again.trace.records == result.trace.records  # same seed, same trace


def test_goal_updater_gives_its_child_the_goal_under_another_key(tmp_path: Path):
    path = tmp_path / "t.xml"
    path.write_text('<root BTCPP_format="4"><BehaviorTree ID="T">'
                    '<GoalUpdater input_goal="{goal}" output_goal="{updated_goal}"><AlwaysSuccess/></GoalUpdater>'
                    '</BehaviorTree></root>')
    trace = run_tree(path, blackboard={"goal": {"x": 1.0, "y": 2.0}}, robot=False)
    assert trace.history("T") == [S] and trace.blackboard("/updated_goal", 1) == {"x": 1.0, "y": 2.0}
    path.write_text(path.read_text().replace('"{updated_goal}"', '"updated_goal"'))
    with pytest.raises(LoadError, match="'output_goal' of 'goal_updater' must be a blackboard key"):
        load_tree(path)


def test_follow_path_passes_the_poses_a_path_was_planned_through_in_order(tmp_path: Path):
    path = tmp_path / "t.xml"
    path.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><PipelineSequence>'
                    '<RateController hz="1"><ComputePathThroughPoses goals="{goals}" path="{path}"/></RateController>'
                    '<FollowPath path="{path}"/></PipelineSequence></BehaviorTree></root>')
    building = load_building("default")
    kitchen, lounge = (Pose2D(*building.locations[n].centre, 0.0, "1") for n in ("l1_kitchen", "l1_113"))
    trace = run_tree(path, blackboard={"goals": [kitchen, lounge]}, start=Pose2D(23.0, 10.5, 0.0, "1"))
    assert trace.outcome == "succeeded"
    assert trace.blackboard("/path", 1)["via"] == [to_json(kitchen)]
    sent = [(e["x"], e["y"]) for _, e in trace.events("navigate")]
    assert sent == [(round(kitchen.x, 3), round(kitchen.y, 3)), (round(lounge.x, 3), round(lounge.y, 3))]
    assert [e["event"] for _, e in trace.events("nav")].count("arrived") == 2


def test_nav2s_tree_goes_to_yaml_and_back_to_xml_with_its_nodes_and_ports(tmp_path: Path):
    nav2 = Path(__file__).parents[1] / "trees" / "nav2" / "navigate_to_pose_w_replanning_and_recovery.xml"
    yaml_file, xml_file = tmp_path / "nav2.yaml", tmp_path / "back.xml"
    assert main(["convert", "--to", "yaml", str(nav2), "-o", str(yaml_file)]) == 0
    assert main(["convert", "--to", "xml", str(yaml_file), "-o", str(xml_file)]) == 0
    def nodes(path: Path) -> list:
        return [(n.path, n.kind, n.args) for n in load_tree(path).root.walk()]
    assert nodes(xml_file) == nodes(nav2) == nodes(yaml_file)
    assert '<RecoveryNode name="NavigateRecovery" number_of_retries="6">' in xml_file.read_text()


def test_goal_updated_succeeds_when_the_goal_changes_while_its_parent_runs():
    trace = run_tree("""
root:
  selector:
    memory: false
    children:
      - goal_updated:
      - sequence:
          children:
            - scripted: {statuses: [running, success]}
            - set: {value: 2, output: "{goal}"}
            - running:
""", blackboard={"goal": 1}, robot=False)
    assert trace.history("selector") == [R, R, S]
    assert trace.history("selector/goal_updated") == [F, F, S]  # noted on tick 1, the same on 2, changed on 3


def test_is_battery_low_compares_the_charge_as_nav2s_battery_state_gives_it():
    low = run_tree("root:\n  is_battery_low: {min_battery: 1.0}\n", ticks=1)  # full or not: at most all of it
    empty = run_tree("root:\n  is_battery_low: {min_battery: 0.0}\n", ticks=1)
    assert low.history("is_battery_low") == [S] and empty.history("is_battery_low") == [F]
    with pytest.raises(LoadError, match="not a voltage"):
        run_tree("root:\n  is_battery_low: {min_battery: 12.0, is_voltage: true}\n", ticks=1)
