"""Same mission and seed => the same trace, byte for byte, whatever the machine's speed: the
planner's budget in simulation is solver conflicts, not wall time."""

import subprocess
import sys

from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner
from world.search import Budget


def test_a_planning_mission_with_dialog_gives_identical_traces_in_two_processes(repo, tmp_path):
    # plans, rides the elevator, asks for a door to be opened and hands the coffee over (recognized speech)
    mission = repo / "missions" / "delivery.yaml"
    runs = [subprocess.Popen([sys.executable, "-m", "app", "run", str(mission), "--set", "person=carol", "--quiet",
                              "--trace", str(tmp_path / f"{n}.jsonl")], cwd=repo, stderr=subprocess.PIPE, text=True)
            for n in range(2)]  # side by side, so each has the machine's other core at most
    for run in runs:
        assert run.wait(timeout=600) == 0, run.stderr.read()
    first, second = (tmp_path / "0.jsonl").read_bytes(), (tmp_path / "1.jsonl").read_bytes()
    assert first == second
    text = first.decode()
    assert text.count('"command":"ask_voice"') >= 2 and '"kind":"person"' in text  # it did talk to people
    assert '"call":"plan"' in text and '"ms":' not in text  # planner calls, without wall times


def test_a_search_out_of_conflicts_says_so_the_same_way_every_time():
    building = load_building("default")
    reasons = set()
    for _ in range(2):
        planner = Planner(building, KnowledgeBase.from_building(building, "l1_lab"), conflicts=1)
        plan = planner.plan("mailcollected(alice) and mailcollected(carol) and mailcollected(eve)", optimal=True)
        reasons.add((plan.found, plan.optimal, tuple(plan.actions), plan.reason))
    assert len(reasons) == 1
    found, optimal, _, reason = reasons.pop()
    assert not optimal
    assert found or "within the planner's budget (1 solver conflicts" in reason


def test_budgets():
    assert Budget.deterministic(10).describe() == "10 solver conflicts"
    assert Budget(2.5).describe() == "2.5 s" and Budget(2.5).left()
    assert not Budget(0.0, started=0.0).left()
