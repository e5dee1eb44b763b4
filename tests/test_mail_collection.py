"""The mail collection mission on the default building, headless in the simulation: carol and dan
passed their mail to eve, so the robot visits alice, bob and eve, and never carol or dan."""

from pathlib import Path

import pytest

from app.testing import run_mission

MISSION = Path(__file__).parents[1] / "missions" / "mail_collection.yaml"


@pytest.fixture(scope="module")
def collected():
    return run_mission(MISSION)


def test_everyone_is_asked_for_except_those_who_passed_their_mail(collected):
    trace = collected.trace
    assert collected.outcome == "succeeded"
    (_, goal), = trace.events("goal")
    assert goal["goal"] == " and ".join(f"mailcollected({p})" for p in ("alice", "bob", "carol", "dan", "eve"))
    (plan,) = trace.plans()
    done = [e["action"] for _, e in trace.events("action") if e["event"] == "done"]
    assert done == plan
    collects = [a for a in done if a.startswith("collectmail")]
    assert collects == ["collectmail(alice)", "collectmail(bob)", "collectmail(eve)"]
    assert not any(a.endswith(("(d2_201)", "(d2_210)")) for a in done)  # carol's and dan's offices
    # eve is on the second floor: the elevator comes between bob and eve.
    assert done.index("collectmail(bob)") < done.index("changefloor(l2_elev_east)") < done.index("collectmail(eve)")


def test_mail_passed_on_is_collected_with_the_receivers(collected):
    trace = collected.trace
    asked = [e for _, e in trace.events("hal") if e.get("command") == "ask_voice"]
    hello = [e["text"].split(",")[0] for e in asked if e["question"] != "heard_right"]
    assert hello == ["Hello alice", "Hello bob", "Hello eve"]
    # An answer the recognizer was unsure of is checked with the same person, and nothing else is asked.
    checks = [e["text"] for e in asked if e["question"] == "heard_right"]
    assert all(c.startswith("Sorry, did you say ") for c in checks)
    eve_at = next(t for t, e in trace.events("action") if e["action"] == "collectmail(eve)" and e["event"] == "done")
    progress = [e for t, e in trace.events("planner") if e["call"] == "progress" and t == eve_at]
    assert progress[0]["by"] == "collectmail(eve)"
    said = [e["text"] for _, e in trace.events("hal") if e.get("command") == "say"]
    assert said == ["I am collecting the mail.", "I have everyone's mail."]
