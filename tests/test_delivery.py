"""The delivery mission, headless in the simulation on the default building, checked tick by tick:
to another floor through a door closed by default, through a door found closed, to a person
who is not in their office, and to one who walks about (waited for on his route)."""

from pathlib import Path

import pytest

from app.testing import run_mission

ROOT = Path(__file__).parents[1]
MISSIONS = Path(__file__).parent / "missions"


def done(trace):
    return [(t, e["action"]) for t, e in trace.events("action") if e["event"] == "done"]


def observed(trace):
    return [(t, f) for t, e in trace.events("observe") for f in e["fluents"]]


def said(trace):
    return [e["text"] for _, e in trace.events("hal") if e.get("command") == "say"]


@pytest.fixture(scope="module")
def to_carol():
    return run_mission(ROOT / "missions" / "delivery.yaml", overrides={"person": "carol", "item": "coffee"})


def test_delivery_to_another_floor_takes_the_elevator_and_asks_for_the_closed_door(to_carol):
    trace = to_carol.trace
    assert to_carol.outcome == "succeeded"
    (plan,) = trace.plans()
    actions = [a for _, a in done(trace)]
    assert actions == plan  # carried out as planned: nothing surprised the robot
    ride = actions.index("changefloor(l2_elev_east)")
    assert actions[ride - 3:ride] == ["approach(d1_elev_east)", "callelevator(elev_east,up)", "gothrough(d1_elev_east)"]
    assert actions[-4:] == ["approach(d2_201)", "opendoor(d2_201)", "gothrough(d2_201)", "deliver(carol,coffee)"]
    # The world: the elevator came, carried the robot up; carol opened her door; she took the coffee.
    ticks = dict((a, t) for t, a in done(trace))
    (rode_at, ride_event), = [(t, e) for t, e in trace.events("world") if e.get("elevator")]
    assert ride_event["floor"] == "2"
    assert ticks["gothrough(d1_elev_east)"] < rode_at <= ticks["changefloor(l2_elev_east)"]
    opened = [t for t, e in trace.events("world") if e.get("door") == "d2_201" and e["open"]]
    assert opened and ticks["approach(d2_201)"] < opened[0] <= ticks["opendoor(d2_201)"]
    assert (ticks["deliver(carol,coffee)"], "served(carol,coffee)") in observed(trace)
    # Besides the errand, the robot only greets someone it saw walk up to it or wave (dan walks the
    # second floor's corridor), at once, and with the greeting the mission gives it.
    greets = list(trace.events("greet"))
    assert all(g["activity"] in ("approach", "wave") for _, g in greets)
    spoken = [(t, e["text"]) for t, e in trace.events("hal") if e.get("command") == "say"]
    assert sorted(t for t, text in spoken if text == "Hello!") == [t for t, _ in greets]
    assert [text for _, text in spoken if text != "Hello!"] == ["I am taking the coffee to carol.",
                                                              "I gave the coffee to carol."]
    # The robot is told to stand still at the end.
    commands = [e for _, e in trace.events("hal") if e.get("command") == "velocity"]
    assert commands[-1]["linear"] == commands[-1]["angular"] == 0.0


def test_a_door_found_closed_means_replanning_to_ask_for_it_to_be_opened():
    result = run_mission(MISSIONS / "delivery_door_found_closed.yaml")
    trace = result.trace
    assert result.outcome == "succeeded"
    first, second = trace.plans()
    assert "opendoor(d1_101)" not in first and second[:2] == ["opendoor(d1_101)", "gothrough(d1_101)"]
    closed_at = next(t for t, f in observed(trace) if f == "-open(d1_101)")
    (replan_at, replan), = trace.events("replan")
    assert replan_at == closed_at and replan["plan"] == second
    asked = [e for _, e in trace.events("hal") if e.get("question") == "open_door"]
    assert asked and asked[0]["about"] == "d1_101"
    opener = [e for _, e in trace.events("world") if e.get("door") == "d1_101"]
    assert opener[0] == {"kind": "world", "door": "d1_101", "open": True, "by": "alice"}
    assert [a for _, a in done(trace)][-1] == "deliver(alice,coffee)"


def test_a_person_not_in_their_office_is_asked_about_then_searched_for():
    """bob knows where alice usually is, not where she is today; the robot checks an answer it was
    unsure of, finds bob's knowledge stale, and searches the rooms until it finds her."""
    result = run_mission(MISSIONS / "delivery_not_in_office.yaml")
    trace = result.trace
    assert result.outcome == "succeeded"
    failed = [(t, e["action"], e["reason"]) for t, e in trace.events("action") if e["event"] == "failed"]
    assert failed[0][1:] == ("deliver(alice,coffee)", "nobody answered")
    assert (failed[0][0], "-inside(alice,l1_101)") in observed(trace)
    replans = [e for _, e in trace.events("replan")]
    assert "askploc(bob,alice)" in replans[0]["plan"]
    # bob says l1_101; the recognizer makes it l1_104, unsure, so the robot asks back and takes its second reading.
    (heard_at, heard), = [(t, e) for t, e in trace.events("speech") if e["heard"] == "l1_101"][:1]
    assert heard["recognized"][0][0] == "l1_104" and heard["recognized"][0][1] < 0.6
    assert [e["text"] for t, e in trace.events("asked") if t >= heard_at][0] == "Sorry, did you say l1_104?"
    (fixed_at, fixed), = trace.events("corrected")
    assert fixed["text"] == "l1_101" and fixed["instead_of"] == "l1_104"
    # ... but alice was not there: bob's knowledge is stale, and the robot stops asking him.
    assert (fixed_at, "askploc(bob,alice)", "bob says l1_101, but alice was not there") in failed
    assert (fixed_at, "-knows(bob,ploc(alice))") in observed(trace)
    searched = [a for _, a, _ in failed if a.startswith("searchroom")]
    assert searched and all(a.startswith("searchroom(alice,") for a in searched)
    found = next(t for t, f in observed(trace) if f == "inside(alice,l1_102)")
    assert (found, "searchroom(alice,l1_102)") in done(trace)
    assert [a for _, a in done(trace)][-1] == "deliver(alice,coffee)"
    assert "inside(alice,l1_104)" not in [f for _, f in observed(trace)]  # the misreading never reached the plan


def test_a_person_who_walks_about_is_waited_for_on_his_route():
    """dan walks between the corridor, the lab and his office; the robot misses him in the corridor,
    asks eve in the lab (she does not know), asks her whether she is dan, and with nobody else there
    waits in the lab, on his route, for him to come by (skills.people.WALKER_WAIT); he does."""
    from skills.people import WALKER_WAIT

    result = run_mission(ROOT / "missions" / "delivery.yaml", overrides={"person": "dan", "item": "coffee"})
    trace = result.trace
    assert result.outcome == "succeeded"
    failed = [(t, e["action"], e.get("reason")) for t, e in trace.events("action") if e["event"] == "failed"]
    assert [f[1:] for f in failed] == [("deliver(dan,coffee)", "nobody answered"),
                                       ("askploc(eve,dan)", "eve does not know where dan is")]
    assert [t for t, f in observed(trace) if f == "-inside(dan,l2_cor)"] == [failed[0][0]]
    (begun,) = [t for t, e in trace.events("action") if e["action"] == "searchroom(dan,l2_lab)"
                and e["event"] == "start"]
    lab = [(t, e["people"]) for t, e in trace.events("detected") if e["room"] == "l2_lab"]
    assert lab[0][0] == begun and len(lab[0][1]) == 1  # eve, at her desk: asked first, not dan
    asked = [(t, e["text"]) for t, e in trace.events("hal") if e.get("question") == "identity"]
    assert asked[0][1] == "Excuse me, are you dan?" and len(asked) == 2
    came, found = lab[1][0], next(t for t, f in observed(trace) if f == "inside(dan,l2_lab)")
    assert begun < asked[0][0] < came < asked[1][0] < found  # someone came by while it waited: dan
    assert came - begun <= WALKER_WAIT / 0.1 + 50  # within the wait (ticks of 0.1 s), the drive and eve's answer
    assert (found, "searchroom(dan,l2_lab)") in done(trace)
    assert not list(trace.events("told_wrong"))  # nobody is blamed: eve did not know, and said so
    assert [a for _, a in done(trace)][-1] == "deliver(dan,coffee)"


def test_ctrl_c_during_a_delivery_stops_the_robot_writes_the_trace_and_exits_130(tmp_path, monkeypatch, capsys):
    import json

    from app.cli import main
    from app.run.runner import Runner

    real_step = Runner.tick

    def tick(self):
        if self.ticks == 60:  # mid-drive: Ctrl-C arrives while the tree is running
            self.backend.step = lambda dt: (_ for _ in ()).throw(KeyboardInterrupt())
        return real_step(self)

    monkeypatch.setattr(Runner, "tick", tick)
    trace = tmp_path / "t.jsonl"
    assert main(["run", str(ROOT / "missions" / "delivery.yaml"), "--trace", str(trace)]) == 130
    assert "interrupted; the robot was stopped" in capsys.readouterr().err
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert records[-1]["tick"] == 61
    moving = [e for r in records[:-1] for e in r.get("events", []) if e.get("command") == "velocity"]
    assert moving[-1]["linear"] > 0.0  # it was driving
    stop = {"kind": "hal", "robot": "bwibot", "command": "velocity", "linear": 0.0, "angular": 0.0}
    assert stop in records[-1]["events"]
    assert records[-1]["events"][-1]["reason"] == "interrupted"
