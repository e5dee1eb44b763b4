"""Guiding a visitor (issue 45): the planner's choice of robots (app.fleet.guidance), a visit tick by
tick on GDC floor 3 (app.fleet.guided_visit: a wrong turn re-planned and re-guided, an escort), the
robot's `guide` mission headless from its YAML, and bench/guidance.py's figures from the seed."""

import importlib.util
import random

import pytest

from app.fleet.guidance import WEIGHT, Robot, plan
from app.fleet.guided_visit import GuidedVisit, GuideRobot
from app.testing import run_mission
from hal.sim.humans.visitors import Traits, Visitor, entrance
from tests.conftest import REPO, data_set
from world.loader import load_building
from world.walkways import walkways

needs_data = pytest.mark.data("utexas_gdc")
GOAL = "l3_436"  # the far end of the 500s corridor: the lobby, then the l3_500 junction
JUNCTION = "l3_500"


@pytest.fixture(scope="module")
def ways():
    return walkways(load_building(data_set("utexas_gdc") / "maps/real/3/3.yaml"), "3")


def visit(ways, choices: int, wrong_shown: float = 0.5) -> GuidedVisit:
    """r1 works by the junction (in l3_502), r2 far off in the 800s; a visitor for GOAL who goes wrong
    half the time even when shown the way, their choices from `choices`."""
    robots = [GuideRobot("r1", "l3_502", "l3_502", ways.centres["l3_502"]),
              GuideRobot("r2", "l3_828", "l3_828", ways.centres["l3_828"])]
    visitor = Visitor("visitor", ways, entrance(ways), GOAL, Traits(1.2, wrong_shown, 0.5, 10.0),
                      random.Random(choices))
    return GuidedVisit(ways, robots, visitor)


@needs_data
def test_the_way_and_its_decision_points(ways):
    way = ways.way(entrance(ways), GOAL)
    assert way == ["l3_elev_east", "l3_200", JUNCTION, GOAL]
    assert ways.decision_points(way) == ["l3_200", JUNCTION]  # the elevator lobby, the corridor junction
    assert ways.is_lobby("l3_200") and len(ways.ways_on(JUNCTION)) >= 3


@needs_data
def test_a_visitor_who_takes_a_wrong_turn_is_re_guided_and_reaches_the_goal(ways):
    for choices in range(100):  # the first of the visitor's seeds that goes wrong where a robot showed the way
        episode = visit(ways, choices)
        episode.start()
        ticks: list[tuple[float, str, str | None, dict[str, str]]] = []
        while not episode.over:
            episode.tick()
            ticks.append((episode.now, episode.visitor.location, episode.visitor.toward,
                          {r.name: r.job for r in episode.robots.values()}))
        result = episode.result()
        shown_then_wrong = [(a, b) for a, b in zip(result.events, result.events[1:])  # in the order they happened
                            if a["event"] == "says" and a.get("robot") and b["event"] == "wrong turn"
                            and a["at"] == b["at"] and a["time"] == b["time"]]
        if shown_then_wrong and [e for e in result.events[result.events.index(shown_then_wrong[0][1]):]
                                 if e["event"] == "shows"]:
            break
    else:
        pytest.fail("no visitor of 100 went wrong where a robot showed the way, and was shown it again")
    said, wrong = shown_then_wrong[0]
    events = result.events
    after = events[events.index(wrong) + 1:]
    replan = next(e for e in after if e["event"] == "plan")
    assert replan["from"] == wrong["took"] and replan["time"] <= wrong["time"] + episode.dt  # at once
    # Tick by tick: the visitor walks off the wrong way, then a robot shows them the way again at a
    # decision point of the new plan, and they reach the goal.
    went = next(e for e in after if e["event"] == "entered" and e["at"] == wrong["took"])  # they saw it was wrong
    reshown = next(e for e in after[after.index(went):] if e["event"] == "shows")
    assert reshown["at"] in replan["way"]
    assert reshown["robot"] in replan["stands"].values()
    assert result.reached and events[-1]["event"] in ("arrived", "back at its task")
    arrived = next(e for e in events if e["event"] == "arrived")
    assert arrived["at"] == GOAL and arrived["time"] > reshown["time"]
    assert [t for t in ticks if t[0] >= arrived["time"]][0][1] == GOAL
    assert ticks[-1][3] == {"r1": "working", "r2": "working"}  # both back at their tasks
    assert result.wrong_turns >= 1 and result.replans == result.wrong_turns
    assert result.diverted_minutes > 0


@needs_data
def test_the_planner_prefers_fewer_diverted_minutes_when_the_visitor_time_is_equal(ways):
    near = Robot("near", "l3_504", ways.centres["l3_504"], "l3_504")
    far = Robot("far", "l3_510", ways.centres["l3_510"], "l3_510")
    start, came = "l3_502", None  # a room off the junction: its one decision point on the way to GOAL
    assert ways.decision_points(ways.way(start, GOAL)) == [JUNCTION]
    for weight in (0.0, WEIGHT):
        both = plan(ways, start, came, GOAL, [far, near], weight, holds=(60.0,))  # time for either to get there
        only_far = plan(ways, start, came, GOAL, [far], weight, holds=(60.0,))
        assert [(s.robot, s.at) for s in both.stands] == [("near", JUNCTION)]
        assert [(s.robot, s.at) for s in only_far.stands] == [("far", JUNCTION)]
        assert both.visitor_time == only_far.visitor_time  # the visitor gains the same from either robot
        assert both.diverted < only_far.diverted
    start = entrance(ways)
    # A robot that would come after the visitor is not sent, and one not worth its diverted time neither.
    assert plan(ways, start, None, GOAL, [far], WEIGHT, holds=(0.0,)).stands == []
    assert plan(ways, start, None, GOAL, [near], 100.0, holds=(60.0,)).stands == []


@needs_data
def test_an_escort_walks_the_visitor_there_without_a_wrong_turn(ways):
    robots = [GuideRobot("r1", "l3_502", "l3_502", ways.centres["l3_502"])]
    visitor = Visitor("visitor", ways, entrance(ways), GOAL, Traits(1.2, 0.5, 0.0, 10.0), random.Random(0))
    result = GuidedVisit(ways, robots, visitor, escort=True).run()
    said = [e["text"] for e in result.events if e["event"] == "says"]
    assert result.reached and result.wrong_turns == 0 and said == [f"Follow me to {GOAL}"]
    assert result.events[-1] == {"kind": "guide", "robot": "r1", "event": "back at its task", "at": "l3_502",
                                 "time": result.events[-1]["time"]}


def test_the_guide_mission_runs_headless_from_its_yaml():
    result = run_mission(REPO / "missions/guide.yaml")
    assert result.outcome == "succeeded", result.reason
    said = [e["text"] for _, e in result.trace.events() if e.get("command") == "say"]
    shown = [e["text"] for _, e in result.trace.events() if e.get("command") == "show"]
    assert said == ["the robotics lab: right, down the corridor"]  # when the visitor came near
    assert shown[0] == "→ the robotics lab: right, down the corridor"  # the arrow, from its arrival
    seen = [e for _, e in result.trace.events() if e.get("kind") == "detected"]
    assert seen and seen[-1]["people"]


@needs_data
def test_the_bench_gives_the_same_figures_for_the_same_seeds():
    spec = importlib.util.spec_from_file_location("guidance_bench", REPO / "bench/guidance.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    first, again = bench.run(2, 2, WEIGHT), bench.run(2, 2, WEIGHT)
    assert first == again
    rows = first["configurations"]
    assert rows["nobody"]["robot_min"]["median"] == 0.0
    assert rows["escort (1 robot)"]["wrong_turns"]["median"] == 0.0
