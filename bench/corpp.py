"""The seed's Figure 8 experiment: how many questions, how accurate, how rewarding, by what the
POMDP is told before it asks.

Simulated users (the same ones for every arm) each want a request drawn from the commonsense
distribution at a time of day (the world obeys the logic: only authorized people ask). Arms:
POMDP only (a uniform prior), LR+PP (uniform over what the logic allows), PR+PP (the P-log prior
without the logic) and CORPP (P-log given the logic's verdict). For each wrong-delivery penalty,
one PBVI policy serves all arms (its belief points come from all their priors).

    python bench/corpp.py [--users N] [--penalties 10 60 100] [--points N] [--plot FILE.png] [--json FILE]
                          [--workers N | --address ADDRESS]

Each penalty (its policy solved, then every population of users) is independent: with --workers or
--address they run on Ray through the sweep's pool (app/sweep/pool.py), with the same figures.

PBVI's belief points (--points) matter: the policy is approximate, and with 600 points PR+PP and
CORPP trade places at the higher penalties within the confidence intervals; 1500 (the default,
3-7 minutes per penalty here) gives better policies for every arm.

Users (the same ones for every arm): with prior users, each request is drawn from CORPP's own
prior and every answer follows the POMDP's observation model, so CORPP's advantage holds by
construction. The honest populations are also run: a share of users (10%, 30%) whose requests are
drawn uniformly from everything the logic allows instead of from the commonsense prior, and users
whose answers carry recognition errors that are not the model's (a wh-answer misheard as the value
next to it in the grammar 20% of the time, a yes/no flipped 15% of the time, where the model
assumes 5%).

JSON: {"penalties": {"10": {"corpp": {"questions", "accuracy", "reward", ..._ci95}, "pomdp": ...,
"lr_pp": ..., "pr_pp": ..., "off_prior_10": {"corpp": ..., ...}, "off_prior_30": {...},
"misheard": {...}}, ...}, "solve_s": {...}}.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.sweep.pool import map_jobs  # noqa: E402
from dialog.corpp import Dialog, SimulatedUser, belief_of, uniform_over  # noqa: E402
from dialog.logic import authorized, possible_requests  # noqa: E402
from dialog.people_db import load_people  # noqa: E402
from dialog.pomdp import Model, cached_solve  # noqa: E402
from dialog.prior import prior  # noqa: E402

ARMS = ("pomdp", "lr_pp", "pr_pp", "corpp")
NAMES = {"pomdp": "POMDP only", "lr_pp": "LR + PP", "pr_pp": "PR + PP", "corpp": "CORPP"}


def mean_ci(values: list[float]) -> tuple[float, float]:
    a = np.asarray(values, dtype=float)
    return float(a.mean()), float(1.96 * a.std(ddof=1) / np.sqrt(len(a))) if len(a) > 1 else 0.0


class MishearingUser:
    """Answers with errors the POMDP's observation model does not have: a wh-answer misheard as the
    value next to it in the grammar (a confusable word), a yes/no flipped more often than modelled."""

    def __init__(self, truth, model: Model, rng: np.random.Generator, wh_error: float = 0.2,
                 polar_error: float = 0.15):
        self.truth, self.model, self.rng = truth, model, rng
        self.wh_error, self.polar_error = wh_error, polar_error

    def __call__(self, attribute: str, value: str) -> str:
        a = ("item", "room", "person").index(attribute)
        right = self.truth[a]
        if value:
            said = "yes" if value == right else "no"
            return ({"yes": "no", "no": "yes"}[said]) if self.rng.random() < self.polar_error else said
        values = list(self.model.values[a])
        if self.rng.random() < self.wh_error and len(values) > 1:
            return values[(values.index(right) + 1) % len(values)]
        return right


def run_arms(policy, model: Model, priors: dict, times, truths, seeds, user) -> dict:
    row = {}
    for arm in ARMS:
        questions, right, rewards = [], [], []
        for t, truth, seed in zip(times, truths, seeds):
            outcome = Dialog(policy, priors[arm][t]).run(user(truth, model, np.random.default_rng(seed)), truth)
            questions.append(len(outcome.questions))
            right.append(float(outcome.request == truth))
            rewards.append(outcome.reward)
        (q, q_ci), (a, a_ci), (r, r_ci) = mean_ci(questions), mean_ci(right), mean_ci(rewards)
        row[arm] = {"questions": round(q, 3), "accuracy": round(a, 4), "reward": round(r, 2),
                    "questions_ci95": round(q_ci, 3), "accuracy_ci95": round(a_ci, 4), "reward_ci95": round(r_ci, 2)}
    return row


def print_arms(title: str, row: dict) -> None:
    print(f"  {title}")
    print(f"    {'arm':12} {'questions':>16} {'accuracy':>16} {'reward':>16}")
    for arm in ARMS:
        v = row[arm]
        print(f"    {NAMES[arm]:12} {v['questions']:8.2f} ± {v['questions_ci95']:5.2f} "
              f"{v['accuracy']:8.3f} ± {v['accuracy_ci95']:5.3f} {v['reward']:8.2f} ± {v['reward_ci95']:5.2f}")


def evaluate(values, penalty: float, starts, cache: str, points: int, priors, times, truths, seeds,
             populations) -> tuple[dict, float, int, float]:
    """One penalty: its policy, then every arm with every population; (row, solve s, alphas, s)."""
    t0 = time.perf_counter()
    model = Model(values, penalty=penalty)
    policy = cached_solve(model, starts, cache, points=points)
    row = run_arms(policy, model, priors, times, truths, seeds, SimulatedUser)
    for name, population in populations.items():
        row[name] = run_arms(policy, model, priors, times, population, seeds, SimulatedUser)
    row["misheard"] = run_arms(policy, model, priors, times, truths, seeds, MishearingUser)
    return row, round(policy.seconds, 2), len(policy.alphas), time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--users", type=int, default=1000)
    parser.add_argument("--penalties", type=float, nargs="+", default=[10.0, 60.0, 100.0])
    parser.add_argument("--points", type=int, default=1500, help="PBVI belief points")
    parser.add_argument("--cache", metavar="DIR", help="where solved policies are kept (default: a temporary folder)")
    parser.add_argument("--plot", metavar="FILE.png", default="corpp.png")
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--workers", type=int, help="solve and evaluate the penalties on a local Ray with N workers")
    parser.add_argument("--address", help="... or on this Ray cluster (bwi sweep --help)")
    args = parser.parse_args()
    db = load_people()
    allowed = authorized(db)
    requests = possible_requests(db)
    base = Model((db.items, db.rooms, db.names))
    priors = {arm: {} for arm in ARMS}
    for t in db.times:
        priors["pomdp"][t] = belief_of(base, None)
        priors["lr_pp"][t] = uniform_over(base, requests)
        priors["pr_pp"][t] = belief_of(base, prior(db, t, None))
        priors["corpp"][t] = belief_of(base, prior(db, t, allowed))
    rng = np.random.default_rng(0)
    times = [db.times[int(rng.integers(len(db.times)))] for _ in range(args.users)]
    truths = [base.states[int(rng.choice(len(base.states), p=priors["corpp"][t]))] for t in times]
    seeds = rng.integers(0, 2**31, args.users)
    # Off the prior: the same users, but a share of them want something drawn uniformly from what the
    # logic allows (requests the commonsense prior deems unlikely included).
    uniform = [requests[int(rng.integers(len(requests)))] for _ in range(args.users)]
    off = rng.random(args.users)
    populations = {"off_prior_10": [u if o < 0.1 else t for t, u, o in zip(truths, uniform, off)],
                   "off_prior_30": [u if o < 0.3 else t for t, u, o in zip(truths, uniform, off)]}
    cache = args.cache or tempfile.mkdtemp(prefix="corpp-")
    starts = [b for arm in ARMS for b in priors[arm].values()]
    figures: dict = {"users": args.users, "points": args.points, "penalties": {}, "solve_s": {}}
    jobs = [(base.values, penalty, starts, cache, args.points, priors, times, truths, seeds, populations)
            for penalty in args.penalties]
    for penalty, (row, solve_s, alphas, seconds) in zip(args.penalties,
                                                       map_jobs(evaluate, jobs, args.workers, args.address)):
        figures["solve_s"][f"{penalty:g}"] = solve_s
        figures["penalties"][f"{penalty:g}"] = row
        print(f"penalty {penalty:g} (policy: {alphas} alpha vectors, solved in {solve_s:.1f} s, "
              f"{seconds:.1f} s with the users)")
        print_arms("users off the prior: 10% want something drawn uniformly from what the logic allows",
                   row["off_prior_10"])
        print_arms("users off the prior: 30% of them", row["off_prior_30"])
        print_arms("prior users, answers misheard as the model does not expect (20% wh, 15% yes/no)",
                   row["misheard"])
        print_arms("prior users (requests from CORPP's own prior, answers as its model says: flattering)", row)
    plot(args.plot, figures)
    print(f"plot: {args.plot}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


def plot(path: str, figures: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    markers = {"pomdp": "o", "lr_pp": "s", "pr_pp": "^", "corpp": "*"}
    for arm in ARMS:
        xs = [row[arm]["questions"] for row in figures["penalties"].values()]
        ys = [row[arm]["accuracy"] for row in figures["penalties"].values()]
        ax.plot(xs, ys, marker=markers[arm], label=NAMES[arm])
        for penalty, x, y in zip(figures["penalties"], xs, ys):
            ax.annotate(penalty, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("questions asked (mean)")
    ax.set_ylabel("accuracy")
    ax.set_title("Figure 8: questions against accuracy (labels: wrong-delivery penalty)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    sys.exit(main())
