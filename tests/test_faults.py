"""Faults injected on purpose (hal/sim/faults.py), one scenario each, headless from the mission files:
the delivery completes, or ends safely with the reason when it cannot; the robot never touches a
wall or a person (ground truth, tick by tick: hal/sim/safety.py); and the trace shows the fault and
the recovery."""

import math
import re
from pathlib import Path

import pytest

from app.run.mission import load_mission
from app.run.runner import Runner
from app.run.trace import Trace
from hal.sim.faults import FaultError, parse_fault
from hal.sim.safety import Safety, SafetyWatch
from tests.conftest import data_set

ROOT = Path(__file__).parents[1]
DELIVERY = ROOT / "missions" / "delivery.yaml"
MISSIONS = Path(__file__).parent / "missions"
GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"


def run(mission: Path, *faults: str, **options) -> tuple[str, str, Trace, Safety]:
    runner = Runner(load_mission(mission, options.get("overrides"), faults=[parse_fault(f) for f in faults]))
    watch = SafetyWatch(runner.backend)
    result = runner.run(after_tick=watch.step)
    assert result.trace is not None
    assert watch.safety.collisions == 0, watch.safety.where
    return result.outcome, result.reason, result.trace, watch.safety


def events(trace: Trace, kind: str, **match) -> list[tuple[int, dict]]:
    return [(t, e) for t, e in trace.events(kind) if all(e.get(k) == v for k, v in match.items())]


def stopped_at_the_end(trace: Trace) -> bool:
    velocities = [e for _, e in trace.events("hal") if e.get("command") == "velocity"]
    return velocities[-1]["linear"] == 0.0 and velocities[-1]["angular"] == 0.0


def test_faults_are_spelled_kind_at_time_with_arguments_and_mistakes_say_what_is_wrong():
    fault = parse_fault("person_wrong@12.5:alice,seconds=60")
    assert (fault.kind, fault.at, fault.args) == ("person_wrong", 12.5, {"person": "alice", "seconds": 60.0})
    assert parse_fault(fault.spelled()) == fault
    assert parse_fault("kidnap@40").arg("location") == ""
    for text, problem in [("lidar_dropout", "not KIND@TIME"), ("lidar_drop@3", "did you mean 'lidar_dropout'"),
                          ("door_jam@3", "door_jam needs door"), ("kill@-1", "0 or more"),
                          ("lidar_dropout@3:x", "seconds is a number"), ("kill@3:1", "takes 0 argument"),
                          ("lidar_spurious@1:returns=2.5", "whole number"),
                          ("kidnap@1:place=x", "no argument .place.")]:
        with pytest.raises(FaultError, match=problem):
            parse_fault(text)


def test_a_silent_lidar_stops_the_robot_until_scans_come_back():
    outcome, _, trace, _ = run(DELIVERY, "lidar_dropout@20:5")
    assert outcome == "succeeded"
    (began, _), (ended, _) = events(trace, "fault", fault="lidar_dropout")
    (silent, _), = events(trace, "nav", event="sensor silent")
    (back, e), = events(trace, "nav", event="sensor back")
    assert began < silent <= began + 11 and ended <= back <= ended + 1  # within a second, at 10 ticks a second
    stops = [t for t, e in trace.events("hal") if e.get("command") == "velocity" and e["linear"] == 0.0]
    assert silent in stops  # it stopped the moment it noticed ...
    assert not [t for t, e in trace.events("hal") if e.get("command") == "velocity" and e["linear"] != 0.0
                and silent < t < back]  # ... and did not move until it could see again


def test_a_lidar_silent_for_good_ends_the_mission_safely_with_the_reason():
    outcome, reason, trace, _ = run(DELIVERY, "lidar_dropout@20:500")
    assert outcome == "failed" and "the lidar has been silent for 30 s" in reason
    assert stopped_at_the_end(trace)


def test_phantom_returns_are_cleared_and_do_not_stop_a_delivery():
    outcome, _, trace, _ = run(DELIVERY, "lidar_spurious@15:10")
    assert outcome == "succeeded"
    (began, _), (ended, _) = events(trace, "fault", fault="lidar_spurious")
    assert ended - began == 100
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_slipping_wheels_are_corrected_by_localization():
    runner = Runner(load_mission(DELIVERY, faults=[parse_fault("odometry_slip@15:10,slip=0.4")]))
    world, robot = runner.backend.world, runner.backend.robots[0]
    errors: list[tuple[float, float, float]] = []  # (time, odometry's error, localization's error)
    start = world.robot_poses["bwibot"]

    def watch() -> None:
        truth, odom, belief = world.robot_poses["bwibot"], robot.base.odometry().pose, robot.navigator.pose()
        # the odometry frame starts at the origin, turned as the robot started
        c, s = math.cos(start.theta), math.sin(start.theta)
        ox, oy = start.x + c * odom.x - s * odom.y, start.y + s * odom.x + c * odom.y
        errors.append((world.now, math.hypot(ox - truth.x, oy - truth.y), math.hypot(belief.x - truth.x,
                                                                                       belief.y - truth.y)))

    result = runner.run(after_tick=watch)
    assert result.outcome == "succeeded"
    odometry = max(e for t, e, _ in errors if 25 <= t <= 30)
    assert odometry > 2.5  # the wheels counted metres the robot did not go (1.7 m of drift without the slip) ...
    assert max(e for t, _, e in errors if t >= 30) < 0.3  # ... and the scans put it right


@pytest.fixture(scope="module")
def kidnapped() -> tuple[str, str, Trace, Safety]:
    """The delivery whose robot is carried into bob's office at 20 s: one run, read by two tests."""
    return run(DELIVERY, "kidnap@20:l1_110")


def test_a_kidnapped_robot_finds_it_is_lost_relocalizes_in_place_and_delivers(kidnapped):
    outcome, _, trace, _ = kidnapped
    assert outcome == "succeeded"
    (carried, fault), = events(trace, "fault", fault="kidnap")
    assert fault["to"][2] == "1"
    (lost, recovery), = events(trace, "nav", event="recovery")
    (found, recovered), = events(trace, "nav", event="recovered")
    assert carried < lost < found and recovery["recovery"] == recovered["recovery"] == "relocalize"
    assert recovery["fit"] < 0.5 < recovered["fit"]  # its scans fitted the map again
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_a_robot_carried_into_one_of_several_rooms_alike_asks_which_and_delivers(kidnapped):
    """Bob's office is one of six alike (three of them turned half round): from inside, the scans fit
    them all as well, so the robot asks, and bob's answer starts its filter in the right one."""
    outcome, _, trace, _ = kidnapped
    assert outcome == "succeeded"
    (carried, _), = events(trace, "fault", fault="kidnap")
    (found, _), = events(trace, "nav", event="recovered")
    (unsure, failed), = [(t, e) for t, e in events(trace, "nav", event="failed") if t == found]
    assert failed["reason"].startswith("unsure: its scans fit as well in l1_")
    (asked, question), = events(trace, "asked", question="where_am_i")
    assert asked == unsure and "not sure where I am" in question["text"]
    (told, _), = events(trace, "told_where", place="l1_110")  # bob, in his office
    assert carried < found <= told < asked + 40
    assert len(events(trace, "nav", event="recovery")) == 1  # no second relocalization: it knew
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_a_robot_carried_off_plans_again_from_where_it_relocalized_not_from_where_it_was():
    """The soak run's robot, carried from one part of GDC floor 3 to another, relocalized right but kept
    replanning from the room it had been taken from, and failed the same way until the patrol ended."""
    outcome, _, trace, _ = run(MISSIONS / "delivery_kidnapped_behind_a_door.yaml")
    assert outcome == "succeeded"
    (carried, _), = events(trace, "fault", fault="kidnap")
    (jammed, _), = events(trace, "fault", fault="door_jam")
    (found, recovered), = events(trace, "nav", event="recovered")
    assert carried < found and recovered["fit"] > 0.9 and jammed < found + 20  # shut just after it found itself
    (failed, action), = events(trace, "action", action="approach(d1_101)", event="failed")
    assert "no path" in action["reason"]
    # where its localization put it: in the lab, at once or (unsure between the lab and l1_112, as with a
    # lidar at the base's centre) when the person there said
    told = [t for t, _ in events(trace, "told_where", place="l1_lab")]
    lab = events(trace, "observe", fluents=["loc(l1_lab)"])[0][0]
    assert lab <= failed and told in ([], [lab])
    replan = [e for t, e in trace.events("replan") if t >= failed][0]
    assert replan["plan"][0] == "approach(d1_lab)"  # from the lab, not from the corridor it was carried from
    assert events(trace, "door_jammed", door="d1_lab")
    assert events(trace, "action", action="gothrough(d1_103_lab)", event="done")
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")
    assert stopped_at_the_end(trace)


@pytest.mark.data("utexas_gdc")
def test_a_robot_carried_into_a_room_that_looks_like_another_notices_at_once_and_relocalizes():
    """The soak run's robot, carried from l3_800 to l3_414 on GDC floor 3 on its way to d3_600: its
    filter settled on a room alike 40 m off (the fit came back to 0.8), the lidar's walls drawn at the
    wrong pose boxed it in on the costmap, and every stop failed "no path" until the patrol ended."""
    runner = Runner(load_mission(ROOT / "missions" / "patrol.yaml", {"targets": ["d3_600"]}, str(GDC3), 0,
                                 start="l3_800", faults=[parse_fault("kidnap@20:l3_414")]))
    watch = SafetyWatch(runner.backend)
    result = runner.run(after_tick=watch.step)
    trace = result.trace
    assert result.outcome == "succeeded" and watch.safety.collisions == 0
    (carried, _), = events(trace, "fault", fault="kidnap")
    (lost, recovery), = events(trace, "nav", event="recovery")
    (found, recovered), = events(trace, "nav", event="recovered")
    assert carried < lost <= carried + 10  # within a second: three corrections in a row that misfit
    assert recovery["recovery"] == "relocalize" and "stopped fitting" in recovery["reason"]
    assert recovery["fit"] < 0.5 < 0.9 < recovered["fit"]
    # l3_414 and another office (l3_802 or l3_728: which one scores as well depends on the scan) look alike
    # from inside; nobody is there to say which, so it goes on by its best guess, the right one
    (unsure, failed), = events(trace, "nav", event="failed")
    alike = re.match(r"unsure: its scans fit as well in (l3_\d+), ", failed["reason"])
    assert unsure == found and alike and alike.group(1) in ("l3_802", "l3_728"), failed["reason"]
    (went, on), = trace.events("went_on")
    assert went == unsure + 201 and on["guess"] == "l3_414"  # after the question's 20 s
    assert runner.summary.notes == ["nobody here could say which room this is: it went on believing it was in "
                                    "l3_414, and may have been in a room alike"]
    assert not list(trace.events("skipped"))
    (_, done), = trace.events("patrol_done")
    assert done["visits"] == 1


@pytest.mark.data("utexas_gdc")
def test_a_doorway_too_tight_to_pass_is_left_for_the_errand_and_the_robot_goes_round():
    """The soak run's end at 5.3 h: with d3_414b1 jammed, the way into l3_414b was d3_414b2, whose doorway
    on the real map leaves the robot a few centimetres; it got stuck there, backed off into l3_500 and,
    still believed facing the door, was planned through it from a room the door is not in, three times."""
    runner = Runner(load_mission(ROOT / "missions" / "patrol.yaml", {"targets": ["d3_414b3"]}, str(GDC3), 0,
                                 start="l3_500", faults=[parse_fault("door_jam@0:d3_414b1")]))
    result = runner.run()
    trace = result.trace
    assert result.outcome == "succeeded"
    (stuck, failed), = events(trace, "action", action="gothrough(d3_414b2)", event="failed")
    assert failed["reason"].startswith("stuck: no closer to the goal")
    assert events(trace, "observe", fluents=["impassable(d3_414b2)"])[0][0] == stuck
    replan = [e for t, e in trace.events("replan") if t == stuck][0]
    assert not [a for a in replan["plan"] if "d3_414b2" in a]  # another way in, by l3_414a and l3_414
    assert replan["plan"][-1] == "approach(d3_414b3)"
    assert len(events(trace, "action", event="failed")) == 1
    (_, done), = trace.events("patrol_done")
    assert done["visits"] == 1


def test_a_jammed_door_is_given_up_on_and_the_robot_goes_round_by_another():
    outcome, _, trace, _ = run(MISSIONS / "delivery_door_jammed.yaml")
    assert outcome == "succeeded"
    (tried, _), = events(trace, "door_jammed", door="d1_lab")
    replan = [e for t, e in trace.events("replan") if t >= tried][0]
    assert replan["reason"] == "opendoor(d1_lab) failed: d1_lab is jammed" and "gothrough(d1_103_lab)" in replan["plan"]
    assert not [e for t, e in trace.events("action") if t > tried and e["action"] == "opendoor(d1_lab)"]


def test_a_door_nobody_answers_for_is_asked_about_once_then_the_robot_goes_another_way():
    outcome, _, trace, _ = run(MISSIONS / "delivery_nobody_at_the_door.yaml")
    assert outcome == "succeeded"
    asked = [e for _, e in trace.events("action") if e["action"] == "opendoor(d1_lab)" and e["event"] == "failed"]
    assert [e["reason"] for e in asked] == ["nobody answered"]  # once, not until max_failures
    (failed, _), = events(trace, "observe", fluents=["unattended(d1_lab)"])
    replan = [e for t, e in trace.events("replan") if t >= failed][0]
    assert "opendoor(d1_lab)" not in replan["plan"] and "gothrough(d1_103_lab)" in replan["plan"]
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_an_elevator_out_of_service_is_reported_when_there_is_no_other():
    outcome, reason, trace, _ = run(DELIVERY, "elevator_out@0:elev_east", overrides={"person": "carol"})
    assert outcome == "failed"
    assert "elev_east is out of service" in reason and "no new plan" in reason
    assert len(events(trace, "elevator_out_of_service", elevator="elev_east")) == 1  # called once, not again
    assert stopped_at_the_end(trace)


def test_a_person_who_answers_wrongly_is_not_believed_twice():
    outcome, _, trace, _ = run(MISSIONS / "delivery_wrong_answer.yaml")
    assert outcome == "succeeded"
    said = [e["says"] for _, e in trace.events("person") if e.get("person") == "bob"]
    assert said and said[0] not in ("l1_101", "l1_102")  # neither what he believes nor the truth
    assert any(f == "-knows(bob,ploc(alice))" for _, e in trace.events("observe") for f in e["fluents"])
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_a_person_who_walks_away_mid_question_is_asked_again():
    outcome, _, trace, _ = run(DELIVERY, "person_leaves@0:alice")
    assert outcome == "succeeded"
    (left, walked), = [(t, e) for t, e in trace.events("person") if "walks_to" in e]
    assert walked["person"] == "alice"
    failed = [e for t, e in trace.events("action") if t >= left and e["event"] == "failed"]
    assert failed and failed[0]["action"] == "deliver(alice,coffee)" and failed[0]["reason"] == "alice walked away"
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")


def test_a_jammed_door_given_a_time_is_freed_as_it_was():
    faults = [parse_fault("door_jam@1:d1_lab,seconds=2"), parse_fault("door_jam@1:d1_103_lab")]
    runner = Runner(load_mission(ROOT / "missions" / "square.yaml", faults=faults))
    world = runner.backend.world
    for _ in range(25):
        runner.tick()
    assert not world.door_open["d1_lab"] and world.jammed == {"d1_lab", "d1_103_lab"}
    for _ in range(15):
        runner.tick()
    assert world.door_open["d1_lab"] and world.jammed == {"d1_103_lab"}  # open again, as before; the other for good
    assert not world.door_open["d1_103_lab"]
    result = runner.run()
    ends = [e for _, e in result.trace.events("fault") if e["event"] == "end"]
    assert [e["fault"] for e in ends] == ["door_jam"]


def test_a_glitching_battery_reading_is_not_believed():
    outcome, _, trace, _ = run(DELIVERY, "battery_glitch@5:40,reading=0")
    assert outcome == "succeeded"
    refused = [e for _, e in trace.events("battery_reading_refused")]
    assert refused and all(e["reading"] == 0.0 and e["believed"] > 90 for e in refused)
    assert not any(f.startswith("battery(0)") for _, e in trace.events("observe") for f in e["fluents"])


def test_faults_in_a_mission_file_and_on_the_command_line_are_checked_with_located_errors(tmp_path):
    import subprocess
    import sys

    from world.diagnostics import LoadError

    mission = tmp_path / "m.yaml"
    mission.write_text(f"mission: m\nbuilding: default\ntree: {ROOT / 'trees' / 'square.yaml'}\nworld:\n"
                       "  faults:\n    - door_jam@0:d1_10\n    - {kind: lidar_dropout, at: soon}\n"
                       "    - {kind: kidnap, at: 1, robot: r9}\n")
    with pytest.raises(LoadError) as error:
        load_mission(mission)
    text = str(error.value)
    assert f"{mission}:6:7: world.faults: door_jam: no door 'd1_10' (did you mean 'd1_110'" in text
    assert f"{mission}:7:7: world.faults: lidar_dropout: the time is a number, not 'soon'" in text
    assert "a kidnap fault is for robot 'r9', which the mission does not have" in text
    bad = subprocess.run([sys.executable, "-m", "app", "run", "square", "--fault", "lidar_dropout@x"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and bad.stderr.startswith("usage: bwi run")
    assert "argument --fault: lidar_dropout: the time is a number, not 'x'" in bad.stderr
    over_ros = subprocess.run([sys.executable, "-m", "app", "run", "square", "--hal", "ros", "--fault", "kill@3"],
                              cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert over_ros.returncode == 2 and "faults are made in the simulation; a robot over ros meets its own" in \
        over_ros.stderr


def test_a_run_with_faults_drawn_at_random_is_the_same_every_time():
    def trace_of() -> list:
        runner = Runner(load_mission(ROOT / "missions" / "square.yaml", faults=[parse_fault("kidnap@3"),
                                                                                 parse_fault("lidar_spurious@1:4")]))
        return runner.run().trace.records

    first = trace_of()
    assert [e["fault"] for r in first for e in r.get("events", []) if e["kind"] == "fault"] == \
        ["lidar_spurious", "kidnap", "lidar_spurious"]
    assert first == trace_of()


def test_a_robot_whose_scans_fit_nowhere_after_relocalizing_asks_which_room_it_is_in():
    # Carried into bob's office while its lidar sees mostly phantoms: the global search finds no place
    # the scans fit, so it asks; bob says where they are, and it starts its filter over that room.
    outcome, _, trace, _ = run(DELIVERY, "kidnap@20:l1_110", "lidar_spurious@20:45,returns=300")
    assert outcome == "succeeded"
    (recovered, e), = events(trace, "nav", event="recovered")[:1]
    assert e["fit"] < 0.5
    (lost, failed), = [(t, e) for t, e in events(trace, "nav", event="failed") if t == recovered]
    assert failed["reason"].startswith("lost: its scans fit nowhere on the map of floor 1")
    (asked, question), = events(trace, "asked", question="where_am_i")[:1]
    assert asked == lost and question["text"] == "Excuse me, I am lost. Which room is this?"
    (said, answer), = [(t, e) for t, e in trace.events("person") if t > asked][:1]
    assert (answer["person"], answer["says"]) == ("bob", "l1_110")
    (told, where), = events(trace, "told_where")[:1]
    assert where["place"] == "l1_110" and told <= said + 1
    assert events(trace, "action", action="deliver(alice,coffee)", event="done")
