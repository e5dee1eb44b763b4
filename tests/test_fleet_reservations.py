"""The reservation table and the head-on rule, without MQTT: windows granted only when free, a
later free window offered otherwise, a late robot's overrun pushing the next ones back, windows
released, and lost robots' windows expiring; the building's shared resources, measured; and the
planner going around others' reservations, or waiting for them."""

import pytest

from app.fleet import contract
from app.fleet.board import Board
from app.fleet.coordinator import Coordinator
from app.fleet.gate import APPROACH_LEAD, ENTER_NEAR, Gate
from app.fleet.passage import Passage
from app.fleet.reservations import GRACE, LOST_AFTER, Reservation, ReservationTable
from app.fleet.schedule import NO_SHOW, OVERRUN
from app.fleet.traffic import Approach, head_on, local_give_way, resolve
from hal.interfaces import Pose2D
from tests.conftest import REPO
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner
from world.resources import Resource, corridor_width, passing_width, plan_uses, plan_windows, shared_resources


def test_a_window_is_granted_only_when_free_else_the_next_free_one_is_offered():
    table = ReservationTable()
    assert table.reserve(Reservation("lift", "r1", 10.0, 40.0)).granted
    answer = table.reserve(Reservation("lift", "r2", 20.0, 30.0))
    assert not answer.granted and answer.window == (40.0, 50.0)
    assert [r.robot for r in answer.conflicts] == ["r1"]
    assert table.reserve(Reservation("lift", "r2", 40.0, 50.0)).granted  # back to back is not overlapping
    assert table.reserve(Reservation("lane", "r2", 20.0, 30.0)).granted  # another resource
    assert table.reserve(Reservation("lift", "r1", 0.0, 35.0)).granted  # its own window, replaced
    assert [(r.robot, r.start) for r in table.of(resource="lift")] == [("r1", 0.0), ("r2", 40.0)]
    with pytest.raises(ValueError, match="empty window"):
        table.reserve(Reservation("lift", "r3", 5.0, 5.0))


def test_a_robot_running_late_inside_pushes_the_next_windows_back():
    table = ReservationTable()
    table.reserve(Reservation("lane", "r1", 0.0, 10.0))
    table.reserve(Reservation("lane", "r2", 10.0, 20.0))
    table.reserve(Reservation("lane", "r3", 20.0, 25.0))
    assert not table.extend("r1", "lane", 14.0).granted  # not in it yet: it waits its turn again
    assert table.enter("r1", "lane")
    answer = table.extend("r1", "lane", 14.0)
    assert answer.granted and [(r.robot, r.start, r.end) for r in answer.moved] == [("r2", 14.0, 24.0),
                                                                                    ("r3", 24.0, 29.0)]
    assert table.release("r1", "lane") and table.of(resource="lane")[0].robot == "r2"


def test_windows_over_and_robots_lost_expire():
    table = ReservationTable()
    table.reserve(Reservation("lift", "r1", 0.0, 10.0))
    table.reserve(Reservation("lane", "r2", 0.0, 100.0))
    assert table.expire(10.0 + GRACE - 0.1) == []
    assert [r.robot for r in table.expire(10.0 + GRACE)] == ["r1"]  # never said it passed
    table.went_offline("r2", 20.0)
    assert table.expire(20.0 + LOST_AFTER - 0.1) == []
    table.came_online("r2")  # back in time
    assert table.expire(20.0 + LOST_AFTER) == []
    table.went_offline("r2", 40.0)
    assert [r.robot for r in table.expire(40.0 + LOST_AFTER)] == ["r2"] and table.of() == []


def test_a_head_on_meeting_is_settled_by_priority_then_the_shorter_way_back_then_the_name():
    a = Approach("r1", "lane", "d_west", priority=0, way_back=5.0)
    b = Approach("r2", "lane", "d_east", priority=0, way_back=1.0)
    assert not head_on(a, Approach("r2", "lane", "d_west"))  # one behind the other: no meeting
    assert (resolve(a, b).goes, resolve(a, b).backs_off) == ("r1", "r2")
    assert resolve(b, a) == resolve(a, b)  # the same answer whoever asks
    urgent = Approach("r2", "lane", "d_east", priority=2, way_back=1.0)
    assert resolve(a, urgent).goes == "r2" and "priority" in resolve(a, urgent).reason
    even = Approach("r0", "lane", "d_east", way_back=5.05)
    assert resolve(a, even).backs_off == "r1"  # as far back: the later name
    local = local_give_way(a, urgent)  # locally, priorities are not known
    assert local.local and local.backs_off == "r2" and "cannot be reached" in local.reason
    assert local_give_way(urgent, a).backs_off == local.backs_off  # both robots reach the same answer alone
    with pytest.raises(ValueError, match="do not meet"):
        resolve(a, a)


def test_the_shared_resources_of_a_building_are_its_elevators_doors_to_ask_and_narrow_ways():
    narrow = load_building(REPO / "tests/buildings/narrow.yaml")
    found = shared_resources(narrow)
    assert {name: r.kind for name, r in found.items()} == {"lane": "corridor", "d_lane_west": "doorway",
                                                          "d_lane_east": "doorway"}
    assert corridor_width(narrow, "lane") < passing_width() <= corridor_width(narrow, "hall")
    default = shared_resources(load_building("default"))
    assert default["elev_east"].kind == "elevator" and default["d1_103_lab"].kind == "door"
    assert "d1_kitchen" not in default and "l1_cor" not in default  # 1.6 m and 3 m: two robots pass
    # the elevator's door is its landing there: whoever rides holds the car
    assert default["d1_elev_east"] == Resource("d1_elev_east", "landing", "1")
    assert default["d2_elev_east"].kind == "landing"


def test_the_planner_goes_around_a_reserved_corridor_and_waits_when_every_way_is_reserved():
    building = load_building(REPO / "tests/buildings/narrow.yaml")

    def plan(*reserved):
        planner = Planner(building, KnowledgeBase.from_building(building, "west"), reserved=reserved,
                          conflicts=20000)
        return planner.plan("loc(east)", optimal=True)

    lane = ["approach(d_lane_west)", "gothrough(d_lane_west)", "approach(d_lane_east)", "gothrough(d_lane_east)"]
    hall = [a.replace("lane", "hall") for a in lane]
    alone = plan()
    assert alone.actions == lane and alone.waits == {}  # the lane is the shorter way, a little
    windows = plan_windows(building, alone.actions, alone.step_costs, alone.states, shared_resources(building))
    first, through = sum(alone.step_costs[:1]), sum(alone.step_costs[:2])
    assert windows == [("d_lane_west", 0.0, through), ("lane", first, alone.cost),  # from the learned costs
                       ("d_lane_east", through, alone.cost)]  # approaching a doorway is queueing at it
    # With a lead, a door is held only from `lead` seconds before the drive up to it ends (a drive no
    # longer than the lead holds it from the start)
    lead = first / 2
    led = plan_windows(building, alone.actions, alone.step_costs, alone.states, shared_resources(building), lead)
    third = sum(alone.step_costs[:3])
    assert led[0] == ("d_lane_west", round(first - lead, 2), through) and led[1] == windows[1]
    assert led[2] == ("d_lane_east", round(max(through, third - lead), 2), alone.cost)
    # Time-indexed: a window counts only if it is open while the plan comes into the resource.
    assert plan(("lane", 0.0, first - 0.5)).actions == lane  # over before the robot gets there
    assert plan(("lane", 60.0, 90.0)).actions == lane  # it has passed before that window opens
    around = plan(("lane", 0.0, first + 5.0))
    assert around.actions == hall and around.waits == {}  # 5 s of waiting costs more than the hall's 0.2 s
    waited = plan(("lane", 0.0, 60.0), ("d_hall_west", 10.0, 80.0))
    assert waited.actions == lane and waited.waits == {1: ("lane", pytest.approx(60.0 - first))}  # the shorter
    assert waited.cost == pytest.approx(60.0 - first + alone.cost)  # it waits from when it gets there
    hall_first = plan(("lane", 0.0, 60.0), ("d_hall_west", 0.0, 30.0))
    assert hall_first.actions == hall and hall_first.waits[1][0] == "d_hall_west"
    assert hall_first.waits[1][1] == pytest.approx(30.0 - hall_first.step_costs[0])


def test_the_planner_waits_for_the_landing_before_coming_up_and_for_the_car_on_the_landing():
    building = load_building("default")

    def plan(*reserved):
        planner = Planner(building, KnowledgeBase.from_building(building, "l1_cor"), reserved=reserved,
                          conflicts=20000)
        return planner.plan("loc(l2_cor)", optimal=True)

    ride = ["approach(d1_elev_east)", "callelevator(elev_east,up)", "gothrough(d1_elev_east)",
            "changefloor(l2_elev_east)", "approach(d2_elev_east)", "gothrough(d2_elev_east)"]
    alone = plan()
    assert alone.actions == ride and alone.waits == {}
    # the car taken: the robot comes up and calls, and waits on the landing to go in
    car = plan(("elev_east", 0.0, 60.0))
    assert car.actions == ride and car.waits == {2: ("elev_east", pytest.approx(60.0 - sum(alone.step_costs[:2])))}
    # the landing taken: it waits before coming up to it (here after a drive that costs no more)
    landing = plan(("d1_elev_east", 0.0, 60.0))
    assert landing.actions[-6:] == ride and [r for r, _ in landing.waits.values()] == ["d1_elev_east"]
    assert landing.cost >= 60.0
    # the landing upstairs is not waited for to come out of the cab onto it
    assert plan(("d2_elev_east", 0.0, 60.0)).waits == {}
    uses = plan_uses(building, alone.actions, alone.states, shared_resources(building))
    assert uses == [("d1_elev_east", 0, 2), ("elev_east", 2, 5)]


def heard(coordinator, kind, sender=None, **fields):
    """Give the coordinator a message from `sender` as it would arrive; (robot, answer) of what it says."""
    message = contract.read(contract.topic(kind, sender), contract.write(kind, **fields))
    return told(coordinator.heard(message))


def told(outs):
    return [(out.topic.split("/")[2], contract.read(out.topic, out.payload).body) for out in outs
            if out.topic.endswith("/reservation")]


def test_the_coordinator_settles_a_head_on_meeting_one_backs_off_and_the_other_goes(tmp_path):
    clock = [0.0]
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), lambda: clock[0])
    heard(coordinator, "submit", mission="delivery", task="urgent", params={"priority": 2})
    for robot in ("r1", "r2"):  # came in without a turn (their coordinator was out of reach): they meet
        heard(coordinator, "reserve", robot, robot=robot, op="ask", resource="lane", start=0.0, end=10.0)
    assert heard(coordinator, "reserve", "r1", robot="r1", op="enter", resource="lane", via="west",
                 way_back=2.5) == []
    answers = heard(coordinator, "reserve", "r2", robot="r2", op="blocked", resource="lane", via="east", way_back=0.5)
    assert [(robot, body["answer"]) for robot, body in answers] == [("r2", "back_off"), ("r1", "go")]
    assert "r2 backs off less" in answers[0][1]["reason"] and answers[0][1]["holder"] == "r1"
    assert answers[0][1]["start"] == 10.0  # its turn, once r1's is over
    coordinator.board.close()
    again = Coordinator(Board(tmp_path / "again.sqlite"), lambda: clock[0])
    heard(again, "submit", mission="delivery", task="urgent", params={"priority": 2})
    heard(again, "reserve", "r1", robot="r1", op="enter", resource="lane", via="west", way_back=2.5)
    answers = heard(again, "reserve", "r2", robot="r2", op="enter", resource="lane", via="east", way_back=0.5,
                    task="urgent")
    assert [(robot, body["answer"]) for robot, body in answers] == [("r1", "back_off"), ("r2", "go")]  # priority
    assert "priority 2 to 0" in answers[0][1]["reason"]
    again.board.close()


def test_a_robot_late_in_a_corridor_gets_more_time_and_the_next_is_told_its_turn_moved(tmp_path):
    clock = [0.0]
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), lambda: clock[0])
    heard(coordinator, "reserve", "r1", robot="r1", op="ask", resource="lane", start=0.0, end=10.0)
    assert heard(coordinator, "reserve", "r2", robot="r2", op="ask", resource="lane", start=0.0,
                 end=5.0)[0][1]["start"] == 10.0
    heard(coordinator, "reserve", "r1", robot="r1", op="enter", resource="lane", via="west")
    clock[0] = 8.0 - 0.1
    assert told(coordinator.tick()) == []  # more than LEAD seconds left
    clock[0] = 8.0
    answers = told(coordinator.tick())
    assert [(robot, body["answer"], body.get("start"), body.get("end")) for robot, body in answers] == \
        [("r1", "granted", 0.0, OVERRUN), ("r2", "moved", OVERRUN, OVERRUN + 5.0)]
    coordinator.board.close()


def test_a_robot_waiting_at_an_empty_lift_takes_the_turn_of_one_not_there_for_it(tmp_path):
    clock = [0.0]
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), lambda: clock[0])
    heard(coordinator, "reserve", "r1", robot="r1", op="ask", resource="lift", start=20.0, end=40.0)
    heard(coordinator, "reserve", "r3", robot="r3", op="ask", resource="lift", start=40.0, end=60.0)  # after r1's
    assert heard(coordinator, "reserve", "r2", robot="r2", op="ask", resource="lift", start=1.0,
                 end=21.0)[0][1]["start"] == 60.0  # at the lift, its turn after r1's and r3's
    clock[0] = 20.0 + NO_SHOW - 0.1
    assert told(coordinator.tick()) == []  # r1 may still come
    clock[0] = 20.0 + NO_SHOW
    answers = told(coordinator.tick())
    assert [(robot, body["answer"], body.get("start"), body.get("end")) for robot, body in answers] == \
        [("r2", "go", 1.0, 21.0), ("r1", "moved", 21.0, 41.0), ("r3", "moved", 41.0, 61.0)]
    assert "r1 is not there for its turn" in answers[0][1]["reason"] and answers[1][1]["holder"] == "r2"
    # r3 comes up to the lift too: it waits behind r2, which is not passed by while it is not in yet ...
    clock[0] = 26.0
    assert [body["answer"] for _, body in heard(coordinator, "reserve", "r3", robot="r3", op="ask", resource="lift",
                                                 start=0.5, end=20.5)] == ["wait"]
    clock[0] = 26.0 + NO_SHOW + 1.0
    assert told(coordinator.tick()) == []
    # ... nor once it is in (nor while anyone is: one come in without a turn, blocked there)
    heard(coordinator, "reserve", "r2", robot="r2", op="enter", resource="lift", via="l1_cor")
    clock[0] = 40.0
    assert told(coordinator.tick()) == []
    heard(coordinator, "reserve", "r2", robot="r2", op="release", resource="lift")  # out: r1's turn comes forward
    heard(coordinator, "reserve", "r9", robot="r9", op="blocked", resource="lift", via="l2_cor")
    clock[0] = 60.0
    assert [body["answer"] for _, body in told(coordinator.tick()) if body["answer"] == "go"] == []
    heard(coordinator, "reserve", "r9", robot="r9", op="release", resource="lift")
    clock[0] = 61.0  # empty, and r1 still not there (its window over: it expires): r3, waiting at it, goes
    assert [(robot, body["answer"]) for robot, body in told(coordinator.tick())] == [("r3", "go")]
    coordinator.board.close()


def test_a_turn_granted_and_not_taken_is_passed_too_but_never_to_a_robot_offline(tmp_path):
    clock = [0.0]
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), lambda: clock[0])
    heard(coordinator, "reserve", "r2", robot="r2", op="ask", resource="lift", start=1.0, end=21.0)  # free: granted
    heard(coordinator, "reserve", "r5", robot="r5", op="ask", resource="lift", start=1.0, end=11.0)  # waits, at it
    clock[0] = 1.0 + NO_SHOW
    answers = told(coordinator.tick())
    assert [(robot, body["answer"], body.get("start")) for robot, body in answers] == \
        [("r5", "go", 1.0), ("r2", "moved", 11.0)]  # granted a turn is no sign of being there
    coordinator.board.close()
    offline = Coordinator(Board(tmp_path / "offline.sqlite"), lambda: clock[0])
    clock[0] = 0.0
    heard(offline, "reserve", "r1", robot="r1", op="ask", resource="lift", start=20.0, end=40.0)
    heard(offline, "reserve", "r5", robot="r5", op="ask", resource="lift", start=1.0, end=21.0)  # waits, at it
    heard(offline, "connection", "r5", robot="r5", state="offline")
    clock[0] = 20.0 + NO_SHOW
    assert [body["answer"] for _, body in told(offline.tick()) if body["answer"] in ("go", "moved")] == []
    offline.board.close()


def test_a_robot_set_off_early_for_a_door_says_it_is_in_it_only_when_near_it():
    """A turn that begins in the last APPROACH_LEAD s of a long drive up to a door: the robot sets off
    early, and says `enter` only within ENTER_NEAR metres of the door (or when the drive is over), so a
    robot held up on its way does not hold the door for the whole drive."""
    building = load_building(REPO / "tests/buildings/narrow.yaml")
    planner = Planner(building, KnowledgeBase.from_building(building, "west"), conflicts=20000)
    plan = planner.plan("loc(east)", optimal=True)
    assert plan.actions[:2] == ["approach(d_lane_west)", "gothrough(d_lane_west)"]
    door = building.doors["d_lane_west"]
    sent: list[tuple[str, str]] = []
    now = [0.0]
    passage = Passage("r1", lambda topic, payload: sent.append(
        (contract.read(topic, payload).body["op"], contract.read(topic, payload).body["resource"])), lambda: now[0])
    here = [Pose2D(door.centre[0] - 20.0, door.centre[1], 0.0, door.floor)]
    gate = Gate(building, passage, where=lambda: here[0])
    costs = [APPROACH_LEAD + 30.0] + list(plan.step_costs[1:])  # a long drive up to the door
    gate.planned(list(plan.actions), costs, list(plan.states))
    assert ("ask", "d_lane_west") in sent
    for turn in passage.turns.values():  # the coordinator's answers: the door's window begins in 30 s
        turn.status = "granted"
    assert gate.may_start(0) and "d_lane_west" in gate.held
    entered = [(op, r) for op, r in sent if op == "enter"]
    assert entered == []  # set off, 20 m away: not in the door, nor in the lane and door beyond it
    gate.during(0)
    assert [(op, r) for op, r in sent if op == "enter"] == []
    here[0] = Pose2D(door.centre[0] - ENTER_NEAR + 0.5, door.centre[1], 0.0, door.floor)
    gate.during(0)
    assert sorted(r for op, r in sent if op == "enter") == ["d_lane_east", "d_lane_west", "lane"]  # near the door
    gate.during(0)
    gate.finished(0)
    assert sorted(r for op, r in sent if op == "enter") == ["d_lane_east", "d_lane_west", "lane"]  # said once
    # held up on the way, its turn given to a robot waiting at the door: arriving, it waits for it again
    sent.clear()
    late = Gate(building, _sent_by("r3", sent, lambda: now[0]), where=lambda: here[0])
    late.planned(list(plan.actions), costs, list(plan.states))
    for turn in late.passage.turns.values():
        turn.status = "granted"
    here[0] = Pose2D(door.centre[0] - 20.0, door.centre[1], 0.0, door.floor)
    assert late.may_start(0)
    late.finished(0, succeeded=False)  # a failed drive up is no arrival
    assert [op for op, _ in sent if op == "enter"] == []
    for turn in late.passage.turns.values():  # the coordinator: "moved", behind the robot that took it
        turn.status, turn.start, turn.end = "wait", 40.0, 60.0
    late.finished(0)  # the drive up is done: at the door, not in its turn
    assert [op for op, _ in sent if op == "enter"] == [] and not late.may_start(1) and late.waiting
    assert not late.held & {"d_lane_west", "lane", "d_lane_east"}
    now[0] = 45.0  # its turn now
    assert late.may_start(1)
    assert sorted(r for op, r in sent if op == "enter") == ["d_lane_east", "d_lane_west", "lane"]
    # without a pose to go by, it says so as it sets off (as before)
    sent.clear()
    blind = Gate(building, Passage("r2", lambda topic, payload: sent.append(
        (contract.read(topic, payload).body["op"], contract.read(topic, payload).body["resource"])), lambda: 0.0))
    blind.planned(list(plan.actions), costs, list(plan.states))
    for turn in blind.passage.turns.values():
        turn.status = "granted"
    assert blind.may_start(0) and ("enter", "d_lane_west") in sent


def _sent_by(name: str, sent: list[tuple[str, str]], now=lambda: 0.0) -> Passage:
    """A robot's passage whose messages are read back through the contract as (op, resource)."""
    def publish(topic, payload):
        body = contract.read(topic, payload).body
        sent.append((body["op"], body["resource"]))
    return Passage(name, publish, now)


def test_a_plan_that_begins_on_the_landing_going_into_the_cab_waits_for_the_car_too():
    """Replanned on the landing (the car called, its turn not come), the plan begins with going into the
    cab: the landing the robot is on and the car are needed at once, never the landing alone."""
    building = load_building("default")
    knowledge = KnowledgeBase.from_building(building, "l1_cor")
    knowledge.state |= {"facing(d1_elev_east)", "beside(d1_elev_east)", "open(d1_elev_east)", "called(elev_east,up)"}
    plan = Planner(building, knowledge, conflicts=20000).plan("loc(l2_cor)", optimal=True)
    assert plan.actions[0] == "gothrough(d1_elev_east)"
    sent: list[tuple[str, str]] = []
    gate = Gate(building, _sent_by("r1", sent))
    gate.planned(list(plan.actions), list(plan.step_costs), list(plan.states))
    assert [(first, sorted(lengths)) for first, _, lengths, _ in gate.groups] == [(0, ["d1_elev_east", "elev_east"])]
    gate.passage.turns["d1_elev_east"].status = "granted"
    gate.passage.turns["elev_east"].status = "wait"
    gate.passage.turns["elev_east"].start = 30.0  # another robot's ride first
    assert not gate.may_start(0) and ("enter", "elev_east") not in sent
