"""The shopping mission, headless in the simulation: bob asks the robot for something; CORPP's
questions find out it is coffee for alice in l1_101; the robot delivers it."""

from pathlib import Path

import pytest

from app.testing import run_mission

MISSION = Path(__file__).parents[1] / "missions" / "shopping.yaml"


@pytest.fixture(scope="module")
def shopping(tmp_path_factory):
    return run_mission(MISSION, overrides={"policies": str(tmp_path_factory.mktemp("policies"))})


def test_the_request_is_identified_by_questions_then_delivered(shopping):
    trace = shopping.trace
    assert shopping.outcome == "succeeded"
    asked = [(t, e) for t, e in trace.events("hal") if e.get("command") == "ask_voice"]
    heard = [(t, e) for t, e in trace.events("heard")]
    (identified_at, identified), = trace.events("identified")
    assert (identified["item"], identified["room"], identified["person"]) == ("coffee", "l1_101", "alice")
    dialog = [e for t, e in asked if t <= identified_at]
    assert 1 <= len(dialog) == identified["questions"] == len(heard) <= 8
    assert all(e["question"] in ("request", "confirm") for e in dialog)
    answers = [e for t, e in trace.events("person") if t <= identified_at]
    assert {e["person"] for e in answers} == {"bob"}  # bob, in the lab with the robot, answers
    # Then the plan, for the identified goal, from what bob said about where alice is.
    (plan,) = trace.plans()
    assert plan[-1] == "deliver(alice,coffee)" and plan[-3:-1] == ["approach(d1_101)", "gothrough(d1_101)"]
    assert min(t for t, e in trace.events("planner") if e["call"] == "plan") >= identified_at
    assert (identified_at, "inside(alice,l1_101)") in [(t, f) for t, e in trace.events("observe") for f in e["fluents"]]
    delivered = [e for _, e in trace.events("person") if e["person"] == "alice"]
    assert delivered and delivered[-1]["says"] == "yes"
