"""Error paths of the simulated building's machinery, tick by tick: elevator doors that close on
their hold timer, two robots riding one cab, and a recharge that cannot happen."""

import math
from pathlib import Path

from app.run.mission import load_mission
from app.run.runner import PLANNER_CONFLICTS, Runner
from app.testing import run_mission
from hal.interfaces import Pose2D
from hal.sim import SimBackend
from hal.sim.elevators import DOOR_TIME, HOLD_OPEN
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner

ROOT = Path(__file__).parents[1]
DT = 0.1
CAB = Pose2D(22.5, 4.5, 0.0, "1")  # inside l1_elev_east


def step(backend, seconds):
    for _ in range(int(round(seconds / DT))):
        backend.step(DT)


def test_elevator_doors_close_on_their_hold_timer_and_a_new_call_opens_them_again():
    events = []
    b = SimBackend(load_building("default"), [("r", Pose2D(22.5, 7.5, -math.pi / 2, "1"))], 0, events.append)
    world, robot = b.world, b.robots[0]
    called = robot.elevator.call("elev_east", "1")  # the cab waits on floor 1: only its door opens
    step(b, DOOR_TIME + DT)
    assert called.status == "done" and world.door_open["d1_elev_east"]
    opened_at = world.now
    step(b, HOLD_OPEN - 2 * DT - DOOR_TIME)
    assert world.door_open["d1_elev_east"]  # still held open ...
    step(b, 3 * DT + DOOR_TIME)
    assert not world.door_open["d1_elev_east"]  # ... and closed when the timer ran out
    doors = [(e["open"], e.get("by")) for e in events if e.get("door") == "d1_elev_east"]
    assert doors == [(True, "elev_east"), (False, "elev_east")]
    assert world.now - opened_at >= HOLD_OPEN - DT
    again = robot.elevator.call("elev_east", "1")
    step(b, DOOR_TIME + DT)
    assert again.status == "done" and world.door_open["d1_elev_east"]
    # A ride asked for from outside the cab fails and says why; the door stays as it was.
    outside = robot.elevator.ride("elev_east", "2")
    assert outside.status == "failed" and outside.reason == "r is not in the cab of elev_east (at floor 1)"
    b.close()


def test_two_robots_in_the_cab_ride_together_and_keep_their_places():
    events = []
    robots = [("a", Pose2D(22.0, 4.5, 0.0, "1")), ("b", Pose2D(23.0, 4.5, math.pi, "1")),
              ("c", Pose2D(22.5, 7.5, 0.0, "1"))]  # c waits in the corridor
    b = SimBackend(load_building("default"), robots, 0, events.append)
    world = b.world
    a = b.robots[0]
    ride = a.elevator.ride("elev_east", "2")
    step(b, 2 * DOOR_TIME + 4.0 + DT)
    assert ride.status == "done"
    poses = world.robot_poses
    assert poses["a"].floor == poses["b"].floor == "2" and poses["c"].floor == "1"
    assert math.hypot(poses["a"].x - 22.0, poses["a"].y - 4.5) < 1e-9  # the same spot in the upper cab
    assert math.hypot(poses["b"].x - 23.0, poses["b"].y - 4.5) < 1e-9
    carried = sorted(e["robot"] for e in events if e["kind"] == "world" and e.get("elevator") == "elev_east")
    assert carried == ["a", "b"]
    assert [r.navigator.floor for r in b.robots] == ["2", "2", "1"]  # both navigators swapped maps
    assert world.door_open["d2_elev_east"] and not world.door_open["d1_elev_east"]
    b.close()


def test_a_recharge_away_from_the_charger_fails_and_says_why(write):
    tree = write("t.yaml", "tree: charge_here\nroot:\n  recharge: {seconds: 60}\n")
    start = "robots: [{name: r, start: {x: 3.0, y: 7.5, theta: 0.0, floor: '1'}}]\n"  # in the corridor
    mission = write("m.yaml", f"tree: {tree}\n{start}world: {{battery: 40}}\nlimits: {{seconds: 120}}\n")
    result = run_mission(mission)
    assert result.outcome == "failed"
    assert "not charging: the robot is not at the charger" in result.reason
    (started, charging), = result.trace.events("charging")
    assert charging["level"] == 40.0
    assert not list(result.trace.events("charged"))


def test_a_robot_held_up_until_the_car_door_closed_calls_the_car_again():
    """The robot stands still (for someone, say) just as it sets off into the cab it called, longer than
    the car holds its door open: the door closes in front of it. It drives at the closed door until it
    gives up this try, forgets the door was open, calls the car again and rides it up (before, the
    replan believed the door open and drove at it until the errand failed)."""
    runner = Runner(load_mission(ROOT / "missions" / "delivery.yaml", {"person": "carol", "item": "coffee"}))
    held: list[int] = []  # the tick

    def on_event(event: dict) -> None:
        if (event.get("kind") == "action" and event.get("event") == "start"
                and event.get("action") == "gothrough(d1_elev_east)" and not held):
            runner.robots[0].navigator.pause(HOLD_OPEN + 5.0)
            held.append(runner.ticks)

    runner.watch(on_event)
    result = runner.run()
    trace = result.trace
    assert result.outcome == "succeeded", result.reason
    (held_at,) = held
    closed = [t for t, e in trace.events("world") if e.get("door") == "d1_elev_east" and not e["open"]]
    assert any(held_at < t < held_at + (HOLD_OPEN + 5.0) / DT for t in closed)  # it closed while the robot stood
    actions = [(t, e["action"], e["event"]) for t, e in trace.events("action") if e["event"] in ("done", "failed")]
    failed = [(t, a) for t, a, how in actions if how == "failed"]
    assert [a for _, a in failed] == ["gothrough(d1_elev_east)"]  # one try at the closed door, no more
    forgot = [t for t, e in trace.events("observe") if "-open(d1_elev_east)" in e["fluents"] and t > held_at]
    assert forgot == [failed[0][0]]
    after = [a for t, a, how in actions if how == "done" and t > failed[0][0]]
    assert after[:3] == ["callelevator(elev_east,up)", "gothrough(d1_elev_east)", "changefloor(l2_elev_east)"]
    rides = [t for t, e in trace.events("world") if e.get("elevator") and e.get("robot")]
    assert rides and rides[0] > failed[0][0]


def test_a_robot_shut_in_the_cab_presses_its_floors_button_and_goes_out():
    """The door closed while the robot waited in the cab for its way out to clear: the planner's way
    out is this floor's button (the door opens again), and the simulated car opens without moving."""
    building = load_building("default")
    kb = KnowledgeBase.from_building(building, "l2_elev_east")
    plan = Planner(building, kb, conflicts=PLANNER_CONFLICTS).plan("loc(l2_cor)", optimal=True)
    assert plan.actions == ["changefloor(l2_elev_east)", "approach(d2_elev_east)", "gothrough(d2_elev_east)"]
    kb.state.add("open(d2_elev_east)")  # open: straight out
    assert Planner(building, kb, conflicts=PLANNER_CONFLICTS).plan("loc(l2_cor)").actions == \
        ["approach(d2_elev_east)", "gothrough(d2_elev_east)"]
    events = []
    b = SimBackend(building, [("r", Pose2D(22.5, 4.5, math.pi / 2, "2"))], 0, events.append)
    b.elevators.car["elev_east"] = "2"
    ride = b.robots[0].elevator.ride("elev_east", "2")
    step(b, 2 * DOOR_TIME + DT)
    assert ride.status == "done" and b.world.door_open["d2_elev_east"]
    assert b.world.robot_poses["r"] == Pose2D(22.5, 4.5, math.pi / 2, "2")
    assert not [e for e in events if e["kind"] == "world" and e.get("elevator") and e.get("robot")]  # carried nowhere
    b.close()
