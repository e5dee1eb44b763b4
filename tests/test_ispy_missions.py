"""The I Spy and fetch missions, headless in the simulation from their YAML files: the robot explores
the four objects on the table with its arm, plays I Spy with ann (who uses the real players' words
for the I Spy objects the things are made like), keeps what the words mean, and then brings ann
"the full red bottle" by those words. Checked tick by tick."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.testing import run_mission
from tests.conftest import link_data_sets

MISSIONS = Path(__file__).parents[1] / "missions"
pytestmark = pytest.mark.data("ispy")
TABLE = ["o1_water_bottle_full", "o1_water_bottle_empty", "o1_red_water_bottle", "o1_soda_can_full"]
BEHAVIOURS = ["arm_reach", "arm_grasp", "arm_lift", "arm_hold", "arm_lower", "arm_drop", "arm_push", "arm_press"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    data = link_data_sets(tmp_path_factory.mktemp("data"))  # ispy.yaml's data://ispy is found there too
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("BWI_DATA", str(tmp_path_factory.mktemp("nothing_taught")))
        unlearned = run_mission(MISSIONS / "fetch.yaml")
        patch.setenv("BWI_DATA", str(data))
        game = run_mission(MISSIONS / "ispy.yaml")
        kept = json.loads((data / "learned" / "ispy.json").read_text())
        fetch = run_mission(MISSIONS / "fetch.yaml")
    return unlearned, game, kept, fetch


def test_the_game_explores_each_object_then_plays_rounds_tick_by_tick(runs):
    _, game, kept, _ = runs
    trace = game.trace
    assert game.outcome == "succeeded"
    arm = [(t, e["command"], e.get("object")) for t, e in trace.events("hal")
           if e.get("command", "").startswith("arm_")]
    explored = [(c, o) for _, c, o in arm if c != "arm_point"]
    # every object, twice (trials), with all eight behaviours, one after another, before any question
    assert explored == [(c, o) for o in TABLE for _ in range(2) for c in BEHAVIOURS]
    first_question = next(t for t, _ in trace.events("asked"))
    assert first_question > max(t for t, c, _ in arm if c != "arm_point")
    assert set(trace.history("ispy/play_ispy")[1:first_question - 1]) == {"RUNNING"}
    # the rounds: ann describes, the robot points until she says yes; it describes one, she guesses
    rounds = [e for _, e in trace.events("ispy_round")]
    assert [r["round"] for r in rounds] == [1, 2, 3, 4]
    assert sorted(r["target"] for r in rounds) == sorted(TABLE)  # she describes each object once
    asked = [e["question"] for _, e in trace.events("asked")]
    assert asked[0] == "ispy_describe" and asked[1] == "ispy_is_it" and "ispy_guess" in asked and "ispy_word" in asked
    points = [t for t, c, _ in arm if c == "arm_point"]
    is_it = [t for t, e in trace.events("asked") if e["question"] == "ispy_is_it"]
    assert len(points) >= len(is_it) and all(any(p <= q for p in points) for q in is_it)
    assert sum(r["guesses"] for r in rounds) == len(is_it)
    # what it learned is kept: every trial's numbers in the dataset's layout, and the words' labels
    assert sorted(kept["explorations"]) == sorted(TABLE)
    assert all(len(trials) == 2 and len(trials[0]) == 17 for trials in kept["explorations"].values())
    assert len(kept["explorations"]["o1_soda_can_full"][0]["lift/haptics"]) == 60
    assert {"red", "bottle"} <= set(kept["labels"])
    assert True in kept["labels"]["red"]["o1_red_water_bottle"]


def test_fetch_takes_the_object_the_words_fit_and_hands_it_over(runs):
    _, _, _, fetch = runs
    trace = fetch.trace
    assert fetch.outcome == "succeeded"
    (_, chose), = trace.events("chose")
    assert chose["object"] == "o1_red_water_bottle" and "red" in chose["words"]
    # the words it has classifiers for judge; any other it says it does not know yet
    told = [w for _, e in trace.events("new_words") for w in e["words"]]
    assert sorted(chose["words"] + told) == ["bottle", "full", "red"]
    assert max(chose["scores"], key=chose["scores"].get) == "o1_red_water_bottle"
    arm = [(t, e["command"]) for t, e in trace.events("hal") if e.get("command", "").startswith("arm_")]
    assert [c for _, c in arm] == ["arm_reach", "arm_grasp", "arm_lift", "arm_release"]  # explored before: kept
    lifted = arm[2][0]
    drove = [t for t, e in trace.events("hal") if "linear" in e and e["linear"] > 0]
    assert drove and min(drove) > lifted  # it drives off holding the bottle
    handed = next(t for t, e in trace.events("asked") if e["skill"] == "hand_over")
    assert handed > max(drove) - 50 and arm[3][0] > handed
    # what ann is told names the bottle as people do, never by the building's id
    to_ann = [e["text"] for _, e in trace.events("hal") if e.get("command") in ("ask_voice", "say")]
    assert "Hello ann, I have your red water bottle. Please take it and say yes." in to_ann
    assert not any("o1_" in text for text in to_ann)
    poses = [record["poses"]["bwibot"] for t in range(1, trace.last_tick + 1)
             if "bwibot" in (record := trace.at(t)).get("poses", {})]
    assert poses[-1][1] > 6 and poses[-1][0] < 8  # in ann's office


def test_fetch_with_nothing_taught_says_which_words_it_does_not_know(runs):
    unlearned, _, _, _ = runs
    assert unlearned.outcome == "failed"
    said = [e["text"] for _, e in unlearned.trace.events("say")] + \
        [e.get("text", "") for _, e in unlearned.trace.events("hal") if e.get("command") == "say"]
    assert any("I don't know the words full, red, bottle yet." in s for s in said)
    failed = [e["reason"] for _, e in unlearned.trace.events("failed")]
    assert failed.count("I don't know any of the words of 'bring me the full red bottle' yet") == 2  # tried twice
    explored = [e for _, e in unlearned.trace.events("hal") if e.get("command") == "arm_press"]
    assert len(explored) == 4  # the first try's explorations were kept for the second
