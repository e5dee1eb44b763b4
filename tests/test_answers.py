"""The planner's answers remembered by the question (world/answers.py): with a budget of solver
conflicts the same facts get the same plan, check and update without clingo again, each caller its
own copy; with a wall-clock budget, or once a stop is requested, nothing is kept."""

from pathlib import Path

from world import answers
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner
from world.stop import StopRequest

FIGURE4 = Path(__file__).parent / "buildings" / "figure4.yaml"
GOAL = "served(alice,coffee)"


def planner(conflicts: int | None = 200_000, stop: StopRequest | None = None) -> Planner:
    building = load_building(FIGURE4)
    knowledge = KnowledgeBase.from_building(building, "cor", unknown=("dan",))
    knowledge.item_at.add(("coffee", "lab1"))
    return Planner(building, knowledge, conflicts=conflicts, stop=stop)


def test_the_same_question_gets_the_answer_found_before_as_a_copy_of_its_own():
    first = planner().plan(GOAL, optimal=True)
    kept = dict(answers._answers)
    again = planner().plan(GOAL, optimal=True)  # another planner, the same facts
    assert answers._answers == kept  # nothing new was searched for, nor kept
    assert (again.actions, again.cost, again.states, again.step_costs) == \
        (first.actions, first.cost, first.states, first.step_costs) and again.found
    first.actions.append("noop")  # a caller changing its plan changes nobody else's
    assert planner().plan(GOAL, optimal=True).actions == again.actions
    other = planner()
    other.knowledge.item_at.add(("coffee", "o1"))  # other facts: another question
    assert other.plan(GOAL, optimal=True).actions != [] and len(answers._answers) == len(kept) + 1


def test_updates_and_checks_are_remembered_and_leave_the_state_as_the_search_would():
    one, two = planner(), planner()
    assert one.update(["-open(d1)"]).accepted and two.update(["-open(d1)"]).accepted
    assert one.knowledge.state == two.knowledge.state and one.knowledge.state is not two.knowledge.state
    rest = one.plan(GOAL).actions
    assert one.monitor(rest, GOAL) is True and two.monitor(rest, GOAL) is True
    assert two.monitor(rest[1:], GOAL) is False  # another question: the first action left out


def test_nothing_is_kept_with_a_wall_clock_budget_or_after_a_stop():
    before = dict(answers._answers)
    planner(conflicts=None).plan("loc(o2)")
    stop = StopRequest()
    stop.request()
    stopped = planner(stop=stop).plan("loc(o3)")
    assert not stopped.found and "stopped" in stopped.reason
    assert answers._answers == before
