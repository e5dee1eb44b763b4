"""SARSA(lambda) over the partial policy of near-optimal plans (world/sarsa.py), and the learning
executor running the Figure 5 mission in the simulation, episode after episode."""

import json
from pathlib import Path

import numpy as np
import pytest

from app.testing import run_mission
from world.planner import Plan
from world.sarsa import PartialPolicy, Sarsa, situation, values_file

MISSION = Path(__file__).parents[1] / "missions" / "learn_mail.yaml"


def two_routes() -> tuple[PartialPolicy, dict[str, float]]:
    """Two plans from the lab to o1's mail: via d1 (estimated cheaper) or via d2. Really, d1 is slow."""
    start = frozenset({"loc(lab)"})
    via = {d: frozenset({"loc(cor)", f"beside({d})"}) for d in ("d1", "d2")}
    there = frozenset({"loc(o1)"})
    done = frozenset({"loc(o1)", "mailcollected(alice)"})
    plans = [Plan([f"gothrough({d})", "gothrough(d3)", "collectmail(alice)"], cost=c,
                  states=[start, via[d], there, done], step_costs=[s, 10.0, 10.0])
             for d, c, s in (("d1", 30.0, 10.0), ("d2", 33.0, 13.0))]
    truth = {"gothrough(d1)": 25.0, "gothrough(d2)": 14.0, "gothrough(d3)": 9.0, "collectmail(alice)": 3.0}
    return PartialPolicy.of(plans), truth


def test_the_partial_policy_is_the_graph_of_the_plans():
    policy, _ = two_routes()
    start = policy.start()
    assert policy.choices[start] == ["gothrough(d1)", "gothrough(d2)"]
    assert policy.estimate[(start, "gothrough(d1)")] == 30.0
    # Counting fluents do not make states differ: the same place by another route is the same state.
    assert situation({"loc(o1)", "battery(97)", "visited(d1)"}) == situation({"loc(o1)", "battery(95)"})


def test_the_first_update_is_the_sarsa_rule():
    policy, _ = two_routes()
    sarsa = Sarsa()
    s0 = policy.start()
    s1 = policy.leads_to[(s0, "gothrough(d1)")]
    error = sarsa.update(s0, "gothrough(d1)", 25.0, policy, s1, "gothrough(d3)")
    assert error == pytest.approx(-25.0 + 0.9999 * -20.0 - -30.0)
    assert sarsa.q[(s0, "gothrough(d1)")] == pytest.approx(-30.0 + 0.2 * error)


def test_learning_finds_the_truly_faster_route_and_keeps_it():
    policy, truth = two_routes()
    sarsa = Sarsa()
    rng = np.random.default_rng(0)
    assert sarsa.greedy_path(policy.start(), policy)[0] == "gothrough(d1)"  # the planner's choice first
    chosen = []
    for _ in range(40):
        state, action = policy.start(), sarsa.choose(policy.start(), policy, rng)
        while action is not None:
            after = policy.leads_to[(state, action)]
            following = sarsa.choose(after, policy, rng)
            sarsa.update(state, action, truth[action], policy, after, following)
            state, action = after, following
        chosen.append(sarsa.greedy_path(policy.start(), policy)[0])
    assert chosen[-10:] == ["gothrough(d2)"] * 10 and sarsa.episodes == 40
    assert sarsa.value(policy.start(), "gothrough(d2)", policy) == pytest.approx(-26.0, abs=1.0)
    assert sarsa.plan_cost(policy.plans[1]) == pytest.approx(26.0)


def test_values_are_kept_per_goal_and_read_back(tmp_path):
    policy, truth = two_routes()
    sarsa = Sarsa()
    s0 = policy.start()
    sarsa.update(s0, "gothrough(d2)", 14.0, policy)
    path = values_file(tmp_path, "mailcollected(alice)")
    assert path.name.startswith("mailcollected_alice") and path != values_file(tmp_path, "loc(o1)")
    sarsa.save(path, "mailcollected(alice)")
    again = Sarsa.load(path)
    assert again.q == sarsa.q and again.durations == sarsa.durations and again.episodes == 1
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left behind


@pytest.fixture(scope="module")
def two_episodes(tmp_path_factory):
    values = tmp_path_factory.mktemp("values")
    runs = [run_mission(MISSION, overrides={"values": str(values)}, seed=n) for n in range(2)]
    return values, runs


def test_the_learning_executor_follows_and_updates_the_policy(two_episodes):
    values, (first, second) = two_episodes
    assert first.outcome == second.outcome == "succeeded"
    trace = first.trace
    (_, policy), = trace.events("policy")
    assert len(policy["plans"]) >= 4 and policy["costs"] == sorted(policy["costs"])
    done = [e["action"] for _, e in trace.events("action") if e["event"] == "done"]
    learned = [e["action"] for _, e in trace.events("learn")]
    assert learned == done and done in policy["plans"]  # every action taken was learned from
    assert not any(a.startswith(("collectmail(carol)", "collectmail(dan)")) for a in done)  # they passed it on
    (_, summary), = trace.events("episode")
    assert summary["episode"] == 1 and summary["taken"] == done and summary["succeeded"]
    seconds = [e["seconds"] for _, e in trace.events("learn")]
    assert summary["seconds"] == pytest.approx(sum(seconds), abs=0.05)


def test_values_carry_over_to_the_next_episode(two_episodes):
    values, (first, second) = two_episodes
    (file,) = list(Path(values).iterdir())
    stored = json.loads(file.read_text())
    assert stored["episodes"] == 2 and stored["parameters"]["alpha"] == 0.2
    (_, summary), = second.trace.events("episode")
    assert summary["episode"] == 2
