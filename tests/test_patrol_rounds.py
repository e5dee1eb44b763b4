"""A patrol's round (world/travel.py, world/route.py, world/rounds.py, skills/patrol.py): the places it
cannot stop at are named with the reason and make it partial; the stops are ordered into the shortest
round by the planner's own costs, the same round every time; a floor whose corridors touch is
patrolled along them, without asking anyone to open a door."""

import math
import os
import random
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from app.run.mission import load_mission
from app.run.runner import PLANNER_CONFLICTS, Runner
from tests.conftest import data_set
from world.facts import atom, term
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner
from world.rounds import every_door, plan_round
from world.route import (
    Problem,
    best_sides,
    brute_force,
    nearest_neighbour,
    nearest_neighbour_two_opt,
    or_tools,
    shortest_round,
    tour_cost,
    two_opt,
)
from world.travel import place_nodes, robot_node, travel_graph

ROOT = Path(__file__).parents[1]
ISLAND = ROOT / "tests" / "buildings" / "island.yaml"
GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"
D3_710A3 = [("d3_710a3", "l3_710"), ("d3_710a3", "l3_710a")]  # both its sides too narrow for the robot


def random_problem(rng: random.Random, stops: int, end: str) -> Problem:
    """Stops of one or two nodes (a door's sides) at random places; asymmetric costs, like the planner's."""
    points = [(rng.uniform(0, 50), rng.uniform(0, 50))]
    groups = []
    for _ in range(stops):
        x, y = rng.uniform(0, 50), rng.uniform(0, 50)
        groups.append([])
        for _ in range(rng.choice([1, 2])):
            points.append((x + rng.uniform(-3, 3), y + rng.uniform(-3, 3)))
            groups[-1].append(len(points) - 1)
    if end == "fixed":
        points.append((rng.uniform(0, 50), rng.uniform(0, 50)))
    cost = [[int(10 * math.dist(a, b)) + (20 if i != j else 0) + (7 if i < j else 0)
             for j, b in enumerate(points)] for i, a in enumerate(points)]
    return Problem(cost, groups, 0, {"open": None, "closed": 0, "fixed": len(points) - 1}[end])


# -- the route solver -------------------------------------------------------------------------------

def test_on_small_problems_the_round_is_the_best_of_every_order_and_side():
    rng = random.Random(3)
    baseline_short = 0
    for n in range(28):
        problem = random_problem(rng, 1 + n % 7, ("open", "closed", "fixed")[n % 3])
        best = brute_force(problem)
        chosen = or_tools(problem, solutions=100)
        assert chosen.cost == best.cost == tour_cost(problem, chosen.nodes) == shortest_round(problem).cost
        assert sorted(chosen.stops) == list(range(len(problem.groups)))
        assert all(v in problem.groups[s] for s, v in zip(chosen.stops, chosen.nodes))
        baseline = nearest_neighbour_two_opt(problem)
        assert best.cost <= baseline.cost <= nearest_neighbour(problem).cost
        baseline_short += baseline.cost > best.cost
    assert baseline_short > 0  # nearest neighbour + 2-opt misses the best round now and then; OR-Tools did not


def test_or_tools_is_never_worse_than_the_baseline_and_better_on_larger_rounds():
    rng = random.Random(5)
    gains = []
    for n in range(3):
        problem = random_problem(rng, 15, ("open", "closed")[n % 2])
        baseline, routed = nearest_neighbour_two_opt(problem), or_tools(problem, solutions=200)
        assert routed.cost <= baseline.cost
        gains.append(baseline.cost - routed.cost)
    assert max(gains) > 0


def test_the_same_problem_gives_the_same_round():
    problem = random_problem(random.Random(8), 15, "closed")
    first, again = or_tools(problem, solutions=200), or_tools(problem, solutions=200)
    assert (first.stops, first.nodes, first.cost) == (again.stops, again.nodes, again.cost)


ROUND_OF_THE_DEFAULT_BUILDING = """
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.rounds import every_door, plan_round
building = load_building("default")
made = plan_round(building, KnowledgeBase.from_building(building, "l1_cor"), every_door(building), closed=True)
print(made.solver, made.planned_seconds, made.stops)
"""


def test_the_round_of_every_door_is_the_same_in_two_processes():
    runs = [subprocess.Popen([sys.executable, "-c", ROUND_OF_THE_DEFAULT_BUILDING], stdout=subprocess.PIPE,
                             text=True, cwd=ROOT, env={**os.environ, "PYTHONHASHSEED": seed}) for seed in ("1", "2")]
    outputs = [run.communicate(timeout=300)[0] for run in runs]
    assert outputs[0] == outputs[1] and outputs[0].startswith("OR-Tools ")


def test_two_opt_and_the_sides_of_each_door():
    # 0 start; a stop of two sides (1: near, 2: far); a stop of one node (3); the order 3, then the door
    near, far = 10, 40
    cost = [[0, near, far, 50], [near, 0, 5, 30], [far, 5, 0, 60], [50, 30, 60, 0]]
    problem = Problem(cost, [[1, 2], [3]], 0)
    assert best_sides(problem, [0, 1]) == ([1, 3], near + 30)
    assert best_sides(problem, [1, 0]) == ([3, 1], 50 + 30)
    assert two_opt(problem, nearest_neighbour(problem)).cost == near + 30
    with pytest.raises(ValueError):
        Problem(cost, [[1, 2], [2, 3]], 0)  # a node for two stops


# -- the graph of the planner's costs ---------------------------------------------------------------------

def test_the_graph_costs_what_the_planner_plans():
    building = load_building(ISLAND)
    knowledge = KnowledgeBase.from_building(building, "b")
    graph = travel_graph(building, (), knowledge)
    away = graph.distances(robot_node(building, knowledge))
    planner = Planner(building, knowledge, timings=False, conflicts=PLANNER_CONFLICTS)
    for door in ("da", "db"):
        plan = planner.plan(atom("facing", term(door)), optimal=True)
        assert plan.found and min(away[n][0] for n in place_nodes(building, graph, door)) == round(plan.cost * 10)
    knowledge.state.discard(atom("open", term("db")))  # believed closed: opendoor on the way in
    inside = atom("loc", term("cor"))
    plan = Planner(building, knowledge, timings=False, conflicts=PLANNER_CONFLICTS).plan(inside, optimal=True)
    away = travel_graph(building, (), knowledge).distances(robot_node(building, knowledge))
    assert "opendoor(db)" in plan.actions
    assert min(away[n][0] for n in place_nodes(building, graph, "cor") if n in away) == round(plan.cost * 10)


def test_a_place_behind_door_sides_the_robot_cannot_reach_is_left_out_saying_which():
    building = load_building(ISLAND)
    knowledge = KnowledgeBase.from_building(building, "cor")
    plan = plan_round(building, knowledge, ["db", "a", "dc"], out_of_reach=[("da", "a")])
    assert plan.stops == ["db"]
    assert [(x.place, x.reason) for x in plan.left_out] == [
        ("a", "every way there passes a door side the robot cannot drive to (da into a)"),
        ("dc", "not reachable from cor: no door, corridor or elevator joins them")]


# -- patrols in simulation --------------------------------------------------------------------------------

def patrol(building: Path, start: str, **params):
    mission = load_mission(ROOT / "missions" / "patrol.yaml", params, str(building), 0, start=start)
    runner = Runner(mission)
    return runner, runner.run()


@pytest.fixture(scope="module")
def island_patrol():
    return patrol(ISLAND, "cor")


def test_a_patrol_names_the_doors_of_an_island_and_ends_partial(island_patrol):
    runner, result = island_patrol
    why = "not reachable from cor: no door, corridor or elevator joins them"
    assert result.outcome == "partial" and result.reason == f"left out 1 of the 3 doors asked for: dc ({why})"
    (_, started), = result.trace.events("patrol")
    assert started["left_out"] == [["dc", why]] and sorted(started["targets"]) == ["da", "db"]
    (_, done), = result.trace.events("patrol_done")
    assert (done["asked"], done["reached"], done["visits"], done["left_out"]) == (3, 2, 2, [["dc", why]])
    assert done["planned_m"] > 0 and abs(done["driven_m"] - runner.summary.distance) < 0.05
    assert f"left out 1 of the 3 asked for: dc ({why})" in runner.summary.patrolled


def test_with_reachable_only_it_succeeds_still_naming_them_and_goes_back_to_the_charger():
    runner, result = patrol(ISLAND, "cor", reachable_only=True, return_to="charger")
    assert result.outcome == "succeeded", result.reason
    (_, done), = result.trace.events("patrol_done")
    assert done["left_out"][0][0] == "dc" and done["returned_to"] == "charger"
    actions = [e["action"] for _, e in result.trace.events("action") if e["event"] == "done"]
    assert actions[-1] == "goto(charger)"
    assert "left out 1 of the 3 asked for: dc" in runner.summary.patrolled


PX = 0.1  # metres per pixel of the floor below
CORRIDORS = {"ca": (1, 1, 11, 4), "cb": (11, 1, 21, 4), "cc": (21, 1, 31, 4)}  # touching: BWI joins them
ROOMS = {"r1": (1, 4.2, 5, 9), "rab": (5.2, 4.2, 17, 9), "r3": (17.2, 4.2, 25, 9), "r4": (25.2, 4.2, 31, 9)}
DOORS = {"d1": ("r1", "ca", 3.0), "dab_a": ("rab", "ca", 8.0), "dab_b": ("rab", "cb", 14.0),
         "d3": ("r3", "cb", 19.0), "d4": ("r4", "cc", 28.0)}


def bwi_floor(folder: Path) -> Path:
    """A BWI map folder with no connectivity.yaml: three corridors in a row whose polygons touch, and four
    rooms along them behind doors (one room, rab, opens on two corridors)."""
    height, width = 10.0, 32.0
    occupancy = np.zeros((round(height / PX), round(width / PX)), np.uint8)
    labels = np.full(occupancy.shape, 255, np.uint8)

    def pixel(x: float, y: float) -> list[int]:
        return [round(x / PX), round((height - y) / PX)]

    polygons = []
    for value, (x0, y0, x1, y1) in enumerate([*CORRIDORS.values(), *ROOMS.values()]):
        polygons.append([v for corner in (pixel(x0, y0), pixel(x1, y0), pixel(x1, y1), pixel(x0, y1)) for v in corner])
        (c0, r1), (c1, r0) = pixel(x0, y0), pixel(x1, y1)
        occupancy[r0:r1, c0:c1], labels[r0:r1, c0:c1] = 254, value
    doors = []
    for name, (room, corridor, x) in DOORS.items():
        (c0, r1), (c1, r0) = pixel(x - 0.5, 4.0), pixel(x + 0.5, 4.2)
        occupancy[r0:r1, c0:c1] = 254
        doors.append({"name": name, "door_corner_pt_1": [x - 0.5, 4.1], "door_corner_pt_2": [x + 0.5, 4.1],
                      "approach": [{"from": corridor, "point": [x, 3.3, math.pi / 2]},
                                   {"from": room, "point": [x, 4.9, -math.pi / 2]}]})
    folder.mkdir()
    cv2.imwrite(str(folder / "floor.pgm"), occupancy)
    cv2.imwrite(str(folder / "locations.pgm"), labels)
    (folder / "floor.yaml").write_text(f"image: floor.pgm\nresolution: {PX}\norigin: [0.0, 0.0, 0.0]\n"
                                       "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (folder / "locations.yaml").write_text(yaml.safe_dump({"data": "locations.pgm", "locations": [*CORRIDORS, *ROOMS],
                                                           "polygons": polygons}))
    (folder / "doors.yaml").write_text(yaml.safe_dump(doors))
    return folder / "floor.yaml"


def test_a_floor_joined_by_open_corridors_is_patrolled_along_them_without_asking_anyone(tmp_path):
    floor = bwi_floor(tmp_path / "corridors")
    assert load_building(floor).open_group("ca") == {"ca", "cb", "cc"}  # derived: the file is not there
    mission = tmp_path / "corridors.yaml"
    closed = list(DOORS)  # every door shut, and known to be: only the corridors join the floor
    mission.write_text(yaml.safe_dump({"mission": "corridors", "building": str(floor),
                                       "tree": str(ROOT / "trees" / "patrol.yaml"), "knowledge": {"closed": closed},
                                       "world": {"closed": closed}, "limits": {"seconds": 900}}))
    runner = Runner(load_mission(mission, start="ca"))
    result = runner.run()
    assert result.outcome == "succeeded", result.reason
    (_, done), = result.trace.events("patrol_done")
    assert done["reached"] == done["asked"] == len(DOORS) and not done.get("left_out")
    actions = [e["action"] for _, e in result.trace.events("action") if e["event"] == "done"]
    assert actions == [f"approach({d})" for d in DOORS]  # the corridor, west to east: nothing else
    assert runner.summary.questions == 0


# -- GDC floor 3 -----------------------------------------------------------------------------------------

@pytest.mark.data("utexas_gdc")
def test_on_gdc_3_the_round_is_far_shorter_than_the_maps_order_and_the_same_every_time():
    building = load_building(GDC3)
    knowledge = KnowledgeBase.from_building(building, "l3_400")
    doors = every_door(building)
    routed = plan_round(building, knowledge, doors, D3_710A3)
    listed = plan_round(building, knowledge, doors, D3_710A3, order="listed")
    assert [(x.place, x.reason) for x in routed.left_out] == [("d3_710a3", "no side the robot can drive to")]
    assert sorted(routed.stops) == sorted(listed.stops) and len(routed.stops) == len(doors) - 1
    assert routed.planned_metres < 0.5 * listed.planned_metres and routed.solver == "OR-Tools"
    assert plan_round(building, knowledge, doors, D3_710A3).stops == routed.stops
