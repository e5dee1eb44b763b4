"""CORPP's parts: the people database, the logical reasoner (clingo), the P-log prior (plingo), the
POMDP and its PBVI policy, and conversations with simulated people."""

import numpy as np
import pytest

from dialog.corpp import Dialog, SimulatedUser, belief_of, uniform_over
from dialog.logic import ReasoningError, authorized, possible_requests
from dialog.people_db import load_people
from dialog.pomdp import Model, cached_solve, solve
from dialog.prior import PlogError, prior
from dialog.prior import solve as solve_plog
from world.diagnostics import LoadError

SMALL = """
items: [coffee, soda]
times: [morning, afternoon]
people:
  alice: {role: prof, paid: true, office: r1}
  bob: {role: student, registered: true, office: r2}
  carol: {role: prof, office: r1}
"""


@pytest.fixture
def small(write):
    return load_people(write("people.yaml", SMALL))


def test_the_shipped_database_loads_and_its_offices_are_in_the_default_building():
    from world.loader import load_building

    db = load_people(rooms=set(load_building("default").locations))
    assert db.names == ("alice", "bob", "carol", "dan", "eve") and db.person("carol").paid is None


def test_bad_databases_are_clear_errors(write):
    bad = write("bad.yaml",
                "items: [coffee]\ntimes: [morning]\npeople:\n  zed: {role: proff, office: r1, payed: true}\n")
    with pytest.raises(LoadError) as error:
        load_people(bad, rooms={"r1"})
    text = str(error.value)
    assert "bad.yaml:4" in text and "role must be one of prof, student, staff (did you mean 'prof'?)" in text
    assert "person 'zed' has no 'payed' (did you mean 'paid'?)" in text
    with pytest.raises(LoadError, match="no location 'r9'"):
        load_people(write("b2.yaml", "items: [a]\ntimes: [t]\npeople: {x: {role: prof, office: r9}}\n"), rooms={"r1"})


def test_an_unknown_person_names_the_database(small):
    with pytest.raises(KeyError, match="no person 'alicia' in the database .*did you mean 'alice'"):
        small.person("alicia")


def test_the_logic_authorizes_paid_professors_and_registered_students(small):
    assert authorized(small) == {"alice", "bob"}  # carol's payment is unknown: by default, not paid
    assert len(possible_requests(small)) == 2 * 2 * 2


def test_contradictory_facts_are_reported_with_the_source(write):
    db = load_people(write("c.yaml", SMALL + 'facts: ["-paid(alice)"]\n'))
    with pytest.raises(ReasoningError, match="c.yaml: contradictory facts"):
        possible_requests(db)


def test_a_fact_about_someone_not_in_the_database_is_an_error(write):
    db = load_people(write("z.yaml", SMALL + 'facts: ["paid(alicia)"]\n'))
    with pytest.raises(ReasoningError, match="z.yaml: fact 'paid\\(alicia\\)' is about 'alicia', who is not in the "
                                             "database \\(did you mean 'alice'"):
        possible_requests(db)


def test_the_prior_follows_commonsense_and_the_logic(small):
    p = prior(small, "morning", authorized(small))
    assert sum(p.values()) == pytest.approx(1.0)
    assert sum(v for (i, _, _), v in p.items() if i == "coffee") == pytest.approx(0.8, abs=1e-3)
    assert not any(person == "carol" for _, _, person in p)  # observed not to ask
    alice = {r: v for (_, r, person), v in p.items() if person == "alice"}
    assert alice["r1"] / sum(alice.values()) == pytest.approx(0.8, abs=1e-3)
    everyone = prior(small, "afternoon", None)
    assert any(person == "carol" for _, _, person in everyone)


def test_a_p_log_error_names_the_program():
    with pytest.raises(PlogError, match="mine.plog: the P-log program has an error"):
        solve_plog("&random { req_item(X) : item(X) .", "mine.plog")


def test_the_observation_model_is_the_corpp_one(small):
    m = Model((small.items, small.rooms, small.names))
    O = m.observation_matrices()
    assert np.allclose(O.sum(axis=2), 1.0)
    who = m.questions.index(("person", ""))
    alice_state = m.states.index(("coffee", "r1", "alice"))
    assert O[who, alice_state, m.observations.index("person:alice")] == pytest.approx(3 ** -0.1)
    polar = m.questions.index(("item", "soda"))
    assert O[polar, alice_state, m.observations.index("no")] == pytest.approx(0.95)


def test_the_policy_asks_when_unsure_and_delivers_when_sure(small, tmp_path):
    m = Model((small.items, small.rooms, small.names), penalty=60)
    uniform = belief_of(m, None)
    sure = np.zeros(len(m.states))
    sure[m.states.index(("coffee", "r1", "alice"))] = 1.0
    cache = tmp_path / "policies"
    policy = cached_solve(m, [uniform], cache, points=200)
    assert policy.action(uniform) < len(m.questions)  # a question first
    assert m.states[policy.action(sure) - len(m.questions)] == ("coffee", "r1", "alice")
    again = cached_solve(m, [uniform], cache, points=200)  # from the cache
    assert np.array_equal(again.alphas, policy.alphas) and len(list(cache.iterdir())) == 1


def test_commonsense_means_fewer_questions_for_the_same_accuracy(small):
    m = Model((small.items, small.rooms, small.names), penalty=60)
    corpp = belief_of(m, prior(small, "morning", authorized(small)))
    uniform = uniform_over(m, [(i, r, p) for i, r, p in m.states])
    policy = solve(m, [corpp, uniform], points=300)
    rng = np.random.default_rng(3)
    results = {"corpp": [], "uniform": []}
    for _ in range(150):
        truth = m.states[int(rng.choice(len(m.states), p=corpp))]
        seed = int(rng.integers(1 << 30))
        for arm, start in (("corpp", corpp), ("uniform", uniform)):
            out = Dialog(policy, start).run(SimulatedUser(truth, m, np.random.default_rng(seed)), truth)
            results[arm].append((len(out.questions), out.request == truth))
    questions = {arm: np.mean([q for q, _ in r]) for arm, r in results.items()}
    accuracy = {arm: np.mean([ok for _, ok in r]) for arm, r in results.items()}
    assert questions["corpp"] < questions["uniform"] and accuracy["corpp"] >= 0.85


def test_n_best_hypotheses_weigh_in_by_their_scores(small):
    m = Model((small.items, small.rooms, small.names))
    policy = solve(m, [belief_of(m, None)], points=50, iterations=2)
    sure, unsure = Dialog(policy, belief_of(m, None)), Dialog(policy, belief_of(m, None))
    sure.hear_hypotheses("item", "", [("coffee", 1.0)])
    unsure.hear_hypotheses("item", "", [("coffee", 0.6), ("soda", 0.4)])
    coffee = [i for i, s in enumerate(m.states) if s[0] == "coffee"]
    assert 0.5 < unsure.belief[coffee].sum() < sure.belief[coffee].sum() < 1.0
    before = unsure.belief.copy()
    unsure.hear_hypotheses("item", "", [("tea", 1.0)])  # outside the domain: tells nothing
    assert np.array_equal(before, unsure.belief)
