"""The dialog study's corpus, read in our building's names, on a small corpus written here in the
study's layout with the quirks of its real logs (a log cut off mid-line, an empty chosen file, a task
the log never reached, a "yes" typed for a command)."""

from pathlib import Path

import pytest

from dialog.language.corpus import (
    CorpusError,
    Task,
    item_id,
    parse_person,
    parse_roles,
    read_corpus,
    room_id,
    study_people,
)

DIRECTORY = """<table id="person_directory"><tbody>
  <tr><td><img src="images/people/B.png"></td><td>Robert "Bob" Brown</td></tr>
  <tr><td><img src="images/people/S.png"></td><td>Dr. Sybil Smalt</td></tr>
  <tr><td><img src="images/people/W.png"></td><td>Walter Ward, Supervisor</td></tr>
</tbody></table>"""

LOG_V1 = """No handlers could be found for logger "gensim.models.doc2vec"
main: running command dialog...
say_to_user_with_referents: What should I do? {}
get_from_user requested feedback
get_from_user (raw): 'yes'
say_to_user_with_referents: What should I do? {}
get_from_user (raw): 'Go to Walter's office.'
get_from_user (processed): 'go to walter 's office'
say_to_user: I'm still learning the meanings of some words.
say_to_user_with_referents: Among these nearby objects, could you show me one you would use the word 'can'? {}
get_oidx_from_user: 12
say_to_user: Thanks. Now, back to business.
say_to_user_with_referents: Where should I go? {'action': 'walk'}
get_from_user (raw): 'the office by the lab'
say_to_user_with_referents: You want me to go to <g>here</g>? {'action': 'walk', 'goal': '3422'}
get_from_user (raw): 'yes'
perform_action: {'action': 'walk', 'recipient': None, 'patient': None, 'goal': '3422', 'source': None}
main: running command dialog...
say_to_user_with_referents: What should I do? {}
get_from_user (raw): 'bring the can to smalt'
say_to_user_with_referents: To whom should I deliver <p>this</p>? {'action': 'bring', 'patient': 'oidx_12'}
get_from_user (raw): 'Dr. Sybil Sm"""

LOG_V2 = """main: running command dialog...
say_to_user_with_referents: What should I do? {}
get_from_user (raw): 'move the can from the kitchen to 3414b'
say_to_user_with_referents: Where should I move something from on its way to <g>there</g>? {'action': 'move'}
get_from_user (raw): 'the kitchen'
say_to_user_with_referents: What should I move from <s>here</s> to <g>there</g>? {'action': 'move'}
get_from_user_enum: 2
say_to_user_with_referents: I should move <p>this</p> from <s>here</s> to <g>there</g>? {'action': 'move'}
get_from_user (raw): 'yes'
perform_action: {'action': 'move', 'source': '3520', 'patient': 'oidx_3', 'goal': '3414b', 'recipient': None}
"""


def study(root: Path) -> Path:
    files = {
        "www/index.php": DIRECTORY,
        "mturk_experiment/fold0/train/user_data/w1.1.drawn.txt": "action:walk;goal:3422",
        "mturk_experiment/fold0/train/user_data/w1.1.chosen.txt":
            "action:walk;recipient:None;patient:None;goal:3422;source:None",
        "mturk_experiment/fold0/train/user_data/w1.2.drawn.txt": "action:bring;recipient:s;patient:oidx_12",
        "mturk_experiment/fold0/train/user_data/w1.2.chosen.txt": "",  # the worker gave up
        "mturk_experiment/fold0/train/user_data/w1.3.drawn.txt": "action:move;source:3508;patient:oidx_25;goal:3520",
        "mturk_experiment/fold0/train/logs/w1.log": LOG_V1,
        "mturk_v2_experiments/fold1/train/user_data/w2.2.drawn.txt":
            "action:move;source:3520;patient:oidx_3;goal:3414b",
        "mturk_v2_experiments/fold1/train/user_data/w2.2.chosen.txt":
            "action:move;source:3520;patient:oidx_4;goal:3414b;recipient:None",
        "mturk_v2_experiments/fold1/train/log/w2.log": LOG_V2,
        "mturk_v2_experiments/fold2/train/user_data/w3.1.drawn.txt": "action:fly;goal:3422",
    }
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_the_study_names_are_ours():
    assert room_id("3414b") == "l3_414b" and room_id("3520") == "l3_520"
    assert item_id("oidx_12") == "oidx_12"
    with pytest.raises(ValueError):
        room_id("kitchen")
    assert parse_roles("action:walk;goal:3422;source:None") == {"action": "walk", "goal": "3422", "source": None}
    with pytest.raises(ValueError):
        parse_roles("")


def test_the_directory_gives_full_names_nicknames_and_titles(tmp_path):
    people = study_people(study(tmp_path))
    assert sorted(people) == ["b", "s", "w"]
    bob = people["b"]
    assert (bob.id, bob.full_name, bob.nicknames, bob.title) == ("robert", "Robert Brown", ("Bob",), "")
    assert (people["s"].id, people["s"].full_name, people["s"].title) == ("sybil", "Sybil Smalt", "Dr.")
    assert (people["w"].full_name, people["w"].title) == ("Walter Ward", "Supervisor")
    assert parse_person("P", "Peggy Parker, Intern").title == "Intern"


def test_each_task_its_dialog_and_what_was_done(tmp_path):
    corpus = read_corpus(study(tmp_path), folds=(0, 1, 2))
    walk, bring, move = corpus.dialogs
    assert walk.task == Task("walk", location="l3_422")
    assert walk.first_command == "Go to Walter's office."  # the "yes" typed for a command is not one
    assert walk.reached_goal and walk.performed == walk.chosen
    asked = [(t.text, t.asked) for t in walk.turns if t.speaker == "person"]
    assert asked == [("yes", "command"), ("Go to Walter's office.", "command"), ("", "perception"),
                     ("the office by the lab", "location"), ("yes", "confirm")]
    assert walk.turns[6].pointed == "oidx_12"  # the object the worker pointed at
    assert bring.task == Task("bring", item="oidx_12", person="sybil")
    assert bring.first_command == "bring the can to smalt"
    assert bring.chosen is None and bring.performed is None and not bring.reached_goal
    assert [t.text for t in bring.answers()] == ["bring the can to smalt"]  # the cut-off answer is not kept
    assert (move.experiment, move.fold, move.phase, move.number) == ("mturk_v2_experiments", 1, "train", 2)
    assert move.task == Task("move", location="l3_414b", item="oidx_3", source="l3_520")
    assert [t.asked for t in move.turns if t.speaker == "person"] == ["command", "source", "item", "confirm"]
    assert [t.chose for t in move.turns if t.chose is not None] == [2]
    assert move.performed == move.task and move.chosen != move.task
    assert not move.reached_goal  # chosen.txt, what the worker saw done, decides


def test_what_could_not_be_read_is_counted_with_its_file_and_why(tmp_path):
    corpus = read_corpus(study(tmp_path), folds=(0, 1, 2))
    assert corpus.reasons() == {"cut-off answer": 1, "task the log never reached": 1, "unreadable task": 1}
    cut = next(s for s in corpus.skipped if s.reason.startswith("cut-off"))
    assert cut.file.endswith("w1.log") and cut.line == len(LOG_V1.splitlines())
    bad = next(s for s in corpus.skipped if s.reason.startswith("unreadable task"))
    assert "w3.1.drawn.txt" in bad.file and "fly" in bad.reason


def test_folds_and_phases_select(tmp_path):
    root = study(tmp_path)
    assert [d.worker for d in read_corpus(root, folds=(1,)).dialogs] == ["w2"]
    assert read_corpus(root, folds=(0,), phases=("test",)).dialogs == []


def test_a_folder_that_is_not_the_study_is_an_error(tmp_path):
    with pytest.raises(CorpusError, match="not the dialog study.s folder.*no www/"):
        read_corpus(tmp_path)
    (tmp_path / "www").mkdir()
    (tmp_path / "www" / "index.php").write_text(DIRECTORY)
    with pytest.raises(CorpusError, match="no fold folders"):
        read_corpus(tmp_path)


def test_the_bench_reads_the_belief_for_what_the_task_asks():
    """bench/language_corpus.answer: the belief's slot for the task, and where the robot would go when
    the belief has a person or a delivery instead (the keyword matcher is told the task's action)."""
    from bench.language_corpus import answer
    from world.loader import load_building

    building = load_building("default")
    nothing = dict.fromkeys(("action", "location", "person", "item", "source", "goal"))
    assert answer({**nothing, "action": "walk", "location": "l1_lab"}, "walk", "location", building) == "l1_lab"
    assert answer({**nothing, "action": "bring", "person": "bob"}, "walk", "location", building) == "l1_110"
    assert answer({**nothing, "action": "walk", "location": "l1_110"}, "bring", "person", building) == "bob"
    assert answer({**nothing, "action": "bring", "person": "bob"}, "move", "location", building) == "l1_110"
    assert answer({**nothing, "action": "walk", "location": "l1_lab"}, "move", "location", building) is None
    assert answer({**nothing, "action": "move", "goal": "l1_lab", "location": "l1_101"}, "move", "location",
                  building) == "l1_lab"


def test_a_tie_is_credited_as_a_pick_among_the_tied():
    from bench.language_corpus import answer, credit
    from world.loader import load_building

    building = load_building("default")
    belief = {name: {"value": None, "confidence": 0.0} for name in ("action", "person", "item", "source", "goal")}
    belief["location"] = {"value": "l1_kitchen", "confidence": 0.5, "tied": ["l1_kitchen", "l2_kitchen"]}

    def credited(truth):
        best = {name: entry["value"] for name, entry in belief.items()}
        return credit(belief, "walk", "location", answer(best, "walk", "location", building), truth)

    assert credited("l2_kitchen") == 0.5
    assert credited("l1_lab") == 0.0
    belief["location"] = {"value": "l1_kitchen", "confidence": 1.0}
    assert credited("l1_kitchen") == 1.0
