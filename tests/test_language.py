"""Understanding commands (dialog/language): typed meanings from the CCG parser, grounding through
clingo on the default building and on GDC, the dialog agent's questions, learning from the
Figure 10 conversation, the learned lexicon on disk, and bad input."""

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dialog.language.agent import DialogAgent, Said
from dialog.language.grounding import Goal, Grounder
from dialog.language.learning import CorruptLexicon, Learner, bootstrap_pairs, load, save
from dialog.language.lexicon import Lexicon
from dialog.language.parser import Parser
from tests.conftest import data_set
from world.loader import load_building
from world.people_file import with_people


@pytest.fixture(scope="module")
def default():
    return load_building("default")


@pytest.fixture(scope="module")
def understand(default):
    parser, grounder = Parser(Lexicon(default)), Grounder(default)

    def goals(text):
        return [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)]

    return parser, grounder, goals


def test_meanings_are_typed_lambda_terms_with_possessives_and_nesting(understand):
    parser, _, _ = understand
    assert str(parser.read("please bring some java to Robert Brown").parses[0]) == "bring(i_coffee,p_bob)"
    assert str(parser.read("go to alice's office").parses[0]) == r"walk(the(\x.(office(x) & owns(p_alice,x))))"
    nested = [str(p) for p in parser.read("go to the person whose office is next to bob's").parses]
    assert r"walk(the(\x.(person(x) & exists y.(office(y) & owns(x,y) & next_to(y,the(\z.(office(z) & " \
           r"owns(p_bob,z))))))))" in nested
    reading = parser.read("bring calander to alice")  # an unknown noun where the item is: an item not yet said
    assert reading.unknown == ["calander"] and [str(p) for p in reading.parses] == ["bring(something,p_alice)"]
    assert str(parser.read("bring the hot coffee to alice").parses[0]) == "bring(i_coffee,p_alice)"  # before a noun


@pytest.mark.parametrize("text, location", [
    ("go to alice's office", "l1_101"),
    ("go to the kitchen on the second floor", "l2_kitchen"),
    ("go to the office between 101 and 103", "l1_102"),
    ("go to the easternmost office on the first floor", "l1_104"),
    ("go to the office across from alice's", "l1_110"),
    ("go to the office closest to the kitchen on the second floor", "l2_212"),
    ("walk to the meeting room", "l1_112"),
    ("go to the learning lab", "l2_lab"),
])
def test_places_described_by_owner_floor_and_geometry_ground_through_clingo(understand, text, location):
    assert understand[2](text)[0] == Goal("walk", location=location)


def test_people_items_and_ambiguous_descriptions(understand):
    goals = understand[2]
    assert goals("bring tea to the secretary") == [Goal("bring", item="tea", person="carol")]
    assert goals("bring a soda to the lab manager") == [Goal("bring", item="soda", person="eve")]
    whose = goals("go to the person whose office is across from alice's")
    assert Goal("walk", location="l1_110", person="bob") in whose
    assert goals("go to the lounge") == [Goal("walk", location="l1_113"), Goal("walk", location="l2_213")]


@pytest.mark.data("utexas_gdc")
def test_grounding_on_gdc_with_a_people_file(tmp_path):
    people = tmp_path / "people.yaml"
    people.write_text("people:\n  peter: {office: l3_508, full_name: Peter Stone, title: the professor}\n"
                      "items:\n  coffee: {aliases: [java]}\n")
    gdc = with_people(load_building(str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml")), people)
    parser, grounder = Parser(Lexicon(gdc)), Grounder(gdc)

    def goals(text):
        return [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)]

    assert goals("go to peter's office") == [Goal("walk", location="l3_508")]
    assert goals("bring java to the professor") == [Goal("bring", item="coffee", person="peter")]
    beside = goals("go to the room next to peter stone's office")
    assert beside and all(g.location != "l3_508" and gdc.locations[g.location].floor == "3" for g in beside)


def talk(agent, *turns):
    replies = [agent.start()]
    for text in turns:
        reply = agent.hear(text)
        replies.append(reply.text)
        if reply.done:
            return replies, reply
    return replies, reply


def test_the_agent_asks_for_what_is_missing_and_which_one_then_confirms(default):
    learner = Learner(default)
    replies, reply = talk(DialogAgent(learner.parser, learner.grounder), "bring coffee", "bob", "yes")
    assert replies[1:] == ["Who should I bring the coffee to?", "You want me to bring coffee to bob?", "Okay."]
    assert reply.goal == Goal("bring", item="coffee", person="bob")
    replies, reply = talk(DialogAgent(learner.parser, learner.grounder), "go to the lounge",
                          "the one on the second floor", "yes")
    assert replies[1].startswith("Which do you mean: lounge 113 on floor 1 or lounge 213 on floor 2")
    assert reply.goal == Goal("walk", location="l2_213")
    replies, reply = talk(DialogAgent(learner.parser, learner.grounder, max_turns=3), "hmm", "blah", "what")
    assert reply.done and reply.goal is None and "could not understand" in replies[-1]


def test_a_spoken_turn_weighs_the_recognizers_n_best(default):
    learner = Learner(default)
    agent = DialogAgent(learner.parser, learner.grounder)
    agent.start()
    reply = agent.hear("ring tea to bob", [("ring tea to bob", 0.55), ("bring tea to bob", 0.4)])
    assert reply.text == "You want me to bring tea to bob?"  # the second reading says what the first could not
    agent = DialogAgent(learner.parser, learner.grounder)
    agent.hear("go to the lounge", [("go to the lounge", 0.6), ("go to 213", 0.3)])
    assert agent.proposal() == Goal("walk", location="l2_213")  # the second settles which lounge


def test_the_figure_10_conversation_teaches_calander_and_day_planner(default):
    assert len(bootstrap_pairs(default)) == 20  # the bootstrap: at most 20 command/goal pairs
    learner = Learner(default)  # bootstrapped from them
    assert learner.learned.version == 0 and len(learner.learned.pairs) == 20
    agent = DialogAgent(learner.parser, learner.grounder)
    replies, reply = talk(agent, "please bring the calander to alice", "a calander", "a day planner", "calendar",
                          "yes")
    assert replies[1] == "What should I bring to alice?"
    assert replies[2].startswith("Sorry, I didn't understand") and replies[3].startswith("Sorry")
    added = learner.learn(agent.conversation, reply.goal)
    assert {(e.word, e.meaning) for e in added} == {("calander", "i_calendar"), ("day_planner", "i_calendar")}
    for said in ("bring the calander to bob", "bring a day planner to bob"):  # no question but the confirmation
        replies, _ = talk(DialogAgent(learner.parser, learner.grounder), said)
        assert replies[1] == "You want me to bring calendar to bob?"


def test_a_new_verb_is_learned_from_a_command_that_needed_questions(default):
    learner = Learner(default)
    agent = DialogAgent(learner.parser, learner.grounder)
    _, reply = talk(agent, "i would like you to fetch tea for dan", "yes")
    assert reply.goal == Goal("bring", item="tea", person="dan")
    assert {e.word for e in learner.learn(agent.conversation, reply.goal)} == {"fetch"}
    assert str(learner.parser.read("fetch tea for dan").parses[0]) == "bring(i_tea,p_dan)"


def test_a_command_that_leaves_a_part_out_teaches_only_what_it_says(default):
    learner = Learner(default)
    goal = Goal("bring", item="tea", person="bob")  # bob came from a later answer
    added = learner.learn([Said("i would like you to get earl grey", "command"), Said("bob", "recipient")], goal)
    # not "get bob tea" with earl = bob and grey = tea: a run of unknown words names one thing
    assert {(e.word, e.meaning) for e in added if e.category == "NP"} == {("earl_grey", "i_tea")}
    sandwich = Goal("bring", item="sandwich", person="bob")
    added = learner.learn([Said("um bring hoagie to rbt brn", "command")], sandwich)  # too short to mend
    assert {(e.word, e.meaning) for e in added} == {("hoagie", "i_sandwich"), ("rbt_brn", "p_bob")}
    added = learner.learn([Said("bring hoagie to robert bron", "command")], sandwich)
    assert added == []  # "robert" alone names him (dialog/language/names.py): nothing to learn


def test_the_learned_lexicon_is_saved_versioned_and_a_corrupt_one_is_named(default, tmp_path):
    learner = Learner(default)
    agent = DialogAgent(learner.parser, learner.grounder)
    _, reply = talk(agent, "bring the calander to alice", "calendar", "yes")
    learner.learn(agent.conversation, reply.goal)
    path = tmp_path / "lexicon.json"
    save(path, learner.learned)
    again = load(path)
    assert again.version == 1 and again.entries == learner.learned.entries
    assert not list(tmp_path.glob(".lexicon.json.*"))  # no temporary left behind
    path.write_text('{"format": 1, "version": 2, "entries": [["x"')
    with pytest.raises(CorruptLexicon, match="lexicon.json"):
        load(path)


def test_bwi_understand_prints_the_goal_or_the_question(tmp_path, capsys):
    from app.cli import main

    lexicon = ["--lexicon", str(tmp_path)]
    assert main(["understand", "bring some java to Robert Brown", *lexicon]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["goal"] == {"action": "bring", "location": None, "item": "coffee", "person": "bob",
                           "source": None}
    assert out["question"] is None and out["parses"][0][0] == "bring(i_coffee,p_bob)"
    assert main(["understand", "", *lexicon]) == 2  # no command: an input mistake
    capsys.readouterr()
    for text in ("qwzx vbnm", "éàü ∂ƒ 北京", "go " * 300, "go to the lounge",
                 "go to the office closest to the kitchen"):
        assert main(["understand", text, *lexicon]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["goal"] is None and out["question"].endswith("?")
    (tmp_path / "lexicon.json").write_text("{not json")
    assert main(["understand", "bring tea to bob", *lexicon]) == 0
    captured = capsys.readouterr()
    assert "lexicon.json" in captured.err and "bootstrap lexicon" in captured.err
    assert json.loads(captured.out)["goal"]["item"] == "tea"
    assert main(["lexicon", "reset", *lexicon]) == 0 and not (tmp_path / "lexicon.json").exists()


def test_bwi_chat_learns_from_a_conversation_typed_at_the_terminal(tmp_path):
    import subprocess
    import sys

    turns = "bring the calander to bob\ncalendar\nyes\nyes\nbring the calander to alice\nyes\nyes\n"
    run = subprocess.run([sys.executable, "-m", "app", "chat", "--lexicon", str(tmp_path)], input=turns,
                         capture_output=True, text=True, timeout=120, cwd=Path(__file__).parents[1])
    assert run.returncode == 0 and "Traceback" not in run.stderr
    assert "I learned calander." in run.stdout
    second = run.stdout.split("I learned calander.")[1]
    assert "What should I bring" not in second and "You want me to bring calendar to alice?" in second
    assert load(tmp_path / "lexicon.json").version == 2  # one version per conversation confirmed


@pytest.fixture(scope="module")
def bootstrapped(default):
    return Learner(default)


@settings(max_examples=60, deadline=None)
@given(text=st.text(max_size=120))
def test_no_text_makes_the_agent_fail(bootstrapped, text):
    learner = bootstrapped
    agent = DialogAgent(learner.parser, learner.grounder)
    reply = agent.hear(text)
    assert reply.text and (reply.done or reply.text.endswith("?"))


def test_a_simulated_user_not_understood_says_the_item_another_way_when_they_rephrase(default):
    from dialog.language.users import SimulatedUser

    for seed in range(30):
        user = SimulatedUser(default, seed)
        user._item("soda")
        first = user.said["soda"]
        user.rephrase = True
        user._item("soda")
        assert user.said["soda"] != first  # not the word the robot just did not understand
