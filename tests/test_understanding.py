"""What `bwi understand` says of one command (dialog/language/understanding.py): the goal or the
question, and in both cases the belief over the study's slots; and the batch mode, one command per
line on stdin and one JSON object per line back, in one process."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dialog.language.learning import Learner
from dialog.language.understanding import BELIEF_SLOTS, MAX_TEXT, understand
from world.loader import load_building

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def learner():
    return Learner(load_building("default"))


def test_the_belief_is_there_while_the_agent_asks(learner):
    understood = understand(learner, "bring it to alice")
    assert understood.goal is None and understood.question == "What should I bring to alice?"
    belief = understood.belief
    assert set(belief) == set(BELIEF_SLOTS) and understood.unknown == ["it"]
    # "it", where the item is, is an item not yet said: bring(something, alice), a whole parse
    assert belief["person"] == {"value": "alice", "confidence": 1.0}
    assert belief["action"] == {"value": "bring", "confidence": 1.0}
    assert belief["item"] == {"value": None, "confidence": 0.0}
    out = understood.as_json()
    assert out["goal"] is None and out["belief"]["person"]["value"] == "alice"


def test_a_recipient_named_before_an_unknown_item_is_kept(learner):
    # "bring bob ..." with the rest unknown parses only as bring(bob, ?): bob is a person, so he is
    # whom to bring it to, not the thing to bring; "a hoagie" is an item not yet said
    for text in ("could you bring bob a hoagie", "get bob a hoagie", "bring bob the"):
        understood = understand(learner, text)
        assert understood.question == "What should I bring to bob?", text
        assert understood.belief["person"]["value"] == "bob"
        assert understood.belief["item"]["value"] is None


def test_the_belief_of_a_move_and_of_a_place_that_fits_two(learner):
    understood = understand(learner, "take the coffee from the kitchen to alice's office")
    assert understood.question == "Which do you mean: the kitchen on floor 1 or the kitchen on floor 2?"
    belief = understood.belief
    assert belief["action"] == {"value": "move", "confidence": 1.0}
    assert belief["item"] == {"value": "coffee", "confidence": 1.0}
    assert belief["goal"] == {"value": "l1_101", "confidence": 1.0}
    assert belief["source"]["value"] in ("l1_kitchen", "l2_kitchen") and belief["source"]["confidence"] == 0.5
    assert sorted(belief["source"]["tied"]) == ["l1_kitchen", "l2_kitchen"] and "tied" not in belief["item"]
    assert belief["location"]["value"] is None and belief["person"]["value"] is None


def test_a_move_to_someone_names_them_and_a_walk_to_someone_is_to_their_office(learner):
    belief = understand(learner, "move the gizmo to bob").belief
    assert belief["action"]["value"] == "move" and belief["item"]["value"] is None
    assert belief["person"]["value"] == "bob" and belief["goal"]["value"] == "l1_110"
    walk = understand(learner, "walk to bob")
    assert walk.goal is not None and walk.goal.location == "l1_110" and walk.belief["location"]["value"] == "l1_110"


def test_the_belief_agrees_with_a_goal_it_would_confirm(learner):
    understood = understand(learner, "bring some java to Robert Brown")
    assert understood.goal is not None and understood.question is None
    assert {k: v["value"] for k, v in understood.belief.items()} == {
        "action": "bring", "location": None, "person": "bob", "item": "coffee", "source": None, "goal": None}
    assert all(v["confidence"] == 1.0 for v in understood.belief.values() if v["value"])
    walk = understand(learner, "go to the robotics lab").belief
    assert walk["location"] == {"value": "l1_lab", "confidence": 1.0} and walk["goal"]["value"] is None


def test_nothing_understood_is_a_belief_of_nothing(learner):
    understood = understand(learner, "qwzx vbnm")
    assert understood.question.endswith("?")
    assert all(v == {"value": None, "confidence": 0.0} for v in understood.belief.values())
    assert "note" in understand(learner, "go " * 300).as_json()


def test_batch_mode_reads_a_command_a_line_and_writes_a_json_object_a_line(tmp_path):
    lines = ["bring it to alice", "", "move the tea from the robotics lab to 101", "go " * 300]
    run = subprocess.run([sys.executable, "-m", "app", "understand", "--building", "default", "--lexicon",
                          str(tmp_path), "--json", "-"], input="\n".join(lines) + "\n", capture_output=True,
                         text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 0 and "Traceback" not in run.stderr
    out = [json.loads(line) for line in run.stdout.splitlines()]
    assert len(out) == len(lines)
    assert out[0]["question"] == "What should I bring to alice?" and out[0]["belief"]["person"]["value"] == "alice"
    assert out[1] == {"line": 2, "error": "an empty line: no command"}
    assert out[2]["goal"] == {"action": "move", "location": "l1_101", "item": "tea", "person": None,
                              "source": "l1_lab"}
    assert out[3]["note"] == f"only the first {MAX_TEXT} characters were read"


def test_a_wrong_argument_prints_usage_and_exits_2(capsys):
    from app.cli import main

    with pytest.raises(SystemExit) as exited:
        main(["understand", "--json", "-", "--no-such-option"])
    err = capsys.readouterr().err
    assert exited.value.code == 2 and err.startswith("usage: bwi understand")  # the command's usage, not bwi's
    assert err.rstrip().endswith("bwi understand: error: unrecognized arguments: --no-such-option")
    with pytest.raises(SystemExit) as exited:
        main(["world", "info", "default", "--no-such-option"])
    assert exited.value.code == 2 and capsys.readouterr().err.startswith("usage: bwi world info")
    assert main(["understand", "  "]) == 2 and "no command" in capsys.readouterr().err  # as an empty line of -


def test_a_lexicon_folder_that_is_not_there_is_said(tmp_path, capsys):
    from app.cli import main

    assert main(["understand", "--lexicon", str(tmp_path / "nowhere"), "go to the kitchen"]) == 0
    err = capsys.readouterr().err
    assert f"--lexicon {tmp_path / 'nowhere'}: no such folder; nothing learned is used" in err
    assert main(["understand", "--lexicon", str(tmp_path), "go to the kitchen"]) == 0
    assert "no such folder" not in capsys.readouterr().err


def test_what_people_also_type_negations_apostrophes_and_other_verbs(learner):
    for text in ("don't go to the kitchen on floor 1", "please do not bring coffee to alice"):
        understood = understand(learner, text)
        assert understood.goal is None and understood.question == "Okay, I won't. What should I do instead?"
    assert understand(learner, "stop by bob's office").question != "Okay, I won't. What should I do instead?"
    assert understand(learner, "go to alice\u2019s office").goal.location == "l1_101"  # a typographic apostrophe
    moved = understand(learner, "move tea to carol")  # not a walk to carol with the tea left out
    assert moved.question == "Where should I take the tea from?" and moved.belief["person"]["value"] == "carol"
    assert understand(learner, "look for bob").goal.as_dict() == {
        "action": "search", "location": None, "item": None, "person": "bob", "source": None}
    assert understand(learner, "look for bob in the kitchen").question.startswith("Which do you mean: the kitchen")


def test_a_reading_that_grounds_to_nothing_does_not_halve_the_confidence(learner):
    # "[the office across from alice]'s office" is a second parse that names nothing
    understood = understand(learner, "go to the office across from alice's office")
    assert understood.belief["location"] == {"value": "l1_110", "confidence": 1.0}


def test_an_item_known_by_an_id_is_asked_about_with_its_word(tmp_path):
    building = tmp_path / "b.yaml"
    building.write_text(
        "building: ids\nfloors:\n  '1':\n    rooms:\n      l1_a: {rect: [0, 0, 4, 4], kind: kitchen}\n"
        "      l1_b: {rect: [4, 0, 8, 4], kind: office}\n"
        "    doors:\n      d1: {between: [l1_a, l1_b], at: [4, 2]}\n"
        "people:\n  ann: {office: l1_b}\nitems:\n  oidx_5: {aliases: [can]}\n")
    understood = understand(Learner(load_building(str(building))), "bring the can")
    assert understood.question == "Who should I bring oidx_5 (a can) to?"
