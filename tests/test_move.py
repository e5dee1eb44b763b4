"""Moving an item from one room to another, asked in words: the commands people type ground to
Goal(move, item, source, location); the dialog asks for what is missing; the planner fetches the item
where it is and puts it down in the destination; and the concierge does it all in the simulation
(tests/missions/concierge_move.yaml), checked tick by tick."""

from pathlib import Path

import pytest

from app.run.runner import PLANNER_CONFLICTS
from app.testing import run_mission
from dialog.language.agent import DialogAgent
from dialog.language.grounding import Goal, Grounder
from dialog.language.learning import Learner
from dialog.language.lexicon import Lexicon
from dialog.language.parser import Parser
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner

MISSION = Path(__file__).parent / "missions" / "concierge_move.yaml"


@pytest.fixture(scope="module")
def default():
    return load_building("default")


@pytest.fixture(scope="module")
def learner(default):
    return Learner(default)


@pytest.mark.parametrize("text, goal", [
    ("take the coffee from the robotics lab to alice's office",
     Goal("move", item="coffee", source="l1_lab", location="l1_101")),
    ("move the soda from 101 to the lounge on floor 2", Goal("move", item="soda", source="l1_101", location="l2_213")),
    ("carry the tea to 104 from bob's office", Goal("move", item="tea", source="l1_110", location="l1_104")),
    ("get the tea in the learning lab and put it in carol's office",
     Goal("move", item="tea", source="l2_lab", location="l2_201")),
    ("bring the soda from the kitchen on floor 1 to the lab on floor 2",
     Goal("move", item="soda", source="l1_kitchen", location="l2_lab")),
    ("get the tea from 101 and take to 102", Goal("move", item="tea", source="l1_101", location="l1_102")),
    ("pick up the sandwich in 101 and bring it to the robotics lab",
     Goal("move", item="sandwich", source="l1_101", location="l1_lab")),
    ("take the calendar from 101 to dan", Goal("move", item="calendar", source="l1_101", location="l2_210",
                                               person="dan")),
])
def test_move_commands_ground_to_a_move_goal(default, text, goal):
    parser, grounder = Parser(Lexicon(default)), Grounder(default)
    assert [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)] == [goal]


@pytest.mark.parametrize("text, goal", [
    # an item in a room is taken from there
    ("take the coffee in the robotics lab to alice's office", Goal("move", item="coffee", source="l1_lab",
                                                                   location="l1_101")),
    ("get the tea out of 101 and take it to 102", Goal("move", item="tea", source="l1_101", location="l1_102")),
    # an unknown noun where the item is: a move whose item is still to be asked ("the" + a word it lacks)
    ("move the gizmo from the robotics lab to alice's office", Goal("move", source="l1_lab", location="l1_101")),
    ("take it from 101 to the robotics lab", Goal("move", source="l1_101", location="l1_lab")),
])
def test_where_an_item_is_and_an_item_not_known_yet(default, text, goal):
    parser, grounder = Parser(Lexicon(default)), Grounder(default)
    assert [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)] == [goal]


def test_from_someone_is_from_their_office_and_from_a_kind_without_the(learner):
    from dialog.language.understanding import understand

    belief = understand(learner, "fetch the coffee from bob").belief  # "fetch": a verb it lacks
    assert belief["action"]["value"] == "move" and belief["source"]["value"] == "l1_110"
    belief = understand(learner, "fetch coffee from kitchen to lounge").belief
    assert sorted(belief["source"]["tied"]) == ["l1_kitchen", "l2_kitchen"]


def test_a_move_with_an_unknown_item_asks_for_it(learner):
    agent, replies = talk(learner, "move the gizmo from the robotics lab to alice's office", "the coffee")
    assert [r.text for r in replies] == ["What should I take?",
                                         "You want me to take coffee from the robotics lab on floor 1 to office 101 "
                                         "on floor 1?"]


def test_a_move_from_a_room_to_itself_or_of_a_person_is_no_goal(default):
    parser, grounder = Parser(Lexicon(default)), Grounder(default)
    for text in ("take the coffee from 101 to alice's office", "move bob from 101 to 102"):
        assert [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)] == []
    parses = parser.read("take the coffee to alice").parses
    assert [g for p in parses for g in grounder.goals(p.meaning)] == [Goal("bring", item="coffee", person="alice")]


def talk(learner, *turns):
    agent = DialogAgent(learner.parser, learner.grounder)
    return agent, [agent.hear(t) for t in turns]


def test_the_agent_asks_for_the_missing_parts_of_a_move_then_confirms(learner):
    agent, replies = talk(learner, "move the tea to 101", "the robotics lab", "yes")
    assert [r.text for r in replies] == [
        "Where should I take the tea from?",
        "You want me to take tea from the robotics lab on floor 1 to office 101 on floor 1?", "Okay."]
    assert replies[-1].goal == Goal("move", item="tea", source="l1_lab", location="l1_101")
    assert [s.asked for s in agent.conversation] == ["command", "source", "confirm"]
    agent, replies = talk(learner, "take the coffee from the kitchen", "the one on floor 2", "to eve", "yes")
    assert [r.text for r in replies[:3]] == [
        "Which do you mean: the kitchen on floor 1 or the kitchen on floor 2?", "Where should I take the coffee to?",
        "You want me to take coffee from the kitchen on floor 2 to eve?"]
    assert replies[-1].goal == Goal("move", item="coffee", source="l2_kitchen", location="l2_lab", person="eve")
    _, replies = talk(learner, "take it from 101 to 102", "the sandwich")
    assert replies[0].text == "What should I take?"
    assert replies[1].text == "You want me to take sandwich from office 101 on floor 1 to office 102 on floor 1?"


def test_the_plan_for_a_move_fetches_the_item_where_it_is_and_puts_it_down_there(default):
    kb = KnowledgeBase.from_building(default, "l1_110")
    kb.item_at.add(("tea", "l1_kitchen"))
    plan = Planner(default, kb, conflicts=PLANNER_CONFLICTS).plan("carried_to(tea,l1_kitchen,l1_101)")
    assert plan.found
    assert plan.actions.index("gothrough(d1_kitchen)") < plan.actions.index("pickup(tea)") \
        < plan.actions.index("gothrough(d1_101)") < plan.actions.index("putdown(tea)") == len(plan.actions) - 1
    kb.item_at.add(("tea", "l1_101"))  # tea to be had where it goes is not moved there from the kitchen
    again = Planner(default, kb, conflicts=PLANNER_CONFLICTS).plan("carried_to(tea,l1_kitchen,l1_101)")
    assert "pickup(tea)" in again.actions[:5]


def _pose_at(trace, tick):
    pose = None
    for record in trace.records[: tick + 1]:
        pose = record.get("poses", {}).get("bwibot", pose)
    return pose


@pytest.fixture(scope="module")
def move_run():
    return run_mission(MISSION)


def test_the_concierge_moves_the_tea_from_the_kitchen_to_alices_office(move_run, default):
    trace = move_run.trace
    assert move_run.outcome == "succeeded"
    assert [e["text"] for _, e in trace.events("asked") if e["skill"] == "understand_command"] == [
        "How can I help?", "Which do you mean: the kitchen on floor 1 or the kitchen on floor 2?",
        "You want me to take tea from the kitchen on floor 1 to office 101 on floor 1?"]
    (understood_at, understood), = trace.events("understood")
    assert understood["goal"] == "carried_to(tea,l1_kitchen,l1_101)"
    assert understood["request"] == {"action": "move", "location": "l1_101", "item": "tea", "person": None,
                                     "source": "l1_kitchen"}
    # Tick by tick: the dialog runs until it is understood, and the plan comes after it.
    path = next(p for p in trace.paths if p.endswith("understand_command"))
    history = trace.history(path)
    assert history[understood_at - 1] == "SUCCESS" and set(history[:understood_at - 1]) == {"RUNNING"}
    plan = trace.plans()[0]
    assert plan[-1] == "putdown(tea)" and plan.index("pickup(tea)") == plan.index("gothrough(d1_kitchen)") + 1
    started, finished = {}, {}  # the first time each action started and ended
    for t, e in trace.events("action"):
        {"start": started, "done": finished}.get(e["event"], {}).setdefault(e["action"], t)
    assert understood_at <= started["approach(d1_110)"] < started["pickup(tea)"] < started["putdown(tea)"]
    for action, room in (("pickup(tea)", "l1_kitchen"), ("putdown(tea)", "l1_101")):
        x, y, _, floor = _pose_at(trace, started[action])
        assert default.location_at(x, y, floor) == room  # where the robot stood when it asked
        answered = [e["person"] for t, e in trace.events("person") if started[action] < t <= finished[action]]
        assert answered == [{"pickup(tea)": "carol", "putdown(tea)": "alice"}[action]]
    reached = [e for _, e in trace.events("reached")]
    assert reached[0]["goal"] == "carried_to(tea,l1_kitchen,l1_101)"
    done_at = next(t for t, e in trace.events("asked") if e["text"] == "Did I do the right thing?")
    assert done_at > finished["putdown(tea)"]
    x, y, _, floor = _pose_at(trace, done_at)
    assert default.location_at(x, y, floor) == "l1_110"  # back with bob


def test_a_new_verb_for_moving_is_learned_from_a_confirmed_move(default):
    learner = Learner(default)
    agent, replies = talk(learner, "haul the tea from the robotics lab to 101", "yes")
    assert replies[-1].goal == Goal("move", item="tea", source="l1_lab", location="l1_101")
    assert {e.word for e in learner.learn(agent.conversation, replies[-1].goal)} == {"haul"}
    _, replies = talk(learner, "haul the coffee from 102 to 104")
    assert replies[0].text == "You want me to take coffee from office 102 on floor 1 to office 104 on floor 1?"
