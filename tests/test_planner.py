"""The ASP planner on the seed's Figure 4 example (tests/buildings/figure4.yaml): optimal plans,
mail passed on, rejected observations, monitoring a door that turns out closed, recharging."""

from pathlib import Path

import pytest

from app.run.runner import PLANNER_CONFLICTS
from world.facts import building_facts
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner, PlanningError

FIGURE4 = Path(__file__).parent / "buildings" / "figure4.yaml"


@pytest.fixture
def figure4():
    building = load_building(FIGURE4)
    knowledge = KnowledgeBase.from_building(building, "cor", unknown=("dan",))
    knowledge.item_at.add(("coffee", "lab1"))
    events = []
    return Planner(building, knowledge, emit=events.append, conflicts=PLANNER_CONFLICTS), events


def test_facts_come_from_the_building():
    facts = set(building_facts(load_building(FIGURE4)))
    assert {"door(d4)", "hasdoor(lab1,d4)", "hasdoor(cor,d4)", "object_in(charger,lab1)", "person(dan)"} <= facts
    assert "person_place(lab1)" in facts and not any(f.startswith("elevator_stop") for f in facts)


def test_shortest_and_cheapest_plans(figure4):
    planner, events = figure4
    assert planner.plan("loc(o1)").actions == ["approach(d1)", "gothrough(d1)"]
    assert planner.plan("loc(cor)").actions == []  # already there
    # Coffee is in the lab; the lab's west door d4 is nearer both the robot and alice.
    best = planner.plan("served(alice,coffee)", optimal=True)
    through = [a for a in best.actions if a.startswith("gothrough")]
    assert through == ["gothrough(d4)", "gothrough(d4)", "gothrough(d1)"]
    assert best.actions.index("gothrough(d4)") < best.actions.index("pickup(coffee)") < 4
    assert best.actions[-1] == "deliver(alice,coffee)" and len(best) == 8
    assert best.cost > 0
    shortest = planner.plan("served(alice,coffee)")
    assert len(shortest) == len(best) and planner.monitor(shortest.actions, "served(alice,coffee)")
    calls = [e for e in events if e["kind"] == "planner" and e.get("optimal")]
    assert calls[-1]["call"] == "plan" and calls[-1]["plan"] == best.actions and calls[-1]["horizon"] == 8
    assert all("ms" in e for e in calls)


def test_a_plan_is_called_optimal_only_when_that_is_proven(figure4):
    """Two horizons past the shortest bring nothing cheaper, yet a plan of 11 to 30 steps could still be:
    the cheapest step costs 2 s, and 10 steps of it (20 s) are under the plan's 69.8 s. So the plan is
    the best within 10 steps, and the trace says so; searched to the planner's whole horizon, it is proven."""
    planner, events = figure4
    best = planner.plan("served(alice,coffee)", optimal=True)
    assert (best.optimal, best.within, best.cost) == (False, 10, pytest.approx(69.8))
    assert events[-1]["cheapest"] == "within 10 steps"
    planner.plan("served(alice,coffee)")  # the shortest plan claims nothing about cost
    assert events[-1]["optimal"] is False and "cheapest" not in events[-1]
    whole = Planner(planner.building, planner.knowledge, max_horizon=10, emit=events.append,
                    conflicts=PLANNER_CONFLICTS)
    proven = whole.plan("served(alice,coffee)", optimal=True)
    assert (proven.optimal, proven.within, proven.actions) == (True, 10, best.actions)
    assert events[-1]["cheapest"] == "proven"
    # Nothing to do costs nothing: no plan can be cheaper, whatever the horizon.
    here = planner.plan("loc(cor)", optimal=True)
    assert here.optimal and here.cost == 0 and here.actions == []


def test_no_plan_within_the_horizon_is_clear(figure4):
    planner, _ = figure4
    planner.max_horizon = 1
    plan = planner.plan("loc(o1)")
    assert not plan.found and plan.reason == "no plan within 1 steps"
    planner.knowledge.locked.add("d1")
    planner.knowledge.state.discard("open(d1)")
    planner.max_horizon = 12
    assert planner.plan("loc(o1)").reason == "no plan within 12 steps"


def test_mail_passed_on_means_dan_is_never_visited(figure4):
    planner, _ = figure4
    planner.knowledge.passto.add(("dan", "alice"))
    everyone = [f"mailcollected({p})" for p in ("alice", "bob", "carol", "dan")]
    plan = planner.plan(everyone, optimal=True)
    assert plan.found, plan.reason
    assert {"collectmail(alice)", "collectmail(bob)", "collectmail(carol)"} <= set(plan.actions)
    assert not any("dan" in a for a in plan.actions)
    assert not any(a.endswith("(d4)") or a.endswith("(d5)") for a in plan.actions)  # the lab is not visited
    planner.update(["mailcollected(alice)"])
    assert "mailcollected(dan)" in planner.state()  # collected with alice's
    # Without the pass, dan must be found first: searched for in a room, or asked about.
    planner.knowledge.passto.clear()
    planner.knowledge.state -= {"mailcollected(alice)", "mailcollected(dan)"}
    plan = planner.plan(everyone, optimal=True)
    assert any(a.startswith("searchroom(dan,") or a.startswith("askploc(") for a in plan.actions)


def test_observations_that_put_the_robot_in_two_rooms_are_rejected(figure4):
    planner, events = figure4
    before = set(planner.knowledge.state)
    rejected = planner.update(["loc(o1)", "loc(o2)"])
    assert not rejected.accepted and "inconsistent" in rejected.reason
    assert planner.knowledge.state == before  # nothing taken in
    moved = planner.update(["loc(o2)", "-open(d3)"])
    assert moved.accepted
    assert "loc(o2)" in planner.knowledge.state and "loc(cor)" not in planner.knowledge.state
    assert "open(d3)" not in planner.knowledge.state and "open(d1)" in planner.knowledge.state
    assert [e["accepted"] for e in events if e.get("call") == "update"] == [False, True]
    with pytest.raises(PlanningError, match="unknown fluent 'lco'.*loc"):
        planner.update(["lco(o1)"])


def test_a_door_found_closed_invalidates_the_plan_and_the_replan_takes_the_other(figure4):
    planner, _ = figure4
    plan = planner.plan("loc(lab1)", optimal=True)
    assert plan.actions == ["approach(d4)", "gothrough(d4)"]
    # The robot approaches d4 and sees it closed.
    assert planner.update(["facing(d4)", "-open(d4)"]).accepted
    assert not planner.monitor(plan.actions[1:], "loc(lab1)")
    replan = planner.plan("loc(lab1)", optimal=True)
    assert replan.actions == ["approach(d5)", "gothrough(d5)"]  # cheaper than asking for d4 to be opened
    planner.knowledge.locked.add("d5")
    planner.update(["-open(d5)"])
    assert planner.plan("loc(lab1)", optimal=True).actions == ["opendoor(d4)", "gothrough(d4)"]


def test_a_low_battery_means_recharging_before_the_task_goes_on(figure4):
    planner, _ = figure4
    planner.update(["battery(3)"])  # three moves left: just enough to reach the charger
    plan = planner.plan("served(alice,coffee)", optimal=True)
    assert plan.found, plan.reason
    assert "recharge" in plan.actions
    charge = plan.actions.index("recharge")
    assert plan.actions[charge - 1] == "goto(charger)"
    assert charge < plan.actions.index("deliver(alice,coffee)")
    full = planner.plan("battery(100)")
    assert full.actions[-2:] == ["goto(charger)", "recharge"]


def test_all_plans_within_a_bound_leave_out_padded_copies(figure4):
    planner, events = figure4
    plans = planner.all_plans("loc(lab1)", bound=2.0)
    routes = [p.actions for p in plans]
    assert routes[0] == ["approach(d4)", "gothrough(d4)"]
    assert ["approach(d5)", "gothrough(d5)"] in routes
    # visiting d5 on the way to d4 is a plan too, but it only adds an action to a plan: left out
    assert ["approach(d5)", "approach(d4)", "gothrough(d4)"] not in routes
    assert all(p.cost <= 2.0 * plans[0].cost + 1e-9 for p in plans)
    assert any(e.get("call") == "all_plans" for e in events)


def test_an_elevator_door_found_open_is_still_called_before_the_ride():
    # Another robot just left the cab: its door is held open when this one arrives facing it.
    building = load_building("default")
    knowledge = KnowledgeBase.from_building(building, "l2_cor")
    knowledge.state |= {"facing(d2_elev_east)", "open(d2_elev_east)"}
    plan = Planner(building, knowledge, conflicts=PLANNER_CONFLICTS).plan("loc(l1_cor)")
    assert plan.actions[:3] == ["callelevator(elev_east,down)", "gothrough(d2_elev_east)", "changefloor(l1_elev_east)"]


@pytest.mark.data("utexas_gdc")
def test_an_elevator_out_of_service_means_the_other_elevator_or_no_plan():
    from tests.conftest import data_set

    building = load_building(str(data_set("utexas_gdc") / "maps" / "simulation" / "multimap" / "combined.yaml"))
    knowledge = KnowledgeBase.from_building(building, "l3_414b")
    planner = Planner(building, knowledge, conflicts=PLANNER_CONFLICTS)
    first = planner.plan("loc(l2_302)").actions  # a shortest plan: by either elevator (10 steps both ways)
    used, other = ("elev_east", "elev_west") if "callelevator(elev_east,down)" in first else ("elev_west", "elev_east")
    assert f"callelevator({used},down)" in first
    knowledge.state.add(f"out_of_service({used})")
    around = planner.plan("loc(l2_302)").actions
    assert f"callelevator({other},down)" in around and not any(used in a for a in around)
    knowledge.state.add(f"out_of_service({other})")
    assert planner.plan("loc(l2_302)").reason == "no plan within 30 steps"
