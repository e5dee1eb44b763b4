"""Every location is a place to go: the planner's `enter` drives into any location joined to the
robot's without a door (GDC floor 3's kitchen l3_520, its pods and lounges have no door of their own),
to the location's most central cell the robot's navigation can reach (world/arrival.py)."""

from pathlib import Path

import pytest

from app.run.mission import load_mission
from app.run.robots import with_people
from app.run.runner import PLANNER_CONFLICTS, Runner
from tests.conftest import data_set
from world.facts import term
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner

ROOT = Path(__file__).parents[1]
MISSIONS = Path(__file__).parent / "missions"
GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"
needs_data = pytest.mark.data("utexas_gdc")
START = "l3_500"
TEN = ["l3_520", "l3_514", "l3_518", "l3_436", "l3_434", "l3_424", "l3_408", "l3_410", "l3_406", "l3_504"]


def plans_to_every_location(building, start: str) -> dict[str, list[str]]:
    planner = Planner(building, KnowledgeBase.from_building(building, start), conflicts=PLANNER_CONFLICTS)
    plans = {}
    for name in building.locations:
        plan = planner.plan(f"loc({term(name)})")
        assert plan.found, f"loc({name}) from {start}: {plan.reason}"
        plans[name] = plan.actions
    return plans


@needs_data
def test_from_one_start_a_plan_reaches_each_of_the_sixty_locations_of_gdc_3():
    building = load_building(GDC3)
    doorless = {name for name in building.locations if not building.doors_of(name)}
    assert len(building.locations) == 60 and {"l3_520", "l3_250", "l3_406", "l3_408"} <= doorless
    plans = plans_to_every_location(building, START)
    assert plans["l3_520"] == ["enter(l3_520)"]  # the kitchen, across the corridor it opens onto
    # l3_250 is joined only to l3_300 and l3_303, beyond a door of l3_500's group: through it, then in
    assert plans["l3_250"][-1] == "enter(l3_250)" and any(a.startswith("gothrough(") for a in plans["l3_250"])
    # a location with no door of its own is only ever arrived in by enter
    assert all(plans[name][-1].startswith("enter(") for name in doorless if name != START)


def test_every_location_of_the_default_building_has_a_plan():
    building = load_building("default")
    plans = plans_to_every_location(building, "l1_lab")
    assert len(plans) == 24 and plans["l1_lab"] == []


@needs_data
def test_a_delivery_to_the_kitchen_fetches_from_a_pod_and_walks_in():
    building = with_people(load_building(GDC3), {"alice": "l3_520"})
    knowledge = KnowledgeBase.from_building(building, START)
    knowledge.item_at.add(("coffee", "l3_506"))
    plan = Planner(building, knowledge, conflicts=PLANNER_CONFLICTS).plan("served(alice,coffee)", optimal=True)
    assert plan.actions == ["enter(l3_506)", "pickup(coffee)", "enter(l3_520)", "deliver(alice,coffee)"]


@needs_data
def test_a_delivery_to_someone_in_the_kitchen_walks_in_beside_her_and_hands_it_over():
    """alice stands at the kitchen's centre, where enter drives to: the navigation finds that spot taken,
    and the robot goes to another spot of the kitchen, a metre or more from it."""
    mission = load_mission(ROOT / "missions" / "delivery.yaml", {"person": "alice", "item": "coffee"}, str(GDC3), 0,
                           people=["alice@l3_520"], start="l3_414b")
    runner = Runner(mission)
    result = runner.run()
    assert result.outcome == "succeeded", result.reason
    done = [e["action"] for _, e in result.trace.events("action") if e["event"] == "done"]
    assert done[-2:] == ["enter(l3_520)", "deliver(alice,coffee)"]
    (_, taken), = result.trace.events("spot_taken")
    building, kitchen = runner.context.building, runner.context.building.locations["l3_520"]
    assert taken["at"] == [round(v, 3) for v in kitchen.centre]
    truth = runner.backend.world.robot_poses["bwibot"]
    assert building.location_at(truth.x, truth.y, truth.floor) == "l3_520"


@pytest.fixture(scope="module")
def ten_locations():
    """One run that visits ten locations of GDC 3 in turn (nine without a door), each by a plan, with the
    robot's true pose at each moment it observes where it arrived."""
    runner = Runner(load_mission(MISSIONS / "gdc3_ten_locations.yaml"))
    world, arrived = runner.backend.world, []

    def note(event: dict) -> None:
        for fluent in event.get("fluents", ()) if event.get("kind") == "observe" else ():
            if fluent.startswith("loc("):
                arrived.append((fluent[4:-1], world.robot_poses["bwibot"]))

    runner.watch(note)
    return runner, runner.run(), arrived


@needs_data
def test_ten_locations_are_driven_to_in_turn_and_the_robot_is_inside_each(ten_locations):
    runner, result, arrived = ten_locations
    building = runner.context.building
    assert result.outcome == "succeeded", result.reason
    assert [place for place, _ in arrived] == TEN
    for place, pose in arrived:
        assert building.location_at(pose.x, pose.y, pose.floor) == place, (place, pose)
    assert result.trace.plans() == [[f"enter({place})"] for place in TEN]  # all in l3_500's open group
    # each enter taken in by its effects (what it observed agreed with what the planner expected)
    progress = [e for _, e in result.trace.events("planner") if e["call"] == "progress"]
    assert len(progress) == 10 and all(e["by"] == e["action"] and e["accepted"] for e in progress)


@needs_data
def test_the_planner_is_told_which_locations_the_navigation_reaches_no_part_of(ten_locations):
    runner, _, _ = ten_locations
    planner, building = runner.context.planner, runner.context.building
    navigator = runner.robots[0].navigator
    # GDC 3's real map leaves these rooms no way in at the robot's width (l3_426 and l3_428 are walled off)
    assert {"l3_412", "l3_426", "l3_428", "l3_710"} <= set(planner.unreachable)
    assert not planner.monitor(["enter(l3_426)"], "loc(l3_426)") and planner.monitor(["enter(l3_520)"], "loc(l3_520)")
    horizon, planner.max_horizon = planner.max_horizon, 4
    assert planner.plan("loc(l3_426)").reason == \
        "no plan within 4 steps (l3_426: the robot's navigation can reach no part of it)"
    planner.max_horizon = horizon
    for name, point in planner.arrivals.items():
        assert building.locations[name].kind != "elevator"
        if point is not None:  # the most central cell it can reach, inside the location
            assert navigator.can_reach(building.locations[name].floor, *point)
            assert building.location_at(*point, building.locations[name].floor) == name
    for name, loc in building.locations.items():  # the rest: their centre, a free cell inside them
        assert building.location_at(*loc.centre, loc.floor) == name
        assert building.floors[loc.floor].grid.is_free(*loc.centre)
        if name not in planner.arrivals and loc.kind != "elevator":
            assert navigator.can_reach(loc.floor, *loc.centre)
