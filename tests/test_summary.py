"""The run summary says what happened: every action, failures with their reasons, each question with
its answer, what was said; and the distance it gives is the distance driven."""

import json
import math

from app.cli import main
from app.run.mission import load_mission
from app.run.runner import Runner
from app.run.summary import Summary


def test_the_summary_lists_everything_wrapped():
    s = Summary()
    actions = [f"approach(d{i})" for i in range(15)]
    for a in actions:
        s.event({"kind": "action", "action": a, "event": "done"})
    s.event({"kind": "hal", "command": "say", "text": "On my way."})
    s.event({"kind": "hal", "command": "show", "text": "On my way."})
    s.event({"kind": "hal", "command": "ask_voice", "text": "Where is alice?"})
    s.event({"kind": "person", "person": "bob", "says": "l1_101"})
    s.event({"kind": "hal", "command": "ask_screen", "text": "Could you open d3?"})
    s.event({"kind": "failed", "skill": "open_door", "reason": "nobody could open d3"})
    s.event({"kind": "action", "action": "opendoor(d3)", "event": "failed", "reason": "nobody could open d3"})
    lines = s.lines(10.0, 1.0, width=60)
    text = "\n".join(lines)
    assert all(len(line) <= 60 for line in lines)
    assert all(a in text for a in actions) and "..." not in text and "done (15)" in text
    assert '"Where is alice?" -> bob: "l1_101"' in text
    assert '"Could you open d3?" -> no answer' in text
    assert text.count("nobody could open d3") == 1 and "failed: opendoor(d3): nobody could open d3" in text
    assert text.count("On my way.") == 1
    assert "2 questions asked" in text
    data = s.as_dict(10.0, 1.0)
    assert data["questions"][0] == {"question": "Where is alice?", "answer": "l1_101", "by": "bob", "heard": "",
                                    "score": None}
    assert data["failed"] == [{"what": "opendoor(d3)", "why": "nobody could open d3"}]


def test_the_summary_says_how_sure_the_cheapest_plans_are():
    s = Summary()
    for cheapest in ("within 10 steps", "proven", "within 12 steps", "within 10 steps"):
        s.event({"kind": "planner", "call": "plan", "optimal": True, "cheapest": cheapest})
    s.event({"kind": "planner", "call": "plan", "optimal": False})  # a shortest plan claims nothing
    line = "3 the cheapest within 10 or 12 steps (a longer plan may be cheaper)"
    assert f"  plans: 1 proven cheapest; {line}" in s.lines(10.0, 1.0, width=200)
    assert s.as_dict(10.0, 1.0)["plans"] == f"1 proven cheapest; {line}"


def test_summary_json_is_one_document(repo, capsys):
    assert main(["run", str(repo / "missions" / "delivery.yaml"), "--summary", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["plans"].startswith("1 the cheapest within")  # the delivery's plan, not proven
    assert data["outcome"] == "succeeded" and data["actions"][-1] == "deliver(alice,coffee)"
    assert data["questions"][0]["answer"] == "yes" and data["said"] == [
        "I am taking the coffee to alice.", "I gave the coffee to alice."]


def test_a_drive_into_a_wall_fails_with_the_reason_and_the_distance_is_what_odometry_shows(repo):
    runner = Runner(load_mission(repo / "missions" / "square.yaml", {"side": -1.0}), trace=False)
    odometry, last = 0.0, runner.robots[0].base.odometry().pose
    result = None
    while not runner.lifecycle.finished:
        runner.tick()
        pose = runner.robots[0].base.odometry().pose
        odometry += math.hypot(pose.x - last.x, pose.y - last.y)
        last = pose
    result = runner.result()
    runner.backend.close()
    assert result.outcome == "failed" and "no progress for 3 s" in result.reason and "in the way" in result.reason
    assert result.time < 60  # not the whole time allowed
    assert abs(runner.summary.distance - odometry) < 0.1
    assert runner.summary.distance < 8 * 1.05  # at most the two laps it was asked to drive


def test_odometry_does_not_spin_when_driving_backwards(repo):
    runner = Runner(load_mission(repo / "missions" / "square.yaml", {"side": -1.0}), trace=False)
    for _ in range(25):
        runner.tick()
    pose = runner.robots[0].base.odometry().pose
    runner.backend.close()
    assert pose.x < -0.9 and abs(pose.y) < 0.05 and abs(pose.theta) < 0.05


def test_with_speech_the_summary_says_what_was_recognized():
    s = Summary()
    s.event({"kind": "hal", "command": "ask_voice", "text": "Please take it and say yes."})
    s.event({"kind": "person", "person": "alice", "says": "yes"})
    s.event({"kind": "speech", "heard": "yes", "recognized": [["yes", 0.93], ["no", 0.07]]})
    text = "\n".join(s.lines(1.0, 1.0))
    assert '-> alice: "yes" (spoken; recognized "yes", 0.93)' in text
