"""The concierge mission, headless in the simulation: bob, in his office, asks in his own words (the
Figure 10 conversation); the robot asks what it could not make out, confirms, brings the calendar
to alice, comes back, asks whether that was right, and learns "calander" and "day planner". The
next run, from the lexicon it kept, understands bob's first sentence without a question."""

import json
from pathlib import Path

import pytest

from app.testing import run_mission

MISSION = Path(__file__).parents[1] / "missions" / "concierge.yaml"
ROOT = "concierge"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    lexicon = tmp_path_factory.mktemp("lexicon")
    first = run_mission(MISSION, overrides={"lexicon": str(lexicon)})
    learned = json.loads((lexicon / "lexicon.json").read_text())
    second = run_mission(MISSION, overrides={"lexicon": str(lexicon)})
    return first, learned, second


def asked(trace):
    """What the dialog asked (hand_over asks too)."""
    return [(t, e["text"]) for t, e in trace.events("asked")
            if e["skill"] in ("understand_command", "learn_from_conversation")]


def test_the_dialog_asks_until_it_knows_then_plans_for_what_was_confirmed(runs):
    first, _, _ = runs
    trace = first.trace
    assert first.outcome == "succeeded"
    questions = [text for _, text in asked(trace)]
    assert questions[:5] == ["How can I help?", "What should I bring to alice?",
                             "Sorry, I didn't understand. What should I bring to alice?",
                             "Sorry, I didn't understand. What should I bring to alice?",
                             "You want me to bring calendar to alice?"]
    (understood_at, understood), = trace.events("understood")
    assert understood["goal"] == "served(alice,calendar)" and understood["questions"] == 4  # besides "How can I help?"
    # Tick by tick: understanding runs while the questions are out, and the plan comes after it.
    path = next(p for p in trace.paths if p.endswith("understand_command"))
    history = trace.history(path)
    assert history[understood_at - 1] == "SUCCESS" and set(history[:understood_at - 1]) == {"RUNNING"}
    first_plan = min(t for t, e in trace.events("planner") if e["call"] == "plan")
    assert first_plan >= understood_at
    plan, back = trace.plans()[:2]
    assert plan[-1] == "deliver(alice,calendar)" and back[-1] == "gothrough(d1_110)"  # back to bob
    answers = [(t, e) for t, e in trace.events("person")]
    assert {e["person"] for t, e in answers if t <= understood_at} == {"bob"}
    (done_at, _), = [(t, e) for t, e in trace.events("asked") if e["text"] == "Did I do the right thing?"]
    delivered_at = max(t for t, e in answers if e["person"] == "alice")
    assert delivered_at < done_at  # asked after the delivery, back in the lab, and bob answers
    assert [e["says"] for t, e in answers if t > done_at] == ["yes"]


def test_what_the_conversation_taught_is_kept_and_used_the_next_time(runs):
    first, learned, second = runs
    (_, event), = first.trace.events("learned")
    assert sorted(event["words"]) == ["calander", "day planner"] and event["version"] == 1
    assert sorted(word for word, _, meaning in learned["entries"] if meaning == "i_calendar") == \
        ["calander", "day_planner"]
    assert second.outcome == "succeeded"
    questions = [text for _, text in asked(second.trace)]
    assert questions == ["How can I help?", "You want me to bring calendar to alice?", "Did I do the right thing?"]
    (_, understood), = second.trace.events("understood")
    assert understood["questions"] == 1 and understood["not_understood"] == 0


@pytest.mark.data("utexas_gdc")
def test_the_concierge_works_on_gdc_with_a_people_file(tmp_path, monkeypatch, capsys):
    from app.cli import main
    from tests.conftest import data_set

    people = tmp_path / "people.yaml"
    people.write_text("people:\n  bob: {office: l3_414b}\n  alice: {office: l3_508, title: the professor}\n"
                      "items:\n  calendar: {aliases: [planner]}\n")
    monkeypatch.setenv("BWI_DATA", str(tmp_path / "data"))
    gdc = str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml")
    assert main(["run", "concierge", "--building", gdc, "--people", str(people), "--start", "l3_414b",
                 "--summary", "json", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "succeeded" and "deliver(alice,calendar)" in json.dumps(summary)
    assert (tmp_path / "data" / "learned" / "lexicon.json").exists()


def test_requests_repeat_and_the_second_is_taken_with_what_the_first_taught(tmp_path):
    run = run_mission(MISSION, overrides={"lexicon": str(tmp_path), "requests": 2})
    assert run.outcome == "succeeded"
    questions = [text for _, text in asked(run.trace)]
    assert questions.count("How can I help?") == 2 and questions.count("Did I do the right thing?") == 2
    assert [e["version"] for _, e in run.trace.events("learned")] == [1, 2]
