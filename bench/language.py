"""Understanding commands, before and after learning from conversations (Table 2 of the paper), with
simulated users (dialog/language/users.py) on the default building.

Each repetition: the parser is bootstrapped with the 20 pairs of dialog/language/bootstrap.yaml;
10 test users each convey 1 navigation and 1 delivery goal (INIT); other users hold conversations
on other goals until 35 have succeeded (as in the paper: "thirty-five such successful
conversations were used to retrain"), and it learns from those; 10 new users convey the same test
goals (TRAINED). Nothing learned is written to disk.

    python bench/language.py [--repeats N] [--training N] [--json FILE] [--show K]

`--training N` learns from N successful conversations instead of the paper's 35: the learning curve
(what more conversations teach of the users' own words).

JSON keys: init / trained: {navigation, delivery (goals completed), turns (questions per dialog),
not_understood (share of the users' turns answered "I didn't understand")}, each the median over
the repetitions with its min and max under `spread`; init_on_trained_users: the trained group's
users with the bootstrap parser (paired: what of the difference is the users'); parse_ms: median
milliseconds per utterance.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dialog.language.agent import DialogAgent  # noqa: E402
from dialog.language.learning import Learner  # noqa: E402
from dialog.language.users import SimulatedUser, goals_of  # noqa: E402
from world.loader import load_building  # noqa: E402

TEST_USERS, TRAINING = 10, 35
HELD = 6  # conversations held at most per one to learn from (to get TRAINING that succeeded)


def test(learner: Learner, building, goals, first_seed: int, times: list[float]):
    outcomes = []
    for k in range(TEST_USERS):
        user = SimulatedUser(building, first_seed + k)
        for goal in (goals[k], goals[TEST_USERS + k]):
            agent = DialogAgent(learner.parser, learner.grounder)
            outcomes.append(user.converse(agent, goal))
            times += [r.milliseconds for r in agent.readings]
    return outcomes


def figures(outcomes) -> dict:
    nav = [o for o in outcomes if o.goal.action == "walk"]
    deliver = [o for o in outcomes if o.goal.action == "bring"]
    turns = sum(o.turns for o in outcomes)
    return {"navigation": sum(o.completed for o in nav) / len(nav),
            "delivery": sum(o.completed for o in deliver) / len(deliver),
            "turns": statistics.mean(o.questions for o in outcomes),
            "not_understood": sum(o.not_understood for o in outcomes) / max(turns, 1)}


def experiment(building, seed: int, times: list[float], training: int = TRAINING):
    rng = random.Random(seed)
    learner = Learner(building)  # bootstrapped with the 20 pairs of dialog/language/bootstrap.yaml
    goals = goals_of(building, rng, TEST_USERS, TEST_USERS)  # navigation first, then delivery
    before = test(learner, building, goals, 10_000 * seed + 1000, times)
    learned, k = 0, 0
    while learned < training and k < HELD * training:  # as the paper: 35 successful conversations
        k += 1
        user = SimulatedUser(building, 10_000 * seed + 2000 + k)
        goal = _new_goal(building, rng, goals)
        agent = DialogAgent(learner.parser, learner.grounder)
        outcome = user.converse(agent, goal)
        if outcome.completed:
            learner.learn(agent.conversation, goal)
            learned += 1
    after = test(learner, building, goals, 10_000 * seed + 3000, times)
    # The paper's groups are different people; the same new users with the bootstrap parser say how
    # much of the difference is theirs.
    paired = test(Learner(building), building, goals, 10_000 * seed + 3000, [])
    return before, after, paired, k, learner


def _new_goal(building, rng: random.Random, taken):
    """A random navigation or delivery goal that is not a test goal."""
    while True:
        goal = goals_of(building, rng, 1, 1)[rng.randrange(2)]
        if goal not in taken:
            return goal


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10, help="independent repetitions (seeds 1..N)")
    parser.add_argument("--show", type=int, default=5, help="delivery conversations to print before and after "
                        "(the first repetition's first ones)")
    parser.add_argument("--training", type=int, default=TRAINING, help="successful conversations to learn "
                        "from (the paper: 35)")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    building = load_building("default")
    times: list[float] = []
    runs = []
    for seed in range(1, args.repeats + 1):
        before, after, paired, held, learner = experiment(building, seed, times, args.training)
        runs.append((figures(before), figures(after), held, len(learner.learned.entries), figures(paired)))
        if seed == 1:
            shown = (before, after)
    out: dict = {}
    for phase, index in (("init", 0), ("trained", 1), ("init_on_trained_users", 4)):
        out[phase] = {}
        spread = {}
        for key in ("navigation", "delivery", "turns", "not_understood"):
            values = [run[index][key] for run in runs]
            out[phase][key] = round(statistics.median(values), 3)
            spread[key] = [round(min(values), 3), round(max(values), 3)]
        out[phase]["spread"] = spread
    out["parse_ms"] = round(statistics.median(times), 2)
    out["parse_ms_p90"] = round(sorted(times)[int(0.9 * len(times))], 2)
    out["training_conversations"] = statistics.median(run[2] for run in runs)
    out["learned_entries"] = statistics.median(run[3] for run in runs)
    print(f"language understanding, default building: {args.repeats} repetitions of {TEST_USERS} test users x "
          f"(1 navigation + 1 delivery), before and after learning from {args.training} successful conversations; "
          "median [min-max]")
    print(f"{'':21} {'navigation':>18} {'delivery':>18} {'questions':>18} {'not understood':>18}")
    for phase in ("init", "trained", "init_on_trained_users"):
        f, s = out[phase], out[phase]["spread"]
        print(f"{phase:21} " + " ".join(f"{f[k]:>7.2f} [{s[k][0]:.2f}-{s[k][1]:.2f}]"
                                        for k in ("navigation", "delivery", "turns", "not_understood")))
    print(f"parse: median {out['parse_ms']:.2f} ms, p90 {out['parse_ms_p90']:.2f} ms per utterance "
          f"({len(times)} utterances); {out['training_conversations']} conversations held to learn from "
          f"{args.training}, "
          f"{out['learned_entries']} entries")
    print("goals: trained delivery >= 2x init delivery, trained questions < init, navigation not worse; "
          "parse_ms <= 50")
    for label, outcomes in zip(("BEFORE", "AFTER"), shown):
        for outcome in [o for o in outcomes if o.goal.action == "bring"][:args.show]:  # the first K deliveries
            print(f"\n[{label}] goal {outcome.goal.as_dict()} -> {'done' if outcome.completed else 'not done'}")
            for who, text in outcome.transcript:
                print(f"  {who:>5}: {text}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
