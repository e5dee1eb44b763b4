"""Planning as tree nodes, run headless in the simulation on the seed's Figure 4 building:
plan -> execute_plan with monitoring and replanning, any_plan, and the checks made at load time."""

from pathlib import Path

import pytest

from app.run.mission import load_mission
from app.run.runner import Runner
from app.testing import run_mission, run_tree
from world.diagnostics import LoadError

HERE = Path(__file__).parent
MISSIONS = HERE / "missions"
FIGURE4 = str(HERE / "buildings" / "figure4.yaml")
EXECUTE = "plan_and_execute/sequence/execute_plan"


def actions(trace, event="done"):
    return [(tick, e["action"]) for tick, e in trace.events("action") if e["event"] == event]


@pytest.fixture(scope="module")
def mail():
    return run_mission(MISSIONS / "figure4_mail.yaml")


def test_mail_mission_executes_the_optimal_plan_action_by_action(mail):
    trace = mail.trace
    assert mail.outcome == "succeeded" and trace.outcome == "succeeded"
    (plan,) = trace.plans()
    assert plan[-1] == "collectmail(alice)" and "collectmail(carol)" in plan
    assert [a for _, a in actions(trace)] == plan  # nothing failed, nothing replanned
    assert not any("dan" in a for a in plan)
    # Each action starts on the tick the one before it finished; the executor runs until the last.
    starts, dones = actions(trace, "start"), actions(trace)
    assert starts[0][0] == 1 and [t for t, _ in starts[1:]] == [t for t, _ in dones[:-1]]
    done_at = trace.first_tick(path=EXECUTE, status="SUCCESS")
    assert done_at == dones[-1][0] and trace.status(EXECUTE, done_at - 1) == "RUNNING"
    # After each action the knowledge base took in its effects, and the rest of the plan was checked.
    progress = [e for _, e in trace.events("planner") if e["call"] == "progress"]
    assert [e["action"] for e in progress] == plan
    assert all(e["by"] == e["action"] for e in progress)
    assert {"mailcollected(carol)"} <= {f for _, e in trace.events("observe") for f in e["fluents"]}
    # Wall-clock planner times stay out of the trace, so it is the same on every run.
    assert not any("ms" in e for _, e in trace.events("planner"))


def test_same_mission_same_seed_same_trace(mail):
    again = run_mission(MISSIONS / "figure4_mail.yaml")
    assert again.trace.records == mail.trace.records


def test_a_door_found_closed_is_replanned_through_the_other():
    result = run_mission(MISSIONS / "figure4_closed_door.yaml")
    trace = result.trace
    assert result.outcome == "succeeded"
    first, second = trace.plans()
    assert first == ["approach(d4)", "gothrough(d4)", "goto(charger)"]
    assert second == ["approach(d5)", "gothrough(d5)", "goto(charger)"]
    observed = [(t, f) for t, e in trace.events("observe") for f in e["fluents"]]
    closed_at = next(t for t, f in observed if f == "-open(d4)")
    (replan_tick, replan), = trace.events("replan")
    assert replan_tick == closed_at and "approach(d4)" in replan["reason"]
    assert [a for _, a in actions(trace)] == ["approach(d4)", "approach(d5)", "gothrough(d5)", "goto(charger)"]
    assert not any(e.get("door") == "d4" for _, e in trace.events("world"))  # nobody opened d4


def test_a_low_battery_means_recharging_first():
    result = run_mission(MISSIONS / "figure4_low_battery.yaml")
    done = [a for _, a in actions(result.trace)]
    assert result.outcome == "succeeded"
    assert done.index("goto(charger)") < done.index("recharge") < done.index("collectmail(carol)")
    assert done[-1] == "collectmail(alice)"
    (charged_at, charged), = [(t, e) for t, e in result.trace.events("charged")]
    assert charged["level"] >= 99.0
    readings = [(t, e["observations"][-1]) for t, e in result.trace.events("planner") if e["call"] == "progress"]
    assert all(r.startswith("battery(") for _, r in readings)  # the battery is read after every action
    assert [r for t, r in readings if t < charged_at][0] == "battery(3)"
    assert [r for t, r in readings if t >= charged_at][0] in ("battery(99)", "battery(100)")


def test_any_plan_picks_among_the_shortest_plans_by_the_seed():
    tree = """
root:
  sequence:
    children:
      - any_plan: {goal: "loc(lab1)", plan: "{plan}"}
"""
    start = {"x": 12.0, "y": 1.5}
    from hal.interfaces import Pose2D

    chosen = set()
    for seed in range(6):
        trace = run_tree(tree, building=FIGURE4, seed=seed, start=Pose2D(**start, floor="1"))
        (_, event), = trace.events("chosen")
        assert event["among"] == 2
        chosen.add(tuple(event["plan"]))
        assert trace.blackboard("/plan", 1) == event["plan"]
    assert chosen == {("approach(d4)", "gothrough(d4)"), ("approach(d5)", "gothrough(d5)")}


def test_an_action_the_tree_maps_wrongly_fails_with_the_reason():
    tree = """
root:
  execute_plan: {goal: "loc(o2)", actions: {approach: approach_door}, max_failures: 1}
"""
    from hal.interfaces import Pose2D

    trace = run_tree(tree, building=FIGURE4, start=Pose2D(4.0, 1.5, 0.0, "1"))
    (_, gave_up), = trace.events("gave_up")
    assert "approach(d2) has 1 arguments but actions maps 0 ports" in gave_up["reason"]
    assert trace.outcome == "failed"


@pytest.mark.parametrize("text, message", [
    ('goal: "sreved(alice,coffee)"', "unknown fluent 'sreved' (did you mean 'served'?)"),
    ("actions: {approach: aproach_door door}", "unknown skill 'aproach_door' (did you mean 'approach_door'"),
    ("actions: {approach: approach_door dor}", "skill approach_door has no input port 'dor'"),
])
def test_goals_and_action_maps_are_checked_when_the_tree_loads(tmp_path, text, message):
    tree = tmp_path / "t.yaml"
    goal = "" if text.startswith("goal") else 'goal: "loc(o1)", '
    tree.write_text(f"root:\n  execute_plan: {{{goal}{text}}}\n")
    (tmp_path / "m.yaml").write_text(f"building: {FIGURE4}\ntree: t.yaml\n")
    with pytest.raises(LoadError) as error:
        load_mission(tmp_path / "m.yaml")
    assert message in str(error.value) and "t.yaml:2" in str(error.value)


def test_knowledge_and_world_sections_are_checked_against_the_building(tmp_path):
    (tmp_path / "m.yaml").write_text(
        f"building: {FIGURE4}\ntree: {HERE.parent / 'trees' / 'plan_and_execute.yaml'}\n"
        "params: {goal: loc(o1)}\nknowledge:\n  unknown: [dna]\n  battery: 140\nworld:\n  closed: [d9]\n")
    with pytest.raises(LoadError) as error:
        load_mission(tmp_path / "m.yaml")
    text = str(error.value)
    assert "m.yaml:5" in text and "figure4 has no person 'dna' (did you mean 'dan'?)" in text
    assert "m.yaml:6" in text and "battery must be a percentage" in text
    assert "m.yaml:8" in text and "figure4 has no door 'd9'" in text and "doors: d1, d2, d3, d4, d5" in text


def test_the_knowledge_base_starts_where_the_robot_does_with_what_it_was_told():
    runner = Runner(load_mission(MISSIONS / "figure4_low_battery.yaml"), trace=False)
    kb = runner.context.knowledge
    assert kb.location() == "cor" and kb.battery() == 3 and kb.where_is("dan") == "lab1"
    runner.backend.close()


def test_a_goal_that_names_nobody_fails_with_the_nearest_name():
    result = run_mission(MISSIONS / "figure4_mail.yaml", overrides={"goal": "mailcollected(bobb)"})
    assert result.outcome == "failed" and result.ticks == 1
    assert result.reason == "tree failed: the goal names 'bobb', which is nothing in figure4 (did you mean 'bob'?)"


def test_planner_wall_times_go_into_the_trace_only_when_asked():
    runner = Runner(load_mission(MISSIONS / "figure4_closed_door.yaml"), timings=True)
    runner.tick()
    calls = [e for _, e in runner.result().trace.events("planner")]
    assert calls and all(e["ms"] >= 0 for e in calls)
    runner.backend.close()


def test_where_someone_who_walks_about_was_not_fades_on_their_route_and_elsewhere_holds():
    from world.knowledge import FADE, KnowledgeBase
    from world.loader import load_building

    kb = KnowledgeBase.from_building(load_building(str(Path(__file__).parents[1] / "world" / "buildings"
                                                       / "default.yaml")), "l1_lab")
    assert kb.moving == {"dan": {"l2_cor", "l2_lab", "l2_210"}}  # the one with a route
    kb.rule_out("dan", "l2_210", now=10.0)
    kb.rule_out("alice", "l1_110", now=10.0)
    assert kb.fade(10.0 + FADE - 1.0) == []
    assert "notinside(dan,l2_210)" in kb.facts()
    assert kb.fade(10.0 + FADE) == [("dan", "l2_210")]
    assert kb.notinside == {("alice", "l1_110")} and kb.ruled_out_at == {}
    assert kb.fade(1e6) == []  # alice sits in her office: the robot does not look there again
    kb.notinside.add(("dan", "l2_lab"))  # from a journal: no time, so it fades from now on
    assert kb.fade(500.0) == [] and kb.fade(500.0 + FADE) == [("dan", "l2_lab")]
    kb.rule_out("dan", "l2_201", now=1000.0)  # off his route: it holds
    assert kb.fade(1e6) == [] and ("dan", "l2_201") in kb.notinside


def test_someone_who_walks_a_route_is_looked_for_on_it_and_off_it_only_once_it_is_all_ruled_out():
    from app.run.runner import PLANNER_CONFLICTS
    from world.knowledge import KnowledgeBase
    from world.loader import load_building
    from world.planner import Planner

    building = load_building("default")
    kb = KnowledgeBase.from_building(building, "l2_kitchen", unknown=("dan",))
    kb.state.add("holding(coffee)")
    kb.items |= set(building.items)

    def places():
        plan = Planner(building, kb, conflicts=PLANNER_CONFLICTS).plan("served(dan,coffee)", optimal=True)
        assert plan.found, plan.reason
        # where the plan looks for dan, or where it takes an answer to be (where it hands over)
        looked = [a[len("searchroom(dan,"):-1] for a in plan.actions if a.startswith("searchroom(dan,")]
        return looked, plan.states[-1]

    route = {"l2_cor", "l2_lab", "l2_210"}
    for place in sorted(route):  # the kitchen, where the robot is, is off dan's route: not looked in while any is open
        looked, end = places()
        assert looked == [] or set(looked) <= route
        assert any(f"inside(dan,{p})" in end for p in route)
        kb.rule_out("dan", place, now=0.0)
    looked, end = places()  # all of it ruled out: he may have left it, the nearest room first
    assert looked == ["l2_kitchen"] and "inside(dan,l2_kitchen)" in end
