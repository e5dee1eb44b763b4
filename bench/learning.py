"""The seed's Figure 5 experiment in simulation: the learning executor, episode after episode.

missions/learn_mail.yaml (world/buildings/figure5.yaml: 5 rooms, 8 doors, 4 people; carol and
dan passed their mail, so only alice and bob need visiting) is run once per episode with one
values folder, so each episode goes on from what the one before learned. First, to know the
truth, every plan of the partial policy is carried out as it stands (execute_plan), `--trials`
times each: the fastest on average is `optimal_plan`.

    python bench/learning.py [--episodes N] [--trials N] [--plot FILE.png] [--json FILE]
                             [--workers N | --address ADDRESS]

The episodes run one after another (each learns from the one before); the truth runs (each plan,
`--trials` times) are independent, and with --workers or --address they run on Ray through the
sweep's pool (app/sweep/pool.py), with the same figures as in this process, seed for seed.

JSON: chosen_plan, optimal_plan (the truly fastest, from the simulation), settled_episode (the
episode from which the chosen plan never changes again), candidate_plans, and per episode the
plan taken, its seconds, the chosen plan and the learned cost of each plan.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.run.mission import load_mission  # noqa: E402
from app.run.runner import Runner  # noqa: E402
from app.sweep.pool import map_jobs  # noqa: E402
from app.trees.loader import load_tree_text  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "missions" / "learn_mail.yaml"


def run_plan(plan: list[str], goal: str, seed: int) -> float:
    """Simulated seconds to carry out `plan` as it stands (no learning, replanning only if it breaks)."""
    mission = load_mission(MISSION, seed=seed)
    text = (f"root:\n  execute_plan: {{goal: \"{goal}\", plan: {json.dumps(plan)}, max_failures: 1}}\n")
    runner = Runner(dataclasses.replace(mission, tree=load_tree_text(text, str(MISSION))), trace=False)
    result = runner.run()
    if result.outcome != "succeeded":
        raise RuntimeError(f"plan {plan} did not succeed: {result.reason}")
    return result.time


def episode(values: str, seed: int) -> dict:
    runner = Runner(load_mission(MISSION, overrides={"values": values}, seed=seed))
    result = runner.run()
    assert result.trace is not None
    (_, summary), = result.trace.events("episode")
    return {**summary, "outcome": result.outcome, "mission_s": round(result.time, 2)}


def settled(chosen: list[tuple[str, ...]]) -> int:
    """The first episode (1-based) from which the chosen plan stays the same to the end."""
    at = len(chosen)
    while at > 1 and chosen[at - 2] == chosen[-1]:
        at -= 1
    return at


def plot(path: str, episodes: list[dict], names: list[str], truth: list[float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(11, 4.8))
    xs = [e["episode"] for e in episodes]
    for i, name in enumerate(names):
        line, = ax.plot(xs, [e["learned_costs"][i] for e in episodes], label=f"{name} (true {truth[i]:.1f} s)")
        ax.axhline(truth[i], color=line.get_color(), linestyle=":", linewidth=0.8)
    ax.scatter(xs, [e["seconds"] for e in episodes], color="black", marker="x", label="episode's time")
    ax.set_xlabel("episode")
    ax.set_ylabel("learned plan cost (s)")
    ax.set_title("Figure 5: learning which mail-collection plan is fastest")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def short(plan: list[str]) -> str:
    """A plan by its doors and whom it visits first: 'd1 d5 bob...'."""
    words = [a[a.index("(") + 1:-1] for a in plan if a.startswith(("gothrough", "collectmail"))]
    return " ".join(words)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--trials", type=int, default=2, help="runs of each plan to find the truly fastest")
    parser.add_argument("--plot", metavar="FILE.png", default="learning.png")
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--workers", type=int, help="run the truth runs on a local Ray with N workers")
    parser.add_argument("--address", help="... or on this Ray cluster (bwi sweep --help)")
    args = parser.parse_args()
    started = time.perf_counter()
    goal = load_mission(MISSION).params["goal"]
    with tempfile.TemporaryDirectory() as values:
        episodes = []
        for n in range(args.episodes):
            episodes.append(episode(values, seed=n))
    plans = episodes[0]["plans"]
    names = [short(p) for p in plans]
    seconds = map_jobs(run_plan, [(p, goal, 100 + k) for p in plans for k in range(args.trials)],
                       args.workers, args.address)
    truth = [sum(seconds[i * args.trials:(i + 1) * args.trials]) / args.trials for i in range(len(plans))]
    optimal = min(range(len(plans)), key=lambda i: truth[i])
    chosen = [tuple(e["chosen"]) for e in episodes]
    figures = {
        "chosen_plan": list(chosen[-1]), "optimal_plan": plans[optimal], "settled_episode": settled(chosen),
        "chosen_is_optimal": list(chosen[-1]) == plans[optimal], "episodes": len(episodes),
        "candidate_plans": [{"plan": p, "estimated_s": e, "true_s": round(t, 2)}
                            for p, e, t in zip(plans, episodes[0]["planner_costs"], truth)],
        "per_episode": [{k: e[k] for k in ("episode", "taken", "seconds", "chosen", "learned_costs")}
                        for e in episodes],
        "wall_s": round(time.perf_counter() - started, 1),
    }
    print(f"{len(plans)} plans within 1.5 of the cheapest estimate (doors, people):")
    print(f"{'#':>3} {'plan':34} {'estimate s':>10} {'true s':>7}")
    for i, (name, row) in enumerate(zip(names, figures["candidate_plans"])):
        print(f"{i:3d} {name:34} {row['estimated_s']:10.1f} {row['true_s']:7.1f}")
    print(f"\n{'episode':>7} {'taken':>5} {'seconds':>8} {'chosen':>6}  learned cost of each plan (s)")
    for e in episodes:
        taken = plans.index(e["taken"]) if e["taken"] in plans else -1
        costs = " ".join(f"{c:6.1f}" for c in e["learned_costs"])
        print(f"{e['episode']:7d} {taken:5d} {e['seconds']:8.1f} {plans.index(e['chosen']):6d}  {costs}")
    print(f"\nchosen: {short(figures['chosen_plan'])}; truly fastest: {names[optimal]}; "
          f"settled from episode {figures['settled_episode']} (the paper: 12); wall {figures['wall_s']} s")
    plot(args.plot, episodes, names, truth)
    print(f"plot: {args.plot}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
