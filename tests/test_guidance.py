"""Guiding a visitor (issue 45): the planner's choice of robots (app.fleet.guidance), a visit tick by
tick on GDC floor 3 (app.fleet.guided_visit: a wrong turn re-planned and re-guided, an escort), the
robot's `guide` mission headless from its YAML, and bench/guidance.py's figures from the seed."""

import importlib.util
import random

import pytest

from app.fleet import contract as c
from app.fleet.agent import Agent
from app.fleet.board import Board
from app.fleet.broker import start_broker
from app.fleet.coordinator import Coordinator
from app.fleet.guidance import WEIGHT, Robot, plan
from app.fleet.guided_visit import GuidedVisit, GuideRobot
from app.fleet.link import Link
from app.fleet.serve import LISTENS, send
from app.testing import run_mission
from hal.sim.humans.visitors import Traits, Visitor
from tests.conftest import REPO, data_set
from world.loader import load_building
from world.walkways import entrance, walkways

needs_data = pytest.mark.data("utexas_gdc")
GOAL = "l3_436"  # the far end of the 500s corridor: the lobby, then the l3_500 junction
JUNCTION = "l3_500"
WAIT = 20.0  # seconds for a message to arrive (a slow machine); a queue wait, never a sleep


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


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@needs_data
@pytest.mark.needs("mosquitto")
def test_a_visitor_guided_over_the_fleet_contract_is_re_planned_after_a_wrong_turn(tmp_path):
    """Over the real Mosquitto: a visitor's `guide` request is planned, not auctioned; r1 (by the
    junction) is assigned to stand there; r1 says the visitor went wrong, and is assigned to show the
    way again from the side they come back by; the visitor arrives; all of it journalled."""
    building = load_building(data_set("utexas_gdc") / "maps/real/3/3.yaml")
    broker = start_broker(tmp_path / "broker", ["r1", "r2"])
    users = broker.credentials()["users"]
    clock = Clock()
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), clock, building=building)
    hub = Link(broker.address, "coordinator", users["coordinator"], LISTENS).connect()
    robots = {name: Link(broker.address, name, users[name], Agent.listens(name), Agent.will(name)).connect()
              for name in ("r1", "r2")}
    submitter = Link(broker.address, "submit", users["submit"], [c.topic("tasks")]).connect()
    watcher = Link(broker.address, "watch", users["watch"], [c.topic("guidance")]).connect()
    try:
        for name, room in (("r1", "l3_502"), ("r2", "l3_828")):
            x, y = building.locations[room].centre
            robots[name].publish(c.topic("state", name), c.write("state", robot=name, time=0.0, busy=False,
                                                                 pose={"x": x, "y": y, "theta": 0.0, "floor": "3"}))
        relay(hub, coordinator, 2)
        submitter.publish(c.topic("submit"), c.write("submit", mission="guide", task="ask1",
                                                     params={"to": GOAL, "visitor": "ann", "escort": False}))
        relay(hub, coordinator)
        order = orders(robots["r1"])
        assert order["order"] == "assign" and order["mission"] == "guide"
        assert order["params"]["point"] == JUNCTION and order["params"]["direction"] == f"{GOAL} is straight on"
        assert order["params"]["arrow"].startswith("↑")
        first = order["task"]
        assert coordinator.board.get("ask1").status == "assigned"  # planned: no call for bids
        guided = guidance(watcher)
        assert guided["stands"] == [{"robot": "r1", "at": JUNCTION, "toward": GOAL, "task": first}]
        clock.t = 30.0
        x, y = coordinator.guiding.floors["3"].link(JUNCTION, "l3_200")  # where r1 stands, by the lobby's side
        robots["r1"].publish(c.topic("state", "r1"), c.write("state", robot="r1", time=30.0, busy=True, task=first,
                                                             pose={"x": x, "y": y, "theta": 0.0, "floor": "3"}))
        relay(hub, coordinator)
        robots["r1"].publish(c.topic("visitor", "r1"), c.write("visitor", robot="r1", visitor="ann", at=JUNCTION,
                                                               event="wrong_turn", went="l3_502"))
        relay(hub, coordinator)
        abort, again = orders(robots["r1"]), orders(robots["r1"])
        assert abort == {"v": 1, "order": "abort", "task": first, "reason": "ann's way changed"}
        assert again["order"] == "assign" and again["params"]["point"] == JUNCTION
        assert again["params"]["direction"] != order["params"]["direction"]  # from the side they come back by
        guided = guidance(watcher)
        assert guided["at"] == "l3_502" and guided["way"] == ["l3_502", JUNCTION, GOAL]
        clock.t = 60.0
        robots["r1"].publish(c.topic("visitor", "r1"), c.write("visitor", robot="r1", visitor="ann", at=GOAL,
                                                               event="arrived"))
        relay(hub, coordinator)
        assert guidance(watcher)["status"] == "arrived"
        board = coordinator.board
        assert board.get("ask1").status == "done" and board.get(first).status == "failed"
        assert [what for what, _ in board.guidance_history("ann")] == [
            "planned", "stands", "wrong_turn", "re-planned", "stands", "arrived"]
    finally:
        for link in [hub, submitter, watcher, *robots.values()]:
            link.close(linger=1.0)
        coordinator.board.close()
        broker.stop()


@needs_data
def test_a_visitors_request_that_cannot_be_planned_fails_with_the_reason_and_a_restart_ends_the_open_ones(
        tmp_path):
    building = load_building(data_set("utexas_gdc") / "maps/real/3/3.yaml")
    board = Board(tmp_path / "board.sqlite")
    coordinator = Coordinator(board, Clock(), building=building)
    x, y = building.locations["l3_502"].centre
    for kind, fields in (("connection", {"state": "online"}),
                         ("state", {"time": 0.0, "busy": False, "pose": {"x": x, "y": y, "theta": 0.0, "floor": "3"}})):
        coordinator.heard(c.read(c.topic(kind, "r1"), c.write(kind, robot="r1", **fields)))
    asks = [("ask1", {"to": "l3_999", "visitor": "ann"}), ("ask2", {"to": GOAL, "visitor": "bo b"}),
            ("ask3", {"to": GOAL, "visitor": "cy"})]
    for task, params in asks:
        coordinator.heard(c.read(c.topic("submit"), c.write("submit", mission="guide", task=task, params=params)))
    assert [(t.task, t.status, t.reason) for t in board.tasks()][:2] == [
        ("ask1", "failed", "'l3_999' is no location of 3"),
        ("ask2", "failed", "'bo b' is not a visitor's name (letters, digits, _.:-; up to 64)")]
    assert board.get("ask3").status == "assigned" and not coordinator.calls  # planned, never auctioned
    assert board.get("ask3.1").robot == "r1" and board.get("ask3.1").mission in ("guide", "escort")
    coordinator.heard(c.read(c.topic("submit"), c.write("submit", mission="guide", task="ask5",
                                                        params={"to": GOAL, "visitor": "di", "escort": True})))
    assert (board.get("ask5").status, board.get("ask5").reason) == (
        "failed", "no robot online and idle on its floor to escort")  # r1 has cy's task
    assert Coordinator(Board(tmp_path / "board.sqlite"), Clock(), building=building).board.get("ask3").status == \
        "failed"  # started again, it cannot know where cy is now
    without = Coordinator(Board(tmp_path / "other.sqlite"), Clock())  # no building to guide in
    without.heard(c.read(c.topic("submit"), c.write("submit", mission="guide", task="ask4", params={"to": GOAL})))
    assert without.board.get("ask4").status == "failed" and "guides no visitors" in without.board.get("ask4").reason

def relay(hub, coordinator, count: int = 1) -> None:
    """The coordinator takes the next `count` messages and sends its answers."""
    for _ in range(count):
        message = hub.take(WAIT)
        assert message is not None, "a message never came"
        send(hub, coordinator.heard(message))


def orders(link) -> dict:
    message = link.take(WAIT)
    assert message is not None and message.kind == "task", "no order came"
    return message.body


def guidance(link) -> dict:
    """The last retained guidance message's one visitor (the others that came before it skipped)."""
    message = link.take(WAIT)
    assert message is not None and message.kind == "guidance"
    while (more := link.take(0.5)) is not None:
        message = more
    (visitor,) = message.body["visitors"]
    return visitor
