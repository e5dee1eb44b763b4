"""Understanding commands, before and after learning from conversations (Table 2 of the paper), with
simulated users (dialog/language/users.py) on the default building.

Each repetition: the parser is bootstrapped with the 20 pairs of dialog/language/bootstrap.yaml;
10 test users each convey 1 navigation and 1 delivery goal (INIT); other users hold conversations
on other goals until 35 have succeeded (as in the paper: "thirty-five such successful
conversations were used to retrain"), and it learns from those; 10 new users convey the same test
goals (TRAINED). Nothing learned is written to disk.

    python bench/language.py [--repeats N] [--training N] [--json FILE] [--show K]
    python bench/language.py --corpus DIR [--test-fold 3] [--train-folds 0,1,2] [--pair-with confirmed|reached|task]
                             [--train-limit N] [--phases test,test_np] [--json FILE]

`--training N` learns from N successful conversations instead of the paper's 35: the learning curve
(what more conversations teach of the users' own words).

`--corpus DIR` runs on the dialog study's real commands instead (bench/language_corpus.py): the first
command of each test-fold dialog on the study's building, per figure (walk_room, bring_recipient,
bring_item, move_item, move_source, move_goal) {before, after, keyword, n}, the same under
`reached_goal`, `learned` (entries by kind) and parse_ms {median, spread}. Fold 3 is the test set: develop
with `--test-fold 2 --train-folds 0,1`.

JSON keys (simulated users): init / trained: {navigation, delivery (goals completed), turns (questions per dialog),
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


def corpus_mode(args) -> int:
    from bench.language_corpus import run, show
    from dialog.language.corpus import CorpusError

    try:
        folds = tuple(int(f) for f in args.train_folds.split(",") if f.strip())
    except ValueError:
        print(f"error: --train-folds: folds are numbers, as 0,1,2 (got {args.train_folds!r})", file=sys.stderr)
        return 2
    if args.test_fold in folds:
        print(f"error: fold {args.test_fold} is both trained and tested on", file=sys.stderr)
        return 2
    try:
        phases = tuple(p.strip() for p in args.phases.split(",")) if args.phases else None
        out = run(args.corpus, args.test_fold, folds, args.pair_with, args.train_limit, args.show, phases)
    except (CorpusError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    show(out)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("--repeats", type=int, default=10, help="independent repetitions (seeds 1..N)")
    parser.add_argument("--show", type=int, default=5, help="delivery conversations to print before and after "
                        "(the first repetition's first ones)")
    parser.add_argument("--training", type=int, default=TRAINING, help="successful conversations to learn "
                        "from (the paper: 35)")
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--corpus", type=Path, metavar="DIR", help="the dialog study's folder: its real commands")
    parser.add_argument("--test-fold", type=int, default=3, help="the study's fold to test on (default 3)")
    parser.add_argument("--train-folds", default="0,1,2", help="the study's folds to learn from (default 0,1,2)")
    parser.add_argument("--pair-with", choices=("confirmed", "reached", "task"), default="confirmed",
                        help="pair each training dialog with the goal the worker confirmed (reached: only when it "
                        "was their task), or with the task they were given")
    parser.add_argument("--train-limit", type=int, help="learn from this many training dialogs at most")
    parser.add_argument("--phases", help="the test fold's folders to test on, e.g. test (default: all of them: the "
                        "study's agent differed between them, the workers' first commands did not)")
    args = parser.parse_args()
    if args.corpus is not None:
        return corpus_mode(args)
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
